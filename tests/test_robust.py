"""ScAttitude/Robust-v0: both env checkers, vector env equal to single envs bit for bit with every
effect on, a failed wheel delivers exactly zero, and the scripted baselines run on it from its
nominal config."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import sc_attitude_env  # noqa: F401  (registers the ids)
from sc_attitude_env.envs.attitude import ROBUST_CONFIG
from tests.test_vector import run_against_single_envs

ROBUST = "ScAttitude/Robust-v0"
KEYS = ("wheel_momentum", "wheel_speed", "angular_momentum", "disturbance_torque")
KEYS += ("measured_attitude", "measured_rate", "gyro_bias", "fault")


def test_defaults_are_the_documented_ones():
    c = ROBUST_CONFIG
    assert c.n_wheels == 4 and c.star_tracker_sigma == (10.0, 10.0, 50.0) and c.actuator_lag == 0.2
    assert (c.gyro_arw, c.gyro_rrw, c.gyro_bias_sigma) == (1e-4, 1e-6, 1e-4)
    assert c.inertia_uncertainty == 0.2 and c.torque_authority_min == 0.7
    assert c.misalignment_max == pytest.approx(math.radians(0.5)) and c.fault_probability == 0.1
    total = sum(getattr(c, f)[1] for f in ("disturbance_body", "disturbance_reference"))
    total += sum(getattr(c, f)[1] for f in ("disturbance_periodic_1", "disturbance_periodic_2"))
    assert total == pytest.approx(0.05 * max(c.max_torque))  # 5 % of the torque bound
    assert gym.make(ROBUST, fault_probability=0.0).unwrapped.config.fault_probability == 0.0


def test_env_checkers_pass_with_warnings_as_errors():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(ROBUST).unwrapped, skip_render_check=True)
        sb3_check_env(gym.make(ROBUST), warn=True)


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_vector_env_equals_single_envs_with_everything_on(mode):
    """Also ``info["episode_params"]`` (the drawn plant) on every autoreset, as the single env's reset."""
    kw = dict(fault_probability=0.5, fault_time=(0.0, 2.0), history_length=1, star_tracker_dropout=0.1)
    kw.update(initial_angle=(0.0, 0.01), success_angle=0.05, success_rate=0.02, hold_time=0.4, max_rate=0.5)
    run_against_single_envs(ROBUST, mode, n=3, steps=60, extra=KEYS, **kw)


@pytest.mark.parametrize("vectorization_mode", ["sync", "vector_entry_point"])
@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_record_episode_statistics_owns_the_episode_key(vectorization_mode, mode):
    """The drawn plant is ``info["episode_params"]``: ``info["episode"]`` is the episode statistics
    of Gymnasium's ``RecordEpisodeStatistics`` (which raises if a step's info already holds it, as
    SyncVectorEnv's does after an autoreset) and of SB3's ``Monitor``."""
    single = gym.wrappers.RecordEpisodeStatistics(gym.make(ROBUST, max_episode_steps=3))
    assert "episode" not in single.reset(seed=0)[1] and "episode_params" in single.reset()[1]
    kw = {"vector_kwargs": {"autoreset_mode": mode}} if vectorization_mode == "sync" else {"autoreset_mode": mode}
    if vectorization_mode == "vector_entry_point":
        kw["info_mode"] = "full"

    def lengths(env) -> list[int]:
        env = gym.wrappers.vector.RecordEpisodeStatistics(env)
        env.reset(seed=[0, None])
        out = []
        for _ in range(8):
            _, _, _, _, info = env.step(np.zeros((2, env.single_action_space.shape[0]), np.float32))
            if "episode" in info:
                out += info["episode"]["l"][info["_episode"]].tolist()
        env.close()
        return out

    got = lengths(gym.make_vec(ROBUST, num_envs=2, vectorization_mode=vectorization_mode, max_episode_steps=3, **kw))
    # what the wrapper reports over Gymnasium's own env (Gymnasium 1.2's wrapper counts same-step
    # autoresets as next-step ones: lengths 3, 3, 2, 2; Gymnasium 1.4's 3, 3, 3, 3)
    ref = {"vector_kwargs": {"autoreset_mode": mode}}
    want = lengths(gym.make_vec("Pendulum-v1", num_envs=2, vectorization_mode="sync", max_episode_steps=3, **ref))
    assert got == want and len(got) >= 4


def test_failed_wheel_delivers_exactly_zero_from_t_f_on():
    env = gym.make(ROBUST, fault_probability=1.0, fault_actuator=1, fault_time=1.0, actuator_lag=0.2)
    _, info = env.reset(seed=3)
    np.testing.assert_array_equal(info["fault"], [1.0, 1.0])
    h = None
    for t in range(30):
        _, _, term, trunc, info = env.step(np.array([0.8, -0.6, 0.4], np.float32))
        if t >= 5:  # no motor torque on wheel 1: its absolute axial momentum does not change
            if h is not None:
                assert info["wheel_momentum"][1] == h
            h = info["wheel_momentum"][1]
        if term or trunc:
            break


@pytest.mark.parametrize("name", ["lyapunov", "eigenaxis"])
def test_scripted_baselines_run_from_the_nominal_config(name):
    from baselines.lyapunov import LyapunovController
    from baselines.slew import EigenaxisSlewController

    env = gym.make(ROBUST)
    cls = {"lyapunov": LyapunovController, "eigenaxis": EigenaxisSlewController}[name]
    pol = cls.from_env(env)
    obs, _ = env.reset(seed=0)
    for _ in range(100):
        a, _ = pol.predict(obs)
        obs, r, term, trunc, _ = env.step(a)
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if term or trunc:
            break
