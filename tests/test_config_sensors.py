"""Config fields of the sensors, actuator dynamics, faults and observation history: defaults (all
off), accepted forms, and a clear error naming the field for every bad value."""

from __future__ import annotations

import math

import pytest

from sc_attitude_env.envs.config import AttitudeConfig, FaultKind

NAN, INF = float("nan"), float("inf")


def test_defaults_are_all_off():
    cfg = AttitudeConfig()
    assert cfg.star_tracker_sigma == (0.0, 0.0, 0.0) and cfg.star_tracker_period == 1
    assert cfg.star_tracker_dropout == 0.0 and not cfg.has_star_tracker
    assert (cfg.gyro_arw, cfg.gyro_rrw, cfg.gyro_bias_sigma) == (0.0, 0.0, 0.0) and not cfg.has_gyro
    assert (cfg.actuator_lag, cfg.actuator_delay, cfg.fault_probability) == (0.0, 0, 0.0)
    assert cfg.fault_mode is FaultKind.OFF and cfg.fault_actuator is None
    assert cfg.history_length == 0 and cfg.obs_dim == 7


def test_accepted_forms():
    cfg = AttitudeConfig(star_tracker_sigma=10, fault_time=12.5, fault_mode="stuck", fault_actuator=2)
    assert cfg.star_tracker_sigma == (10.0, 10.0, 10.0) and cfg.has_star_tracker
    assert cfg.star_tracker_sigma_rad[0] == pytest.approx(10.0 / 3600.0 * math.pi / 180.0, rel=1e-15)
    assert cfg.fault_time == (12.5, 12.5) and cfg.fault_mode is FaultKind.STUCK and cfg.fault_actuator == 2
    assert AttitudeConfig(star_tracker_period=5).has_star_tracker  # held updates differ from the truth
    assert AttitudeConfig(gyro_bias_sigma=1e-4).has_gyro
    assert AttitudeConfig(history_length=3).obs_dim == 7 + 3 * 10
    assert AttitudeConfig(frame="orbital", history_length=2).obs_dim == 13 + 2 * 16
    assert isinstance(AttitudeConfig(actuator_delay=3.0).actuator_delay, int)


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("star_tracker_sigma", -1.0, r"star_tracker_sigma must be 3 finite values >= 0 \[arcsec\]"),
        ("star_tracker_sigma", (1.0, NAN, 1.0), "star_tracker_sigma must be"),
        ("star_tracker_sigma", (1.0, 2.0), "star_tracker_sigma must be"),
        ("star_tracker_sigma", "x", "star_tracker_sigma must be"),
        ("star_tracker_period", 0, "star_tracker_period must be an integer in .1, 1000000."),
        ("star_tracker_period", 2.5, "star_tracker_period must be an integer"),
        ("star_tracker_dropout", 1.0, r"star_tracker_dropout must be in \[0, 1\)"),
        ("star_tracker_dropout", -0.1, "star_tracker_dropout must be in"),
        ("gyro_arw", -1e-4, "gyro_arw must be a finite number >= 0"),
        ("gyro_rrw", NAN, "gyro_rrw must be a finite number >= 0"),
        ("gyro_bias_sigma", INF, "gyro_bias_sigma must be a finite number >= 0"),
        ("actuator_lag", -0.2, "actuator_lag must be a finite number >= 0"),
        ("actuator_delay", -1, "actuator_delay must be an integer in .0, 1000."),
        ("actuator_delay", 1.5, "actuator_delay must be an integer in .0, 1000."),
        ("actuator_delay", True, "actuator_delay must be an integer in .0, 1000."),
        ("fault_probability", 1.5, r"fault_probability must be in \[0, 1\]"),
        ("fault_probability", NAN, "fault_probability must be a finite number"),
        ("fault_actuator", -1, "fault_actuator must be an integer >= 0"),
        ("fault_actuator", 3, r"fault_actuator must be an actuator index in \[0, 2\]"),
        ("fault_time", (5.0, 1.0), r"fault_time must be a time >= 0 or \(min, max\)"),
        ("fault_time", -1.0, "fault_time must be"),
        ("fault_mode", "broken", "fault_mode must be one of 'off', 'stuck'"),
        ("fault_stuck_level", 1.5, r"fault_stuck_level must be a finite number in \[-1, 1\]"),
        ("history_length", -2, "history_length must be an integer in .0, 1000."),
    ],
)
def test_bad_values_are_clear_errors(field, value, match):
    with pytest.raises(ValueError, match=match):
        AttitudeConfig(**{field: value})
