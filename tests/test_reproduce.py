"""The papers' experiments through the env, numbers asserted: E1-E3 of Volosov & Shevchenko (2017), one eigenaxis
slew of Petrov, Bodner & Alekseev (1970).

The experiments run once per session (~15 s); the paper's statements are checked against them.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from baselines import reproduce as R
from sc_attitude_env.core.dynamics import MU_EARTH
from sc_attitude_env.core.quaternion import error_angle, krylov_to_quat


@pytest.fixture(scope="module")
def exps():
    return R.run_all()


def test_e1_law12_turns_60_deg_to_minus_identity(exps):
    m = exps["E1"].numbers["law12"]["measured"]
    assert m["initial_theta_deg"] == pytest.approx(300.0, abs=1e-9)
    assert m["angle_travelled_deg"] == pytest.approx(60.0, abs=0.1)
    assert m["path_angle_deg"] == pytest.approx(60.0, abs=0.1)  # no overshoot
    np.testing.assert_allclose(m["final_attitude"], [-1.0, 0.0, 0.0, 0.0], atol=1e-4)
    assert m["final_rate_deg_s"] < 1e-3


def test_e1_law14_unwinds_300_deg_to_identity(exps):
    m = exps["E1"].numbers["law14"]["measured"]
    assert m["angle_travelled_deg"] == pytest.approx(300.0, abs=0.1)
    assert m["path_angle_deg"] == pytest.approx(300.0, abs=0.1)
    np.testing.assert_allclose(m["final_attitude"], [1.0, 0.0, 0.0, 0.0], atol=1e-3)
    assert m["final_rate_deg_s"] < 1e-2
    # both laws end at the same attitude (L and -L)
    assert m["final_error_angle_deg"] < 0.05 and exps["E1"].numbers["law12"]["measured"]["final_error_angle_deg"] < 1e-3


def test_e1_rotation_stays_about_z(exps):
    for key in ("law12", "law14"):
        tr = exps["E1"].traj[key]
        assert np.max(np.abs(tr.q[:, 1:3])) < 1e-9 and np.max(np.abs(tr.w[:, :2])) < 1e-9


def test_e2_converges_to_krylov_target(exps):
    e2 = exps["E2"].numbers
    # Volosov & Shevchenko 2017: (90, 60, 120) deg -> L_S = 1/4 (0, -sqrt 2, 2 sqrt 2, sqrt 6)
    np.testing.assert_allclose(e2["measured"]["target"], e2["paper"]["target"], atol=1e-15)
    m = e2["measured"]
    assert m["initial_error_angle_deg"] == pytest.approx(180.0, abs=1e-9)  # L_S^T L0 = l0S = 0
    # L -> +L_S as in the paper's fig. 3 (the sign choice sign(0) = +1 at the start)
    np.testing.assert_allclose(m["final_attitude"], e2["paper"]["target"], atol=2e-4)
    assert m["final_error_angle_deg"] < 0.01
    assert m["final_rate_deg_s"] < 1e-3
    assert 90.0 < m["time_within_1deg_s"] < 120.0  # overdamped: slow pole ~ 1/19 s^-1 about the 40 kg m^2 axes


def test_e3_converges_to_orbital_frame(exps):
    m = exps["E3"].numbers["measured"]
    np.testing.assert_allclose(m["initial_attitude"], krylov_to_quat(np.radians([90.0, -90.0, 120.0])), atol=1e-15)
    wstar3 = -math.degrees(math.sqrt(MU_EARTH / 7_070_000.0**3))
    assert m["wstar3_deg_s"] == pytest.approx(wstar3, rel=1e-12)
    assert round(m["wstar3_deg_s"], 3) == -0.061  # the paper's value
    q = np.array(m["final_attitude"])
    assert q[0] > 1.0 - 1e-8 and np.max(np.abs(q[1:])) < 1e-4  # l0 -> 1, l1..3 -> 0
    np.testing.assert_allclose(m["final_rate_deg_s"], [0.0, 0.0, wstar3], atol=1e-4)  # w -> (0, 0, w*3)
    assert m["final_error_angle_deg"] < 0.01
    assert 100.0 < m["time_within_1deg_s"] < 250.0  # tau = 40 s: hundreds of seconds, as the paper's figs.


def test_zero_order_hold_matches_in_stage_law(exps):
    """The env holds the torque over 0.05 s; the paper evaluates the law in every RK4 stage."""
    for name, key in (("E1", "law12"), ("E1", "law14"), ("E2", "law12"), ("E3", "orbital")):
        tr, st = exps[name].traj[key], exps[name].traj[key + "_stage"]
        assert np.max(np.abs(tr.q - st.q)) < 3e-3, (name, key)
        assert error_angle(tr.q[-1], st.q[-1]) < math.radians(0.01)


def test_slew_case(exps):
    s = exps["S"].numbers
    assert s["min_time_closed_form_s"] == pytest.approx(s["min_time_exact_s"], rel=1e-9)
    mn, fx = s["min_time"], s["fixed_time"]
    assert mn["success"] and fx["success"]
    assert s["min_time_exact_s"] < mn["planned_time_s"] <= 1.03 * s["min_time_exact_s"]
    assert 0.97 * s["min_time_exact_s"] <= mn["arrival_time_s"] <= 1.03 * s["min_time_exact_s"] + 0.2
    assert mn["error_at_planned_end_deg"] < 0.1 and fx["error_at_planned_end_deg"] < 0.1
    assert mn["max_torque_fraction"] <= 1.0 and mn["max_demand_fraction"] <= 1.0
    assert fx["planned_time_s"] - 0.4 <= fx["arrival_time_s"] <= fx["planned_time_s"] + 0.2
    assert fx["fuel_until_planned_end_Nms"] < 0.7 * mn["fuel_until_planned_end_Nms"]
    assert mn["fuel_until_planned_end_Nms"] == pytest.approx(mn["fuel_schedule_Nms"], rel=0.02)


def test_outputs_and_table(exps, tmp_path):
    files = R.write_outputs(exps, tmp_path, plots=True)
    names = {f.name for f in files}
    assert {
        "reproduce.json",
        "e1_law12_vs_law14.png",
        "e2_quaternion_rates.png",
        "e3_quaternion_rates.png",
        "slew_phase_plane_torque.png",
    } <= names
    data = json.loads((tmp_path / "reproduce.json").read_text())
    assert set(data) >= {"E1", "E2", "E3", "S", "notes"}
    assert data["E1"]["law12"]["paper"]["angle_travelled_deg"] == 60.0
    table = R.format_table(exps)
    for needle in ("law (12) angle travelled", "law (14) angle travelled", "orbital rate w*3", "closed form (29)"):
        assert needle in table


@pytest.mark.slow
def test_cli(tmp_path, capsys):
    assert R.main(["--out", str(tmp_path), "--no-plots"]) == 0
    assert "E3" in capsys.readouterr().out
    assert (tmp_path / "reproduce.json").is_file()
