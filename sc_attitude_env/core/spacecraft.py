"""A spacecraft with reaction wheels and disturbance torques: the full right-hand side and its RK4.

State ``(L, w, h)``: attitude quaternion (4,), inertial body rate (3,) [rad/s], wheel momenta
(N,) [N m s]. The body's torque is the sum of the terms of ``docs/SPEC.md`` section 8::

    J dw/dt = M_c + M_g + M_d(t, L) - A u - w x (J w + A h),    dh/dt = u,

with ``M_c`` a torque applied directly (torquers; zero when wheels actuate), ``M_g`` the gravity
gradient, ``M_d`` the disturbance (:mod:`.disturbance`) and ``-A u - w x (A h)`` the wheels
(:mod:`.wheels`, ``u`` motor minus friction torques). The rigid-body part, ``w x (J w)``, ``M_g``
and the kinematics, is :func:`sc_attitude_env.core.dynamics._deriv`, unchanged.

Wheel parameters travel as ``wp = (I_w, c_v, c_c, Omega_c, Omega_max)`` (:data:`WP_DIM`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core.disturbance import disturbance_torque, periodic_basis
from sc_attitude_env.core.dynamics import _deriv
from sc_attitude_env.core.wheels import clamp_speeds, wheel_torque

__all__ = ["WP_DIM", "wheel_params", "derivatives", "propagate"]

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

WP_DIM = 5
WP_IW, WP_CV, WP_CC, WP_OMC, WP_OMMAX = range(WP_DIM)


def wheel_params(
    inertia: float, max_speed: float, viscous: float = 0.0, coulomb: float = 0.0, coulomb_speed: float = 1.0
) -> NDArray[np.float64]:
    """``wp`` (5,): ``I_w`` [kg m^2], ``c_v`` [N m s/rad], ``c_c`` [N m], ``Omega_c`` [rad/s], ``Omega_max`` [rad/s]."""
    return np.array([inertia, viscous, coulomb, coulomb_speed, max_speed], dtype=np.float64)


@_jit_inline
def _stage(q0, q1, q2, q3, w0, w1, w2, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, dh):
    """``(dL/dt, dw/dt)`` (7 scalars) and ``dh/dt`` into ``dh`` at one state and time ``t`` [s]."""
    m0, m1, m2 = m[0], m[1], m[2]
    if A.shape[1] > 0:
        a0, a1, a2 = wheel_torque(A, h, u, w0, w1, w2, wp[WP_IW], wp[WP_CV], wp[WP_CC], wp[WP_OMC], dh)
        m0, m1, m2 = m0 + a0, m1 + a1, m2 + a2
    if cf.shape[0] > 0:
        s1, c1, s2, c2 = periodic_basis(n, t)
        d0, d1, d2 = disturbance_torque(cf, q0, q1, q2, q3, s1, c1, s2, c2)
        m0, m1, m2 = m0 + d0, m1 + d1, m2 + d2
    return _deriv(q0, q1, q2, q3, w0, w1, w2, m0, m1, m2, J, Jinv, wstar3, ggc)


@_jit
def _derivatives(q, w, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, dq, dw, dh):
    r = _stage(q[0], q[1], q[2], q[3], w[0], w[1], w[2], h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, dh)
    for j in range(4):
        dq[j] = r[j]
    for j in range(3):
        dw[j] = r[4 + j]


@_jit
def _propagate(q, w, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, step, n_substeps):
    """RK4 over ``n_substeps`` steps of ``step`` [s] in place on ``q``, ``w``, ``h``; speed clamp after each."""
    nw = h.shape[0]
    hs = np.empty(nw)
    k1, k2, k3, k4 = np.empty(nw), np.empty(nw), np.empty(nw), np.empty(nw)
    q0, q1, q2, q3, w0, w1, w2 = q[0], q[1], q[2], q[3], w[0], w[1], w[2]
    half = 0.5 * step
    for _ in range(n_substeps):
        a = _stage(q0, q1, q2, q3, w0, w1, w2, h, t, m, u, A, wp, J, Jinv, wstar3, ggc, cf, n, k1)
        for k in range(nw):
            hs[k] = h[k] + half * k1[k]
        b = _stage(
            q0 + half * a[0],
            q1 + half * a[1],
            q2 + half * a[2],
            q3 + half * a[3],
            w0 + half * a[4],
            w1 + half * a[5],
            w2 + half * a[6],
            hs,
            t + half,
            m,
            u,
            A,
            wp,
            J,
            Jinv,
            wstar3,
            ggc,
            cf,
            n,
            k2,
        )
        for k in range(nw):
            hs[k] = h[k] + half * k2[k]
        c = _stage(
            q0 + half * b[0],
            q1 + half * b[1],
            q2 + half * b[2],
            q3 + half * b[3],
            w0 + half * b[4],
            w1 + half * b[5],
            w2 + half * b[6],
            hs,
            t + half,
            m,
            u,
            A,
            wp,
            J,
            Jinv,
            wstar3,
            ggc,
            cf,
            n,
            k3,
        )
        for k in range(nw):
            hs[k] = h[k] + step * k3[k]
        d = _stage(
            q0 + step * c[0],
            q1 + step * c[1],
            q2 + step * c[2],
            q3 + step * c[3],
            w0 + step * c[4],
            w1 + step * c[5],
            w2 + step * c[6],
            hs,
            t + step,
            m,
            u,
            A,
            wp,
            J,
            Jinv,
            wstar3,
            ggc,
            cf,
            n,
            k4,
        )
        s = step / 6.0
        q0 += s * (a[0] + 2.0 * (b[0] + c[0]) + d[0])
        q1 += s * (a[1] + 2.0 * (b[1] + c[1]) + d[1])
        q2 += s * (a[2] + 2.0 * (b[2] + c[2]) + d[2])
        q3 += s * (a[3] + 2.0 * (b[3] + c[3]) + d[3])
        w0 += s * (a[4] + 2.0 * (b[4] + c[4]) + d[4])
        w1 += s * (a[5] + 2.0 * (b[5] + c[5]) + d[5])
        w2 += s * (a[6] + 2.0 * (b[6] + c[6]) + d[6])
        for k in range(nw):
            h[k] += s * (k1[k] + 2.0 * (k2[k] + k3[k]) + k4[k])
        inv = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0, q1, q2, q3 = q0 * inv, q1 * inv, q2 * inv, q3 * inv
        t += step
        if nw > 0:
            w[0], w[1], w[2] = w0, w1, w2
            clamp_speeds(A, h, w, Jinv, wp[WP_IW], wp[WP_OMMAX])
            w0, w1, w2 = w[0], w[1], w[2]
    q[0], q[1], q[2], q[3] = q0, q1, q2, q3
    w[0], w[1], w[2] = w0, w1, w2
    return t


def _args(q, w, h, torque, motor, A, wp, J, cf):
    q = np.array(q, dtype=np.float64, copy=True)
    w = np.array(w, dtype=np.float64, copy=True)
    A = np.zeros((3, 0)) if A is None else np.ascontiguousarray(A, dtype=np.float64)
    h = np.zeros(A.shape[1]) if h is None else np.array(h, dtype=np.float64, copy=True)
    m = np.zeros(3) if torque is None else np.array(torque, dtype=np.float64).reshape(3)
    u = np.zeros(A.shape[1]) if motor is None else np.array(motor, dtype=np.float64).reshape(A.shape[1])
    wp = np.ones(WP_DIM) if wp is None else np.ascontiguousarray(wp, dtype=np.float64)
    J = np.ascontiguousarray(J, dtype=np.float64)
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
    q, w, h, m, u, A, wp, J, Jinv, cf = _args(q, w, h, torque, motor, A, wp, J, cf)
    step = dt / n_substeps
    _propagate(q, w, h, float(t), m, u, A, wp, J, Jinv, float(wstar3), float(ggc), cf, float(n), step, int(n_substeps))
    return q, w, h
