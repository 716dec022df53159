"""Sensor models (SPEC 8.4) against their statistics: star-tracker angles, gyro white noise, the
bias random walk's variance growth, and the Allan deviation of the gyro output (IEEE Std 952)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sc_attitude_env.core import sensors as S
from sc_attitude_env.core.quaternion import quat_conj, quat_mul

N_DRAWS = 200_000


def _random_quaternions(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_star_tracker_angles_have_the_configured_sigma_per_axis():
    rng = np.random.default_rng(1)
    q = _random_quaternions(rng, N_DRAWS)
    sigma = np.array([2.0, 3.0, 15.0]) * S.ARCSEC  # boresight (z) 5x worse
    normals = rng.standard_normal((N_DRAWS, 3))
    qm = S.star_tracker_batch(q, sigma, normals)
    np.testing.assert_allclose(np.linalg.norm(qm, axis=1), 1.0, rtol=0, atol=1e-15)
    dq = quat_mul(quat_conj(q), qm)  # body-frame error rotation, independent quaternion code
    eta = 2.0 * dq[:, 1:] / dq[:, :1]  # rotation vector (its Gibbs form is exact for this model)
    np.testing.assert_allclose(eta, normals * sigma, rtol=1e-9, atol=1e-15)  # round-off of the products
    angle = 2.0 * np.arctan2(np.linalg.norm(dq[:, 1:], axis=1), np.abs(dq[:, 0]))
    norm = np.linalg.norm(normals * sigma, axis=1)
    np.testing.assert_allclose(angle, 2.0 * np.arctan(norm / 2.0), rtol=1e-9)  # = |eta| - |eta|^3/12 + ...
    assert np.all(np.abs(angle - norm) <= norm**3 / 12.0 * 1.01 + 1e-15)  # < 5e-12 rad here
    sample = eta.std(axis=0)
    assert np.all(np.abs(sample / sigma - 1.0) < 0.02), sample / sigma


def test_star_tracker_with_zero_noise_is_the_attitude_bit_for_bit():
    rng = np.random.default_rng(2)
    q = _random_quaternions(rng, 1000)
    out = S.star_tracker_batch(q, np.zeros(3), rng.standard_normal((1000, 3)))
    np.testing.assert_array_equal(out, q)


def test_gyro_white_noise_sigma():
    rng = np.random.default_rng(3)
    dt, sv = 0.2, 1e-4
    w = rng.uniform(-0.1, 0.1, N_DRAWS)
    c_u, c_v = S.gyro_coefficients(sv, 0.0, dt)
    assert c_u == 0.0
    wm, b = S.gyro_batch(w, 3e-3, rng.standard_normal((N_DRAWS, 2)), c_u, c_v)
    assert np.all(b == 3e-3)
    err = wm - w - 3e-3
    assert abs(err.std() / (sv / math.sqrt(dt)) - 1.0) < 0.02
    assert abs(err.mean()) < 5.0 * sv / math.sqrt(dt) / math.sqrt(N_DRAWS)


def test_gyro_bias_random_walk_variance_grows_as_sigma_u_squared_t():
    rng = np.random.default_rng(4)
    dt, su, n_paths, n_steps = 0.2, 3e-5, 20_000, 250
    c_u, c_v = S.gyro_coefficients(1e-4, su, dt)
    checkpoints = np.array([10, 50, 250])
    ends = np.empty((n_paths, len(checkpoints)))
    w = np.zeros(n_steps)
    for p in range(n_paths):
        _, b = S.gyro_batch(w, 0.0, rng.standard_normal((n_steps, 2)), c_u, c_v)
        ends[p] = b[checkpoints]
    var = ends.var(axis=0)
    expected = su**2 * checkpoints * dt
    np.testing.assert_allclose(var / expected, 1.0, atol=0.05)  # sampling error ~1 % (sqrt(2/20000))


def test_gyro_allan_deviation_matches_the_farrenkopf_model():
    """AVAR(tau) = s_v^2/tau + s_u^2 tau/3; slope -1/2 at short tau (angle random walk)."""
    rng = np.random.default_rng(5)
    dt, sv, su, n = 0.1, 1e-4, 2e-6, 1_000_000
    c_u, c_v = S.gyro_coefficients(sv, su, dt)
    w = np.full(n, 0.05)  # a constant true rate does not enter the Allan deviation
    wm, _ = S.gyro_batch(w, 1e-3, rng.standard_normal((n, 2)), c_u, c_v)
    m = np.array([1, 2, 4, 8, 16, 64, 256, 1024])
    tau = m * dt
    adev = S.allan_deviation(wm, dt, m)
    model = np.sqrt(sv**2 / tau + su**2 * tau / 3.0)
    np.testing.assert_allclose(adev / model, 1.0, atol=0.05)
    short = m <= 16  # angle random walk dominates here (crossover at tau = sqrt(3) s_v / s_u = 87 s)
    slope = np.polyfit(np.log(tau[short]), np.log(adev[short]), 1)[0]
    assert abs(slope + 0.5) < 0.02, slope


def test_allan_deviation_of_white_noise_reference():
    """The estimator itself against the textbook result for white rate noise: s/sqrt(m)."""
    rng = np.random.default_rng(6)
    x = rng.standard_normal(400_000) * 2.0
    adev = S.allan_deviation(x, 1.0, np.array([1, 10, 100]))
    np.testing.assert_allclose(adev, 2.0 / np.sqrt([1, 10, 100]), rtol=0.03)


@pytest.mark.parametrize("dt", [0.05, 0.2, 1.0])
def test_gyro_coefficients(dt):
    c_u, c_v = S.gyro_coefficients(1e-4, 1e-6, dt)
    assert c_u == pytest.approx(1e-6 * math.sqrt(dt), rel=1e-15)
    assert c_v == pytest.approx(math.sqrt(1e-8 / dt + 1e-12 * dt / 12.0), rel=1e-15)
