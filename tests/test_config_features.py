"""Config fields of the wheels, disturbances and uncertainty: defaults off, accepted forms, and
every bad value rejected with a ValueError naming the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sc_attitude_env.envs.config import AttitudeConfig, WheelLayout, make_config

NEW_FIELDS = (
    "wheels",
    "wheel_axes",
    "wheel_pyramid_angle",
    "wheel_inertia",
    "wheel_max_torque",
    "wheel_max_speed",
    "wheel_friction_viscous",
    "wheel_friction_coulomb",
    "wheel_friction_speed",
    "wheel_initial_momentum",
    "wheel_initial_momentum_spread",
    "disturbance_body",
    "disturbance_reference",
    "disturbance_periodic_1",
    "disturbance_periodic_2",
    "inertia_uncertainty",
    "inertia_product_uncertainty",
    "torque_authority_min",
    "wheel_capacity_min",
    "misalignment_max",
)


def test_defaults_are_off():
    c = AttitudeConfig()
    assert c.wheels is WheelLayout.NONE and c.n_wheels == 0 and c.wheel_axes is None
    assert c.wheel_axes_matrix.shape == (3, 0) and c.wheel_capacity == 0.0
    assert not c.has_disturbance and not c.has_uncertainty
    assert {f for f in NEW_FIELDS} <= set(AttitudeConfig.__dataclass_fields__)


def test_wheel_layouts():
    c = AttitudeConfig(wheels="orthogonal")
    np.testing.assert_array_equal(c.wheel_axes_matrix, np.eye(3))
    assert c.wheel_initial_momentum == (0.0, 0.0, 0.0)
    p = AttitudeConfig(wheels="pyramid", wheel_initial_momentum=[0.1, 0.2, 0.3, 0.4])
    assert p.n_wheels == 4 and p.wheel_initial_momentum == (0.1, 0.2, 0.3, 0.4)
    np.testing.assert_allclose(p.wheel_axes_matrix @ p.wheel_axes_matrix.T, 4 / 3 * np.eye(3), atol=1e-15)
    u = AttitudeConfig(wheels="custom", wheel_axes=[[2, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    np.testing.assert_allclose(np.linalg.norm(u.wheel_axes_matrix, axis=0), 1.0)
    assert p.wheel_capacity == pytest.approx(0.02 * 400.0)
    # a validated config survives replace() (its wheel_axes are the layout's own)
    assert p.replace(max_rate=0.5).wheel_axes == p.wheel_axes
    assert u.replace(max_rate=0.5).wheel_axes == u.wheel_axes
    assert hash(p) == hash(p.replace())


def test_wheel_layout_overrides_rederive_the_axes():
    """A wheel env's id takes another layout or pyramid angle as a keyword: the axes (and the
    per-wheel initial momenta) that validation derived from the default layout are re-derived."""
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401

    env = gym.make("ScAttitude/ReorientWheels-v0", wheels="pyramid")
    cfg = env.unwrapped.config
    assert cfg == gym.make("ScAttitude/Reorient-v0", wheels="pyramid").unwrapped.config
    assert cfg.n_wheels == 4 and cfg.wheel_initial_momentum == (0.0,) * 4
    assert env.observation_space.shape == (11,)
    robust = gym.make("ScAttitude/Robust-v0").unwrapped.config
    tilted = robust.replace(wheel_pyramid_angle=0.5)
    np.testing.assert_allclose(np.asarray(tilted.wheel_axes)[:, 2], math.sin(0.5))
    ortho = robust.replace(wheels="orthogonal")
    np.testing.assert_array_equal(ortho.wheel_axes_matrix, np.eye(3))
    assert ortho.replace(wheels="pyramid") == robust.replace(fault_probability=robust.fault_probability)
    assert robust.replace(wheels="none").wheel_axes is None
    # custom axes carry over while the layout stays custom; distinct momenta are checked per wheel
    u = AttitudeConfig(wheels="custom", wheel_axes=[[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    assert u.replace(wheel_inertia=0.03).wheel_axes == u.wheel_axes
    with pytest.raises(ValueError, match='wheels="custom" needs wheel_axes'):
        make_config(cfg, wheels="custom")
    with pytest.raises(ValueError, match="wheel_initial_momentum must be one value or 3"):
        make_config(cfg.replace(wheel_initial_momentum=[0.1, 0.2, 0.3, 0.4]), wheels="orthogonal")


def test_ranges_and_flags():
    c = AttitudeConfig(disturbance_body=0.01, disturbance_periodic_2=(0.0, 0.02), torque_authority_min=0.8)
    assert c.disturbance_body == (0.01, 0.01) and c.disturbance_periodic_2 == (0.0, 0.02)
    assert c.has_disturbance and c.has_uncertainty
    assert c.orbit_rate == pytest.approx(math.sqrt(c.mu / c.orbit_radius**3))
    # the wheel capacity draw is uncertainty only when there are wheels
    assert not AttitudeConfig(wheel_capacity_min=0.5).has_uncertainty
    assert AttitudeConfig(wheels="orthogonal", wheel_capacity_min=0.5).has_uncertainty


NAN = float("nan")
BAD = [
    ("wheels", "four", "wheels"),
    ("wheel_inertia", -0.1, "wheel_inertia"),
    ("wheel_inertia", 0.0, "wheel_inertia"),
    ("wheel_inertia", NAN, "wheel_inertia"),
    ("wheel_max_torque", -1.0, "wheel_max_torque"),
    ("wheel_max_torque", NAN, "wheel_max_torque"),
    ("wheel_max_speed", -5.0, "wheel_max_speed"),
    ("wheel_max_speed", math.inf, "wheel_max_speed"),
    ("wheel_friction_viscous", -1e-4, "wheel_friction_viscous"),
    ("wheel_friction_viscous", NAN, "wheel_friction_viscous"),
    ("wheel_friction_coulomb", -1e-3, "wheel_friction_coulomb"),
    ("wheel_friction_speed", 0.0, "wheel_friction_speed"),
    ("wheel_initial_momentum_spread", -1.0, "wheel_initial_momentum_spread"),
    ("wheel_pyramid_angle", 0.0, "wheel_pyramid_angle"),
    ("wheel_pyramid_angle", math.pi / 2, "wheel_pyramid_angle"),
    ("wheel_pyramid_angle", NAN, "wheel_pyramid_angle"),
    ("disturbance_body", -0.01, "disturbance_body"),
    ("disturbance_body", (0.02, 0.01), "disturbance_body"),
    ("disturbance_reference", (0.0, NAN), "disturbance_reference"),
    ("disturbance_periodic_1", (0.0, 1.0, 2.0), "disturbance_periodic_1"),
    ("disturbance_periodic_2", "big", "disturbance_periodic_2"),
    ("inertia_uncertainty", 1.0, "inertia_uncertainty"),
    ("inertia_uncertainty", -0.1, "inertia_uncertainty"),
    ("inertia_uncertainty", NAN, "inertia_uncertainty"),
    ("inertia_product_uncertainty", -0.1, "inertia_product_uncertainty"),
    ("inertia_product_uncertainty", 1.5, "inertia_product_uncertainty"),
    ("torque_authority_min", 0.0, "torque_authority_min"),
    ("torque_authority_min", 1.2, "torque_authority_min"),
    ("torque_authority_min", NAN, "torque_authority_min"),
    ("wheel_capacity_min", 0.0, "wheel_capacity_min"),
    ("wheel_capacity_min", NAN, "wheel_capacity_min"),
    ("misalignment_max", -0.01, "misalignment_max"),
    ("misalignment_max", 2.0, "misalignment_max"),
    ("misalignment_max", NAN, "misalignment_max"),
]


@pytest.mark.parametrize(("field", "value", "named"), BAD, ids=[f"{f}={v!r}" for f, v, _ in BAD])
def test_bad_values_rejected_naming_the_field(field, value, named):
    with pytest.raises(ValueError, match=named):
        make_config(None, wheels="orthogonal", **{field: value}) if field != "wheels" else make_config(
            None, wheels=value
        )


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        ({"wheels": "custom"}, "wheel_axes"),
        ({"wheels": "custom", "wheel_axes": [[1, 0, 0], [0, 1, 0], [1, 1, 0]]}, "span 3-D"),
        ({"wheels": "custom", "wheel_axes": [[1, 0, 0], [0, 1, 0], [0, 0, NAN]]}, "wheel_axes"),
        ({"wheels": "custom", "wheel_axes": [[1, 0, 0], [0, 1, 0]]}, "wheel_axes"),
        ({"wheels": "custom", "wheel_axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -1, 0]]}, "3 or 4"),
        ({"wheels": "orthogonal", "wheel_axes": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "wheel_axes"),
        ({"wheels": "orthogonal", "wheel_initial_momentum": [1.0, 2.0]}, "wheel_initial_momentum"),
        ({"wheels": "orthogonal", "wheel_initial_momentum": [1.0, NAN, 0.0]}, "wheel_initial_momentum"),
        ({"wheels": "orthogonal", "wheel_initial_momentum": 9.0}, "wheel_initial_momentum"),  # > 8 N m s
        (
            {
                "wheels": "orthogonal",
                "wheel_initial_momentum": 3.0,
                "wheel_initial_momentum_spread": 2.0,
                "wheel_capacity_min": 0.5,
            },
            "wheel_capacity_min",
        ),
        ({"wheels": "orthogonal", "wheel_friction_viscous": 1.0}, "wheel_friction_viscous"),  # stiff
        # a slender body: products of 0.3 x the mean moment are never physical
        (
            {"inertia": (1.0, 100.0, 100.0), "inertia_uncertainty": 0.5, "inertia_product_uncertainty": 0.3},
            "inertia_product_uncertainty",
        ),
    ],
)
def test_bad_combinations_rejected(kwargs, named):
    with pytest.raises(ValueError, match=named):
        AttitudeConfig(**kwargs)


def test_physical_fraction_check_accepts_moderate_ranges():
    c = AttitudeConfig(inertia_uncertainty=0.5, inertia_product_uncertainty=0.3)
    assert c.inertia_uncertainty == 0.5
