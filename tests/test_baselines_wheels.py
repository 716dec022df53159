"""The scripted baselines on ``ScAttitude/ReorientWheels-v0``: built from the env (nominal
model), they accept its observation, the eigenaxis schedule respects the wheel capacity, and the
momentum-aware laws (lyapunov, unwinding, pid, orbital, mpc; docs/SPEC.md 8.6) keep their
commanded momentum within the wheels' capacity on the slew where it binds."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import sc_attitude_env  # noqa: F401
from baselines import (
    EigenaxisSlewController,
    LyapunovController,
    OrbitalController,
    QuaternionPIDController,
    UnwindingController,
)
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
    rigid.use_observation_layout(env.unwrapped.obs_layout)  # fly it on the wheels env
    _, peak_rigid = _fly(env, rigid, {"attitude": [1, 0, 0, 0], "target": start})
    assert peak_rigid >= 400.0 * (1 - 1e-9)


# --- momentum awareness (docs/SPEC.md 8.6) -------------------------------------------------------


def test_momentum_budget_by_hand_on_three_orthogonal_wheels():
    """``G = A+ J + I_w A^T = diag(40.02, 20.02, 30.02)``: about x the budget 0.9 * 8 N m s allows
    7.2 / 40.02 rad/s; a wheel past the margin may only lose momentum."""
    ctrl = LyapunovController.from_env(gym.make(WHEELS))
    budget = ctrl.momentum
    np.testing.assert_allclose(budget.gain, np.diag([40.02, 20.02, 30.02]), rtol=0, atol=1e-12)
    assert math.isclose(budget.rate_cap([1.0, 0.0, 0.0]), 7.2 / 40.02, rel_tol=1e-12)
    # wheel x holds -7.6 at rest (beyond 7.2): a rate +x (pushes h_x further negative) is refused,
    # a rate -x (unloads it) may go up to (7.6 + 7.6) / 40.02 rad/s
    h_rest = np.array([[-7.6, 0.0, 0.0]])
    assert budget.scale(h_rest, None, np.array([[0.1, 0.0, 0.0]]))[0] == 0.0
    assert math.isclose(budget.scale(h_rest, None, np.array([[-1.0, 0.0, 0.0]]))[0], 15.2 / 40.02, rel_tol=1e-12)
    assert budget.scale(np.zeros((1, 3)), None, np.array([[0.1, 0.0, 0.0]]))[0] == 1.0  # within: unscaled


def test_momentum_budget_predicts_the_env_wheel_speeds_on_a_pyramid():
    """From rest with wheels at rest the total momentum is zero, so ``I_w Omega = -G w`` exactly
    (the allocation's reaction plus the body-rate part) while the motor torques stay in the range
    of ``A^T`` (no motor clipping: body bound 0.5 N m, so ``|u_k| <= 0.75 sqrt(3) 0.5 < 1`` N m):
    checked along a slew on 4 pyramid wheels."""
    env = gym.make("ScAttitude/Reorient-v0", wheels="pyramid", max_torque=0.5)
    ctrl = LyapunovController.from_env(env)
    assert ctrl.momentum.n_wheels == 4
    obs, info = env.reset(seed=3, options={"attitude": axis_angle_to_quat([1, 2, 3], 2.5), "target": [1, 0, 0, 0]})
    worst, state = 0.0, None
    for _ in range(60):
        action, state = ctrl.predict(obs, state)
        obs, _, term, trunc, info = env.step(action)
        rel = 0.02 * np.asarray(info["wheel_speed"])
        worst = max(worst, float(np.max(np.abs(rel + ctrl.momentum.gain @ np.asarray(info["rate"])))))
        if term or trunc:
            break
    assert worst < 1e-9


def _slew_suite(angle_deg, axis=(1.0, 0.0, 0.0), env_id=WHEELS, name="wheels-slew-000"):
    from agents.suites import Scenario, Suite

    target = axis_angle_to_quat(np.asarray(axis), math.radians(angle_deg))
    sc = Scenario(
        name,
        env_id,
        {},
        {"attitude": [1.0, 0.0, 0.0, 0.0], "target": target.tolist(), "rate": [0.0, 0.0, 0.0]},
        0,
        500,
        rest_to_rest=True,
    )
    return Suite("wheels-test", 1, f"{angle_deg} deg about {axis}", (sc,), name, canonical=False)


def _rigid(cls, **kw):
    """The same law built without the wheels (no momentum limit), flown on the wheel env."""
    ctrl = cls.from_env(gym.make("ScAttitude/Reorient-v0", **kw))
    ctrl.use_observation_layout(gym.make(WHEELS, **kw).unwrapped.obs_layout)
    return ctrl


@pytest.mark.parametrize(
    "cls, env_kwargs",
    [
        (LyapunovController, {}),
        (UnwindingController, {"obs_mode": "signed"}),
        (QuaternionPIDController, {}),
        (OrbitalController, {}),
    ],
    ids=["lyapunov", "unwinding", "pid", "orbital"],
)
def test_momentum_aware_laws_slew_180_deg_about_x_without_saturating(cls, env_kwargs):
    """179 deg about body x (40 kg m^2), where one wheel's 8 N m s binds: each law built from the
    wheel env settles with every wheel below 0.9 of its capacity and never saturated; the same law
    without the limit drives wheel x into its speed limit (and still settles: the env cuts the
    torque). Measured settle times (limited / unlimited): lyapunov and unwinding 31.2 / 30.4 s,
    pid 31.6 / 30.4 s, orbital 36.8 / 35.4 s; peak |h|/h_max of the limited laws 0.899."""
    from agents.evaluate import evaluate

    suite = _slew_suite(179.0)
    spec_kw = {"obs_mode": "signed"} if env_kwargs else {}

    class Built:
        required_env_kwargs = spec_kw

        def __init__(self, ctrl):
            self.ctrl, self.batched = ctrl, True

        def predict(self, *args, **kw):
            return self.ctrl.predict(*args, **kw)

    limited = evaluate(Built(cls.from_env(gym.make(WHEELS, **env_kwargs))), suite).episodes[0]
    assert limited.status.value == "success", limited
    assert limited.metrics["peak_momentum"] <= 0.9 + 0.01  # margin 0.9 (+ the body-rate part I_w w)
    assert limited.metrics["momentum_saturation"] == 0.0
    rigid = evaluate(Built(_rigid(cls, **env_kwargs)), suite).episodes[0]
    assert rigid.metrics["peak_momentum"] >= 0.99  # the unlimited law drives wheel x to its speed limit
    assert rigid.metrics["momentum_saturation"] > 0.0
    # the price of the limit: a few percent of settle time
    assert limited.metrics["settle_time"] < 1.15 * rigid.metrics["settle_time"]
