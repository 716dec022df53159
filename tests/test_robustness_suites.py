"""The robustness suites built on the env's actuator, sensor, wheel and fault features (``lag``,
``delay``, ``noise``, ``wheels``, ``fault``, ``robust``, and the periodic part of ``disturbance``):
what each scenario configures, paired noise across policies, and the fault-recovery metric wired to
``info["fault"]`` against hand-computed cases."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.evaluate.runner import fault_time, history_from_infos
from agents.metrics import episode_metrics, recovery_time
from agents.suites import (
    DELAY_SEVERITIES,
    EFFECTS_OFF,
    FAULT_STUCK_LEVEL,
    FAULT_WINDOW,
    LAG_SEVERITIES,
    MEMS_SENSORS,
    NOISE_SEVERITIES,
    REORIENT_WHEELS,
    ROBUST,
    ROBUST_DEFAULTS,
    ROBUST_SEVERITIES,
    SPACECRAFT,
    WHEEL_CAPACITY,
    WHEELS_BINDING,
    WHEELS_SEVERITIES,
    get_suite,
    slew_time_estimate,
    wheel_need,
)
from sc_attitude_env.core.quaternion import axis_angle_to_quat, quat_mul
from sc_attitude_env.envs.attitude import ROBUST_CONFIG

NEW = ("lag", "delay", "noise", "wheels", "fault", "robust")


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path_factory.getbasetemp() / "optimal-cache"))


@pytest.mark.parametrize("name", NEW + ("disturbance",))
def test_every_severity_pairs_the_same_env_seed(name):
    s = get_suite(name)
    assert s.group == "robustness" and len(s.severities()) == 3 and len(s) == 30
    by_slew: dict[str, set] = {}
    for sc in s:
        by_slew.setdefault(sc.name[-3:], set()).add((sc.seed, sc.options["attitude"], sc.options["target"]))
    assert all(len(v) == 1 for v in by_slew.values())  # one slew and env seed per index
    assert [sc.seed for sc in s] == [sc.seed for sc in get_suite("inertia")]  # the same seeds in every class


def test_lag_delay_noise_configure_only_their_effect():
    for name, field, values in (
        ("lag", "actuator_lag", LAG_SEVERITIES),
        ("delay", "actuator_delay", DELAY_SEVERITIES),
        ("noise", "gyro_arw", tuple(m * MEMS_SENSORS["gyro_arw"] for m in NOISE_SEVERITIES)),
    ):
        for sc in get_suite(name):
            assert sc.env_id == "ScAttitude/Reorient-v0" and sc.perturbed
            assert sc.config[field] == pytest.approx(values[sc.meta["level"]])
            assert field not in sc.nominal_config
            extra = set(sc.config) - set(sc.nominal_config)
            assert extra <= {field, "star_tracker_sigma", "gyro_rrw", "gyro_bias_sigma"}
            assert not sc.eigenaxis_reference == (name != "noise")  # noise keeps the rigid-body optimum
    sc = get_suite("noise").scenarios[2]  # 50x
    assert sc.config["star_tracker_sigma"] == (500.0, 500.0, 2500.0) and sc.config["gyro_bias_sigma"] == 5e-3


def test_suite_numbers_agree_with_robust_v0():
    """The suites state the Robust-v0 numbers themselves (a change of the env's defaults must not
    change a suite silently): they must still agree."""
    for k in ("star_tracker_sigma", "gyro_arw", "gyro_rrw", "gyro_bias_sigma"):
        assert MEMS_SENSORS[k] == getattr(ROBUST_CONFIG, k)
    for k, v in ROBUST_DEFAULTS.items():
        got = getattr(ROBUST_CONFIG, k)
        assert (got.value if hasattr(got, "value") else got) == pytest.approx(v), k
    assert set(EFFECTS_OFF) <= set(ROBUST_DEFAULTS)


def test_wheel_need_by_hand():
    # 180 deg about body x at 1 N m: phi'' = 1/40, peak rate sqrt(pi/40), wheel x stores 40 sqrt(pi/40)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    t = axis_angle_to_quat(np.array([1.0, 0.0, 0.0]), math.pi)
    assert wheel_need(q, t) == pytest.approx(40.0 * math.sqrt(math.pi / 40.0))  # 11.21 N m s
    assert slew_time_estimate(q, t) == pytest.approx(2.0 * math.sqrt(math.pi * 40.0))
    # 90 deg about y: 20 sqrt((pi/2)/20) = 5.6 N m s, fits an 8 N m s wheel
    t = axis_angle_to_quat(np.array([0.0, 1.0, 0.0]), math.pi / 2)
    assert wheel_need(q, t) == pytest.approx(20.0 * math.sqrt(math.pi / 40.0)) and wheel_need(q, t) < WHEEL_CAPACITY


def test_wheels_suite_binds_the_capacity():
    s = get_suite("wheels")
    for sc in s:
        assert sc.env_id == REORIENT_WHEELS and sc.config["wheels"] == "orthogonal"
        assert wheel_need(sc.options["attitude"], sc.options["target"]) >= WHEELS_BINDING * WHEEL_CAPACITY
        f = WHEELS_SEVERITIES[sc.meta["level"]]
        h0 = np.array(sc.config.get("wheel_initial_momentum", (0.0, 0.0, 0.0)))
        assert np.count_nonzero(h0) == (f > 0) and np.max(np.abs(h0)) == pytest.approx(f * WHEEL_CAPACITY)
        assert np.linalg.norm(h0) <= WHEEL_CAPACITY  # the total momentum fits every attitude at rest
        assert (sc.nominal_config is None) == (f == 0.0)
    env = s.scenarios[2].make_env()
    _, info = env.reset(seed=s.scenarios[2].seed, options=s.scenarios[2].reset_options())
    assert np.max(np.abs(info["wheel_momentum"])) == pytest.approx(0.9 * WHEEL_CAPACITY)
    assert env.unwrapped.config.wheel_capacity == WHEEL_CAPACITY


def test_fault_suite_fails_a_wheel_mid_slew():
    s = get_suite("fault")
    for sc in s:
        mode = ("off", "stuck", "underactuated")[sc.meta["level"]]
        cfg = sc.config
        assert sc.env_id == REORIENT_WHEELS and cfg["fault_probability"] == 1.0
        assert cfg["wheels"] == ("orthogonal" if mode == "underactuated" else "pyramid")
        assert sc.nominal_config["wheels"] == cfg["wheels"] and "fault_probability" not in sc.nominal_config
        assert cfg["fault_mode"] == ("stuck" if mode == "stuck" else "off")
        assert mode != "stuck" or cfg["fault_stuck_level"] == FAULT_STUCK_LEVEL
        assert 0 <= cfg["fault_actuator"] < (3 if mode == "underactuated" else 4)
        t_est = slew_time_estimate(sc.options["attitude"], sc.options["target"])
        t_f = cfg["fault_time"]
        assert FAULT_WINDOW[0] * t_est - 1e-9 <= t_f <= FAULT_WINDOW[1] * t_est + SPACECRAFT["control_dt"]
        assert t_f / SPACECRAFT["control_dt"] == pytest.approx(round(t_f / SPACECRAFT["control_dt"]))
        assert sc.meta["underactuated"] == (mode == "underactuated")
    sc = s.scenarios[0]
    env = sc.make_env()
    _, info = env.reset(seed=sc.seed, options=sc.reset_options())
    assert fault_time(info) == pytest.approx(sc.config["fault_time"])
    assert int(info["fault"][0]) == sc.config["fault_actuator"]


def test_robust_suite_scales_the_robust_v0_ranges():
    s = get_suite("robust")
    for sc in s:
        k = ROBUST_SEVERITIES[sc.meta["level"]]
        cfg = sc.config
        assert sc.env_id == ROBUST and cfg["wheels"] == "pyramid"
        assert cfg["actuator_lag"] == pytest.approx(k * 0.2)
        assert cfg["disturbance_body"] == pytest.approx((0.0, k * 0.02))
        assert cfg["torque_authority_min"] == pytest.approx(1.0 - k * 0.3)
        assert cfg["fault_probability"] == pytest.approx(k * 0.1)
        assert all(sc.nominal_config[f] == pytest.approx(v) for f, v in EFFECTS_OFF.items())
    one = s.scenarios[1]  # x1: Robust-v0's own effects on the suites' task
    env = one.make_env()
    cfg = env.unwrapped.config
    for f in ROBUST_DEFAULTS:  # equal up to the suites' 12-decimal rounding
        got, want = getattr(cfg, f), getattr(ROBUST_CONFIG, f)
        assert got == want if f == "fault_mode" else got == pytest.approx(want, abs=1e-12), f
    nominal = one.make_nominal_env().unwrapped.config
    assert not (nominal.has_star_tracker or nominal.has_gyro or nominal.has_disturbance or nominal.has_uncertainty)
    assert nominal.fault_probability == 0.0 and nominal.actuator_lag == 0.0 and nominal.obs_dim == cfg.obs_dim


def test_disturbance_v2_adds_the_orbit_periodic_terms():
    sc = get_suite("disturbance").scenarios[2]  # 10 %
    assert sc.config["disturbance_periodic_1"] == (0.05, 0.05) and sc.config["disturbance_periodic_2"] == (0.05, 0.05)
    env = sc.make_env()
    _, info = env.reset(seed=sc.seed, options=sc.reset_options())
    ep = info["episode_params"]
    assert np.linalg.norm(ep["disturbance_periodic_1"]) == pytest.approx(0.05)  # |c_1|, random direction
    assert np.allclose(ep["disturbance_body"], 0.0)  # the bias is the fixed disturbance_body_bias


# --- paired noise ------------------------------------------------------------------------------------


class _Recorder:
    """Wraps a policy and keeps every observation it is given (one env at a time)."""

    def __init__(self, inner):
        self.inner, self.obs = inner, []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.obs.append(np.array(obs, dtype=np.float64))
        return self.inner.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


def _noise(rec: _Recorder, hist, target, max_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Star-tracker rotation angle vector and gyro error per step, from the policy's observations and
    the true history: ``d_meas = conj(L_S) L dq(eta)`` so ``dq = conj(d_true) d_meas``."""
    obs = np.array(rec.obs)
    n = len(obs)
    ts = np.asarray(target, dtype=np.float64)
    ct = np.array([ts[0], -ts[1], -ts[2], -ts[3]])
    eta, gyro = [], []
    for k in range(n):
        d_true = quat_mul(ct, hist.attitude[k])
        d_meas = obs[k, :4] / np.linalg.norm(obs[k, :4])
        dq = quat_mul(np.array([d_true[0], -d_true[1], -d_true[2], -d_true[3]]), d_meas)
        dq = dq if dq[0] >= 0 else -dq
        eta.append(2.0 * dq[1:])
        gyro.append(obs[k, 4:7] * max_rate - hist.rate_rel[k])
    return np.array(eta), np.array(gyro)


def test_two_policies_see_the_same_noise_sequence():
    """Paired noise: on the same scenario the sensor errors (star tracker and gyro) are the same
    sequence for every policy, although the trajectories differ (float32 observations: 1e-6)."""
    from agents.policies import resolve_policy

    suite = get_suite("noise", episodes=2)  # slew 000 at MEMS x1 and x10
    sc = suite.scenarios[1]
    one = dataclasses.replace(suite, scenarios=(sc,), canonical=False)
    runs = []
    for name in ("lyapunov", "pid"):
        spec = resolve_policy(name)
        rec = _Recorder(spec.build(sc.make_nominal_env(), sc))
        res = evaluate(rec, one, name=name)
        runs.append((rec, res.episodes[0].history))
    (ra, ha), (rb, hb) = runs
    assert not np.allclose(ha.attitude[-1], hb.attitude[-1]) or ha.steps != hb.steps  # different flights
    n = min(len(ra.obs), len(rb.obs))
    ea, ga = _noise(ra, ha, sc.options["target"], SPACECRAFT["max_rate"])
    eb, gb = _noise(rb, hb, sc.options["target"], SPACECRAFT["max_rate"])
    sigma = np.array(sc.config["star_tracker_sigma"]) * math.pi / 648_000.0
    assert np.std(ea[:n], axis=0) == pytest.approx(sigma, rel=0.35)  # it is the configured noise
    assert np.allclose(ea[:n], eb[:n], atol=1e-6) and np.allclose(ga[:n], gb[:n], atol=1e-6)
    assert np.max(np.abs(ga[:n])) > 1e-4  # and there is gyro noise to compare


# --- the fault-recovery metric from info["fault"] -----------------------------------------------------


def _infos(angles, fault):
    return [
        {
            "attitude": [1.0, 0.0, 0.0, 0.0],
            "rate": [0.0, 0.0, 0.0],
            "torque": [0.0, 0.0, 0.0],
            "time": float(k),
            "error_angle": a,
            "fuel": 0.0,
            **({} if fault is None else {"fault": np.array(fault)}),
        }
        for k, a in enumerate(angles)
    ]


def test_recovery_time_reads_info_fault_by_hand():
    from types import SimpleNamespace

    cfg = SimpleNamespace(wstar3=0.0, control_dt=1.0, n_wheels=0)
    angles = [0.5, 0.2, 0.1, 3.0, 2.0, 0.4, 0.3, 0.2]  # fault at t = 2, out at 3-4, back in from t = 5
    hist = history_from_infos(_infos(angles, [1.0, 2.0]), [0.0] * 7, cfg)
    assert hist.fault_time == 2.0
    m = episode_metrics(hist, success=True, success_angle=1.0, success_rate=1.0, max_torque=(1, 1, 1))
    assert m["recovery_time"] == pytest.approx(3.0)  # 5 - 2
    assert recovery_time(hist.time, hist.error_angle, hist.rate_norm, 1.0, 1.0, 2.0) == pytest.approx(3.0)
    for fault in (None, [-1.0, math.inf]):  # no fault: no recovery time
        h = history_from_infos(_infos(angles, fault), [0.0] * 7, cfg)
        assert h.fault_time is None
        assert (
            episode_metrics(h, success=True, success_angle=1.0, success_rate=1.0, max_torque=(1, 1, 1))["recovery_time"]
            is None
        )


def test_fault_episode_reports_its_recovery_time():
    """On the fault suite the harness takes the onset from the env and measures the recovery: the
    time from the onset to entering the tolerance for good, recomputed here from the history."""
    suite = get_suite("fault", episodes=1)  # slew 000, pyramid, one wheel off
    res = evaluate("pid", suite)
    ep = res.episodes[0]
    h = ep.history
    sc = suite.scenarios[0]
    assert h.fault_time == pytest.approx(sc.config["fault_time"])
    assert h.wheel_momentum.shape[1] == 4 and ep.metrics["peak_momentum"] is not None
    if ep.status.value == "success":
        cfg = sc.true_config()
        inside = (h.error_angle <= cfg.success_angle) & (h.rate_norm <= cfg.success_rate)
        last_out = np.flatnonzero(~inside)[-1]
        assert ep.metrics["recovery_time"] == pytest.approx(h.time[last_out + 1] - h.fault_time)
    else:
        assert ep.metrics["recovery_time"] is None
