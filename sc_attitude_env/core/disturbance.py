"""Disturbance torques (``docs/SPEC.md`` section 8.3; Wie 2008; Markley & Crassidis 2014).

``M_d(t, L) = b_body + S(L) b_ref + sum_{k=1,2} c_k sin(k n t + phi_k)`` [N m, body axes]:

* ``b_body`` a bias fixed in the body (residual magnetic dipole, a leaking thruster);
* ``b_ref`` a bias fixed in the reference frame (solar pressure on an inertially fixed geometry),
  which rotates in body axes as the body turns;
* ``c_k sin(k n t + phi_k)``, ``k = 1, 2``: orbit-periodic terms at the orbital rate
  ``n = sqrt(mu / R^3)`` and twice it (aerodynamic, magnetic and gravity-gradient residuals are
  dominated by ``n`` and ``2n``), ``c_k`` a vector and ``phi_k`` a phase per body axis.

Each is drawn per episode (the env's sampler). Stored per episode as the 18 coefficients
:data:`N_COEFFS`: ``b_body`` (3), ``b_ref`` (3), ``P_1 = c_1 cos phi_1``, ``Q_1 = c_1 sin phi_1``,
``P_2``, ``Q_2`` (3 each), so that ``c_k sin(k n t + phi_k) = P_k sin(k n t) + Q_k cos(k n t)``:
the periodic part costs one ``sin``/``cos`` pair per time (:func:`periodic_basis`), the same for all
three axes and both harmonics.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.extending import overload
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "N_COEFFS",
    "MAX_PHASE_STEP",
    "coefficients",
    "periodic_basis",
    "basis_near",
    "advance_phase",
    "disturbance_torque",
    "add_disturbance",
    "evaluate",
]

_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

N_COEFFS = 18
"""Coefficients of one episode's disturbance: ``b_body, b_ref, P_1, Q_1, P_2, Q_2`` (3 each)."""


def coefficients(
    b_body: ArrayLike = (0.0, 0.0, 0.0),
    b_ref: ArrayLike = (0.0, 0.0, 0.0),
    c1: ArrayLike = (0.0, 0.0, 0.0),
    phi1: ArrayLike = (0.0, 0.0, 0.0),
    c2: ArrayLike = (0.0, 0.0, 0.0),
    phi2: ArrayLike = (0.0, 0.0, 0.0),
) -> NDArray[np.float64]:
    """The (18,) coefficient vector of ``b_body, b_ref`` [N m] and ``c_k`` [N m], ``phi_k`` [rad] (3 each)."""
    c1, phi1, c2, phi2 = (np.asarray(x, dtype=np.float64) for x in (c1, phi1, c2, phi2))
    return np.concatenate(
        [np.asarray(b_body, float), np.asarray(b_ref, float), c1 * np.cos(phi1), c1 * np.sin(phi1)]
        + [c2 * np.cos(phi2), c2 * np.sin(phi2)]
    )


@_jit_inline
def periodic_basis(n, t):
    """``(sin nt, cos nt, sin 2nt, cos 2nt)`` for orbital rate ``n`` [rad/s] at time ``t`` [s]."""
    s, c = math.sin(n * t), math.cos(n * t)
    return s, c, 2.0 * s * c, (c - s) * (c + s)


@_jit_inline
def disturbance_torque(cf, q0, q1, q2, q3, s1, c1, s2, c2):
    """``M_d`` [N m, body axes] (3 scalars) from the coefficients ``cf`` (18,), the attitude ``L``
    (unit) and :func:`periodic_basis` at this time."""
    # S(L) b_ref = b - 2 l0 (l x b) + 2 l x (l x b)   (SPEC section 1)
    b0, b1, b2 = cf[3], cf[4], cf[5]
    x0 = q2 * b2 - q3 * b1
    x1 = q3 * b0 - q1 * b2
    x2 = q1 * b1 - q2 * b0
    y0 = q2 * x2 - q3 * x1
    y1 = q3 * x0 - q1 * x2
    y2 = q1 * x1 - q2 * x0
    r0 = b0 - 2.0 * q0 * x0 + 2.0 * y0
    r1 = b1 - 2.0 * q0 * x1 + 2.0 * y1
    r2 = b2 - 2.0 * q0 * x2 + 2.0 * y2
    return (
        cf[0] + r0 + (cf[6] * s1 + cf[9] * c1) + (cf[12] * s2 + cf[15] * c2),
        cf[1] + r1 + (cf[7] * s1 + cf[10] * c1) + (cf[13] * s2 + cf[16] * c2),
        cf[2] + r2 + (cf[8] * s1 + cf[11] * c1) + (cf[14] * s2 + cf[17] * c2),
    )


@nb.njit(cache=True, nogil=True, error_model="numpy")
def _evaluate(cf, q, t, n, out):
    for i in range(q.shape[0]):
        s1, c1, s2, c2 = periodic_basis(n, t[i])
        out[i, 0], out[i, 1], out[i, 2] = disturbance_torque(cf, q[i, 0], q[i, 1], q[i, 2], q[i, 3], s1, c1, s2, c2)


def evaluate(cf: ArrayLike, q: ArrayLike, t: ArrayLike, n: float) -> NDArray[np.float64]:
    """``M_d`` (M, 3) [N m] at attitudes ``q`` (M, 4) and times ``t`` (M,) [s] (the compiled formula)."""
    q = np.array(q, dtype=np.float64, ndmin=2)
    t = np.broadcast_to(np.asarray(t, dtype=np.float64), q.shape[:1]).copy()
    out = np.empty((q.shape[0], 3))
    _evaluate(np.ascontiguousarray(cf, dtype=np.float64), q, t, float(n), out)
    return out


# --- the disturbance term of core.dynamics.rhs (compiled away when off) -------------------------
# Per row the kernel passes ``dist = (cf, n, s_ref, c_ref, t_ref)``: the 18 coefficients as a
# tuple, the orbital rate, and ``sin(n t_ref)``, ``cos(n t_ref)`` at the start ``t_ref`` of the
# control step (advanced step by step in the state row, :func:`advance_phase`). The stage times
# are within one control step of ``t_ref``, so the basis at ``t`` follows from the angle-addition
# formulas with ``sin``/``cos`` of ``x = n (t - t_ref)`` by their Taylor series (``|x| <= 0.1``,
# which the config guarantees: error below ``x^11/11! < 3e-19``): no transcendental call per stage.

MAX_PHASE_STEP = 0.1
"""Largest ``n * control_dt`` [rad] the stage series is used for (the config checks it)."""


# Taylor coefficients (multiplications only: divisions would dominate the disturbance term's cost)
_S3, _S5, _S7, _S9, _S11 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0
_C2, _C4, _C6, _C8, _C10 = -0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0


@_jit_inline
def _sin_cos_small(x):
    """``(sin x, cos x)`` for ``|x| <= 0.1`` by Taylor series (to ``x^10``)."""
    z = x * x
    s = x * (1.0 + z * (_S3 + z * (_S5 + z * (_S7 + z * (_S9 + z * _S11)))))
    c = 1.0 + z * (_C2 + z * (_C4 + z * (_C6 + z * (_C8 + z * _C10))))
    return s, c


@_jit_inline
def basis_near(n, s_ref, c_ref, t_ref, t):
    """:func:`periodic_basis` at ``t`` from ``sin``/``cos`` of ``n t_ref`` (``|n (t - t_ref)| <= 0.1``)."""
    ds, dc = _sin_cos_small(n * (t - t_ref))
    s = s_ref * dc + c_ref * ds
    c = c_ref * dc - s_ref * ds
    return s, c, 2.0 * s * c, (c - s) * (c + s)


@_jit_inline
def advance_phase(s, c, sin_step, cos_step):
    """``(sin, cos)`` of ``n t`` advanced by one control step (``sin_step = sin(n dt)`` ...)."""
    return s * cos_step + c * sin_step, c * cos_step - s * sin_step


def add_disturbance(dist, x, t, t0, t1, t2):
    """``t + M_d`` for :func:`sc_attitude_env.core.dynamics.rhs`; compiled only."""
    raise NotImplementedError("compiled-only helper")


@overload(add_disturbance, inline="always", jit_options={"cache": True})
def _add_disturbance_impl(dist, x, t, t0, t1, t2):
    if isinstance(dist, types.NoneType):  # off: compiled away
        return lambda dist, x, t, t0, t1, t2: (t0, t1, t2)

    def disturbance(dist, x, t, t0, t1, t2):
        cf, n, s_ref, c_ref, t_ref = dist
        s1, c1, s2, c2 = basis_near(n, s_ref, c_ref, t_ref, t)
        d0, d1, d2 = disturbance_torque(cf, x[0], x[1], x[2], x[3], s1, c1, s2, c2)
        return t0 + d0, t1 + d1, t2 + d2

    return disturbance
