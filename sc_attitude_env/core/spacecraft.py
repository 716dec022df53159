"""A spacecraft with reaction wheels and disturbance torques: the full right-hand side and its RK4.

State ``(L, w, h)``: attitude quaternion (4,), inertial body rate (3,) [rad/s], wheel momenta
(N,) [N m s]. The body's torque is the sum of the terms of ``docs/SPEC.md`` section 8::

    J dw/dt = M_c + M_g + M_d(t, L) - A u - w x (J w + A h),    dh/dt = u,

with ``M_c`` a torque applied directly (torquers; zero when wheels actuate), ``M_g`` the gravity
gradient, ``M_d`` the disturbance (:mod:`.disturbance`) and ``-A u - w x (A h)`` the wheels
(:mod:`.wheels`, ``u`` motor minus friction torques). This module is the array interface to the
env's own right-hand side and integrator, :func:`sc_attitude_env.core.dynamics.rhs` and ``rk4``
with the wheel and disturbance terms (0, 3 or 4 wheels), for tests and for pure use.

Wheel parameters travel as ``wp = (I_w, c_v, c_c, Omega_c, Omega_max)`` (:data:`WP_DIM`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.dynamics import rhs, rk4
from sc_attitude_env.core.quaternion import as_quaternion
from sc_attitude_env.core.wheels import clamp_speeds

__all__ = ["WP_DIM", "wheel_params", "derivatives", "propagate"]

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

WP_DIM = 5
WP_IW, WP_CV, WP_CC, WP_OMC, WP_OMMAX = range(WP_DIM)


def wheel_params(
    inertia: float, max_speed: float, viscous: float = 0.0, coulomb: float = 0.0, coulomb_speed: float = 1.0
) -> NDArray[np.float64]:
    """``wp`` (5,): ``I_w`` [kg m^2], ``c_v`` [N m s/rad], ``c_c`` [N m], ``Omega_c`` [rad/s], ``Omega_max`` [rad/s].

    ``inertia``, ``max_speed``, ``coulomb_speed`` > 0 with a finite reciprocal (the dynamics divide
    by them), ``viscous``, ``coulomb`` >= 0 (``ValueError`` naming the argument otherwise)."""
    inertia = V.divisor(inertia, "inertia", "[kg m^2]")
    max_speed = V.divisor(max_speed, "max_speed", "[rad/s]")
    viscous = V.positive(viscous, "viscous", allow_zero=True, unit="[N m s/rad]")
    coulomb = V.positive(coulomb, "coulomb", allow_zero=True, unit="[N m]")
    coulomb_speed = V.divisor(coulomb_speed, "coulomb_speed", "[rad/s]")
    return np.array([inertia, viscous, coulomb, coulomb_speed, max_speed], dtype=np.float64)


@_jit_inline
def _wheels3(A, u, wp, fric):
    return (A[0, 0], A[1, 0], A[2, 0], A[0, 1], A[1, 1], A[2, 1], A[0, 2], A[1, 2], A[2, 2]), (u[0], u[1], u[2])


@_jit_inline
def _wheels4(A, u, wp, fric):
    return (
        (A[0, 0], A[1, 0], A[2, 0], A[0, 1], A[1, 1], A[2, 1], A[0, 2], A[1, 2], A[2, 2], A[0, 3], A[1, 3], A[2, 3]),
        (u[0], u[1], u[2], u[3]),
    )


@_jit_inline
def _cf(cf):
    return (
        cf[0], cf[1], cf[2], cf[3], cf[4], cf[5], cf[6], cf[7], cf[8],
        cf[9], cf[10], cf[11], cf[12], cf[13], cf[14], cf[15], cf[16], cf[17],
    )  # fmt: skip


@_jit_inline
def _step(x, t, m, J, Jinv, ws, gg, dist, wheels, step):
    """One :func:`~sc_attitude_env.core.dynamics.rk4` step of the tuple state ``x`` from ``t``."""
    return rk4(x, t, m, J, Jinv, (ws, gg, None, dist, wheels), step)


@_jit
def _propagate(q, w, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, step, n_substeps):
    """RK4 (``core.dynamics.rk4``, the env's integrator) over ``n_substeps`` steps of ``step`` [s]
    in place on ``q``, ``w``, ``h``; the wheels' speed clamp after each step. Returns the end time."""
    nw = h.shape[0]
    mt = (m[0], m[1], m[2])
    fric = (wp[WP_CV], wp[WP_CC], wp[WP_OMC])  # zero coefficients add exactly zero
    cfz = cf if cf.shape[0] > 0 else np.zeros(18)  # zero coefficients add exactly zero
    for _ in range(n_substeps):
        core = (q[0], q[1], q[2], q[3], w[0], w[1], w[2])
        dist = (_cf(cfz), n, math.sin(n * t), math.cos(n * t), t)
        if nw == 0:
            y = _step(core, t, mt, J, Jinv, wstar3, ggc, dist, None, step)
        elif nw == 3:
            a, uu = _wheels3(A, u, wp, fric)
            y3 = _step(
                core + (h[0], h[1], h[2]), t, mt, J, Jinv, wstar3, ggc, dist, (a, uu, 1.0 / wp[WP_IW], fric), step
            )
            h[0], h[1], h[2] = y3[7], y3[8], y3[9]
            y = (y3[0], y3[1], y3[2], y3[3], y3[4], y3[5], y3[6])
        else:
            a4, u4 = _wheels4(A, u, wp, fric)
            xs4 = core + (h[0], h[1], h[2], h[3])
            y4 = _step(xs4, t, mt, J, Jinv, wstar3, ggc, dist, (a4, u4, 1.0 / wp[WP_IW], fric), step)
            h[0], h[1], h[2], h[3] = y4[7], y4[8], y4[9], y4[10]
            y = (y4[0], y4[1], y4[2], y4[3], y4[4], y4[5], y4[6])
        q[0], q[1], q[2], q[3] = y[0], y[1], y[2], y[3]
        w[0], w[1], w[2] = y[4], y[5], y[6]
        t += step
        if nw > 0:
            clamp_speeds(A, h, w, Jinv, wp[WP_IW], wp[WP_OMMAX])
    return t


@_jit
def _derivatives(q, w, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, dq, dw, dh):
    nw = h.shape[0]
    mt = (m[0], m[1], m[2])
    fric = (wp[WP_CV], wp[WP_CC], wp[WP_OMC])
    core = (q[0], q[1], q[2], q[3], w[0], w[1], w[2])
    cfz = cf if cf.shape[0] > 0 else np.zeros(18)
    dist = (_cf(cfz), n, math.sin(n * t), math.cos(n * t), t)
    if nw == 3:
        a, uu = _wheels3(A, u, wp, fric)
        r3 = rhs(core + (h[0], h[1], h[2]), t, mt, J, Jinv, (wstar3, ggc, None, dist, (a, uu, 1.0 / wp[WP_IW], fric)))
        for k in range(3):
            dh[k] = r3[7 + k]
        r = (r3[0], r3[1], r3[2], r3[3], r3[4], r3[5], r3[6])
    elif nw == 4:
        a4, u4 = _wheels4(A, u, wp, fric)
        r4 = rhs(
            core + (h[0], h[1], h[2], h[3]), t, mt, J, Jinv, (wstar3, ggc, None, dist, (a4, u4, 1.0 / wp[WP_IW], fric))
        )
        for k in range(4):
            dh[k] = r4[7 + k]
        r = (r4[0], r4[1], r4[2], r4[3], r4[4], r4[5], r4[6])
    else:
        r = rhs(core, t, mt, J, Jinv, (wstar3, ggc, None, dist, None))
    for j in range(4):
        dq[j] = r[j]
    for j in range(3):
        dw[j] = r[4 + j]


def _args(q, w, h, torque, motor, A, wp, J, cf):
    if as_quaternion(q, "q").shape != (4,):  # finite, non-zero: checked only, the given entries are integrated
        raise ValueError(f"q must have shape (4,) (l0, l1, l2, l3), got {np.shape(q)}")
    q = np.array(q, dtype=np.float64, copy=True)
    w = np.array(V.real_rows(w, (3,), "w"), dtype=np.float64, copy=True)
    if not np.all(np.isfinite(w)):
        raise ValueError(f"w must be finite [rad/s], got {w.tolist()}")
    J = V.validate_inertia(J, "J")
    A = np.zeros((3, 0)) if A is None else np.ascontiguousarray(A, dtype=np.float64)
    h = np.zeros(A.shape[1]) if h is None else np.array(h, dtype=np.float64, copy=True)
    m = np.zeros(3) if torque is None else np.array(torque, dtype=np.float64).reshape(3)
    u = np.zeros(A.shape[1]) if motor is None else np.array(motor, dtype=np.float64).reshape(A.shape[1])
    wp = np.ones(WP_DIM) if wp is None else np.ascontiguousarray(wp, dtype=np.float64)
    J = np.ascontiguousarray(J)
    cf = np.zeros(0) if cf is None else np.ascontiguousarray(cf, dtype=np.float64)
    return q, w, h, m, u, A, wp, J, np.linalg.inv(J), cf


def derivatives(
    q: ArrayLike,
    w: ArrayLike,
    J: ArrayLike,
    *,
    h: ArrayLike | None = None,
    t: float = 0.0,
    torque: ArrayLike | None = None,
    motor: ArrayLike | None = None,
    A: ArrayLike | None = None,
    wp: ArrayLike | None = None,
    cf: ArrayLike | None = None,
    n: float = 0.0,
    wstar3: float = 0.0,
    ggc: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(dL/dt, dw/dt, dh/dt)`` of one state (convenience wrapper; allocates)."""
    q, w, h, m, u, A, wp, J, Jinv, cf = _args(q, w, h, torque, motor, A, wp, J, cf)
    dq, dw, dh = np.empty(4), np.empty(3), np.empty(h.shape[0])
    _derivatives(q, w, h, float(t), m, u, A, wp, J, Jinv, float(wstar3), float(ggc), cf, float(n), dq, dw, dh)
    return dq, dw, dh


def propagate(
    q: ArrayLike,
    w: ArrayLike,
    J: ArrayLike,
    dt: float,
    n_substeps: int = 1,
    *,
    h: ArrayLike | None = None,
    t: float = 0.0,
    torque: ArrayLike | None = None,
    motor: ArrayLike | None = None,
    A: ArrayLike | None = None,
    wp: ArrayLike | None = None,
    cf: ArrayLike | None = None,
    n: float = 0.0,
    wstar3: float = 0.0,
    ggc: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(L, w, h)`` after ``n_substeps`` RK4 steps of ``dt / n_substeps`` [s] from time ``t`` (copies).

    ``torque`` (3,) [N m] direct body torque and ``motor`` (N,) [N m] wheel motor torques, both
    held; ``A`` (3, N) spin axes, ``wp`` :func:`wheel_params`; ``cf`` (18,) disturbance
    coefficients (:func:`sc_attitude_env.core.disturbance.coefficients`) at orbital rate ``n``
    [rad/s]; ``wstar3``, ``ggc`` as in :mod:`sc_attitude_env.core.dynamics`.
    """
    dt = V.positive(dt, "dt", allow_zero=True, unit="[s]")
    n_substeps = V.integer(n_substeps, "n_substeps", 1, 10**6)
    q, w, h, m, u, A, wp, J, Jinv, cf = _args(q, w, h, torque, motor, A, wp, J, cf)
    step = dt / n_substeps
    _propagate(q, w, h, float(t), m, u, A, wp, J, Jinv, float(wstar3), float(ggc), cf, float(n), step, int(n_substeps))
    return q, w, h
