"""The single environments: checkers, determinism, pickling, reset options, physics through the
env step, info, termination, truncation, rendering and error handling."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from scipy import stats
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sc_attitude_env
from sc_attitude_env.core.quaternion import (
    IDENTITY,
    axis_angle_to_quat,
    dcm,
    error_angle,
    error_quaternion,
    krylov_to_quat,
    quat_canonical,
    quat_to_axis_angle,
)

REORIENT, ORBITAL = sc_attitude_env.ENV_IDS[:2]
IDS = pytest.mark.parametrize(
    "env_id", sc_attitude_env.ENV_IDS[:2]
)  # the v0 ids; ReorientWheels-v0: test_reorient_wheels.py


def rollout(env, actions, **reset_kwargs):
    """(obs list, rewards, terminated, truncated, infos) of a reset followed by ``actions``."""
    obs, info = env.reset(**reset_kwargs)
    out = [[obs], [], [], [], [info]]
    for a in actions:
        o, r, te, tr, i = env.step(a)
        for lst, v in zip(out, (o, r, te, tr, i)):
            lst.append(v)
    return out


def assert_same_rollout(a, b):
    for oa, ob in zip(a[0], b[0]):
        np.testing.assert_array_equal(oa, ob)
    assert a[1] == b[1] and a[2] == b[2] and a[3] == b[3]
    for ia, ib in zip(a[4], b[4]):
        assert ia.keys() == ib.keys()
        for k in ia:
            np.testing.assert_array_equal(ia[k], ib[k])


# --- checkers, determinism, pickling ----------------------------------------------------------


@IDS
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_env_checkers_pass_with_warnings_as_errors(env_id, render_mode):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, render_mode=render_mode)
        gym_check_env(env.unwrapped)
        sb3_check_env(env)
        env.close()


@pytest.mark.parametrize("env_id", sc_attitude_env.ENV_IDS)
def test_entry_point_classes_are_exported(env_id):
    """Every registered id's single and vector env class is in its module's ``__all__`` (so in the
    API docs and ``from ... import *``), the single env's also in ``sc_attitude_env.envs``."""
    import sc_attitude_env.envs as envs
    from sc_attitude_env.envs import attitude, vector

    spec = gym.spec(env_id)
    single = spec.entry_point.split(":")[1]
    vec = spec.vector_entry_point.split(":")[1]
    assert single in attitude.__all__ and single in envs.__all__
    assert getattr(envs, single) is getattr(attitude, single)
    assert vec in vector.__all__


@IDS
def test_spaces(env_id):
    env = gym.make(env_id)
    n = 13 if env_id == ORBITAL else 7
    assert env.observation_space == gym.spaces.Box(-1.0, 1.0, (n,), np.float32)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (n,)


@IDS
def test_same_seed_same_trajectory(env_id):
    actions = np.random.default_rng(5).uniform(-1.5, 1.5, (40, 3)).astype(np.float32)
    a = rollout(gym.make(env_id, initial_rate=0.05), actions, seed=42)
    b = rollout(gym.make(env_id, initial_rate=0.05), actions, seed=42)
    assert_same_rollout(a, b)
    c = rollout(gym.make(env_id, initial_rate=0.05), actions, seed=43)
    assert not np.array_equal(a[0][0], c[0][0])
    # a reset without a seed continues the generator: reproducible too
    env1, env2 = gym.make(env_id), gym.make(env_id)
    env1.reset(seed=7)
    env2.reset(seed=7)
    np.testing.assert_array_equal(env1.reset()[0], env2.reset()[0])


@IDS
@pytest.mark.parametrize("steps_before", [0, 17])
def test_pickled_env_continues_identically(env_id, steps_before):
    rng = np.random.default_rng(1)
    env = gym.make(env_id, initial_rate=0.05)
    env.reset(seed=3)
    for a in rng.uniform(-1, 1, (steps_before, 3)):
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.unwrapped.config == env.unwrapped.config
    actions = rng.uniform(-1, 1, (25, 3))
    out_a = [env.step(a) for a in actions]
    out_b = [clone.step(a) for a in actions]
    for (oa, ra, ta, tra, ia), (ob, rb, tb, trb, ib) in zip(out_a, out_b):
        np.testing.assert_array_equal(oa, ob)
        assert (ra, ta, tra) == (rb, tb, trb)
        np.testing.assert_array_equal(ia["attitude"], ib["attitude"])
    # the generator was pickled too: the next random reset agrees
    np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])


@IDS
@pytest.mark.parametrize("obs_mode", ["invariant", "signed"])
def test_L_and_minus_L_are_the_same_attitude(env_id, obs_mode):
    rng = np.random.default_rng(11)
    q = axis_angle_to_quat(rng.standard_normal(3), 2.0)
    target = axis_angle_to_quat(rng.standard_normal(3), 0.4)
    actions = rng.uniform(-1, 1, (30, 3))
    opts = {"target": target, "relative_rate": np.array([0.05, -0.02, 0.03])}
    a = rollout(gym.make(env_id, obs_mode=obs_mode), actions, options={**opts, "attitude": q})
    b = rollout(gym.make(env_id, obs_mode=obs_mode), actions, options={**opts, "attitude": -q})
    c = rollout(gym.make(env_id, obs_mode=obs_mode), actions, options={**opts, "attitude": q, "target": -target})
    for other in (b, c):
        np.testing.assert_allclose(other[1], a[1], rtol=0, atol=1e-12)  # rewards
        for oa, ob in zip(a[0], other[0]):
            if obs_mode == "invariant":
                np.testing.assert_allclose(ob, oa, rtol=0, atol=1e-7)
            else:  # the signed quaternion flips, everything else agrees
                np.testing.assert_allclose(ob[:4], -oa[:4], rtol=0, atol=1e-7)
                np.testing.assert_allclose(ob[4:], oa[4:], rtol=0, atol=1e-7)
        for ia, ib in zip(a[4], other[4]):
            assert ib["error_angle"] == pytest.approx(ia["error_angle"], abs=1e-12)
            np.testing.assert_allclose(ib["rate"], ia["rate"], rtol=0, atol=1e-14)


# --- physics through the env step -------------------------------------------------------------


@IDS
def test_env_step_matches_dop853(ref, env_id):
    """Full symmetric physical inertia, per-axis bounds, clipped action: the env state after each
    control step against DOP853 of the reference model (measured 5.7e-10 after 5 steps)."""
    rng = np.random.default_rng(2024)
    J = ref.random_inertia(rng)
    max_torque = np.array([0.5, 1.0, 2.0])
    env = gym.make(env_id, inertia=J, max_torque=max_torque)
    cfg = env.unwrapped.config
    np.testing.assert_allclose(cfg.inertia_matrix, J, rtol=1e-15)
    q = ref.random_unit_quaternion(rng)
    w = rng.uniform(-0.3, 0.3, 3)
    env.reset(seed=0, options={"attitude": q, "target": IDENTITY, "rate": w})
    action = np.array([1.7, -0.3, -2.5], dtype=np.float32)  # clipped to (1, -0.3, -1)
    torque = np.clip(action, -1, 1) * max_torque
    q_ref, w_ref = q, w
    worst = 0.0
    for _ in range(5):
        *_, info = env.step(action)
        q_ref, w_ref = ref.solve(q_ref, w_ref, torque, J, cfg.control_dt, cfg.wstar3, cfg.gg_coefficient)
        worst = max(worst, ref.same_quaternion(info["attitude"], q_ref), np.abs(info["rate"] - w_ref).max())
        np.testing.assert_allclose(info["torque"], torque, rtol=1e-7)
    assert worst < 2e-8, worst


def test_orbital_env_gravity_gradient_equilibrium():
    """Principal axes on the orbital axes, at rest in the orbital frame, no control: stays put."""
    env = gym.make(ORBITAL, target=IDENTITY, initial_attitude=IDENTITY, hold_time=1e4, max_episode_steps=10_000)
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs[4:7], 0.0)
    for _ in range(5000):  # 1000 s
        obs, reward, terminated, truncated, info = env.step(np.zeros(3))
    assert not terminated and not truncated
    assert info["time"] == pytest.approx(1000.0)
    assert info["error_angle"] < 1e-9
    assert info["relative_rate_norm"] < 1e-12
    np.testing.assert_allclose(obs[4:7], 0.0, atol=1e-9)
    # ... while a tilted body at rest in the orbital frame is turned by the gravity gradient
    tilt = axis_angle_to_quat([1.0, 1.0, 1.0], 0.3)
    env.reset(options={"attitude": tilt, "relative_rate": np.zeros(3)})
    for _ in range(5000):
        *_, info = env.step(np.zeros(3))
    assert error_angle(info["attitude"], tilt) > 1e-2


def test_orbital_env_without_gravity_gradient_keeps_inertial_rate():
    env = gym.make(ORBITAL, gravity_gradient=False)
    assert env.unwrapped.config.gg_coefficient == 0.0
    env.reset(seed=1, options={"rate": np.zeros(3)})
    for _ in range(100):
        *_, info = env.step(np.zeros(3))
    np.testing.assert_array_equal(info["rate"], 0.0)  # no torque, no rotation in inertial space
    assert info["relative_rate_norm"] == pytest.approx(abs(env.unwrapped.config.wstar3), rel=1e-12)


# --- reset options ----------------------------------------------------------------------------


@IDS
def test_reset_options_quaternion_and_krylov(env_id):
    env = gym.make(env_id)
    angles = np.radians([90.0, 60.0, 120.0])
    target_angles = np.array([0.3, -0.2, 1.0])
    obs, info = env.reset(seed=0, options={"attitude": angles, "target": target_angles})
    np.testing.assert_allclose(info["attitude"], krylov_to_quat(angles), atol=1e-15)
    np.testing.assert_allclose(
        info["attitude"], 0.25 * np.array([0, -math.sqrt(2), 2 * math.sqrt(2), math.sqrt(6)]), atol=1e-15
    )
    np.testing.assert_allclose(info["target"], krylov_to_quat(target_angles), atol=1e-15)
    d = quat_canonical(error_quaternion(info["attitude"], info["target"]))
    np.testing.assert_allclose(obs[:4], d, atol=1e-7)
    assert info["error_angle"] == pytest.approx(error_angle(info["attitude"], info["target"]), abs=1e-12)
    # non-unit quaternions are normalised
    _, info = env.reset(options={"attitude": [2.0, 0.0, 0.0, 0.0], "target": [0.0, 0.0, 3.0, 0.0]})
    np.testing.assert_array_equal(info["attitude"], IDENTITY)
    np.testing.assert_array_equal(info["target"], [0.0, 0.0, 1.0, 0.0])
    assert info["error_angle"] == pytest.approx(math.pi)


@IDS
def test_reset_rate_vs_relative_rate(env_id):
    env = gym.make(env_id)
    cfg = env.unwrapped.config
    q = axis_angle_to_quat([0.3, -1.0, 0.2], 1.3)
    r = np.array([0.1, -0.2, 0.05])
    s3 = dcm(q)[:, 2]
    obs, info = env.reset(seed=0, options={"attitude": q, "relative_rate": r})
    np.testing.assert_allclose(info["rate"], r + cfg.wstar3 * s3, rtol=0, atol=1e-16)
    np.testing.assert_allclose(obs[4:7], r / cfg.max_rate, rtol=1e-6)
    assert info["relative_rate_norm"] == pytest.approx(np.linalg.norm(r), rel=1e-12)
    obs, info = env.reset(seed=0, options={"attitude": q, "rate": r})
    np.testing.assert_array_equal(info["rate"], r)
    np.testing.assert_allclose(obs[4:7], (r - cfg.wstar3 * s3) / cfg.max_rate, rtol=1e-6)
    if env_id == ORBITAL:
        assert cfg.wstar3 < 0
        np.testing.assert_allclose(obs[7:10], dcm(q)[:, 1], atol=1e-7)
        np.testing.assert_allclose(obs[10:13], s3, atol=1e-7)
    else:
        assert cfg.wstar3 == 0.0


def test_orbital_env_at_rest_in_orbital_frame_observes_zero_rate():
    env = gym.make(ORBITAL)  # initial_rate = 0: random attitude, at rest in the orbital frame
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        np.testing.assert_allclose(obs[4:7], 0.0, rtol=0, atol=1e-15)
        assert info["relative_rate_norm"] < 1e-15
        np.testing.assert_allclose(info["rate"], env.unwrapped.config.wstar3 * dcm(info["attitude"])[:, 2], atol=1e-18)
        assert np.linalg.norm(info["rate"]) == pytest.approx(abs(env.unwrapped.config.wstar3), rel=1e-12)


@IDS
def test_random_attitudes_and_targets_are_uniform_on_SO3(env_id):
    env = gym.make(env_id)
    env.reset(seed=2024)
    att, tgt, err = [], [], []
    for _ in range(1500):
        _, info = env.reset()
        att.append(info["attitude"])
        tgt.append(info["target"])
        err.append(info["error_angle"])
    cdf = lambda x: (x - np.sin(x)) / np.pi  # noqa: E731  (Haar measure, angle density (1-cos x)/pi)
    for q in (np.array(att), np.array(tgt)):
        assert stats.kstest(quat_to_axis_angle(q)[1], cdf).pvalue > 0.01
    assert stats.kstest(err, cdf).pvalue > 0.01  # independent uniform attitudes: relative one uniform


@IDS
def test_initial_angle_and_initial_rate_ranges(env_id):
    env = gym.make(env_id, initial_angle=(0.5, 1.0), initial_rate=0.1)
    env.reset(seed=8)
    angles, rel = [], []
    for _ in range(800):
        obs, info = env.reset()
        angles.append(info["error_angle"])
        rel.append(obs[4:7] * env.unwrapped.config.max_rate)
    angles, rel = np.array(angles), np.array(rel)
    assert angles.min() >= 0.5 - 1e-12 and angles.max() <= 1.0 + 1e-12
    assert stats.kstest(angles, stats.uniform(0.5, 0.5).cdf).pvalue > 0.01
    assert np.abs(rel).max() <= 0.1 + 1e-7 and np.abs(rel).max() > 0.09
    assert stats.kstest(rel.ravel(), stats.uniform(-0.1, 0.2).cdf).pvalue > 0.01


# --- info, reward, termination, truncation ----------------------------------------------------


@IDS
def test_info_fuel_torque_time_and_reward(env_id):
    max_torque = np.array([0.5, 1.0, 2.0])
    env = gym.make(env_id, max_torque=max_torque, initial_angle=(1.0, 2.0))
    cfg = env.unwrapped.config
    _, info = env.reset(seed=4)
    assert info["time"] == 0.0 and info["fuel"] == 0.0
    np.testing.assert_array_equal(info["torque"], 0.0)
    assert not info["is_success"] and not info["is_failure"]
    actions = [np.array([0.5, -2.0, 3.0]), np.array([-0.25, 0.0, -0.75]), np.array([1.0, 1.0, -1.0])]
    fuel = 0.0
    for k, a in enumerate(actions, 1):
        obs, reward, terminated, truncated, info = env.step(a)
        u = np.clip(a, -1.0, 1.0)
        np.testing.assert_allclose(info["torque"], u * max_torque, rtol=0, atol=1e-15)
        assert np.all(np.abs(info["torque"]) <= max_torque)
        fuel += np.abs(u * max_torque).sum() * cfg.control_dt  # Q = int sum|M_i| dt
        assert info["fuel"] == pytest.approx(fuel, rel=1e-14)
        assert info["time"] == pytest.approx(k * cfg.control_dt, rel=1e-14)
        expected = -(
            cfg.reward_angle * info["error_angle"] / math.pi
            + cfg.reward_rate * min(info["relative_rate_norm"] / cfg.max_rate, 1.0)
            + cfg.reward_torque * np.abs(u).sum() / 3.0
        )
        assert reward == pytest.approx(expected, rel=1e-12)
        assert not terminated and not truncated
        assert set(info) == {
            "attitude",
            "rate",
            "target",
            "error_angle",
            "relative_rate_norm",
            "torque",
            "time",
            "fuel",
            "is_success",
            "is_failure",
        }


@IDS
@pytest.mark.parametrize("hold_time, control_dt", [(2.0, 0.2), (1.0, 0.25), (0.0, 0.2)])
def test_success_after_hold_time(env_id, hold_time, control_dt):
    env = gym.make(env_id, hold_time=hold_time, control_dt=control_dt)
    target = axis_angle_to_quat([1.0, 2.0, -1.0], 0.7)
    env.reset(seed=0, options={"attitude": target, "target": target, "relative_rate": np.zeros(3)})
    n = max(1, round(hold_time / control_dt))
    for k in range(1, n + 1):
        obs, reward, terminated, truncated, info = env.step(np.zeros(3))
        assert terminated == (k == n), k
        assert info["is_success"] == (k == n)
        assert not truncated and not info["is_failure"]
        assert info["error_angle"] < 1e-5  # the orbital env drifts slightly under the gravity gradient
    assert reward == pytest.approx(env.unwrapped.config.reward_success, abs=1e-5)


def test_no_success_outside_tolerance():
    env = gym.make(REORIENT, max_episode_steps=30)
    q = axis_angle_to_quat([0.0, 0.0, 1.0], math.radians(1.5))  # outside the 1 deg tolerance
    env.reset(seed=0, options={"attitude": q, "target": IDENTITY, "rate": np.zeros(3)})
    for _ in range(29):
        _, _, terminated, truncated, info = env.step(np.zeros(3))
        assert not terminated and not truncated and not info["is_success"]
    assert env.step(np.zeros(3))[3]


@IDS
def test_failure_on_excess_initial_rate(env_id):
    env = gym.make(env_id)
    env.reset(seed=0, options={"relative_rate": np.array([2.0, 0.0, 0.0])})
    obs, reward, terminated, truncated, info = env.step(np.zeros(3))
    assert terminated and not truncated
    assert info["is_failure"] and not info["is_success"]
    assert info["relative_rate_norm"] > env.unwrapped.config.max_rate
    assert reward <= -env.unwrapped.config.reward_failure
    assert np.all(np.abs(obs) <= 1.0)  # the rate is clipped into the observation box


def test_failure_when_torque_spins_past_max_rate():
    # J_y = 20 kg m^2, M_y = 1 N m about a principal axis: w_y = 0.05 t, i.e. 0.01 rad/s per step
    env = gym.make(REORIENT, max_rate=0.055)
    env.reset(seed=0, options={"attitude": IDENTITY, "target": IDENTITY, "rate": np.zeros(3)})
    for k in range(1, 7):
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 1.0, 0.0]))
        assert info["relative_rate_norm"] == pytest.approx(0.01 * k, rel=1e-12)
        assert terminated == (k == 6) and info["is_failure"] == (k == 6) and not truncated
    assert reward < -env.unwrapped.config.reward_failure


@IDS
def test_truncation_at_max_episode_steps(env_id):
    env = gym.make(env_id, max_episode_steps=7)
    env.reset(seed=0, options={"attitude": IDENTITY, "target": axis_angle_to_quat([1, 0, 0], 2.0)})
    for k in range(1, 8):
        _, _, terminated, truncated, _ = env.step(np.zeros(3))
        assert not terminated
        assert truncated == (k == 7)


@IDS
def test_registered_episode_length_and_longer_ones(env_id):
    assert gym.spec(env_id).max_episode_steps == 500
    env = gym.make(env_id, max_episode_steps=600)  # above the registered 500: nothing else caps it
    env.reset(seed=0, options={"attitude": IDENTITY, "target": axis_angle_to_quat([1, 0, 0], 2.0)})
    truncated = [env.step(np.zeros(3))[3] for _ in range(600)]
    assert truncated.index(True) == 599


def test_max_episode_steps_is_not_a_config_field():
    with pytest.raises(ValueError, match="max_episode_steps is an argument of gym.make"):
        gym.make(REORIENT, config={"max_episode_steps": 7})


# --- rendering --------------------------------------------------------------------------------


@IDS
def test_render_rgb_array(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0, options={"attitude": IDENTITY, "target": IDENTITY})
    img0 = env.render()
    assert img0.shape == (256, 256, 3) and img0.dtype == np.uint8
    assert (img0 != 255).any()
    env.reset(seed=0, options={"attitude": axis_angle_to_quat([0, 1, 1], 1.0), "target": IDENTITY})
    img1 = env.render()
    assert (img1 != img0).any(axis=-1).sum() > 500  # the body axes moved
    env.reset(seed=0, options={"attitude": IDENTITY, "target": IDENTITY})
    np.testing.assert_array_equal(env.render(), img0)
    assert gym.make(env_id).unwrapped.render() is None


@pytest.mark.parametrize("control_dt, fps", [(0.2, 5), (0.05, 20), (0.3, 1 / 0.3)])
def test_render_fps_is_one_frame_per_control_step(control_dt, fps):
    """``metadata["render_fps"]`` is real time (as Gymnasium's MuJoCo envs, from their dt): video
    recorders play the frames at that rate."""
    for env in (
        gym.make(REORIENT, control_dt=control_dt, render_mode="rgb_array"),
        gym.make_vec(REORIENT, num_envs=2, control_dt=control_dt),
    ):
        assert env.metadata["render_fps"] == pytest.approx(fps) and type(env.metadata["render_fps"]) is type(fps)
    assert gym.make(REORIENT).unwrapped.metadata["render_modes"] == ["rgb_array"]


def test_bad_render_mode():
    # (gym.make would wrap "human" in HumanRendering, so construct the class directly)
    from sc_attitude_env.envs.attitude import ReorientEnv

    with pytest.raises(ValueError, match="render_mode"):
        ReorientEnv(render_mode="human")


# --- bad input --------------------------------------------------------------------------------


@IDS
@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]])
def test_non_finite_action_raises(env_id, bad):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    before = env.reset(seed=0)[1]["attitude"]
    with pytest.raises(ValueError, match="action"):
        env.step(np.array(bad, dtype=np.float64))
    # nothing was stepped
    *_, info = env.step(np.zeros(3))
    assert info["time"] == pytest.approx(env.config.control_dt)
    assert error_angle(info["attitude"], before) < 0.1


@IDS
@pytest.mark.parametrize("bad", [np.zeros(2), np.zeros(4), np.zeros((1, 3)), ["a", "b", "c"]])
def test_bad_action_shape_or_type_raises(env_id, bad):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(bad)


@IDS
@pytest.mark.parametrize(
    "options, match",
    [
        ({"attitude": [0.0, 0.0, 0.0, 0.0]}, "attitude.*non-zero"),
        ({"attitude": [np.nan, 0.0, 0.0, 1.0]}, "attitude.*finite"),
        ({"target": [0.0, 0.0, 0.0, 0.0]}, "target.*non-zero"),
        ({"target": [1.0, np.inf, 0.0, 0.0]}, "target.*finite"),
        ({"attitude": [np.nan, 0.0, 0.0]}, "attitude.*finite"),
        ({"target": [1.0, 2.0]}, "target.*shape"),
        ({"rate": [np.nan, 0.0, 0.0]}, "rate"),
        ({"relative_rate": [0.0, 0.0]}, "relative_rate"),
        ({"rate": [0.0, 0.0, 0.0], "relative_rate": [0.0, 0.0, 0.0]}, "not both"),
        ({"atitude": [1.0, 0.0, 0.0, 0.0]}, "unknown reset option.*atitude"),
        ({"attitude": "abcd"}, "attitude.*quaternion"),
        ({"target": [1.0, "x", 0.0, 0.0]}, "target.*quaternion"),
        ({"rate": "fast"}, "rate.*body rates"),
        (["attitude"], "options must be a dict"),
    ],
)
def test_bad_reset_options_raise(env_id, options, match):
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


@IDS
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"inertia_": (1, 1, 1)}, "unexpected keyword argument 'inertia_'"),
        ({"config": {"dt": 0.1}}, "unexpected keyword argument 'dt'"),
        ({"config": 3}, "config must be"),
        ({"inertia": (1.0, 1.0, 3.0)}, "inertia.*triangle"),
        ({"inertia": [[40, 1, 0], [0, 20, 0], [0, 0, 30]]}, "inertia.*symmetric"),
        ({"inertia": (40.0, -20.0, 30.0)}, "inertia.*positive definite"),
        ({"max_torque": (1.0, 0.0, 1.0)}, "max_torque"),
        ({"control_dt": 0.0}, "control_dt"),
        ({"n_substeps": 0}, "n_substeps"),
        ({"orbit_radius": -7e6}, "orbit_radius"),
        ({"target": (0, 0, 0, 0)}, "target.*non-zero"),
        ({"initial_attitude": (np.nan, 0, 0, 1)}, "initial_attitude.*finite"),
    ],
)
def test_bad_make_kwargs_raise(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


@IDS
def test_public_observe_equals_the_env_observation(env_id):
    from sc_attitude_env.envs.attitude import observe

    env = gym.make(env_id)
    obs, info = env.reset(seed=3)
    cfg = env.unwrapped.config
    for _ in range(5):
        obs, _, _, _, info = env.step(env.action_space.sample())
    np.testing.assert_array_equal(observe(cfg, info["attitude"], info["rate"], info["target"]), obs)
    batch = observe(cfg, np.stack([info["attitude"]] * 2), info["rate"], info["target"], np.float64)
    assert batch.shape == (2, cfg.obs_dim) and batch.dtype == np.float64
    np.testing.assert_allclose(batch[1], obs, atol=1e-7)
    with pytest.raises(ValueError, match=r"rate must have shape \(\.\.\., 3\)"):
        observe(cfg, info["attitude"], np.zeros(4), info["target"])


@pytest.mark.parametrize(
    ("attitude", "rate", "target", "name"),
    [
        (np.zeros(4), np.zeros(3), (1.0, 0.0, 0.0, 0.0), "attitude"),  # not a finite, meaningless observation
        ((1.0, 0.0, 0.0, 0.0), np.zeros(3), (0.0, np.nan, 0.0, 0.0), "target"),
        ((1.0, 0.0, 0.0, 0.0), (np.nan, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), "rate"),
        (("1", "0", "0", "0"), np.zeros(3), (1.0, 0.0, 0.0, 0.0), "attitude"),  # strings are not numbers
        ((1.0, 0.0, 0.0, 0.0), (True, False, False), (1.0, 0.0, 0.0, 0.0), "rate"),
    ],
)
def test_public_observe_rejects_zero_and_non_finite_states(attitude, rate, target, name):
    from sc_attitude_env.envs.attitude import observe
    from sc_attitude_env.envs.config import AttitudeConfig

    with pytest.raises(ValueError, match=name):
        observe(AttitudeConfig(), attitude, rate, target)
