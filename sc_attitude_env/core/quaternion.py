"""Quaternion algebra, direction-cosine matrices and Krylov angles (NumPy, vectorised).

Conventions, stated once for the whole package (``docs/SPEC.md`` section 1; Volosov & Shevchenko 2017):

* A quaternion is ``L = (l0, l1, l2, l3)``, **scalar first**, multiplied with the **Hamilton**
  product; ``l0 = cos(theta/2)``, ``(l1, l2, l3) = axis * sin(theta/2)``.
* ``L`` describes the attitude of the body frame with respect to a reference frame (inertial or
  orbital). ``L`` and ``-L`` are the same attitude.
* ``S(L)`` is the direction-cosine matrix mapping **reference components to body components**:
  ``Z_body = S(L) @ Z_ref`` (Volosov & Shevchenko 2017, eq. 4).
* Kinematics: ``dL/dt = 1/2 L (x) (0, w_rel) = 1/2 B(L) w_rel`` with ``w_rel`` in body components.
* Krylov angles ``(v, g, p)`` = pitch about z, then roll about the new x, then yaw about the new y
  (sequence 3-1-2, Volosov & Shevchenko 2017, eq. 27): ``L = q_z(v) (x) q_x(g) (x) q_y(p)``.

Every function accepts arrays with arbitrary leading batch axes: a quaternion is ``(..., 4)``, a
vector ``(..., 3)``, a matrix ``(..., 3, 3)``. Nothing here imports gymnasium or torch.

The functions that read a quaternion as an attitude (:func:`quat_normalize`, :func:`dcm`,
:func:`error_angle`, :func:`quat_to_axis_angle`, :func:`quat_to_krylov`) validate it with
:func:`as_quaternion`: a wrong shape, a non-finite entry or a (near-)zero norm raises
``ValueError`` naming the argument, never a NaN. The algebra (:func:`quat_mul`, :func:`quat_conj`,
:func:`quat_canonical`, :func:`bmat`, :func:`error_quaternion`) takes any quaternion as it is.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core.validation import float_array

__all__ = [
    "IDENTITY",
    "as_quaternion",
    "cross",
    "quat_mul",
    "quat_conj",
    "quat_normalize",
    "quat_canonical",
    "dcm",
    "bmat",
    "skew",
    "error_quaternion",
    "error_angle",
    "axis_angle_to_quat",
    "quat_to_axis_angle",
    "krylov_to_quat",
    "quat_to_krylov",
    "random_quaternion",
]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])

# A quaternion shorter than this is rejected as "zero": it has no attitude.
_MIN_NORM = 1e-9


def as_quaternion(q: ArrayLike, name: str = "quaternion") -> NDArray[np.float64]:
    """Validate and normalise a quaternion ``(..., 4)``.

    Raises ``ValueError`` naming ``name`` for a wrong shape, non-finite entries or a (near-)zero
    norm; returns a float64 unit quaternion otherwise.
    """
    arr = float_array(q, name, "real numbers (..., 4) (l0, l1, l2, l3)")
    if arr.shape[-1:] != (4,):
        raise ValueError(f"{name} must have shape (..., 4) (l0, l1, l2, l3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    with np.errstate(over="ignore"):
        norm = np.linalg.norm(arr, axis=-1, keepdims=True)
    if not np.all(np.isfinite(norm)):
        raise ValueError(f"{name} must have a finite norm (its squared entries overflow float64), got {arr.tolist()}")
    if np.any(norm < _MIN_NORM):
        raise ValueError(f"{name} must have a non-zero norm (> {_MIN_NORM:g}), got {arr.tolist()}")
    return arr / norm


def _quat_shape(q: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """``q`` if its last axis has 4 entries, else ``ValueError`` naming ``name`` (the algebra's only check)."""
    if q.shape[-1:] != (4,):
        raise ValueError(f"{name} must have shape (..., 4) (l0, l1, l2, l3), got {q.shape}")
    return q


def cross(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """``a x b`` for ``(..., 3)`` arrays, broadcasting (``np.cross`` is ~10x slower on small batches)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def quat_mul(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``p (x) q`` of ``(..., 4)`` quaternions."""
    p = _quat_shape(np.asarray(p, dtype=np.float64), "p")
    q = _quat_shape(np.asarray(q, dtype=np.float64), "q")
    out = np.empty(np.broadcast_shapes(p.shape, q.shape))
    out[..., 0] = p[..., 0] * q[..., 0] - np.sum(p[..., 1:] * q[..., 1:], axis=-1)
    out[..., 1:] = p[..., :1] * q[..., 1:] + q[..., :1] * p[..., 1:] + cross(p[..., 1:], q[..., 1:])
    return out


def quat_conj(q: ArrayLike) -> NDArray[np.float64]:
    """Conjugate ``(q0, -q1, -q2, -q3)``."""
    q = _quat_shape(np.asarray(q, dtype=np.float64), "q")
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: ArrayLike, name: str = "q") -> NDArray[np.float64]:
    """``q / |q|``; ``ValueError`` naming ``name`` for a zero or non-finite ``q`` (:func:`as_quaternion`)."""
    return as_quaternion(q, name)


def quat_canonical(q: ArrayLike) -> NDArray[np.float64]:
    """The representative of ``{q, -q}`` with ``q0 >= 0`` (``sign(0) = +1``, SPEC section 4)."""
    q = _quat_shape(np.asarray(q, dtype=np.float64), "q")
    return np.where(q[..., :1] < 0.0, -q, q)


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """Skew matrix ``[v x]`` with ``[v x] @ u = v x u``; ``(..., 3) -> (..., 3, 3)``."""
    v = np.asarray(v, dtype=np.float64)
    z = np.zeros(v.shape[:-1])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack([np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2)


def dcm(q: ArrayLike) -> NDArray[np.float64]:
    """Direction-cosine matrix ``S(L) = I3 - 2 l0 [l x] + 2 [l x]^2`` (reference -> body), ``(..., 3, 3)``."""
    q = as_quaternion(q, "q")
    lx = skew(q[..., 1:])
    return np.eye(3) - 2.0 * q[..., 0, None, None] * lx + 2.0 * lx @ lx


def bmat(q: ArrayLike) -> NDArray[np.float64]:
    """``B(L) = [-l^T ; l0 I3 + [l x]]``, ``(..., 4, 3)``; ``dL/dt = 1/2 B(L) w_rel``."""
    q = _quat_shape(np.asarray(q, dtype=np.float64), "q")
    top = -q[..., None, 1:]
    bottom = q[..., 0, None, None] * np.eye(3) + skew(q[..., 1:])
    return np.concatenate([top, bottom], axis=-2)


def error_quaternion(q: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """``d = conj(L_S) (x) L``: the attitude of the body relative to the target, ``(..., 4)``.

    ``d0 = L_S . L`` and ``vec(d) = -B(L)^T L_S`` (SPEC section 4). Not canonicalised.
    """
    return quat_mul(quat_conj(target), q)


def error_angle(q: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """Rotation angle [rad] in ``[0, pi]`` between two attitudes; ``L`` and ``-L`` count as equal."""
    q = as_quaternion(q, "q")
    target = as_quaternion(target, "target")
    c = np.abs(np.sum(q * target, axis=-1))
    # 2*atan2(|vec|, |scalar|) is accurate near 0 where 2*acos(c) loses half the digits.
    d = error_quaternion(q, target)
    return 2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), c)


def axis_angle_to_quat(axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Quaternion of a rotation by ``angle`` [rad] about ``axis`` ``(..., 3)`` (normalised here).

    ``ValueError`` naming ``axis`` or ``angle`` for a wrong shape, non-finite entries or a zero axis.
    """
    axis = float_array(axis, "axis", "real numbers (..., 3)")
    if axis.shape[-1:] != (3,):
        raise ValueError(f"axis must have shape (..., 3), got {axis.shape}")
    with np.errstate(over="ignore"):
        norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    if not (np.all(np.isfinite(axis)) and np.all(np.isfinite(norm)) and np.all(norm > 0.0)):
        raise ValueError(f"axis must be finite and non-zero (a rotation axis), got {axis.tolist()}")
    axis = axis / norm
    angle = float_array(angle, "angle", "real numbers [rad]")
    if not np.all(np.isfinite(angle)):
        raise ValueError(f"angle must be finite [rad], got {angle.tolist()}")
    half = 0.5 * angle[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def quat_to_axis_angle(q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Axis ``(..., 3)`` and angle ``(...,)`` in ``[0, pi]`` of the shorter rotation ``q`` represents.

    For a zero rotation the axis is ``(1, 0, 0)``.
    """
    q = quat_canonical(as_quaternion(q, "q"))
    vec = q[..., 1:]
    s = np.linalg.norm(vec, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    safe = np.where(s > 0.0, s, 1.0)[..., None]
    axis = np.where(s[..., None] > 0.0, vec / safe, np.array([1.0, 0.0, 0.0]))
    return axis, angle


def krylov_to_quat(angles: ArrayLike) -> NDArray[np.float64]:
    """Krylov angles ``(v, g, p)`` [rad] (pitch z, roll x, yaw y; Volosov & Shevchenko 2017, eq. 27) -> quaternion."""
    a = float_array(angles, "Krylov angles", "real numbers (..., 3) (v, g, p) [rad]")
    if a.shape[-1:] != (3,):
        raise ValueError(f"Krylov angles must have shape (..., 3) (v, g, p), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"Krylov angles must be finite, got {a.tolist()}")
    cv, cg, cp = (np.cos(0.5 * a[..., i]) for i in range(3))
    sv, sg, sp = (np.sin(0.5 * a[..., i]) for i in range(3))
    return np.stack(
        [
            cv * cg * cp - sv * sg * sp,
            cv * sg * cp - sv * cg * sp,
            sv * sg * cp + cv * cg * sp,
            sv * cg * cp + cv * sg * sp,
        ],
        axis=-1,
    )


def quat_to_krylov(q: ArrayLike) -> NDArray[np.float64]:
    """Quaternion -> Krylov angles ``(v, g, p)`` [rad], ``v, p in (-pi, pi]``, ``g in [-pi/2, pi/2]``.

    Inverse of :func:`krylov_to_quat` up to the usual gimbal-lock ambiguity at ``g = +-pi/2``.
    From ``S = R_y(p)^T R_x(g)^T R_z(v)^T`` (reference -> body):
    ``S[1,2] = sin g``, ``S[1,0] = -sin v cos g``, ``S[1,1] = cos v cos g``,
    ``S[0,2] = -sin p cos g``, ``S[2,2] = cos p cos g``.
    """
    s = dcm(q)
    g = np.arcsin(np.clip(s[..., 1, 2], -1.0, 1.0))
    v = np.arctan2(-s[..., 1, 0], s[..., 1, 1])
    p = np.arctan2(-s[..., 0, 2], s[..., 2, 2])
    return np.stack([v, g, p], axis=-1)


def random_quaternion(rng: np.random.Generator, size: int | tuple[int, ...] | None = None) -> NDArray[np.float64]:
    """Attitudes uniformly distributed on SO(3) (normalised 4-D Gaussian), canonical ``q0 >= 0``.

    ``rng``: a NumPy ``Generator``; ``size``: None, an integer >= 0 or a tuple of them
    (``ValueError`` naming the argument otherwise)."""
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), got {rng!r}")
    sizes = () if size is None else (size,) if isinstance(size, (int, np.integer)) else size
    if not isinstance(sizes, (tuple, list)) or not all(
        isinstance(k, (int, np.integer)) and not isinstance(k, (bool, np.bool_)) and k >= 0 for k in sizes
    ):
        raise ValueError(f"size must be None, an integer >= 0 or a tuple of them, got {size!r}")
    shape = tuple(int(k) for k in sizes)
    q = rng.standard_normal(shape + (4,))
    return quat_canonical(q / np.linalg.norm(q, axis=-1, keepdims=True))
