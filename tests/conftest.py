"""Shared test helpers: an independent NumPy reference model of the dynamics (SPEC section 2).

The reference is written from the SPEC formulas with its own matrices, so that it shares no code
with :mod:`sc_attitude_env.core.dynamics` (the numba kernel under test); scipy's DOP853 with tight
tolerances integrates it.
"""

from __future__ import annotations

import types

import numpy as np
import pytest
from scipy.integrate import solve_ivp


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def ref_dcm(q: np.ndarray) -> np.ndarray:
    """``S(L) = I3 - 2 l0 [l x] + 2 [l x]^2`` (reference -> body), SPEC section 1, of ``q/|q|``."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q)
    lx = _skew(q[1:])
    return np.eye(3) - 2.0 * q[0] * lx + 2.0 * lx @ lx


def ref_bmat(q: np.ndarray) -> np.ndarray:
    """``B(L) = [-l^T ; l0 I3 + [l x]]`` (4, 3), SPEC section 1."""
    return np.vstack([-q[None, 1:], q[0] * np.eye(3) + _skew(q[1:])])


def ref_rhs(y: np.ndarray, torque: np.ndarray, J: np.ndarray, wstar3: float, ggc: float) -> np.ndarray:
    """d/dt (L, w): ``dL/dt = 1/2 B(L)(w - S(L) w*)``, ``J dw/dt = M + ggc s2 x (J s2) - w x Jw``."""
    q, w = y[:4], y[4:]
    S = ref_dcm(q)
    w_rel = w - S @ np.array([0.0, 0.0, wstar3])
    s2 = S[:, 1]
    m = torque + ggc * np.cross(s2, J @ s2) - np.cross(w, J @ w)
    return np.concatenate([0.5 * ref_bmat(q) @ w_rel, np.linalg.solve(J, m)])


def ref_solve(q, w, torque, J, t, wstar3=0.0, ggc=0.0, rtol=1e-12, atol=1e-12):
    """DOP853 solution ``(q, w)`` at time ``t`` [s] (``q`` renormalised, which the exact flow keeps)."""
    sol = solve_ivp(
        lambda _t, y: ref_rhs(y, np.asarray(torque, float), J, wstar3, ggc),
        (0.0, t),
        np.concatenate([q, w]),
        method="DOP853",
        rtol=rtol,
        atol=atol,
    )
    assert sol.success
    y = sol.y[:, -1]
    return y[:4] / np.linalg.norm(y[:4]), y[4:]


def random_inertia(rng: np.random.Generator, full: bool = True) -> np.ndarray:
    """A physical inertia [kg m^2]: moments (a+b, b+c, c+a) satisfy the triangle inequalities;
    rotated by a random rotation if ``full``."""
    a, b, c = rng.uniform(1.0, 30.0, 3)
    D = np.diag([a + b, b + c, c + a])
    if not full:
        return D
    R, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    J = R @ D @ R.T
    return 0.5 * (J + J.T)


def random_unit_quaternion(rng: np.random.Generator) -> np.ndarray:
    q = rng.standard_normal(4)
    return q / np.linalg.norm(q)


def same_quaternion(p, q) -> float:
    """Distance between two attitudes as quaternions, insensitive to the sign: ``min |p -+ q|``."""
    p, q = np.asarray(p), np.asarray(q)
    return float(min(np.linalg.norm(p - q), np.linalg.norm(p + q)))


@pytest.fixture(scope="session")
def ref() -> types.SimpleNamespace:
    """The reference model (session scope, so hypothesis tests may use it)."""
    return types.SimpleNamespace(
        dcm=ref_dcm,
        bmat=ref_bmat,
        rhs=ref_rhs,
        solve=ref_solve,
        random_inertia=random_inertia,
        random_unit_quaternion=random_unit_quaternion,
        same_quaternion=same_quaternion,
    )
