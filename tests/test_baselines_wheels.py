"""The scripted baselines on ``ScAttitude/ReorientWheels-v0``: built from the env (nominal
model), they accept its observation, and the eigenaxis schedule respects the wheel capacity."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

import sc_attitude_env  # noqa: F401
from baselines import EigenaxisSlewController, LyapunovController
from sc_attitude_env.core.quaternion import axis_angle_to_quat

WHEELS = "ScAttitude/ReorientWheels-v0"


def _fly(env, policy, options, steps=500):
    obs, info = env.reset(seed=0, options=options)
    state, start = None, np.array([True])
    peak = 0.0
    for _ in range(steps):
        action, state = policy.predict(obs, state, start)
        start = np.array([False])
        obs, _, term, trunc, info = env.step(action)
        peak = max(peak, float(np.abs(info["wheel_speed"]).max()))
        if term or trunc:
            break
    return info, peak


def test_lyapunov_from_env_runs_on_the_wheels_env():
    env = gym.make(WHEELS)
    ctrl = LyapunovController.from_env(env)
    assert ctrl.obs_dim == 10
    info, _ = _fly(env, ctrl, {"attitude": axis_angle_to_quat([0, 0, 1], math.radians(60)), "target": [1, 0, 0, 0]})
    assert info["is_success"]


def test_eigenaxis_caps_its_rate_by_the_capacity_and_succeeds():
    """A 180 deg slew about x needs 11.2 N m s at the full bound; the wheel holds 8: the plan caps
    the rate at 0.9 * 8 / 40 = 0.18 rad/s, the wheel stays below its limit, the slew succeeds."""
    env = gym.make(WHEELS)
    ctrl = EigenaxisSlewController.from_env(env)
    e = np.array([1.0, 0.0, 0.0])
    assert math.isclose(ctrl.wheel_rate_cap(e), 0.9 * 8.0 / 40.0, rel_tol=1e-12)
    start = axis_angle_to_quat(e, math.radians(179.0))
    info, peak = _fly(env, ctrl, {"attitude": [1, 0, 0, 0], "target": start})
    assert info["is_success"], info
    assert peak < 400.0 * 0.95  # never at the speed limit
    # without the cap (the rigid-body controller) the same slew drives the wheel into its limit
    rigid = EigenaxisSlewController.from_env(gym.make("ScAttitude/Reorient-v0"))
    rigid.obs_dim = 10  # fly it on the wheels env
    _, peak_rigid = _fly(env, rigid, {"attitude": [1, 0, 0, 0], "target": start})
    assert peak_rigid >= 400.0 * (1 - 1e-9)
