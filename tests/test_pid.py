"""The quaternion PID baseline: it solves the nominal task like law (12), and unlike law (12) it
rejects a constant disturbance torque (numbers, not just "it runs")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.suites import get_suite
from baselines import LyapunovController, QuaternionPIDController
from baselines.lyapunov import DEFAULT_ALPHA


def _run_with_bias(cls, scenario, bias, hold_time=30.0, steps=1000):
    """One episode with a constant disturbance ``bias * M_max`` added to the torque (from outside:
    the action is offset; the env saturates the sum), success = held ``hold_time``."""
    env = scenario.make_env({"hold_time": hold_time})
    pol = cls.from_env(env)
    obs, info = env.reset(seed=scenario.seed, options=scenario.reset_options())
    state, start = None, True
    for _ in range(steps):
        a, state = pol.predict(obs, state, np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(np.asarray(a) + bias)
        if terminated or truncated:
            break
    env.close()
    return bool(info["is_success"]), float(info["error_angle"])


@pytest.mark.parametrize("episodes", [10, pytest.param(None, marks=pytest.mark.slow)])
def test_pid_solves_the_slew_suite_like_law_12(episodes):
    pid = evaluate("pid", "slew", episodes=episodes, keep_history=False)
    lyap = evaluate("lyapunov", "slew", episodes=episodes, keep_history=False)
    assert pid.aggregates["success"].mean == 1.0 and not pid.errors  # 10 of 10 (slow: 50 of 50)
    ratio = pid.aggregates["settle_time"].mean / lyap.aggregates["settle_time"].mean
    assert 0.8 < ratio < 1.25  # the integral runs only in the last 10 deg: the slew is law (12)'s
    assert pid.aggregates["unwinding_index"].mean < 1.1


@pytest.mark.parametrize("scenario", list(get_suite("slew", episodes=4)), ids=lambda sc: sc.name)
def test_pid_rejects_a_constant_disturbance_that_defeats_law_12(scenario):
    bias = np.full(3, 0.05)  # 5 % of the bound on every axis: |M_d| = 0.087 N m
    ok_lyap, err_lyap = _run_with_bias(LyapunovController, scenario, bias)
    ok_pid, err_pid = _run_with_bias(QuaternionPIDController, scenario, bias)
    # law (12) settles where alpha |vec d| = |M_d|: theta = 2 asin(|M_d| / alpha) = 1.24 deg > 1 deg
    expected = 2.0 * math.asin(float(np.linalg.norm(bias)) / DEFAULT_ALPHA)
    assert not ok_lyap and err_lyap == pytest.approx(expected, rel=1e-3)
    assert ok_pid and math.degrees(err_pid) < 0.2  # held 30 s inside 1 deg, ends within 0.2 deg


def test_pid_keeps_the_hold_on_a_weak_actuator():
    """At 0.3 of the torque the loop gains drop by 0.3 and the integral must not destabilise it
    (the Routh bound K_i < a K alpha / J, module docstring): every slew of the ``authority``
    suite's worst severity is acquired and held 30 s."""
    suite = [sc for sc in get_suite("authority") if sc.meta["level"] == 2]
    res = evaluate("pid", get_suite("authority"), keep_history=False)
    worst = [ep for ep in res.episodes if ep.scenario in {sc.name for sc in suite}]
    assert len(worst) == 10 and all(ep.status.value == "success" for ep in worst)


def test_pid_state_and_bad_gains():
    pol = QuaternionPIDController((40, 20, 30), 1.0, 1.0, 0.2)
    obs = np.array([[math.cos(0.02), math.sin(0.02), 0, 0, 0, 0, 0]] * 2, dtype=np.float32)  # 2.3 deg
    a, z = pol.predict(obs, None, np.array([True, True]))
    assert z.shape == (2, 3) and z[0, 0] == pytest.approx(0.2 * math.sin(0.02), rel=1e-5)  # dt * e
    a2, z2 = pol.predict(obs, z, np.array([False, True]))
    assert z2[0, 0] == pytest.approx(2 * z[0, 0], rel=1e-5) and z2[1, 0] == pytest.approx(z[0, 0], rel=1e-5)
    assert a2[0, 0] < a[0, 0]  # the integral adds torque against the error
    far = np.array([[math.cos(0.05), math.sin(0.05), 0, 0, 0, 0, 0]], dtype=np.float32)  # 5.7 deg: frozen
    _, zf = pol.predict(far, np.array([[0.1, 0.0, 0.0]]), np.array([False]))
    assert zf[0, 0] == pytest.approx(0.1)
    big = QuaternionPIDController((40, 20, 30), 1.0, 1.0, 0.2, ki=2.0, integral_limit=0.1)
    _, zc = big.predict(obs[:1], np.array([[10.0, 0.0, 0.0]]), np.array([False]))
    assert zc[0, 0] == pytest.approx(0.1 * 1.0 / 2.0)  # clamped: |K_i z| <= 0.1 M_max
    for kw, name in [
        ({"ki": -1.0}, "ki"),
        ({"integral_zone": 0.0}, "integral_zone"),
        ({"integral_limit": 2}, "integral_limit"),
    ]:
        with pytest.raises(ValueError, match=name):
            QuaternionPIDController((40, 20, 30), 1.0, 1.0, 0.2, **kw)
    with pytest.raises(ValueError, match="control_dt"):
        QuaternionPIDController((40, 20, 30), 1.0, 1.0, 0.0)
