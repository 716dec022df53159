"""The nonlinear MPC baseline (CasADi/IPOPT): it solves rest-to-rest slews on the nominal model,
keeps the bounds, is scored on its stated subset, and reports its compute time per step."""

from __future__ import annotations

import numpy as np
import pytest

from agents.evaluate import evaluate, evaluate_all
from agents.policies import default_policies, resolve_policy
from agents.suites import get_suite
from baselines.optimal import INSTALL_HINT, is_available

pytestmark = pytest.mark.skipif(not is_available(), reason=INSTALL_HINT)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path_factory.getbasetemp() / "optimal-cache"))


def test_mpc_solves_slews_close_to_the_optimum():
    res = evaluate("mpc", "slew", episodes=2, optimal=True)
    assert [ep.status.value for ep in res.episodes] == ["success", "success"]
    for ep in res.episodes:
        assert 1.0 < ep.metrics["settle_ratio_opt"] < 1.5  # measured 1.25 and 1.28
        assert ep.metrics["peak_torque_ratio"] <= 1.0 + 1e-6
        assert np.max(np.abs(ep.history.rate_rel)) <= 0.5 + 1e-3  # its rate limit (0.5 max_rate)
        assert ep.metrics["unwinding_index"] < 1.1
    assert res.compute_per_step is not None and 0.0 < res.compute_per_step < 1.0  # s per step


@pytest.mark.slow
def test_mpc_holds_on_a_weak_actuator():
    """Planned for 1 N m, flown at 0.3 N m: the receding horizon still acquires and holds 30 s."""
    suite = get_suite("authority", episodes=3)  # slew 000 at x1.0, x0.5, x0.3
    res = evaluate("mpc", suite, keep_history=False)
    assert [ep.status.value for ep in res.episodes] == ["success"] * 3


def test_mpc_is_scored_on_its_subset_and_only_on_request():
    spec = resolve_policy("mpc")
    slew = get_suite("slew")
    assert [sc.name for sc in slew if spec.is_applicable(sc)] == [f"slew-{i:03d}" for i in range(5)]
    inertia = [sc.name for sc in get_suite("inertia") if spec.is_applicable(sc)]
    assert len(inertia) == 6 and {n[-3:] for n in inertia} == {"000", "001"}  # 2 slews x 3 severities
    assert not any(spec.is_applicable(sc) for sc in get_suite("tumble"))  # rest-to-rest only
    assert "mpc" not in [p.name for p in default_policies()]
    assert "mpc" in [p.name for p in default_policies(on_request=True)]
    board = evaluate_all(["all"], ["tumble"], episodes=1, keep_history=False, progress=False)
    assert "mpc" in board.results["tumble"] and not board.results["tumble"]["mpc"].applicable
    assert "Policy compute time per control step [ms]" in board.markdown()


def test_mpc_on_the_wheel_env_keeps_the_momentum_budget_and_reports_compute_time():
    """A 120 deg slew about body x on ReorientWheels-v0 needs ~9 N m s at the full bound, more than
    a wheel's 8: the MPC built from the wheel env constrains the wheels' momenta over its horizon
    (docs/SPEC.md 8.6), settles with every wheel below 0.9 of its capacity, and the harness reports
    its compute time per step on the wheel env. The rigid-body MPC drives wheel x to its limit."""
    import math

    import gymnasium as gym

    from agents.suites import Scenario, Suite
    from baselines.mpc import MPCController
    from sc_attitude_env.core.quaternion import axis_angle_to_quat

    wheels = "ScAttitude/ReorientWheels-v0"
    target = axis_angle_to_quat(np.array([1.0, 0.0, 0.0]), math.radians(120.0)).tolist()
    start = {"attitude": [1.0, 0, 0, 0], "target": target, "rate": [0.0] * 3}
    sc = Scenario("w-000", wheels, {}, start, 0, 300, rest_to_rest=True)
    suite = Suite("wheels-mpc", 1, "120 deg about x", (sc,), "w-000", canonical=False)
    res = evaluate("mpc", suite)
    ep = res.episodes[0]
    assert ep.status.value == "success", ep
    assert ep.metrics["peak_momentum"] <= 0.9 + 0.01 and ep.metrics["momentum_saturation"] == 0.0
    assert res.compute_per_step is not None and 0.0 < res.compute_per_step < 1.0  # s per step

    class Rigid:
        batched = True

        def __init__(self):
            self.ctrl = MPCController.from_env(gym.make("ScAttitude/Reorient-v0"))
            self.ctrl.use_observation_layout(gym.make(wheels).unwrapped.obs_layout)

        def predict(self, *args, **kw):
            return self.ctrl.predict(*args, **kw)

    rigid = evaluate(Rigid(), suite).episodes[0]
    assert rigid.metrics["peak_momentum"] >= 0.99
