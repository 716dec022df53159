"""Reaction wheels: spin-axis layouts, torque allocation, motor and speed limits, friction, and the
wheels' term of the right-hand side (``docs/SPEC.md`` section 8.1; the standard model of
Markley & Crassidis 2014 and Wie 2008).

Model. ``N`` wheels with unit spin axes ``a_k`` (body axes), the columns of ``A`` (3, N), each with
axial inertia ``I_w`` [kg m^2]. The state of wheel ``k`` is its absolute axial angular momentum
``h_k = I_w (a_k^T w + Omega_k)`` [N m s], ``Omega_k`` its speed relative to the body [rad/s].
``J`` is the spacecraft inertia with the wheels' transverse inertia included and their axial
inertia excluded. The total angular momentum in body axes is ``H = J w + A h``, and
``dH/dt + w x H = M_ext`` gives::

    J dw/dt = M_ext - A u - w x (J w + A h),      dh/dt = u,      u = u_motor - f(Omega),

``f(Omega) = c_v Omega + c_c tanh(Omega / Omega_c)`` the (optional) bearing friction. Motor torque
and friction are internal: they exchange momentum between body and wheels and leave ``H``
unchanged (in inertial components ``S(L)^T H`` is constant when ``M_ext = 0``).

Actuation over one control step (zero-order hold of the motor torques):

1. :func:`allocate`: a body-torque command ``M_c`` [N m] becomes motor torques ``u = -A+ M_c``
   (``A+`` the Moore-Penrose pseudo-inverse; ``A+ = A^T`` for three orthogonal wheels), the
   minimum-norm torques whose reaction on the body is ``-A u = M_c``;
2. :func:`limit_motor`: each wheel's torque clipped to ``[-u_max, u_max]`` (per wheel: a
   saturated wheel does not scale down the others);
3. :func:`limit_speed`: the motor cannot drive a wheel past ``|Omega_k| <= Omega_max``. A torque
   that would carry ``Omega_k`` beyond the limit within the held step is reduced so that the wheel
   just reaches it (to zero at the limit); torque that slows the wheel, and the other wheels'
   torques, are untouched;
4. during the integration :func:`add_wheels` is the wheels' term of the body's torque sum, and
   after each integration step :func:`clamp_speeds` removes what the body-rate coupling
   ``-a_k^T dw/dt`` alone can add beyond the limit (a brake impulse between wheel and body that
   conserves ``H`` exactly; zero unless a wheel sits at its limit).

Everything here is pure (arrays and floats, no gymnasium); the compiled functions take one row.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.extending import overload
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core import validation as V

__all__ = [
    "ISOTROPIC_PYRAMID_ELEVATION",
    "orthogonal_axes",
    "pyramid_axes",
    "validate_axes",
    "allocation_matrix",
    "allocate",
    "limit_motor",
    "limit_speed",
    "friction",
    "wheel_speeds",
    "clamp_speeds",
    "command_wheels",
    "add_wheels",
    "total_momentum",
]

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

ISOTROPIC_PYRAMID_ELEVATION = math.atan(1.0 / math.sqrt(2.0))
"""35.26 deg [rad]: the pyramid whose spin axes are the cube diagonals ``(+-1, +-1, 1)/sqrt(3)``,
``A A^T = (4/3) I`` (equal torque and momentum capability about every body axis). Each axis is
then ``arccos(1/sqrt(3)) = 54.74 deg`` from the pyramid axis ``z``."""


def orthogonal_axes() -> NDArray[np.float64]:
    """(3, 3): three wheels along the body axes, ``A = I``."""
    return np.eye(3)


def pyramid_axes(elevation: float = ISOTROPIC_PYRAMID_ELEVATION) -> NDArray[np.float64]:
    """(3, 4): ``a_k = (cos b cos al_k, cos b sin al_k, sin b)``, ``al_k = 45 deg + k 90 deg``,
    ``b = elevation`` [rad] of each spin axis above the body ``xy`` plane (SPEC 8.1), in ``(0, pi/2)``
    (the axes span 3-D; ``ValueError`` otherwise)."""
    elevation = V.positive(elevation, "elevation", unit="[rad]")
    if not elevation < math.pi / 2:
        raise ValueError(f"elevation must be in (0, pi/2) [rad], got {elevation!r}")
    alpha = np.radians(45.0 + 90.0 * np.arange(4))
    cb, sb = math.cos(elevation), math.sin(elevation)
    return np.array([cb * np.cos(alpha), cb * np.sin(alpha), np.full(4, sb)])


def validate_axes(axes: ArrayLike, name: str = "wheel_axes") -> NDArray[np.float64]:
    """Spin axes as ``(N, 3)`` (one row per wheel, ``3 <= N <= 6``) -> unit columns ``A`` (3, N).

    Raises ``ValueError`` naming ``name`` for non-finite or zero axes and for axes that do not
    span 3-D (smallest singular value of ``A`` below 1e-6 of the largest): then some body torque
    cannot be produced at all.
    """
    try:
        arr = np.asarray(axes, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an (N, 3) array of spin axes, 3 <= N <= 6, got {axes!r}") from None
    if arr.ndim != 2 or arr.shape[1] != 3 or not 3 <= arr.shape[0] <= 6:
        raise ValueError(f"{name} must be an (N, 3) array of spin axes, 3 <= N <= 6, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    norms = np.linalg.norm(arr, axis=1)
    if np.any(norms == 0.0):
        raise ValueError(f"{name} must be non-zero vectors, got {arr.tolist()}")
    A = (arr / norms[:, None]).T
    sv = np.linalg.svd(A, compute_uv=False)
    if sv[-1] < 1e-6 * sv[0]:
        raise ValueError(
            f"{name} must span 3-D (every body torque reachable), got axes {arr.tolist()} "
            f"with singular values {sv.tolist()}"
        )
    return np.ascontiguousarray(A)


def allocation_matrix(A: ArrayLike) -> NDArray[np.float64]:
    """``A+`` (N, 3), the pseudo-inverse of the spin-axis matrix ``A`` (3, N), ``3 <= N <= 6``, finite
    and spanning 3-D (``ValueError`` naming ``A`` otherwise, as :func:`validate_axes`)."""
    arr = V.float_array(A, "A", "a (3, N) spin-axis matrix, 3 <= N <= 6")
    if arr.ndim != 2 or arr.shape[0] != 3 or not 3 <= arr.shape[1] <= 6:
        raise ValueError(f"A must be a (3, N) spin-axis matrix (a column per wheel), 3 <= N <= 6, got {arr.shape}")
    validate_axes(arr.T, "the columns of A (spin axes)")
    return np.ascontiguousarray(np.linalg.pinv(arr))


# --- compiled, one row --------------------------------------------------------------------------


@_jit_inline
def allocate(Ap, m0, m1, m2, u):
    """``u = -A+ M_c`` into ``u`` (N,): motor torques [N m] whose reaction on the body is ``M_c``."""
    for k in range(Ap.shape[0]):
        u[k] = -(Ap[k, 0] * m0 + Ap[k, 1] * m1 + Ap[k, 2] * m2)


@_jit_inline
def limit_motor(u, u_max):
    """Clip each motor torque of ``u`` (N,) to ``[-u_max, u_max]`` in place."""
    for k in range(u.shape[0]):
        u[k] = min(u_max, max(-u_max, u[k]))


@_jit_inline
def limit_speed(u, omega, omega_max, inertia_w, dt):
    """Cut, in place, the part of each motor torque ``u_k`` that would drive ``|Omega_k|`` past
    ``omega_max`` within a step of ``dt`` [s] held at ``u_k``: ``Omega_k + u_k dt / I_w`` is kept in
    ``[-omega_max, omega_max]`` (to zero torque when the wheel is at the limit). A torque towards
    zero speed is never cut; each wheel is limited on its own."""
    g = inertia_w / dt
    for k in range(u.shape[0]):
        if u[k] > 0.0:
            u[k] = min(u[k], max(0.0, (omega_max - omega[k]) * g))
        elif u[k] < 0.0:
            u[k] = max(u[k], min(0.0, (-omega_max - omega[k]) * g))


@_jit_inline
def friction(omega, c_v, c_c, omega_c):
    """Bearing friction torque [N m] of a wheel at speed ``omega`` [rad/s] (opposes ``omega``):
    ``c_v omega + c_c tanh(omega / omega_c)``."""
    return c_v * omega + c_c * math.tanh(omega / omega_c)


@_jit_inline
def wheel_speeds(A, h, w0, w1, w2, inertia_w, omega):
    """``Omega_k = h_k / I_w - a_k^T w`` [rad/s] into ``omega`` (N,)."""
    for k in range(A.shape[1]):
        omega[k] = h[k] / inertia_w - (A[0, k] * w0 + A[1, k] * w1 + A[2, k] * w2)


@_jit_inline
def clamp_speeds(A, h, w, Jinv, inertia_w, omega_max):
    """Bring every ``|Omega_k| > omega_max`` back to the limit, in place on ``h`` (N,) and ``w`` (3,).

    The correction is an internal impulse ``dh_k`` on the wheel and ``-dh_k a_k`` on the body
    (``J dw = -a_k dh_k``), so ``H = J w + A h`` is unchanged; ``dh_k`` solves
    ``Omega_k + dh_k (1/I_w + a_k^T J^-1 a_k) = +-omega_max``. Wheels are corrected one after the
    other, up to three passes (the coupling between wheels through ``J^-1`` is ~``I_w/J``).
    Returns the number of corrections (0 unless a wheel is at its limit).
    """
    count = 0
    for _ in range(3):
        changed = False
        for k in range(A.shape[1]):
            a0, a1, a2 = A[0, k], A[1, k], A[2, k]
            om = h[k] / inertia_w - (a0 * w[0] + a1 * w[1] + a2 * w[2])
            if om > omega_max:
                target = omega_max
            elif om < -omega_max:
                target = -omega_max
            else:
                continue
            j0 = Jinv[0, 0] * a0 + Jinv[0, 1] * a1 + Jinv[0, 2] * a2
            j1 = Jinv[1, 0] * a0 + Jinv[1, 1] * a1 + Jinv[1, 2] * a2
            j2 = Jinv[2, 0] * a0 + Jinv[2, 1] * a1 + Jinv[2, 2] * a2
            dhk = (target - om) / (1.0 / inertia_w + a0 * j0 + a1 * j1 + a2 * j2)
            h[k] += dhk
            w[0] -= j0 * dhk
            w[1] -= j1 * dhk
            w[2] -= j2 * dhk
            changed = True
            count += 1
        if not changed:
            break
    return count


@_jit_inline
def command_wheels(Ap, m0, m1, m2, u_max, authority, A, h, w0, w1, w2, inertia_w, omega_max, dt, omega, u):
    """Steps 1-3 of the actuation: the held motor torques ``u`` (N,) [N m] for a body-torque
    command ``M_c`` [N m]: allocated (:func:`allocate`), clipped to ``u_max`` (:func:`limit_motor`),
    scaled by the motor ``authority`` (1: nominal) and limited by the speed limit over ``dt``
    (:func:`limit_speed`, at the current speeds, written to ``omega`` (N,))."""
    allocate(Ap, m0, m1, m2, u)
    limit_motor(u, u_max)
    if authority != 1.0:
        for k in range(u.shape[0]):
            u[k] *= authority
    wheel_speeds(A, h, w0, w1, w2, inertia_w, omega)
    limit_speed(u, omega, omega_max, inertia_w, dt)


def total_momentum(q: ArrayLike, w: ArrayLike, h: ArrayLike, J: ArrayLike, A: ArrayLike) -> NDArray[np.float64]:
    """Total angular momentum in reference-frame components, ``S(L)^T (J w + A h)`` [N m s].

    ``q`` (..., 4), ``w`` (..., 3), ``h`` (..., N), ``J`` (3, 3) or (..., 3, 3), ``A`` (3, N) or (..., 3, N).
    """
    q, w, h = (np.asarray(x, dtype=np.float64) for x in (q, w, h))
    J, A = np.asarray(J, dtype=np.float64), np.asarray(A, dtype=np.float64)
    H = np.einsum("...ij,...j->...i", J, w) + np.einsum("...ij,...j->...i", A, h)
    l0, l1, l2, l3 = (q[..., i] for i in range(4))
    # S(L)^T H: rotate body components to the reference frame (S^T = S(conj L))
    v = np.stack([l1, l2, l3], axis=-1)
    t = 2.0 * np.cross(v, H)
    return H + l0[..., None] * t + np.cross(v, t)


# --- the wheels' term of core.dynamics.rhs (tuple state, compiled away when off) ----------------
# The kernel integrates the wheel momenta as entries 7.. of RK4's tuple state and passes, per row,
# ``wheels = (A, u, inv_iw, friction)``: ``A`` the spin axes as a tuple ``(a_00, a_01, a_02, a_10,
# ...)`` (wheel-major, 3 per wheel), ``u`` the held motor torques (one per wheel), ``inv_iw = 1/I_w``
# and ``friction`` ``(c_v, c_c, Omega_c)`` or None (off, compiled away).


def add_wheels(wheels, x, t0, t1, t2):
    """``(t + wheel torque, dh/dt)`` for :func:`sc_attitude_env.core.dynamics.rhs`; compiled only."""
    raise NotImplementedError("compiled-only helper")


def _friction_of(friction, om):
    raise NotImplementedError("compiled-only helper")


@overload(_friction_of, inline="always", jit_options={"cache": True})
def _friction_of_impl(friction, om):
    if isinstance(friction, types.NoneType):
        return lambda friction, om: 0.0
    return lambda friction, om: friction[0] * om + friction[1] * math.tanh(om / friction[2])


# The term unrolled for 3 and 4 wheels (the layouts the envs accept).
def _wheels3(wheels, x, t0, t1, t2):
    A, u, inv_iw, fr = wheels
    w0, w1, w2 = x[4], x[5], x[6]
    h0 = x[7]
    om0 = h0 * inv_iw - (A[0] * w0 + A[1] * w1 + A[2] * w2)
    n0 = u[0] - _friction_of(fr, om0)
    h1 = x[8]
    om1 = h1 * inv_iw - (A[3] * w0 + A[4] * w1 + A[5] * w2)
    n1 = u[1] - _friction_of(fr, om1)
    h2 = x[9]
    om2 = h2 * inv_iw - (A[6] * w0 + A[7] * w1 + A[8] * w2)
    n2 = u[2] - _friction_of(fr, om2)
    r0 = A[0] * n0 + A[3] * n1 + A[6] * n2
    g0 = A[0] * h0 + A[3] * h1 + A[6] * h2
    r1 = A[1] * n0 + A[4] * n1 + A[7] * n2
    g1 = A[1] * h0 + A[4] * h1 + A[7] * h2
    r2 = A[2] * n0 + A[5] * n1 + A[8] * n2
    g2 = A[2] * h0 + A[5] * h1 + A[8] * h2
    return (
        (t0 - r0 - (w1 * g2 - w2 * g1), t1 - r1 - (w2 * g0 - w0 * g2), t2 - r2 - (w0 * g1 - w1 * g0)),
        (
            n0,
            n1,
            n2,
        ),
    )


def _wheels4(wheels, x, t0, t1, t2):
    A, u, inv_iw, fr = wheels
    w0, w1, w2 = x[4], x[5], x[6]
    h0 = x[7]
    om0 = h0 * inv_iw - (A[0] * w0 + A[1] * w1 + A[2] * w2)
    n0 = u[0] - _friction_of(fr, om0)
    h1 = x[8]
    om1 = h1 * inv_iw - (A[3] * w0 + A[4] * w1 + A[5] * w2)
    n1 = u[1] - _friction_of(fr, om1)
    h2 = x[9]
    om2 = h2 * inv_iw - (A[6] * w0 + A[7] * w1 + A[8] * w2)
    n2 = u[2] - _friction_of(fr, om2)
    h3 = x[10]
    om3 = h3 * inv_iw - (A[9] * w0 + A[10] * w1 + A[11] * w2)
    n3 = u[3] - _friction_of(fr, om3)
    r0 = A[0] * n0 + A[3] * n1 + A[6] * n2 + A[9] * n3
    g0 = A[0] * h0 + A[3] * h1 + A[6] * h2 + A[9] * h3
    r1 = A[1] * n0 + A[4] * n1 + A[7] * n2 + A[10] * n3
    g1 = A[1] * h0 + A[4] * h1 + A[7] * h2 + A[10] * h3
    r2 = A[2] * n0 + A[5] * n1 + A[8] * n2 + A[11] * n3
    g2 = A[2] * h0 + A[5] * h1 + A[8] * h2 + A[11] * h3
    return (
        (t0 - r0 - (w1 * g2 - w2 * g1), t1 - r1 - (w2 * g0 - w0 * g2), t2 - r2 - (w0 * g1 - w1 * g0)),
        (
            n0,
            n1,
            n2,
            n3,
        ),
    )


@overload(add_wheels, inline="always", jit_options={"cache": True})
def _add_wheels_impl(wheels, x, t0, t1, t2):
    if isinstance(wheels, types.NoneType):  # no wheels: compiled away

        def none(wheels, x, t0, t1, t2):
            return (t0, t1, t2), ()

        return none
    n = wheels[1].count
    if n == 3:
        return _wheels3
    if n == 4:
        return _wheels4
    raise NotImplementedError(f"the compiled wheel term has 3 or 4 wheels, got {n}")
