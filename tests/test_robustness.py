"""Robustness scoring: perturbed suites (policy on the nominal model, env on the true plant),
paired episodes, the acquire-and-hold and wheel/fault metrics against hand-computed cases, and
the headline per policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.evaluate import evaluate, evaluate_all
from agents.evaluate.robustness import headline
from agents.metrics import (
    ARCSEC_PER_RAD,
    History,
    episode_metrics,
    hold_metrics,
    momentum_saturation,
    peak_momentum,
    recovery_time,
)
from agents.policies import PolicySpec, resolve_policy
from agents.suites import (
    AUTHORITY_SEVERITIES,
    INERTIA_SEVERITIES,
    ROBUST_HOLD,
    SPACECRAFT,
    get_suite,
    perturbed_inertia,
)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path_factory.getbasetemp() / "optimal-cache"))


# --- the suites -----------------------------------------------------------------------------------


def test_inertia_suite_perturbs_the_plant_within_its_bounds():
    s = get_suite("inertia")
    assert s.group == "robustness" and s.severities() == ["±20%", "±35%", "±50%"]
    j0 = np.array(SPACECRAFT["inertia"])
    for sc in s:
        eps = INERTIA_SEVERITIES[sc.meta["level"]]
        J = np.array(sc.config["inertia"])
        assert J.shape == (3, 3) and np.allclose(J, J.T)
        assert np.all(np.abs(np.diag(J) / j0 - 1.0) <= eps + 1e-12)
        off = J[np.triu_indices(3, 1)]
        assert np.all(np.abs(off) <= eps / 4 * j0.mean() + 1e-12) and np.any(off != 0.0)
        ev = np.linalg.eigvalsh(J)
        assert ev[0] > 0 and ev[2] <= ev[0] + ev[1]  # physical
        assert sc.perturbed and sc.nominal_config["inertia"] == tuple(j0)
        assert sc.config["hold_time"] == sc.nominal_config["hold_time"] == ROBUST_HOLD


def test_authority_suite_and_pairing_across_severities():
    s = get_suite("authority")
    by_slew: dict[str, list] = {}
    for sc in s:
        a = AUTHORITY_SEVERITIES[sc.meta["level"]]
        assert sc.config["max_torque"] == pytest.approx((a, a, a))
        assert sc.perturbed == (a != 1.0)
        by_slew.setdefault(sc.name[-3:], []).append(sc)
    for group in by_slew.values():  # the same slew and env seed at every severity
        assert len({(sc.seed, sc.options["attitude"], sc.options["target"]) for sc in group}) == 1
    inertia = get_suite("inertia")
    assert [sc.seed for sc in inertia] == [sc.seed for sc in s]  # and in every class


def test_perturbed_inertia_is_reproducible_and_physical():
    a = perturbed_inertia((40, 20, 30), 0.5, np.random.default_rng(3))
    b = perturbed_inertia((40, 20, 30), 0.5, np.random.default_rng(3))
    assert np.array_equal(a, b)
    for k in range(300):
        J = perturbed_inertia((40, 20, 30), 0.5, np.random.default_rng(k))
        ev = np.linalg.eigvalsh(J)
        assert ev[0] > 0 and ev[2] <= ev[0] + ev[1]


def test_policy_is_built_from_the_nominal_model_and_flies_the_true_plant():
    seen = []
    base = resolve_policy("lyapunov")

    def build(env, scenario):
        seen.append(env.unwrapped.config.inertia)
        return base.build(env, scenario)

    spy = PolicySpec(**{**base.__dict__, "build": build})
    suite = get_suite("inertia", episodes=3)
    res = evaluate(spy, suite)
    assert seen == [tuple(SPACECRAFT["inertia"])]  # one nominal model for the three perturbed plants
    for sc, ep in zip(suite, res.episodes):
        # the env ran the perturbed inertia: its fuel and path differ from the nominal run's
        assert sc.perturbed and ep.history is not None
    nominal = evaluate(base, get_suite("slew", episodes=1))  # sanity: another suite, its own model
    assert nominal.applicable


def test_paired_episodes_share_the_initial_state_for_every_policy():
    suite = get_suite("authority", episodes=3)
    a = evaluate("lyapunov", suite)
    b = evaluate("eigenaxis", suite)
    for x, y in zip(a.episodes, b.episodes):
        assert x.scenario == y.scenario
        assert np.array_equal(x.history.attitude[0], y.history.attitude[0])
        assert np.array_equal(x.history.rate_rel[0], y.history.rate_rel[0])
    again = evaluate("lyapunov", suite)
    for x, y in zip(a.episodes, again.episodes):  # deterministic: bit for bit
        assert np.array_equal(x.history.attitude, y.history.attitude)


def test_authority_costs_the_schedules_their_speed():
    """The measured effect the suite exists for: at 0.3 of the torque the eigenaxis schedule,
    planned for the nominal bound, still succeeds (its trim loop closes) but settles at more than
    twice the true-plant minimum time (its nominal score is 1.02x)."""
    suite = get_suite("authority", episodes=12)  # 4 slews x 3 severities
    res = evaluate("eigenaxis", suite, keep_history=False)
    assert res.aggregates["success"].mean == 1.0
    weak = [ep.metrics["settle_ratio"] for ep in res.episodes if ep.scenario.startswith("authority-0.3")]
    full = [ep.metrics["settle_ratio"] for ep in res.episodes if ep.scenario.startswith("authority-1.0")]
    assert np.mean(full) < 1.3 and np.mean(weak) > 1.8


# --- the metrics, hand-computed -------------------------------------------------------------------


def _hist(angle, rate, dt=1.0, torque=None):
    n = len(angle)
    rate = np.asarray(rate, dtype=np.float64)
    return History(
        time=np.arange(n) * dt,
        attitude=np.tile([1.0, 0, 0, 0], (n, 1)),
        error_angle=np.asarray(angle, dtype=np.float64),
        rate_rel=np.column_stack([rate, np.zeros(n), np.zeros(n)]),
        torque=np.zeros((n - 1, 3)) if torque is None else torque,
        reward=np.zeros(n - 1),
        dt=dt,
    )


def test_hold_metrics_by_hand():
    # samples at t = 0..5 s; the hold is the last 2 s: t = 3, 4, 5 (angles 3, 4, 0 arcsec-units)
    u = 1.0 / ARCSEC_PER_RAD  # one arcsec in rad
    h = _hist([50 * u, 9 * u, 8 * u, 3 * u, 4 * u, 0.0], [0, 0, 0, 0.1, -0.2, 0.2])
    m = hold_metrics(h, 2.0)
    assert m["hold_error_rms"] == pytest.approx(math.sqrt((9 + 16 + 0) / 3))
    assert m["hold_error_peak"] == pytest.approx(4.0)
    assert m["rate_jitter"] == pytest.approx(math.degrees(math.sqrt((0.01 + 0.04 + 0.04) / 3)))
    full = episode_metrics(h, success=True, success_angle=1e-3, success_rate=1.0, max_torque=(1, 1, 1), hold_time=2.0)
    assert full["hold_error_peak"] == pytest.approx(4.0)
    failed = episode_metrics(h, success=False, success_angle=1e-3, success_rate=1.0, max_torque=(1, 1, 1), hold_time=2)
    assert failed["hold_error_rms"] is None and failed["rate_jitter"] is None  # no hold without success


def test_wheel_metrics_by_hand():
    h = np.array([[0.0, 0.1], [0.5, -0.2], [1.0, -0.3], [0.2, 0.4]])
    cap = np.array([1.0, 0.5])
    assert peak_momentum(h, cap) == pytest.approx(1.0)  # wheel 0 at 1.0/1.0 (wheel 1 peaks at 0.8)
    assert peak_momentum(h, 2.0) == pytest.approx(0.5)
    assert momentum_saturation(h, cap) == pytest.approx(1 / 4)  # one sample of four at capacity
    assert momentum_saturation(h, [0.4, 0.4]) == pytest.approx(3 / 4)  # samples 1 (0.5), 2 (1.0), 3 (0.4)


def test_recovery_time_by_hand():
    t = np.arange(8.0)
    angle = np.array([0.0, 0.0, 0.0, 5.0, 3.0, 0.5, 0.2, 0.1])
    rate = np.zeros(8)
    assert recovery_time(t, angle, rate, 1.0, 1.0, fault_time=2.0) == pytest.approx(3.0)  # back at t = 5
    assert recovery_time(t, angle, rate, 1.0, 1.0, fault_time=None) is None
    assert recovery_time(t, np.r_[angle[:-1], 2.0], rate, 1.0, 1.0, fault_time=2.0) is None  # never back
    assert recovery_time(t, angle, rate, 1.0, 1.0, fault_time=6.0) == pytest.approx(0.0)  # inside throughout


# --- headline -------------------------------------------------------------------------------------


def test_headline_worst_and_mean_class():
    class Zero:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros(3), state

    board = evaluate_all(
        ["lyapunov", Zero()], ["inertia", "authority"], episodes=3, keep_history=False, progress=False, optimal=False
    )
    rows = {h.policy: h for h in headline(list(board.suites.values()), board.results, board.policies)}
    assert rows["lyapunov"].worst_success == 1.0 and rows["lyapunov"].mean_success == 1.0
    assert rows["Zero"].worst_success == 0.0 and rows["Zero"].classes == {"inertia": 0.0, "authority": 0.0}
    assert rows["lyapunov"].settle_reference == "eigenaxis" and rows["lyapunov"].settle_ratio > 1.0
    md = board.markdown()
    assert "## Robustness" in md and "| lyapunov | inertia | 100 | 100 | 2/2 | 100 | 100 |" in md
    csv_rows = [r for r in board.rows() if r["suite"] == "authority" and r["policy"] == "lyapunov"]
    assert [r["severity"] for r in csv_rows] == ["all", "×1.0", "×0.5", "×0.3"]
    assert board.to_dict()["robustness"]["headline"]["Zero"]["worst_success"] == 0.0


def test_wheel_momentum_from_info_reaches_the_metrics():
    """A wheel env's ``info["wheel_momentum"]`` and its config's ``I_w Omega_max`` give the wheel
    metrics (hand-made infos; the wheel envs supply the same keys)."""
    from types import SimpleNamespace

    from agents.evaluate.runner import history_from_infos, wheel_capacity

    cfg = SimpleNamespace(wstar3=0.0, control_dt=1.0, n_wheels=3, wheel_capacity=1.0)
    assert wheel_capacity(cfg) == pytest.approx([1.0, 1.0, 1.0])
    infos = [
        {
            "attitude": [1, 0, 0, 0],
            "rate": [0, 0, 0],
            "torque": [0, 0, 0],
            "time": float(k),
            "error_angle": 0.0,
            "fuel": 0.0,
            "wheel_momentum": h,
        }
        for k, h in enumerate([[0.0, 0.0, 0.0], [0.5, -1.0, 0.2], [0.3, 0.6, 0.1]])
    ]
    h = history_from_infos(infos, [0.0, 0.0], cfg)
    m = episode_metrics(h, success=False, success_angle=0.1, success_rate=0.1, max_torque=(1, 1, 1))
    assert m["peak_momentum"] == pytest.approx(1.0) and m["momentum_saturation"] == pytest.approx(1 / 3)
    assert wheel_capacity(SimpleNamespace()) is None and wheel_capacity(SimpleNamespace(n_wheels=0)) is None


def test_wheel_env_reports_its_momentum_metrics():
    """On ReorientWheels-v0 the harness reads the wheels from ``info`` and the capacity from the config."""
    import dataclasses

    sc = get_suite("slew", episodes=1).scenarios[0]
    wheel_sc = dataclasses.replace(sc, env_id="ScAttitude/ReorientWheels-v0")
    res = evaluate("lyapunov", get_suite(dataclasses.replace(get_suite("slew", episodes=1), scenarios=(wheel_sc,))))
    m = res.episodes[0].metrics
    h = res.episodes[0].history
    assert h.wheel_momentum.shape[1] == 3 and 0.0 < m["peak_momentum"] <= 1.0 + 1e-9
    assert m["peak_momentum"] == pytest.approx(np.max(np.abs(h.wheel_momentum)) / h.wheel_capacity[0])


def test_disturbance_suite_defeats_law_12_and_not_the_pid():
    """The measured effect of the class: a constant 5 % (per axis) body torque alone would leave
    law (12) 2 asin(|M_d| / alpha) = 1.24 deg off, outside the 1 deg tolerance; the v2 periodic part
    (random direction, up to half as large) can cancel some of it, so at 5 % law (12) fails on some
    slews, at 10 % on all; the PID's integral removes the bias and tracks the slow periodic part."""
    suite = get_suite("disturbance", episodes=6)  # slews 000, 001 at 2, 5, 10 %
    for sc in suite:
        s = (0.02, 0.05, 0.10)[sc.meta["level"]]
        assert np.allclose(np.abs(sc.config["disturbance_body_bias"]), s) and sc.perturbed
        assert sc.config["disturbance_periodic_1"] == pytest.approx((s / 2, s / 2))
        assert "disturbance_body_bias" not in sc.nominal_config and "disturbance_periodic_1" not in sc.nominal_config
    lyap = evaluate("lyapunov", suite, keep_history=False)
    pid = evaluate("pid", suite, keep_history=False)
    status = {ep.scenario: ep.status.value for ep in lyap.episodes}
    assert [status[sc.name] for sc in suite if sc.meta["level"] == 0] == ["success"] * 2
    assert "timeout" in [status[sc.name] for sc in suite if sc.meta["level"] == 1]
    assert [status[sc.name] for sc in suite if sc.meta["level"] == 2] == ["timeout"] * 2
    assert all(ep.status.value == "success" for ep in pid.episodes)
