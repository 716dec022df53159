"""Per-episode model uncertainty (``docs/SPEC.md`` section 8.5): the perturbed inertia and the
actuator misalignment, as pure functions of the random numbers drawn for them.

Inertia. The nominal ``J = V diag(lam) V^T`` (principal moments ``lam``, principal axes ``V``);
an episode's inertia is ``J' = V diag(lam_i s_i) V^T + P`` with scale factors
``s_i = U(1 - eps, 1 + eps)`` and a symmetric ``P`` with zero diagonal and products of inertia
``P_ij = U(-p, p) * mean(lam)`` in body axes. A draw is kept only if ``J'`` is physical
(:func:`is_physical`: positive definite and the principal moments satisfy the triangle
inequalities); the sampler redraws otherwise.

Misalignment. The actuators' axes are turned by a fixed small rotation ``dR`` (angle ``<= delta_max``
about a random axis): body torques ``dR M``, wheel spin axes ``dR A``.
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["is_physical", "perturbed_inertia", "inverse3", "rotation_matrix"]

_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")


@_jit_inline
def _minors_nonnegative(m00, m11, m22, m01, m02, m12, strict):
    """All principal minors of the symmetric 3x3 ``m`` > 0 (``strict``) or >= 0: positive
    (semi)definite. For definiteness the leading minors suffice; semidefiniteness needs all seven."""
    d01 = m00 * m11 - m01 * m01
    d02 = m00 * m22 - m02 * m02
    d12 = m11 * m22 - m12 * m12
    det = m00 * d12 - m01 * (m01 * m22 - m12 * m02) + m02 * (m01 * m12 - m11 * m02)
    if strict:
        return m00 > 0.0 and d01 > 0.0 and det > 0.0
    return m00 >= 0.0 and m11 >= 0.0 and m22 >= 0.0 and d01 >= 0.0 and d02 >= 0.0 and d12 >= 0.0 and det >= 0.0


@_jit_inline
def is_physical(J):
    """``J`` (3, 3) symmetric is positive definite and its principal moments satisfy
    ``J1 + J2 >= J3`` (all permutations).

    The triangle inequalities hold exactly when the second-moment matrix of the mass
    distribution ``M = tr(J)/2 I - J = int r r^T dm`` is positive semidefinite (its eigenvalues are
    ``(J_j + J_k - J_i)/2``), which is checked by its principal minors, without eigenvalues.
    """
    if not _minors_nonnegative(J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2], True):
        return False
    half = 0.5 * (J[0, 0] + J[1, 1] + J[2, 2])
    return _minors_nonnegative(half - J[0, 0], half - J[1, 1], half - J[2, 2], -J[0, 1], -J[0, 2], -J[1, 2], False)


@_jit_inline
def perturbed_inertia(V, lam, s0, s1, s2, p01, p02, p12, out):
    """``out`` (3, 3) = ``V diag(lam * s) V^T + P``, ``P`` symmetric with off-diagonal
    ``p01, p02, p12`` times ``mean(lam)`` [kg m^2] (``s_i``, ``p_ij`` already drawn)."""
    d0, d1, d2 = lam[0] * s0, lam[1] * s1, lam[2] * s2
    for i in range(3):
        for j in range(i, 3):
            v = V[i, 0] * d0 * V[j, 0] + V[i, 1] * d1 * V[j, 1] + V[i, 2] * d2 * V[j, 2]
            out[i, j] = v
            out[j, i] = v
    mean = (lam[0] + lam[1] + lam[2]) / 3.0
    out[0, 1] += p01 * mean
    out[1, 0] = out[0, 1]
    out[0, 2] += p02 * mean
    out[2, 0] = out[0, 2]
    out[1, 2] += p12 * mean
    out[2, 1] = out[1, 2]


@_jit_inline
def inverse3(J, out):
    """``out`` (3, 3) = ``J^-1`` by the adjugate (``J`` symmetric positive definite)."""
    c00 = J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1]
    c01 = J[1, 2] * J[2, 0] - J[1, 0] * J[2, 2]
    c02 = J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]
    inv_det = 1.0 / (J[0, 0] * c00 + J[0, 1] * c01 + J[0, 2] * c02)
    out[0, 0] = c00 * inv_det
    out[1, 0] = c01 * inv_det
    out[2, 0] = c02 * inv_det
    out[0, 1] = (J[0, 2] * J[2, 1] - J[0, 1] * J[2, 2]) * inv_det
    out[1, 1] = (J[0, 0] * J[2, 2] - J[0, 2] * J[2, 0]) * inv_det
    out[2, 1] = (J[0, 1] * J[2, 0] - J[0, 0] * J[2, 1]) * inv_det
    out[0, 2] = (J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1]) * inv_det
    out[1, 2] = (J[0, 2] * J[1, 0] - J[0, 0] * J[1, 2]) * inv_det
    out[2, 2] = (J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]) * inv_det


@_jit_inline
def rotation_matrix(v0, v1, v2, angle, out):
    """``out`` (3, 3): the rotation by ``angle`` [rad] about the direction of ``(v0, v1, v2)``
    (any non-zero length; Rodrigues' formula ``I + sin a [e x] + (1 - cos a) [e x]^2``)."""
    n = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    e0, e1, e2 = v0 / n, v1 / n, v2 / n
    s, c = math.sin(angle), math.cos(angle)
    k = 1.0 - c
    out[0, 0] = c + k * e0 * e0
    out[0, 1] = k * e0 * e1 - s * e2
    out[0, 2] = k * e0 * e2 + s * e1
    out[1, 0] = k * e1 * e0 + s * e2
    out[1, 1] = c + k * e1 * e1
    out[1, 2] = k * e1 * e2 - s * e0
    out[2, 0] = k * e2 * e0 - s * e1
    out[2, 1] = k * e2 * e1 + s * e0
    out[2, 2] = c + k * e2 * e2
