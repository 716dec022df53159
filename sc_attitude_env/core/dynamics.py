"""Rigid-body attitude dynamics and the RK4 integrator, compiled with numba.

Equations (``docs/SPEC.md`` section 2; Volosov & Shevchenko 2017, eqs. 1, 2, 5), conventions as in
:mod:`sc_attitude_env.core.quaternion`:

* kinematics  ``dL/dt = 1/2 L (x) (0, w_rel)``, ``w_rel = w - S(L) w*``, ``w* = (0, 0, w*3)``;
* dynamics    ``J dw/dt = M_c + M_g - w x (J w)`` with a full symmetric ``J``;
* gravity gradient ``M_g = 3 (mu/R^3) s2 x (J s2)``, ``s2`` the second column of ``S(L)``.

``w`` is the inertial angular velocity of the body in body components [rad/s]; ``L`` is the
attitude relative to the reference frame (orbital frame rotating at ``w*3 = -sqrt(mu/R^3)``, or
inertial with ``w*3 = 0``). The control torque is held constant over a call (zero-order hold).

One implementation serves everything: :func:`propagate` steps a batch ``(N, ...)`` of states in
place (a single state is a batch of one) and is what the envs, the vector env, the baselines and
the tests call. The scalar helpers are ``inline``d into it by LLVM. No gymnasium, no torch.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic, overload
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.disturbance import add_disturbance
from sc_attitude_env.core.wheels import add_wheels

__all__ = [
    "MU_EARTH",
    "orbital_rate",
    "gravity_gradient_coefficient",
    "propagate",
    "derivatives",
    "rk4_step",
    "rk4_scalar",
    "rk4",
    "rhs",
    "propagate_one",
]

MU_EARTH = 3.986004e14
"""Earth's gravitational parameter [m^3/s^2] (Volosov & Shevchenko 2017: 398600.4 km^3/s^2)."""

_jit = nb.njit(cache=True, fastmath=False, nogil=True)
_jit_inline = nb.njit(cache=True, fastmath=False, nogil=True, inline="always")


def _mu_over_r3(radius: float, mu: float) -> tuple[float, float]:
    """``(mu, R^3)`` for a finite ``radius > 0`` [m] whose cube is a finite non-zero float64 and a
    finite ``mu > 0`` [m^3/s^2]; ``ValueError`` naming the argument otherwise."""
    radius = V.positive(radius, "radius", unit="[m]")
    mu = V.positive(mu, "mu", unit="[m^3/s^2]")
    try:
        r3 = radius**3
    except OverflowError:
        r3 = math.inf
    if not (math.isfinite(r3) and r3 > 0.0 and math.isfinite(mu / r3)):
        raise ValueError(
            f"radius must be a finite number > 0 [m] with R^3 and mu / R^3 finite and non-zero, got {radius!r}"
        )
    return mu, r3


def orbital_rate(radius: float, mu: float = MU_EARTH) -> float:
    """``w*3 = -sqrt(mu / R^3)`` [rad/s] for a circular orbit of radius ``radius`` [m] (SPEC section 1)."""
    mu, r3 = _mu_over_r3(radius, mu)
    return -math.sqrt(mu / r3)


def gravity_gradient_coefficient(radius: float, mu: float = MU_EARTH) -> float:
    """``3 mu / R^3`` [1/s^2], the factor of the gravity-gradient torque (Volosov & Shevchenko 2017, eq. 5)."""
    mu, r3 = _mu_over_r3(radius, mu)
    return 3.0 * mu / r3


# --- type-specialised pieces of the right-hand side ---------------------------------------------
# ``rhs`` takes ``J``/``Jinv`` as a (3, 3) array, a row-major 9-tuple (a per-episode inertia) or,
# for a diagonal inertia, the (3,) array of its diagonal entries; ``wstar3``/``ggc`` as a float or
# as ``None`` (inertial frame / no gravity gradient); each effect's term likewise (``None``: off).
# Numba compiles one version per combination of types, so the batch kernel pays only for the terms
# its config has (a diagonal inertia in the inertial frame needs about half the flops of the
# general case). The general case (arrays and floats) is what the public API uses.


def _mat3(J, x0, x1, x2):
    """``J x``; compiled only (see the overload)."""
    raise NotImplementedError("compiled-only helper")


@overload(_mat3, inline="always", jit_options={"cache": True})
def _mat3_impl(J, x0, x1, x2):
    if isinstance(J, types.Array) and J.ndim == 1:  # diagonal: (J11, J22, J33)

        def diagonal(J, x0, x1, x2):
            return J[0] * x0, J[1] * x1, J[2] * x2

        return diagonal

    if isinstance(J, types.UniTuple) and J.count == 9:  # row-major 3x3 (a per-episode inertia)

        def row_major(J, x0, x1, x2):
            return (
                J[0] * x0 + J[1] * x1 + J[2] * x2,
                J[3] * x0 + J[4] * x1 + J[5] * x2,
                J[6] * x0 + J[7] * x1 + J[8] * x2,
            )

        return row_major

    def full(J, x0, x1, x2):
        return (
            J[0, 0] * x0 + J[0, 1] * x1 + J[0, 2] * x2,
            J[1, 0] * x0 + J[1, 1] * x1 + J[1, 2] * x2,
            J[2, 0] * x0 + J[2, 1] * x1 + J[2, 2] * x2,
        )

    return full


def _relative_rate(wstar3, q0, q1, q2, q3, w0, w1, w2):
    """``w_rel = w - S(L) w*``; compiled only (see the overload)."""
    raise NotImplementedError("compiled-only helper")


@overload(_relative_rate, inline="always", jit_options={"cache": True})
def _relative_rate_impl(wstar3, q0, q1, q2, q3, w0, w1, w2):
    if isinstance(wstar3, types.NoneType):  # inertial frame

        def inertial(wstar3, q0, q1, q2, q3, w0, w1, w2):
            return w0, w1, w2

        return inertial

    def rotating(wstar3, q0, q1, q2, q3, w0, w1, w2):
        if wstar3 == 0.0:
            return w0, w1, w2
        # S(L) w* = w*3 * (third column of S)
        s3x = 2.0 * (q1 * q3 - q0 * q2)
        s3y = 2.0 * (q2 * q3 + q0 * q1)
        s3z = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
        return w0 - wstar3 * s3x, w1 - wstar3 * s3y, w2 - wstar3 * s3z

    return rotating


def _add_gravity_gradient(ggc, J, q0, q1, q2, q3, t0, t1, t2):
    """``t + M_g``; compiled only (see the overload)."""
    raise NotImplementedError("compiled-only helper")


@overload(_add_gravity_gradient, inline="always", jit_options={"cache": True})
def _add_gravity_gradient_impl(ggc, J, q0, q1, q2, q3, t0, t1, t2):
    if isinstance(ggc, types.NoneType):  # no gravity gradient

        def none(ggc, J, q0, q1, q2, q3, t0, t1, t2):
            return t0, t1, t2

        return none

    def gravity_gradient(ggc, J, q0, q1, q2, q3, t0, t1, t2):
        if ggc == 0.0:
            return t0, t1, t2
        # M_g = 3 mu/R^3 s2 x (J s2), s2 the second column of S(L)  (Volosov & Shevchenko 2017, eq. 5)
        s2x = 2.0 * (q1 * q2 + q0 * q3)
        s2y = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
        s2z = 2.0 * (q2 * q3 - q0 * q1)
        g0, g1, g2 = _mat3(J, s2x, s2y, s2z)
        return t0 + ggc * (s2y * g2 - s2z * g1), t1 + ggc * (s2z * g0 - s2x * g2), t2 + ggc * (s2x * g1 - s2y * g0)

    return gravity_gradient


def _add_body_bias(bias, t0, t1, t2):
    """``t + b_body``; compiled only (see the overload)."""
    raise NotImplementedError("compiled-only helper")


@overload(_add_body_bias, inline="always", jit_options={"cache": True})
def _add_body_bias_impl(bias, t0, t1, t2):
    if isinstance(bias, types.NoneType):  # off: compiled away

        def none(bias, t0, t1, t2):
            return t0, t1, t2

        return none

    def body_bias(bias, t0, t1, t2):  # a constant body-fixed torque (SPEC 8.3), bias = (b0, b1, b2) [N m]
        return t0 + bias[0], t1 + bias[1], t2 + bias[2]

    return body_bias


# --- RK4 on a tuple state ------------------------------------------------------------------------
# The integrated state is a tuple of floats ``x = (l0, l1, l2, l3, w1, w2, w3, ...)``; effects
# with a state of their own (wheel momenta, ...) append theirs. These two intrinsics do the
# elementwise tuple arithmetic of RK4 for any length, as the plain (un-fused, in-order) IEEE
# operations that the scalar code ``x_i + k * y_i`` compiles to.


def _check_tuples(*tys):
    base = tys[0]
    if not (isinstance(base, types.UniTuple) and isinstance(base.dtype, types.Float)):
        return False
    return all(t == base for t in tys)


@intrinsic
def tuple_axpy(typingctx, x, k, y):
    """``x + k * y`` elementwise (``x``, ``y`` tuples of floats of one length, ``k`` a float)."""
    if not (_check_tuples(x, y) and isinstance(k, types.Float)):
        return None
    sig = x(x, k, y)

    def codegen(context, builder, signature, args):
        xv, kv, yv = args
        kv = context.cast(builder, kv, signature.args[1], x.dtype)
        out = ir.Constant(context.get_value_type(x), ir.Undefined)
        for i in range(x.count):
            v = builder.fadd(builder.extract_value(xv, i), builder.fmul(kv, builder.extract_value(yv, i)))
            out = builder.insert_value(out, v, i)
        return out

    return sig, codegen


@intrinsic
def tuple_rk4_combine(typingctx, x, s, a, b, c, d):
    """``x + s * (a + 2 * (b + c) + d)`` elementwise: the RK4 update from the four stages."""
    if not (_check_tuples(x, a, b, c, d) and isinstance(s, types.Float)):
        return None
    sig = x(x, s, a, b, c, d)

    def codegen(context, builder, signature, args):
        xv, sv, av, bv, cv, dv = args
        sv = context.cast(builder, sv, signature.args[1], x.dtype)
        two = ir.Constant(context.get_value_type(x.dtype), 2.0)
        out = ir.Constant(context.get_value_type(x), ir.Undefined)
        for i in range(x.count):
            ai, bi, ci, di = (builder.extract_value(v, i) for v in (av, bv, cv, dv))
            inner = builder.fadd(builder.fadd(ai, builder.fmul(two, builder.fadd(bi, ci))), di)
            out = builder.insert_value(out, builder.fadd(builder.extract_value(xv, i), builder.fmul(sv, inner)), i)
        return out

    return sig, codegen


@_jit_inline
def rhs(x, t, m, J, Jinv, terms):
    """Time derivative of the integrated state ``x`` at time ``t`` [s], as a tuple like ``x``.

    The right-hand side is a sum of small terms, each an ``@overload`` that compiles to nothing
    when its entry of ``terms`` is ``None``:

    * rigid body: kinematics ``dL/dt = 1/2 L (x) (0, w_rel)`` and Euler's equation
      ``J dw/dt = M - w x (J w)``, always on;
    * ``terms[0]`` ``wstar3``: the reference frame's rotation (orbital frame), in ``w_rel``;
    * ``terms[1]`` ``ggc``: the gravity-gradient torque ``ggc s2 x (J s2)``;
    * ``terms[2]`` ``body_bias``: a constant body-fixed disturbance torque ``(b0, b1, b2)`` [N m];
    * ``terms[3]`` ``dist``: the drawn disturbance torques ``M_d(t, L)``
      (:func:`sc_attitude_env.core.disturbance.add_disturbance`);
    * ``terms[4]`` ``wheels``: reaction wheels (:func:`sc_attitude_env.core.wheels.add_wheels`),
      whose momenta are the entries ``x[7:]``; their derivatives follow ``dw/dt`` in the result.

    ``m`` is the control torque ``(m0, m1, m2)`` [N m] held over the step; ``J``/``Jinv`` a (3,)
    diagonal, a (3, 3) matrix or a row-major 9-tuple (a per-episode inertia). The torques are
    summed in the order listed (control, gyroscopic, gravity gradient, disturbances), which is
    the order of the floating-point operations of the v0 envs.
    """
    wstar3, ggc, body_bias, dist, wheels = terms
    q0, q1, q2, q3, w0, w1, w2 = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    # Relative rate w_rel = w - S(L) w*
    r0, r1, r2 = _relative_rate(wstar3, q0, q1, q2, q3, w0, w1, w2)
    # dL/dt = 1/2 B(L) w_rel = 1/2 L (x) (0, w_rel)   (Volosov & Shevchenko 2017, eq. 1)
    dq0 = 0.5 * (-q1 * r0 - q2 * r1 - q3 * r2)
    dq1 = 0.5 * (q0 * r0 + q2 * r2 - q3 * r1)
    dq2 = 0.5 * (q0 * r1 + q3 * r0 - q1 * r2)
    dq3 = 0.5 * (q0 * r2 + q1 * r1 - q2 * r0)
    # Torque: control - gyroscopic, then each external term  (Volosov & Shevchenko 2017, eqs. 2, 5)
    h0, h1, h2 = _mat3(J, w0, w1, w2)
    t0 = m[0] - (w1 * h2 - w2 * h1)
    t1 = m[1] - (w2 * h0 - w0 * h2)
    t2 = m[2] - (w0 * h1 - w1 * h0)
    t0, t1, t2 = _add_gravity_gradient(ggc, J, q0, q1, q2, q3, t0, t1, t2)
    t0, t1, t2 = _add_body_bias(body_bias, t0, t1, t2)
    t0, t1, t2 = add_disturbance(dist, x, t, t0, t1, t2)
    (t0, t1, t2), dh = add_wheels(wheels, x, t0, t1, t2)
    dw0, dw1, dw2 = _mat3(Jinv, t0, t1, t2)
    return (dq0, dq1, dq2, dq3, dw0, dw1, dw2) + dh


@_jit_inline
def rk4(x, t, m, J, Jinv, terms, h):
    """One classical RK4 step of length ``h`` [s] from time ``t`` of the tuple state ``x`` (see
    :func:`rhs`), torque held; then renormalise the attitude ``x[0:4]`` (a first integral).

    The single copy of the integrator: :func:`rk4_scalar`, :func:`propagate_one` and the env's
    batch kernel call it.
    """
    a = rhs(x, t, m, J, Jinv, terms)
    k = 0.5 * h
    b = rhs(tuple_axpy(x, k, a), t + k, m, J, Jinv, terms)
    c = rhs(tuple_axpy(x, k, b), t + k, m, J, Jinv, terms)
    d = rhs(tuple_axpy(x, h, c), t + h, m, J, Jinv, terms)
    y = tuple_rk4_combine(x, h / 6.0, a, b, c, d)
    n = 1.0 / math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    return (y[0] * n, y[1] * n, y[2] * n, y[3] * n) + y[4:]


@_jit_inline
def _deriv(q0, q1, q2, q3, w0, w1, w2, m0, m1, m2, J, Jinv, wstar3, ggc):
    """Time derivative of (L, w) for one state; returns 7 scalars (dL/dt, dw/dt)."""
    return rhs((q0, q1, q2, q3, w0, w1, w2), 0.0, (m0, m1, m2), J, Jinv, (wstar3, ggc, None, None, None))


@_jit_inline
def rk4_scalar(q0, q1, q2, q3, w0, w1, w2, m0, m1, m2, J, Jinv, wstar3, ggc, h):
    """:func:`rk4` of the rigid body on scalars: returns the 7 new state scalars
    ``(l0, l1, l2, l3, w1, w2, w3)``."""
    y = rk4((q0, q1, q2, q3, w0, w1, w2), 0.0, (m0, m1, m2), J, Jinv, (wstar3, ggc, None, None, None), h)
    return y[0], y[1], y[2], y[3], y[4], y[5], y[6]


@_jit_inline
def propagate_one(q, w, m, J, Jinv, wstar3, ggc, h, n_substeps):
    """Advance one state in place: ``q`` (4,), ``w`` (3,), torque ``m`` (3,) over ``n_substeps * h``."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    w0, w1, w2 = w[0], w[1], w[2]
    for _ in range(n_substeps):
        q0, q1, q2, q3, w0, w1, w2 = rk4_scalar(q0, q1, q2, q3, w0, w1, w2, m[0], m[1], m[2], J, Jinv, wstar3, ggc, h)
    q[0], q[1], q[2], q[3] = q0, q1, q2, q3
    w[0], w[1], w[2] = w0, w1, w2


@_jit
def _propagate(q, w, m, J, Jinv, wstar3, ggc, h, n_substeps):
    for i in range(q.shape[0]):
        propagate_one(q[i], w[i], m[i], J, Jinv, wstar3, ggc, h, n_substeps)


@_jit
def _derivatives(q, w, m, J, Jinv, wstar3, ggc, dq, dw):
    for i in range(q.shape[0]):
        r = _deriv(
            q[i, 0],
            q[i, 1],
            q[i, 2],
            q[i, 3],
            w[i, 0],
            w[i, 1],
            w[i, 2],
            m[i, 0],
            m[i, 1],
            m[i, 2],
            J,
            Jinv,
            wstar3,
            ggc,
        )
        for j in range(4):
            dq[i, j] = r[j]
        for j in range(3):
            dw[i, j] = r[4 + j]


def _batch(q: ArrayLike, w: ArrayLike, torque: ArrayLike):
    q = np.array(q, dtype=np.float64, ndmin=2, copy=True)
    w = np.array(w, dtype=np.float64, ndmin=2, copy=True)
    m = np.broadcast_to(np.asarray(torque, dtype=np.float64), w.shape).copy()
    return q, w, m


def derivatives(
    q: ArrayLike, w: ArrayLike, torque: ArrayLike, inertia: ArrayLike, wstar3: float = 0.0, ggc: float = 0.0
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(dL/dt, dw/dt)`` for ``q`` (N, 4), ``w`` (N, 3), ``torque`` (N, 3) or (3,) [N m].

    ``wstar3`` [rad/s] is the orbital rate (0: inertial frame), ``ggc = 3 mu/R^3`` [1/s^2] the
    gravity-gradient factor (0: off). Convenience wrapper (allocates); used by tests.
    """
    q, w, m = _batch(q, w, torque)
    J = np.ascontiguousarray(V.validate_inertia(inertia, "inertia"))
    dq, dw = np.empty_like(q), np.empty_like(w)
    _derivatives(q, w, m, J, np.linalg.inv(J), float(wstar3), float(ggc), dq, dw)
    return dq, dw


def rk4_step(
    q: ArrayLike,
    w: ArrayLike,
    torque: ArrayLike,
    inertia: ArrayLike,
    dt: float,
    n_substeps: int = 1,
    wstar3: float = 0.0,
    ggc: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(q, w)`` after ``n_substeps`` RK4 steps of ``dt / n_substeps`` [s] (copies)."""
    q, w, m = _batch(q, w, torque)
    J = np.ascontiguousarray(inertia, dtype=np.float64)
    _propagate(q, w, m, J, np.linalg.inv(J), float(wstar3), float(ggc), dt / n_substeps, int(n_substeps))
    return q, w


def propagate(q, w, torque, J, Jinv, wstar3, ggc, h, n_substeps) -> None:
    """In-place batch propagation (the hot path; no validation, contiguous float64 arrays).

    ``q`` (N, 4), ``w`` (N, 3), ``torque`` (N, 3) [N m], ``J``/``Jinv`` (3, 3), ``h`` the RK4
    step [s], ``n_substeps`` steps.
    """
    _propagate(q, w, torque, J, Jinv, wstar3, ggc, h, n_substeps)
