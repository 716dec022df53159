"""Sensors, actuator dynamics, faults and the observation history in the envs: exactness of lag,
delay and faults on the torque that reaches the body, measurement statistics drawn inside the
kernel, zero noise reducing bit for bit to the noiseless env, and single envs equal to the vector
env with everything on."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import sc_attitude_env
from sc_attitude_env.core import sensors as S
from sc_attitude_env.core.quaternion import quat_conj, quat_mul
from sc_attitude_env.envs.config import AttitudeConfig
from tests.test_vector import ENDS, run_against_single_envs

REORIENT, ORBITAL = "ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0"
SENSOR_KEYS = ("measured_attitude", "measured_rate", "gyro_bias")
EVERYTHING = dict(
    star_tracker_sigma=(20.0, 20.0, 100.0),
    star_tracker_period=2,
    star_tracker_dropout=0.2,
    gyro_arw=1e-3,
    gyro_rrw=1e-4,
    gyro_bias_sigma=1e-3,
    actuator_lag=0.3,
    actuator_delay=2,
    fault_probability=0.5,
    fault_time=(0.0, 1.5),
    history_length=2,
)


def _rollout(env, actions, seed=0):
    """``(obs, reward, terminated, truncated, info)`` of a reset and every step; an episode end is
    followed by an (unseeded) reset, recorded as ``(obs, 0, False, False, info)``."""
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, info)]
    for a in actions:
        out.append(env.step(a))
        if out[-1][2] or out[-1][3]:
            obs, info = env.reset()
            out.append((obs, 0.0, False, False, info))
    return out


# --- actuators ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("tau, dt", [(1.0, 0.2), (0.2, 0.2), (0.3, 0.1)])
def test_lag_reaches_63_2_percent_after_tau_and_delivers_the_exact_mean(tau, dt):
    env = gym.make(REORIENT, actuator_lag=tau, control_dt=dt, max_torque=(2.0, 1.0, 0.5)).unwrapped
    env.reset(seed=0)
    lay = sc_attitude_env.envs.layout.state_layout(env.config)
    u = np.array([0.5, -1.0, 0.25], np.float32)
    mc = u * np.array([2.0, 1.0, 0.5])
    steps = round(tau / dt)
    alpha, beta = math.exp(-dt / tau), tau / dt * (1.0 - math.exp(-dt / tau))
    for k in range(steps):
        _, _, _, _, info = env.step(u)
        # torque held over step k: the lag's mean from M_a = mc (1 - alpha^k)
        np.testing.assert_allclose(info["torque"], mc * (1.0 - alpha**k * beta), rtol=1e-14)
    np.testing.assert_allclose(env._state[0, lay.actuator_state] / mc, 1.0 - math.exp(-1.0), rtol=1e-14)


@pytest.mark.parametrize("k", [1, 3])
def test_delay_applies_the_command_k_steps_earlier(k):
    env = gym.make(REORIENT, actuator_delay=k, max_torque=(2.0, 1.0, 0.5))
    env.reset(seed=1)
    actions = np.random.default_rng(k).uniform(-1.3, 1.3, (20, 3)).astype(np.float32)
    bound = np.array([2.0, 1.0, 0.5])
    for t, a in enumerate(actions):
        _, _, _, _, info = env.step(a)
        expected = np.zeros(3) if t < k else np.clip(actions[t - k].astype(np.float64), -1, 1) * bound
        np.testing.assert_array_equal(info["torque"], expected)


@pytest.mark.parametrize("lag", [0.0, 0.4])
@pytest.mark.parametrize("mode, level", [("off", 0.0), ("stuck", -0.6)])
def test_fault_delivers_exactly_zero_or_the_stuck_value_from_t_f_on(mode, level, lag):
    env = gym.make(
        REORIENT,
        fault_probability=1.0,
        fault_actuator=1,
        fault_time=2.9,  # rounded up to the step boundary 3.0 s (step 15)
        fault_mode=mode,
        fault_stuck_level=level,
        actuator_lag=lag,
        max_torque=(1.0, 2.0, 1.0),
    )
    _, info = env.reset(seed=2)
    np.testing.assert_array_equal(info["fault"], [1.0, 3.0])
    rng = np.random.default_rng(0)
    for t in range(40):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        _, _, term, trunc, info = env.step(a)
        if t >= 15:
            assert info["torque"][1] == level * 2.0, t
        elif lag == 0.0:
            assert info["torque"][1] == np.float64(a[1]) * 2.0
        assert info["torque"][0] != 0.0 and info["torque"][2] != 0.0
        if term or trunc:
            break


def test_fault_draws_per_episode():
    env = gym.make_vec(REORIENT, num_envs=4000, fault_probability=0.1, fault_time=(5.0, 20.0), info_mode="full")
    _, info = env.reset(seed=0)
    fault = info["fault"]
    has = fault[:, 0] >= 0
    assert abs(has.mean() - 0.1) < 4.0 * math.sqrt(0.09 / 4000)
    assert set(np.unique(fault[has, 0])) == {0.0, 1.0, 2.0}
    assert np.all(np.isinf(fault[~has, 1])) and np.all((fault[has, 1] >= 5.0) & (fault[has, 1] <= 20.2))


# --- sensors -----------------------------------------------------------------------------------------


def test_star_tracker_noise_drawn_in_the_kernel_has_the_configured_sigma():
    sigma = np.array([5.0, 8.0, 40.0])
    n, steps = 2000, 60
    env = gym.make_vec(REORIENT, num_envs=n, star_tracker_sigma=sigma, info_mode="full", max_episode_steps=None)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    eta = []
    for _ in range(steps):
        _, _, _, _, info = env.step(rng.uniform(-0.2, 0.2, (n, 3)).astype(np.float32))
        dq = quat_mul(quat_conj(info["attitude"]), info["measured_attitude"])
        eta.append(2.0 * dq[:, 1:] / dq[:, :1])
    eta = np.concatenate(eta)  # 1.2e5 draws per axis
    ratio = eta.std(axis=0) / (sigma * S.ARCSEC)
    assert np.all(np.abs(ratio - 1.0) < 0.02), ratio


def test_gyro_noise_and_bias_drawn_in_the_kernel():
    sv, su, dt = 2e-3, 1e-4, 0.2
    n, steps = 2000, 60
    env = gym.make_vec(
        REORIENT, num_envs=n, gyro_arw=sv, gyro_rrw=su, gyro_bias_sigma=1e-3, info_mode="full", max_episode_steps=None
    )
    _, info = env.reset(seed=4)
    b0 = info["gyro_bias"].copy()
    rng = np.random.default_rng(1)
    resid, prev = [], info["gyro_bias"].copy()
    for _ in range(steps):
        _, _, _, _, info = env.step(rng.uniform(-0.2, 0.2, (n, 3)).astype(np.float32))
        b = info["gyro_bias"]
        resid.append(info["measured_rate"] - info["rate"] - 0.5 * (b + prev))
        prev = b.copy()
    c_u, c_v = S.gyro_coefficients(sv, su, dt)
    resid = np.concatenate(resid)
    assert np.all(np.abs(resid.std(axis=0) / c_v - 1.0) < 0.02)
    walk = prev - b0  # 60 steps of the bias random walk (the reset sample advanced it once more)
    assert np.all(np.abs(walk.var(axis=0) / (su**2 * steps * dt) - 1.0) < 0.1)


def test_star_tracker_updates_every_m_steps_and_holds_through_dropouts():
    env = gym.make_vec(
        REORIENT,
        num_envs=500,
        star_tracker_sigma=10.0,
        star_tracker_period=3,
        star_tracker_dropout=0.25,
        info_mode="full",
        max_episode_steps=None,
    )
    _, info = env.reset(seed=5)
    last = info["measured_attitude"].copy()
    updates = []
    for t in range(1, 61):
        _, _, _, _, info = env.step(np.full((500, 3), 0.1, np.float32))
        m = info["measured_attitude"]
        changed = np.any(m != last, axis=1)
        if t % 3:
            assert not changed.any(), t  # held between updates
        else:
            updates.append(changed.mean())
        last = m.copy()
    assert abs(np.mean(updates) - 0.75) < 0.03  # 20 update steps x 500 sub-envs, 25 % dropped


def test_observation_is_computed_from_the_measurements_and_info_keeps_the_truth():
    env = gym.make(REORIENT, star_tracker_sigma=200.0, gyro_arw=1e-2, gyro_bias_sigma=1e-2).unwrapped
    obs, info = env.reset(seed=6)
    for _ in range(5):
        obs, _, _, _, info = env.step(np.array([0.3, -0.2, 0.1], np.float32))
    clean = sc_attitude_env.envs.attitude.observe(
        AttitudeConfig(), info["measured_attitude"], info["measured_rate"], info["target"]
    )
    np.testing.assert_array_equal(obs, clean)
    truth = sc_attitude_env.envs.attitude.observe(AttitudeConfig(), info["attitude"], info["rate"], info["target"])
    assert np.all(obs != truth)
    from sc_attitude_env.core.quaternion import error_angle

    assert info["error_angle"] == pytest.approx(float(error_angle(info["attitude"], info["target"])), abs=1e-12)


def test_np_random_includes_the_steps_draws():
    """The single env's generator continues from the noise drawn in its steps, as a sub-env's does."""
    kw = dict(gyro_arw=1e-3, max_episode_steps=5)
    env = gym.make(REORIENT, **kw)
    venv = gym.make_vec(REORIENT, num_envs=1, **kw)
    env.reset(seed=9)
    venv.reset(seed=9)
    for _ in range(3):
        env.step(np.zeros(3, np.float32))
        venv.step(np.zeros((1, 3), np.float32))
    # the vector env's np_random are copies; the single env's is its generator (same state)
    assert env.unwrapped.np_random.bit_generator.state == venv.unwrapped.np_random[0].bit_generator.state
    np.testing.assert_array_equal(env.reset()[0], venv.reset()[0][0])  # unseeded reset continues the stream


def test_setting_np_random_mid_episode_drives_the_steps_draws():
    """Gymnasium's ``env.np_random = rng`` mid-episode: the steps' noise continues from ``rng``."""
    kw, zero = dict(gyro_arw=1e-3), np.zeros(3, np.float32)
    envs = [gym.make(REORIENT, **kw) for _ in range(3)]
    for env, seed in zip(envs, (5, 6, 5)):
        env.reset(seed=9)
        env.step(zero)
        env.unwrapped.np_random = np.random.default_rng(seed)
    a, b, c = (env.step(zero)[0] for env in envs)
    assert not np.array_equal(a, b) and np.array_equal(a, c)
    with pytest.raises(ValueError, match="PCG64"):
        envs[0].unwrapped.np_random = np.random.Generator(np.random.MT19937(0))


# --- zero noise, history, single = vector --------------------------------------------------------------


def test_zero_noise_sensor_path_reduces_bit_for_bit_to_the_noiseless_env(monkeypatch):
    """The measurement machinery switched on with every noise at zero: same numbers as the v0 env."""
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 3)).astype(np.float32)
    kw = dict(ENDS, max_episode_steps=40)
    base = _rollout(gym.make(REORIENT, **kw), actions)
    monkeypatch.setattr(AttitudeConfig, "has_gyro", property(lambda self: True))
    env = gym.make(REORIENT, **kw)
    assert env.unwrapped._spec[sc_attitude_env.envs.kernel.S_SENSORS] is not None
    forced = _rollout(env, actions)
    ends = 0
    for (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) in zip(base, forced):
        np.testing.assert_array_equal(o1, o2)
        assert (r1, t1, u1) == (r2, t2, u2)
        for k in i1:
            np.testing.assert_array_equal(i1[k], i2[k])
        np.testing.assert_array_equal(i2["measured_attitude"], i2["attitude"])
        np.testing.assert_array_equal(i2["measured_rate"], i2["rate"])
        ends += t1 or u1
    assert ends >= 5  # across autoresets


def test_history_stacks_the_last_k_observations_and_actions():
    k = 3
    actions = np.random.default_rng(1).uniform(-1.5, 1.5, (30, 3)).astype(np.float32)
    plain = _rollout(gym.make(ORBITAL), actions)
    hist = _rollout(gym.make(ORBITAL, history_length=k), actions)
    n = 13
    frames = [plain[0][0]] * (k + 1)
    acts = [np.zeros(3, np.float32)] * k
    for t, ((o, r, *_), (oh, rh, *_)) in enumerate(zip(plain, hist)):
        if t > 0:
            acts = [np.clip(actions[t - 1], -1, 1)] + acts[:-1]
        frames = [o] + frames[:-1] if t > 0 else frames
        assert oh.shape == (n + k * (n + 3),) and r == rh
        np.testing.assert_array_equal(oh[:n], o)
        np.testing.assert_array_equal(oh[n : n + k * n], np.concatenate(frames[1:]))
        np.testing.assert_array_equal(oh[n + k * n :], np.concatenate(acts))
    lay = gym.make(ORBITAL, history_length=k).unwrapped.obs_layout
    assert lay.past_observations == slice(n, n + k * n) and lay.dim == n + k * (n + 3)


@pytest.mark.parametrize(
    "mode",
    [AutoresetMode.NEXT_STEP, pytest.param(AutoresetMode.SAME_STEP, marks=pytest.mark.slow)]
    + [pytest.param(AutoresetMode.DISABLED, marks=pytest.mark.slow)],
)
def test_vector_env_equals_single_envs_with_everything_on(mode):
    extra = SENSOR_KEYS + ("fault",)
    ends = run_against_single_envs(REORIENT, mode, n=4, steps=160, extra=extra, **ENDS, **EVERYTHING)
    assert ends["success"] + ends["failure"] + ends["truncation"] >= 10, ends


@pytest.mark.slow
def test_vector_env_equals_single_envs_orbital_with_everything_on():
    extra = SENSOR_KEYS + ("fault",)
    run_against_single_envs(ORBITAL, AutoresetMode.SAME_STEP, n=3, steps=60, extra=extra, **EVERYTHING)


def test_env_checkers_with_everything_on():
    import warnings

    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(REORIENT, **EVERYTHING).unwrapped, skip_render_check=True)
        sb3_check_env(gym.make(ORBITAL, **EVERYTHING), warn=True)


@pytest.mark.parametrize("seed", [0, 7, 2**40 + 3])
def test_batched_normal_draws_are_numpys_bit_for_bit(seed):
    """rng.standard_normals (the sensors' draws, state in registers) = Generator.standard_normal,
    including the ziggurat's rare branches (2e5 draws) and the generator state afterwards."""
    from sc_attitude_env.envs import rng as R

    g = np.random.default_rng(seed)
    p = R.pcg_state(g)[None].copy()
    np.testing.assert_array_equal(R._normals(p, 0, 200_000, 9), g.standard_normal(200_000))
    np.testing.assert_array_equal(p[0], R.pcg_state(g))


@pytest.mark.parametrize("n1, n2", [(3, 6), (0, 3), (3, 0)])
def test_fast_path_normal_draws_are_numpys_bit_for_bit(n1, n2):
    """rng.standard_normals_try (the step's sensor draws: the ziggurat's fast path, branch-free),
    redone by standard_normals_at when a draw leaves it, = Generator.standard_normal number for
    number, and the generator state afterwards; 3e4 rounds, so both outcomes occur many times."""
    from sc_attitude_env.envs import rng as R

    g = np.random.default_rng(5)
    p = R.pcg_state(g)[None].copy()
    reps = 30_000
    got, fast = R._normals_try(p, 0, reps, n1, n2)
    np.testing.assert_array_equal(got, g.standard_normal((reps, n1 + n2)))
    np.testing.assert_array_equal(p[0], R.pcg_state(g))
    assert 0 < fast < reps


@pytest.mark.parametrize("n1, n2", [(3, 6), (0, 3), (3, 0)])
def test_lane_normal_draws_are_numpys_bit_for_bit(n1, n2):
    """rng.standard_normals_lanes (the step's sensor draws: the rows of a block together, SIMD, the
    rare draws finished lane by lane) = Generator.standard_normal of each row number for number,
    and each generator's state afterwards; a row that is off draws nothing. 16 rows, 2000 rounds, so
    the rare branches occur in many lanes and draws."""
    from sc_attitude_env.envs import rng as R

    gens = [np.random.default_rng(100 + b) for b in range(16)]
    on = np.array([b % 5 != 3 for b in range(16)])
    p = R.pcg_rows(gens)
    reps = 2000
    got = R._normals_lanes(p, on, reps, n1, n2)
    for b, g in enumerate(gens):
        if on[b]:
            np.testing.assert_array_equal(got[:, b], g.standard_normal((reps, n1 + n2)))
        np.testing.assert_array_equal(p[b], R.pcg_state(g))
