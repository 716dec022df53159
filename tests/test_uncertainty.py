"""Per-episode uncertainty draws (SPEC 8.5) and the disturbance draws (8.3): physical inertias,
the formulas against NumPy/SciPy, reproducibility from the seed, and no draw when a feature is off."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sc_attitude_env.core import uncertainty as U
from sc_attitude_env.envs import episode as E
from sc_attitude_env.envs import rng as R
from tests.conftest import random_inertia


def physical_by_eigenvalues(J: np.ndarray) -> bool:
    lam = np.linalg.eigvalsh(J)
    return bool(lam[0] > 0 and lam[0] + lam[1] >= lam[2])


def test_is_physical_agrees_with_eigenvalues():
    rng = np.random.default_rng(0)
    n_phys = 0
    for _ in range(20000):
        M = rng.normal(size=(3, 3))
        J = M @ M.T if rng.random() < 0.5 else 0.5 * (M + M.T) + 2.0 * np.eye(3)
        lam = np.linalg.eigvalsh(J)
        margin = min(lam[0], lam[0] + lam[1] - lam[2])
        if abs(margin) < 1e-9 * lam[2]:
            continue  # on the boundary: either answer is rounding
        expected = physical_by_eigenvalues(J)
        assert U.is_physical(J) == expected, (J, lam)
        n_phys += expected
    assert 2000 < n_phys < 18000  # both classes well represented


def test_perturbed_inertia_formula():
    rng = np.random.default_rng(1)
    J0 = random_inertia(rng)
    lam, V = np.linalg.eigh(J0)
    s, pij = rng.uniform(0.8, 1.2, 3), rng.uniform(-0.1, 0.1, 3)
    out = np.empty((3, 3))
    U.perturbed_inertia(V, lam, *s, *pij, out)
    P = np.zeros((3, 3))
    P[0, 1], P[0, 2], P[1, 2] = pij * lam.mean()
    expected = V @ np.diag(lam * s) @ V.T + P + P.T
    np.testing.assert_allclose(out, expected, rtol=1e-14, atol=1e-13)
    U.perturbed_inertia(V, lam, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, out)
    np.testing.assert_allclose(out, J0, rtol=1e-13, atol=1e-13)  # no perturbation: the nominal


def test_inverse_and_rotation():
    rng = np.random.default_rng(2)
    out = np.empty((3, 3))
    for _ in range(20):
        J = random_inertia(rng)
        U.inverse3(J, out)
        np.testing.assert_allclose(out, np.linalg.inv(J), rtol=1e-12, atol=1e-15)
        v, a = rng.normal(size=3), rng.uniform(0, 0.5)
        U.rotation_matrix(*v, a, out)
        np.testing.assert_allclose(out, Rotation.from_rotvec(a * v / np.linalg.norm(v)).as_matrix(), atol=1e-15)


def test_1e5_randomised_inertias_all_physical():
    J0 = np.diag([40.0, 20.0, 30.0])  # the default spacecraft: the triangle inequality binds soon
    Js, tries = E.sample_inertias(np.random.default_rng(123), 100_000, J0, 0.5, 0.3)
    lam = np.linalg.eigvalsh(Js)
    assert np.all(lam[:, 0] > 0.0)
    assert np.all(lam[:, 0] + lam[:, 1] >= lam[:, 2])
    np.testing.assert_array_equal(Js, np.swapaxes(Js, 1, 2))  # symmetric
    assert tries.max() > 1  # redraws did happen at this spread
    # the draws spread over the range: diagonal of V diag(lam s) V^T for a diagonal J0 is lam s
    Jd, _ = E.sample_inertias(np.random.default_rng(5), 20_000, J0, 0.2, 0.0)
    d = np.diagonal(Jd, axis1=1, axis2=2)
    assert np.all(d >= 0.8 * np.diag(J0) - 1e-12) and np.all(d <= 1.2 * np.diag(J0) + 1e-12)
    np.testing.assert_allclose(d.mean(axis=0), np.diag(J0), rtol=0.01)
    assert np.count_nonzero(Jd - Jd * np.eye(3)) == 0  # p = 0: products stay zero


def test_inertia_draws_reproducible_from_seed():
    J0 = np.diag([40.0, 20.0, 30.0])
    a, _ = E.sample_inertias(np.random.default_rng(7), 50, J0, 0.3, 0.1)
    b, _ = E.sample_inertias(np.random.default_rng(7), 50, J0, 0.3, 0.1)
    c, _ = E.sample_inertias(np.random.default_rng(8), 50, J0, 0.3, 0.1)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_inertia_draws_use_numpys_uniform_stream():
    """The scale factors are ``Generator.uniform(1 - eps, 1 + eps)`` in order (no rejection for a
    small spread): the same numbers NumPy draws from the same seed."""
    J0 = np.diag([40.0, 20.0, 30.0])
    Js, tries = E.sample_inertias(np.random.default_rng(11), 3, J0, 0.1, 0.0)
    assert np.all(tries == 1)
    g = np.random.default_rng(11)
    lam, V = np.linalg.eigh(J0)
    for J in Js:
        s = g.uniform(0.9, 1.1, 3)
        np.testing.assert_allclose(J, V @ np.diag(lam * s) @ V.T, rtol=1e-15)


def test_no_draw_when_off():
    pcg = R.pcg_state(np.random.default_rng(3))[None].copy()
    before = pcg.copy()
    J, Jinv = np.empty((3, 3)), np.empty((3, 3))
    lam, V = np.linalg.eigh(np.diag([40.0, 20.0, 30.0]))
    assert E.draw_inertia(pcg, 0, V, lam, 0.0, 0.0, J, Jinv) == 1
    np.testing.assert_allclose(J, np.diag([40.0, 20.0, 30.0]), atol=1e-13)
    cf = np.full(18, 7.0)
    E.draw_disturbance(pcg, 0, np.zeros((4, 2)), cf)
    np.testing.assert_array_equal(cf, 0.0)
    np.testing.assert_array_equal(pcg, before)  # nothing consumed


def test_disturbance_draws_within_ranges():
    pcg = R.pcg_state(np.random.default_rng(4))[None].copy()
    ranges = np.array([[0.01, 0.02], [0.0, 0.03], [0.005, 0.005], [0.0, 0.0]])
    cf = np.empty(18)
    mags = []
    for _ in range(500):
        E.draw_disturbance(pcg, 0, ranges, cf)
        c1 = np.hypot(cf[6:9], cf[9:12])  # |c_1 per axis| from P_1, Q_1
        mags.append([np.linalg.norm(cf[0:3]), np.linalg.norm(cf[3:6]), np.linalg.norm(c1)])
        np.testing.assert_array_equal(cf[12:], 0.0)  # the 2n term is off
    mags = np.array(mags)
    assert mags[:, 0].min() >= 0.01 and mags[:, 0].max() <= 0.02
    assert mags[:, 1].max() <= 0.03
    np.testing.assert_allclose(mags[:, 2], 0.005, rtol=1e-12)


def test_misalignment_angle_bounded():
    pcg = R.pcg_state(np.random.default_rng(6))[None].copy()
    out = np.empty((3, 3))
    angles = []
    for _ in range(300):
        E.draw_misalignment(pcg, 0, math.radians(2.0), out)
        np.testing.assert_allclose(out @ out.T, np.eye(3), atol=1e-15)
        angles.append(np.linalg.norm(Rotation.from_matrix(out).as_rotvec()))
    assert max(angles) <= math.radians(2.0) + 1e-12
    assert min(angles) < math.radians(0.2) and max(angles) > math.radians(1.8)


@pytest.mark.parametrize("eps", [0.0, 0.3])
def test_drawn_inverse_is_the_inverse(eps):
    pcg = R.pcg_state(np.random.default_rng(9))[None].copy()
    lam, V = np.linalg.eigh(random_inertia(np.random.default_rng(10)))
    J, Jinv = np.empty((3, 3)), np.empty((3, 3))
    for _ in range(20):
        E.draw_inertia(pcg, 0, V, lam, eps, 0.1, J, Jinv)
        np.testing.assert_allclose(J @ Jinv, np.eye(3), atol=1e-13)
