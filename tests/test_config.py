"""AttitudeConfig: validation (every bad value raises a ValueError naming the field), derived
quantities, overrides through make_config / replace / gym.make."""

from __future__ import annotations

import dataclasses
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import sc_attitude_env
from sc_attitude_env.core.dynamics import MU_EARTH
from sc_attitude_env.envs.config import (
    AttitudeConfig,
    Frame,
    ObsMode,
    UnknownOptionError,
    make_config,
    validate_inertia,
)

NAN, INF = float("nan"), float("inf")
DT_RANGE = r"control_dt must be a finite number > 0 \[s\] with a finite reciprocal \(>= 5.56e-309\)"


def test_defaults():
    cfg = AttitudeConfig()
    assert cfg.frame is Frame.INERTIAL and cfg.obs_mode is ObsMode.INVARIANT
    assert cfg.inertia == (40.0, 20.0, 30.0)
    np.testing.assert_array_equal(cfg.inertia_matrix, np.diag([40.0, 20.0, 30.0]))
    np.testing.assert_array_equal(cfg.max_torque_array, [1.0, 1.0, 1.0])
    assert (cfg.control_dt, cfg.n_substeps, cfg.orbit_radius) == (0.2, 2, 7_070_000.0)
    assert cfg.mu == MU_EARTH
    assert cfg.wstar3 == 0.0 and cfg.gg_coefficient == 0.0 and cfg.obs_dim == 7 and not cfg.orbital


def test_orbital_derived_quantities():
    cfg = AttitudeConfig(frame="orbital")
    assert cfg.frame is Frame.ORBITAL and cfg.orbital and cfg.obs_dim == 13
    n = math.sqrt(MU_EARTH / 7_070_000.0**3)
    assert cfg.wstar3 == pytest.approx(-n, rel=1e-15)
    assert cfg.gg_coefficient == pytest.approx(3.0 * n**2, rel=1e-15)
    assert cfg.replace(gravity_gradient=False).gg_coefficient == 0.0
    assert cfg.replace(gravity_gradient=False).wstar3 == cfg.wstar3
    # a lower orbit turns faster
    assert cfg.replace(orbit_radius=6.8e6).wstar3 < cfg.wstar3


def test_inertia_forms():
    full = np.array([[30.0, 2.0, -1.0], [2.0, 25.0, 0.5], [-1.0, 0.5, 35.0]])
    cfg = AttitudeConfig(inertia=full)
    np.testing.assert_array_equal(cfg.inertia_matrix, full)
    assert cfg.inertia == tuple(map(tuple, full))  # stored as nested tuples: hashable
    # a diagonal matrix is stored as its moments
    assert AttitudeConfig(inertia=np.diag([1.0, 2.0, 2.5])).inertia == (1.0, 2.0, 2.5)
    # the flat plate J3 = J1 + J2 is physical (boundary of the triangle inequality)
    np.testing.assert_array_equal(validate_inertia((1.0, 1.0, 2.0)), np.diag([1.0, 1.0, 2.0]))
    # inertia_matrix is a copy
    m = cfg.inertia_matrix
    m[0, 0] = -1.0
    assert cfg.inertia_matrix[0, 0] == 30.0


def test_frozen_hashable_comparable_picklable():
    cfg = AttitudeConfig(inertia=(10.0, 12.0, 15.0), target=(2.0, 0.0, 0.0, 0.0))
    assert cfg.target == (1.0, 0.0, 0.0, 0.0)  # normalised
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.control_dt = 0.1  # type: ignore[misc]
    assert cfg == AttitudeConfig(inertia=(10, 12, 15), target=[1, 0, 0, 0])
    assert hash(cfg) == hash(AttitudeConfig(inertia=(10, 12, 15), target=[1, 0, 0, 0]))
    assert cfg != cfg.replace(control_dt=0.1)
    clone = pickle.loads(pickle.dumps(cfg))
    assert clone == cfg
    np.testing.assert_array_equal(clone.inertia_matrix, cfg.inertia_matrix)


def test_make_config_and_replace():
    base = AttitudeConfig(frame=Frame.ORBITAL, max_rate=0.5)
    cfg = make_config(base, control_dt=0.1, n_substeps=4)
    assert (cfg.frame, cfg.max_rate, cfg.control_dt, cfg.n_substeps) == (Frame.ORBITAL, 0.5, 0.1, 4)
    assert base.control_dt == 0.2  # untouched
    assert base.replace(max_torque=0.3).max_torque == (0.3, 0.3, 0.3)  # a scalar bound for every axis
    with pytest.raises(ValueError, match=r"unexpected keyword argument 'controldt'; valid options: .*control_dt"):
        make_config(base, controldt=0.1)
    with pytest.raises(ValueError, match="unexpected keyword argument"):
        base.replace(dt=0.1)
    with pytest.raises(ValueError, match="control_dt"):
        base.replace(control_dt=-1.0)


@pytest.mark.parametrize(
    "field, value, match",
    [
        # inertia
        ("inertia", (NAN, 20.0, 30.0), "inertia must be finite"),
        ("inertia", (INF, 20.0, 30.0), "inertia must be finite"),
        ("inertia", (1.0, 2.0), "inertia must be 3 principal moments or a 3x3"),
        ("inertia", ("a", "b", "c"), "inertia must be 3 principal moments or a 3x3"),
        ("inertia", np.eye(4), "inertia must be 3 principal moments or a 3x3"),
        ("inertia", [[40.0, 1.0, 0.0], [0.0, 20.0, 0.0], [0.0, 0.0, 30.0]], "inertia must be symmetric"),
        ("inertia", (0.0, 0.0, 0.0), "inertia must be symmetric and non-zero"),
        ("inertia", (40.0, 0.0, 30.0), "inertia must be positive definite"),
        ("inertia", (-40.0, -20.0, -30.0), "inertia must be positive definite"),
        ("inertia", [[10.0, 20.0, 0.0], [20.0, 10.0, 0.0], [0.0, 0.0, 10.0]], "inertia must be positive definite"),
        ("inertia", (1.0, 1.0, 3.0), "inertia is not physical.*triangle"),
        ("inertia", (10.0, 20.0, 30.0001), "inertia is not physical.*triangle"),
        # a full matrix whose principal moments (1, 1, 3) violate the triangle inequality
        ("inertia", [[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 1.0]], "inertia is not physical"),
        # torque bounds
        ("max_torque", (1.0, 0.0, 1.0), "max_torque must be 3 finite bounds > 0"),
        ("max_torque", (1.0, -1.0, 1.0), "max_torque"),
        ("max_torque", (1.0, NAN, 1.0), "max_torque"),
        ("max_torque", (1.0, INF, 1.0), "max_torque"),
        ("max_torque", 0.0, "max_torque"),
        ("max_torque", (1.0, 1.0), "max_torque"),
        ("max_torque", "strong", "max_torque must be 3 finite bounds"),
        # time steps
        ("control_dt", 0.0, "control_dt must be a finite number > 0"),
        ("control_dt", -0.2, "control_dt"),
        ("control_dt", NAN, "control_dt"),
        ("control_dt", INF, "control_dt"),
        ("control_dt", "fast", DT_RANGE + ", got .fast."),
        ("control_dt", True, DT_RANGE + ", got True"),
        ("n_substeps", 0, "n_substeps must be an integer in .1, 1000000."),
        ("n_substeps", 2.5, "n_substeps must be an integer"),
        ("n_substeps", -1, "n_substeps"),
        ("hold_time", -1.0, "hold_time must be a finite number >= 0"),
        # orbit
        ("orbit_radius", 0.0, "orbit_radius must be a finite number in .0, 2.8219e.102. .m."),
        ("orbit_radius", -7e6, "orbit_radius"),
        ("orbit_radius", NAN, "orbit_radius"),
        ("mu", 0.0, "mu must be"),
        ("gravity_gradient", "yes", "gravity_gradient must be True or False"),
        # enums
        ("frame", "lvlh", "frame must be one of 'inertial', 'orbital'"),
        ("obs_mode", "raw", "obs_mode must be one of"),
        # attitudes
        ("target", (0.0, 0.0, 0.0, 0.0), "target must have a non-zero norm"),
        ("target", (NAN, 0.0, 0.0, 1.0), "target must be finite"),
        ("target", (1.0, 0.0, 0.0), "target must have shape"),
        ("target", ("a", 0.0, 0.0, 1.0), "target must be real numbers"),
        ("target", ((1.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)), "target must be one quaternion"),
        ("initial_attitude", (0.0, 0.0, 0.0, 0.0), "initial_attitude must have a non-zero norm"),
        ("initial_attitude", (1.0, INF, 0.0, 0.0), "initial_attitude must be finite"),
        ("initial_angle", (1.0, 0.5), "initial_angle must be"),
        ("initial_angle", (0.0, 4.0), "initial_angle"),
        ("initial_angle", (-0.1, 1.0), "initial_angle"),
        ("initial_angle", (0.0, NAN), "initial_angle"),
        ("initial_angle", 1.0, "initial_angle"),
        ("initial_angle", ("lo", "hi"), "initial_angle must be"),
        # rates and tolerances
        ("initial_rate", -0.1, "initial_rate must be a finite number >= 0"),
        ("initial_rate", 0.6, r"initial_rate must be < max_rate/sqrt\(3\)"),
        ("max_rate", 0.0, "max_rate"),
        ("max_rate", NAN, "max_rate"),
        ("success_angle", 0.0, "success_angle"),
        ("success_rate", -1.0, "success_rate"),
        ("reward_angle", -1.0, "reward_angle must be a finite number >= 0"),
        ("reward_failure", NAN, "reward_failure"),
    ],
)
def test_bad_values_raise_naming_the_field(field, value, match):
    with pytest.raises(ValueError, match=match):
        AttitudeConfig(**{field: value})


def test_unknown_fields_raise_everywhere():
    for exc in (TypeError, ValueError, UnknownOptionError):  # the dataclass itself: both types
        with pytest.raises(exc, match="got an unexpected keyword argument 'inertia_'; valid options: frame, "):
            AttitudeConfig(inertia_=1)  # type: ignore[call-arg]
    for env_id in sc_attitude_env.ENV_IDS:
        with pytest.raises(ValueError, match=r"got an unexpected keyword argument 'torque'; valid options"):
            gym.make(env_id, torque=1.0)
        with pytest.raises(ValueError, match="unexpected keyword argument"):
            gym.make(env_id, config={"torque": 1.0})


def test_gym_make_kwargs_reach_the_config():
    env = gym.make(
        "ScAttitude/Orbital-v0",
        inertia=(10.0, 12.0, 15.0),
        max_torque=(0.1, 0.2, 0.3),
        control_dt=0.5,
        n_substeps=5,
        orbit_radius=6.9e6,
    )
    cfg = env.unwrapped.config
    assert cfg.frame is Frame.ORBITAL
    assert (cfg.inertia, cfg.max_torque, cfg.control_dt, cfg.n_substeps, cfg.orbit_radius) == (
        (10.0, 12.0, 15.0),
        (0.1, 0.2, 0.3),
        0.5,
        5,
        6.9e6,
    )
    # config= object, config= dict, and keyword overrides on top
    base = AttitudeConfig(frame="orbital", max_rate=0.3)
    env = gym.make("ScAttitude/Reorient-v0", config=base, control_dt=0.1)
    assert env.unwrapped.config == base.replace(control_dt=0.1)
    env = gym.make("ScAttitude/Reorient-v0", config={"max_rate": 0.3}, hold_time=5.0)
    cfg = env.unwrapped.config
    assert (cfg.frame, cfg.max_rate, cfg.hold_time) == (Frame.INERTIAL, 0.3, 5.0)
    assert gym.make("ScAttitude/Reorient-v0").unwrapped.config == AttitudeConfig()
    assert gym.make("ScAttitude/Orbital-v0").unwrapped.config == AttitudeConfig(frame=Frame.ORBITAL)
