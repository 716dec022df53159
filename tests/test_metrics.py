"""Metrics on hand-made trajectories with known answers, and the aggregate intervals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.metrics import (
    ARCSEC_PER_RAD,
    History,
    aggregate,
    episode_metrics,
    fuel,
    mean_interval,
    path_angle,
    peak_torque,
    saturation_fraction,
    settle_time,
    unwinding_index,
    wilson_interval,
)
from sc_attitude_env.core.quaternion import axis_angle_to_quat, quat_mul

DEG = math.pi / 180.0


# --- settle time ---------------------------------------------------------------------------------


def test_settle_time_last_entry_into_tolerance():
    t = np.arange(11.0)
    angle = np.array([5, 4, 3, 0.5, 2, 0.5, 0.4, 0.3, 0.2, 0.1, 0.1]) * DEG
    # inside at t=3, leaves at t=4, inside for good from t=5
    assert settle_time(t, angle, None, 1.0 * DEG) == 5.0


def test_settle_time_rate_condition_delays_it():
    t = np.arange(11.0)
    angle = np.full(11, 0.1 * DEG)
    rate = np.array([1, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0]) * DEG  # rate spike at t=7
    assert settle_time(t, angle, rate, 1.0 * DEG, 0.5 * DEG) == 8.0
    assert settle_time(t, angle, rate, 1.0 * DEG) == 0.0  # angle only: inside from the start


def test_settle_time_none_when_the_end_is_outside():
    t = np.arange(5.0)
    assert settle_time(t, np.array([0.1, 0.1, 0.1, 0.1, 2.0]) * DEG, None, 1.0 * DEG) is None
    assert settle_time(t, np.full(5, 3.0 * DEG), None, 1.0 * DEG) is None


def test_settle_time_tolerance_is_inclusive():
    assert settle_time([0.0, 1.0, 2.0], [2.0, 1.0, 1.0], None, 1.0) == 1.0


# --- path angle / unwinding ----------------------------------------------------------------------


def _rotation_about(axis, angles):
    return axis_angle_to_quat(np.broadcast_to(np.asarray(axis, float), (len(angles), 3)), np.asarray(angles))


def test_path_angle_of_a_300_deg_turn_and_its_unwinding_index():
    # Volosov & Shevchenko 2017, E1 with law (14): 300 deg about z to reach +L_S; the shortest rotation is 60 deg.
    angles = np.linspace(0.0, 300.0 * DEG, 301)
    q = _rotation_about([0, 0, 1], angles)
    assert path_angle(q) == pytest.approx(300.0 * DEG, rel=1e-12)
    assert unwinding_index(q, 60.0 * DEG) == pytest.approx(5.0, rel=1e-12)


def test_path_angle_ignores_quaternion_sign_and_start_attitude():
    rng = np.random.default_rng(3)
    start = rng.standard_normal(4)
    start /= np.linalg.norm(start)
    angles = np.linspace(0.0, 90.0 * DEG, 46)
    q = quat_mul(start, _rotation_about([1, 2, -1], angles))  # body-axis rotation from `start`
    flips = np.where(rng.random(len(q)) < 0.5, -1.0, 1.0)[:, None]
    assert path_angle(q * flips) == pytest.approx(90.0 * DEG, rel=1e-10)
    assert unwinding_index(q, 90.0 * DEG) == pytest.approx(1.0, rel=1e-10)


def test_path_angle_back_and_forth_counts_both_ways():
    angles = np.concatenate([np.linspace(0, 40 * DEG, 41), np.linspace(39 * DEG, 10 * DEG, 30)])
    q = _rotation_about([0, 1, 0], angles)
    assert path_angle(q) == pytest.approx(70.0 * DEG, rel=1e-12)


def test_unwinding_index_undefined_for_no_initial_error():
    q = _rotation_about([1, 0, 0], np.zeros(3))
    assert unwinding_index(q, 0.0) is None
    assert path_angle(q[:1]) == 0.0


# --- torque metrics ------------------------------------------------------------------------------


def test_fuel_of_constant_torque():
    torque = np.tile([0.5, -1.0, 0.25], (10, 1))
    assert fuel(torque, 0.2) == pytest.approx(1.75 * 10 * 0.2)  # Petrov, Bodner & Alekseev 1970, eq. (13)
    assert fuel(np.zeros((0, 3)), 0.2) == 0.0


def test_saturation_fraction_and_peak_torque_per_axis_bounds():
    torque = np.array([[1.0, 0.0, 0.0], [0.9991, 0.0, 0.0], [0.5, 0.5, 0.5], [0.0, -1.0, 0.0]])
    assert saturation_fraction(torque, [1.0, 1.0, 1.0]) == pytest.approx(0.75)
    assert saturation_fraction(torque, [2.0, 1.0, 1.0]) == pytest.approx(0.25)  # only the y step
    assert peak_torque(torque) == 1.0
    assert peak_torque(torque, [2.0, 1.0, 1.0]) == 1.0
    assert peak_torque(torque, [2.0, 4.0, 1.0]) == 0.5


def _history(angle_deg, rate_deg, torque, dt=1.0):
    n = len(angle_deg)
    q = _rotation_about([0, 0, 1], np.radians(angle_deg))
    return History(
        time=np.arange(n) * dt,
        attitude=q,
        error_angle=np.radians(angle_deg),
        rate_rel=np.column_stack([np.zeros(n), np.zeros(n), np.radians(rate_deg)]),
        torque=np.asarray(torque, float),
        reward=-np.ones(n - 1),
        dt=dt,
    )


def test_episode_metrics_of_a_hand_made_slew():
    # 10 deg -> 0 along z at 2 deg/s, then 3 samples at rest inside tolerance
    angle = [10, 8, 6, 4, 2, 0.5, 0.5, 0.5]
    rate = [0, 2, 2, 2, 2, 0.2, 0.0, 0.0]
    torque = [[0, 0, 1.0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -1.0], [0, 0, -0.2], [0, 0, 0]]
    h = _history(angle, rate, torque)
    m = episode_metrics(
        h, success=True, success_angle=DEG, success_rate=0.5 * DEG, max_torque=[1, 1, 1], min_time=2.5, optimal_time=2.0
    )
    assert m["success"] == 1.0
    assert m["settle_time"] == 5.0
    assert m["settle_ratio"] == pytest.approx(2.0)
    assert m["settle_ratio_opt"] == pytest.approx(2.5)
    assert m["final_error"] == pytest.approx(0.5 * DEG * ARCSEC_PER_RAD) and m["final_error"] == pytest.approx(1800.0)
    assert m["final_rate"] == pytest.approx(0.0)
    assert m["unwinding_index"] == pytest.approx(9.5 / 10.0)  # the path is the angle history
    assert m["fuel"] == pytest.approx(2.2)
    assert m["peak_torque"] == 1.0 and m["peak_torque_ratio"] == 1.0
    assert m["saturation"] == pytest.approx(2 / 7)
    assert m["episode_return"] == -7.0
    assert m["duration"] == 7.0
    # the same trajectory scored as a failure has no settle time
    m = episode_metrics(h, success=False, success_angle=DEG, success_rate=0.5 * DEG, max_torque=[1, 1, 1])
    assert m["settle_time"] is None and m["settle_ratio"] is None and m["success"] == 0.0
    assert m["settle_ratio_opt"] is None
    # no reference time (or a zero one): no ratio
    m = episode_metrics(h, success=True, success_angle=DEG, success_rate=0.5 * DEG, max_torque=[1, 1, 1], min_time=0.0)
    assert m["settle_time"] == 5.0 and m["settle_ratio"] is None and m["settle_ratio_opt"] is None


# --- aggregates ----------------------------------------------------------------------------------


def test_wilson_interval_known_values():
    p, lo, hi = wilson_interval(0, 10)
    assert (p, lo) == (0.0, 0.0) and hi == pytest.approx(1.959964**2 / (10 + 1.959964**2), rel=1e-6)
    p, lo, hi = wilson_interval(10, 10)
    assert p == 1.0 and hi == 1.0 and lo == pytest.approx(10 / (10 + 1.959964**2), rel=1e-6)
    p, lo, hi = wilson_interval(5, 10)
    assert p == 0.5 and lo == pytest.approx(0.236593, abs=1e-5) and hi == pytest.approx(0.763407, abs=1e-5)
    assert wilson_interval(0, 0) == (None, None, None)


def test_mean_interval_student_t():
    m, lo, hi = mean_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    half = 2.776445 * math.sqrt(2.5) / math.sqrt(5)
    assert m == 3.0 and lo == pytest.approx(3.0 - half, rel=1e-6) and hi == pytest.approx(3.0 + half, rel=1e-6)
    assert mean_interval([7.0]) == (7.0, 7.0, 7.0)
    assert mean_interval([None, float("nan")]) == (None, None, None)


def test_aggregate_counts_errors_as_failures_and_skips_undefined_values():
    rows = [
        {"success": 1.0, "settle_time": 10.0, "fuel": 2.0},
        {"success": 1.0, "settle_time": 20.0, "fuel": 4.0},
        {"success": 0.0, "settle_time": None, "fuel": 6.0},
        {"success": 0.0},  # an episode that failed with an error: no other metric
    ]
    agg = aggregate(rows, keys=("success", "settle_time", "fuel"))
    assert agg["success"].mean == 0.5 and agg["success"].n == 4
    assert agg["settle_time"].mean == 15.0 and agg["settle_time"].n == 2 and agg["settle_time"].total == 4
    assert agg["fuel"].mean == 4.0 and agg["fuel"].n == 3
