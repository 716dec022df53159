"""Per-episode parameters drawn at reset from the sub-env's own generator (compiled).

Domain randomisation (``docs/SPEC.md`` section 8.5) and the episode's disturbance torques (8.3)
and initial wheel momenta (8.1) are drawn here, on the PCG64 stream of :mod:`.rng`, so that a
sub-env of the vector env draws exactly what the single env seeded alike draws. Each draw happens
only if its feature is on (a zero range draws nothing), so an env with every range at zero
consumes the same random numbers as the env without the features, and the initial state
(drawn before these) never depends on them.

Draw order (fixed): inertia (per try: 3 moment scales if ``eps > 0``, 3 products if ``p > 0``),
torque authority (1 uniform), wheel capacity (1 uniform), misalignment (3 normals, 1 uniform
angle), disturbance terms body, reference, periodic ``n``, periodic ``2n`` (each: 1 uniform
magnitude, 3 normals for the direction, periodic terms 3 uniform phases), initial wheel
momenta (1 uniform per wheel).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sc_attitude_env.core.uncertainty import inverse3, is_physical, perturbed_inertia, rotation_matrix
from sc_attitude_env.envs import rng as R

__all__ = ["MAX_INERTIA_TRIES", "draw_inertia", "draw_misalignment", "draw_disturbance", "sample_inertias"]

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

MAX_INERTIA_TRIES = 100_000
"""Redraws of an unphysical inertia before the nominal one is used. The config rejects ranges
whose draws are physical less than 1 % of the time, so that this is never reached in practice
(probability below ``0.99 ** 100000``)."""


@_jit_inline
def unit_vector(pcg, j):
    """Uniform on the sphere: 3 normal draws, normalised."""
    x = R.standard_normal(pcg, j)
    y = R.standard_normal(pcg, j)
    z = R.standard_normal(pcg, j)
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


@_jit
def draw_inertia(pcg, j, V, lam, eps, p, J, Jinv):
    """An episode's inertia ``J`` (3, 3) and its inverse ``Jinv`` from nominal principal axes ``V``
    (3, 3) and moments ``lam`` (3,): moments scaled by ``U(1 - eps, 1 + eps)``, products of inertia
    ``U(-p, p) * mean(lam)``, redrawn until physical. Returns the number of tries."""
    for tries in range(1, MAX_INERTIA_TRIES + 1):
        s0 = s1 = s2 = 1.0
        p01 = p02 = p12 = 0.0
        if eps > 0.0:
            s0 = R.uniform(pcg, j, 1.0 - eps, 1.0 + eps)
            s1 = R.uniform(pcg, j, 1.0 - eps, 1.0 + eps)
            s2 = R.uniform(pcg, j, 1.0 - eps, 1.0 + eps)
        if p > 0.0:
            p01 = R.uniform(pcg, j, -p, p)
            p02 = R.uniform(pcg, j, -p, p)
            p12 = R.uniform(pcg, j, -p, p)
        perturbed_inertia(V, lam, s0, s1, s2, p01, p02, p12, J)
        if is_physical(J):
            inverse3(J, Jinv)
            return tries
    perturbed_inertia(V, lam, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, J)
    inverse3(J, Jinv)
    return MAX_INERTIA_TRIES + 1


@_jit
def draw_misalignment(pcg, j, delta_max, out):
    """``out`` (3, 3): a rotation by an angle ``U(0, delta_max)`` [rad] about a uniform random axis."""
    x, y, z = unit_vector(pcg, j)
    rotation_matrix(x, y, z, R.uniform(pcg, j, 0.0, delta_max), out)


@_jit
def draw_disturbance(pcg, j, ranges, cf):
    """The disturbance coefficients ``cf`` (18,) (:mod:`sc_attitude_env.core.disturbance`) of one
    episode. ``ranges`` (4, 2): magnitude ``(lo, hi)`` [N m] of the body bias, the reference bias
    and the periodic terms at ``n`` and ``2n``; a term with ``hi = 0`` is off (zero, no draw).
    Each term is its magnitude ``U(lo, hi)`` times a uniform direction; the periodic terms have a
    phase ``U(0, 2 pi)`` per body axis."""
    for k in range(18):
        cf[k] = 0.0
    for term in range(4):
        lo, hi = ranges[term, 0], ranges[term, 1]
        if hi == 0.0:
            continue
        mag = R.uniform(pcg, j, lo, hi)
        x, y, z = unit_vector(pcg, j)
        c0, c1, c2 = mag * x, mag * y, mag * z
        if term < 2:
            cf[3 * term], cf[3 * term + 1], cf[3 * term + 2] = c0, c1, c2
        else:
            base = 6 + 6 * (term - 2)  # P_k at base, Q_k at base + 3
            for a, c in enumerate((c0, c1, c2)):
                phi = R.uniform(pcg, j, 0.0, 2.0 * math.pi)
                cf[base + a] = c * math.cos(phi)
                cf[base + 3 + a] = c * math.sin(phi)


@_jit
def _sample_inertias(pcg, n, V, lam, eps, p, out, tries):
    Jinv = np.empty((3, 3))
    for i in range(n):
        tries[i] = draw_inertia(pcg, 0, V, lam, eps, p, out[i], Jinv)


def sample_inertias(
    rng: np.random.Generator, n: int, inertia: np.ndarray, eps: float, p: float
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` successive episode inertias (n, 3, 3) drawn from ``rng`` (PCG64, advanced) around the
    nominal ``inertia`` (3, 3), and the tries each took (n,) (for tests and for inspection)."""
    lam, V = np.linalg.eigh(np.asarray(inertia, dtype=np.float64))
    pcg = R.pcg_state(rng)[None].copy()
    out = np.empty((n, 3, 3))
    tries = np.empty(n, dtype=np.int64)
    _sample_inertias(pcg, n, np.ascontiguousarray(V), lam, float(eps), float(p), out, tries)
    R.set_pcg_state(rng, pcg[0])
    return out, tries
