"""A catalogue of bad inputs, by category: each is rejected up front with the documented exception
type and a message that names the argument (and, where there is one, the accepted range).

Categories: config, reset options, actions, API misuse, seeds, command lines. Plus the behaviour
on extreme but valid input: a non-finite state ends the episode as a failure, never NaN.
"""

from __future__ import annotations

import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import sc_attitude_env
from sc_attitude_env.core import actuators as ACT
from sc_attitude_env.core import dynamics as DYN
from sc_attitude_env.core import sensors as SEN
from sc_attitude_env.core import spacecraft as SC
from sc_attitude_env.core import wheels as WH
from sc_attitude_env.core.validation import UnknownOptionError
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.attitude import OrbitalEnv, ReorientEnv
from sc_attitude_env.envs.config import R_EARTH, AttitudeConfig, make_config
from sc_attitude_env.envs.vector import OrbitalVectorEnv, ReorientVectorEnv

REORIENT, ORBITAL = sc_attitude_env.ENV_IDS[:2]
NAN, INF = float("nan"), float("inf")


def _raises(exc: type[BaseException], name: str, fn, *args, **kwargs) -> str:
    """``fn(*args, **kwargs)`` raises ``exc`` (exactly that type or a subclass) naming ``name``."""
    with pytest.raises(exc) as info:
        fn(*args, **kwargs)
    msg = str(info.value)
    assert name in msg, f"message does not name {name!r}: {msg!r}"
    return msg


# --- config -------------------------------------------------------------------------------------
# (overrides, name the message must contain, frame); every one is a ValueError.
CONFIG = [
    # strings, booleans and complex numbers are not coerced into numbers
    ({"control_dt": "0.2"}, "control_dt"),
    ({"control_dt": b"0.2"}, "control_dt"),
    ({"control_dt": True}, "control_dt"),
    ({"control_dt": 0.2 + 0j}, "control_dt"),
    ({"control_dt": None}, "control_dt"),
    ({"control_dt": [0.2]}, "control_dt"),
    ({"control_dt": 0.0}, "control_dt"),
    ({"control_dt": -0.1}, "control_dt"),
    ({"control_dt": NAN}, "control_dt"),
    ({"control_dt": INF}, "control_dt"),
    ({"n_substeps": "2"}, "n_substeps"),
    ({"n_substeps": True}, "n_substeps"),
    ({"n_substeps": 2.5}, "n_substeps"),
    ({"n_substeps": 0}, "n_substeps"),
    ({"n_substeps": -3}, "n_substeps"),
    ({"n_substeps": NAN}, "n_substeps"),
    ({"max_torque": True}, "max_torque"),
    ({"max_torque": (True, 1.0, 1.0)}, "max_torque"),
    ({"max_torque": ("1", "1", "1")}, "max_torque"),
    ({"max_torque": "1"}, "max_torque"),
    ({"max_torque": (1.0, 1.0 + 1j, 1.0)}, "max_torque"),
    ({"max_torque": np.array([1.0, 1.0, 1.0], dtype=complex)}, "max_torque"),
    ({"max_torque": np.array([True, True, True])}, "max_torque"),
    ({"max_torque": (1.0, [1.0, 2.0], 1.0)}, "max_torque"),
    ({"max_torque": (1.0, 0.0, 1.0)}, "max_torque"),
    ({"max_torque": (1.0, -1.0, 1.0)}, "max_torque"),
    ({"max_torque": (1.0, NAN, 1.0)}, "max_torque"),
    ({"max_torque": (1.0, 1.0)}, "max_torque"),
    ({"max_torque": ()}, "max_torque"),
    ({"inertia": ["40", "20", "30"]}, "inertia"),
    ({"inertia": (True, 1.0, 1.0)}, "inertia"),
    ({"inertia": "40 20 30"}, "inertia"),
    ({"inertia": (40.0, 20.0)}, "inertia"),
    ({"inertia": (40.0, 20.0, -30.0)}, "inertia"),
    ({"inertia": (1.0, 1.0, 3.0)}, "inertia"),  # triangle inequality
    ({"inertia": (40.0, NAN, 30.0)}, "inertia"),
    ({"inertia": [[1, 2, 0], [0, 1, 0], [0, 0, 1]]}, "inertia"),  # not symmetric
    ({"inertia": (0.0, 0.0, 0.0)}, "inertia"),
    ({"inertia": (40.0, 20.0, 30.0 + 1j)}, "inertia"),
    # orbit
    ({"orbit_radius": 1e3, "frame": "orbital"}, "orbit_radius"),
    ({"orbit_radius": R_EARTH - 1.0, "frame": "orbital"}, "orbit_radius"),
    ({"orbit_radius": 6.0e6}, "orbit_radius"),  # checked in every frame: the field is meaningless
    ({"orbit_radius": "7e6"}, "orbit_radius"),
    ({"orbit_radius": 0.0}, "orbit_radius"),
    ({"orbit_radius": -7e6}, "orbit_radius"),
    ({"orbit_radius": INF}, "orbit_radius"),
    ({"mu": 0.0}, "mu"),
    ({"mu": "3.986e14"}, "mu"),
    ({"mu": NAN}, "mu"),
    ({"gravity_gradient": 1}, "gravity_gradient"),
    ({"gravity_gradient": "yes"}, "gravity_gradient"),
    # RK4 stability, with the orbital rate: |w| <= max_rate + |w*3|
    ({"control_dt": 2.0, "n_substeps": 1}, "max_rate"),
    ({"max_rate": 12.0, "success_rate": 0.01}, "max_rate"),
    (
        {"frame": "orbital", "mu": 1e21, "orbit_radius": 7.07e6, "control_dt": 1.0, "n_substeps": 2},
        "|w*3|",
    ),
    # tolerances
    ({"success_angle": 4.0}, "success_angle"),
    ({"success_angle": math.pi + 1e-9}, "success_angle"),
    ({"success_angle": 0.0}, "success_angle"),
    ({"success_angle": "0.1"}, "success_angle"),
    ({"success_rate": 1.0}, "success_rate"),  # == max_rate
    ({"success_rate": 2.0}, "success_rate"),
    ({"success_rate": 0.0}, "success_rate"),
    ({"success_rate": True}, "success_rate"),
    ({"max_rate": 0.0}, "max_rate"),
    ({"max_rate": NAN}, "max_rate"),
    ({"max_rate": "1"}, "max_rate"),
    ({"hold_time": -1.0}, "hold_time"),
    ({"hold_time": "2"}, "hold_time"),
    ({"hold_time": INF}, "hold_time"),
    ({"initial_rate": -0.1}, "initial_rate"),
    ({"initial_rate": 0.6}, "initial_rate"),
    ({"initial_rate": False}, "initial_rate"),
    ({"initial_angle": (1.0, 0.5)}, "initial_angle"),
    ({"initial_angle": (0.0, 4.0)}, "initial_angle"),
    ({"initial_angle": ("0", "1")}, "initial_angle"),
    ({"initial_angle": (False, True)}, "initial_angle"),
    ({"initial_angle": 1.0}, "initial_angle"),
    # quaternions
    ({"target": ("1", 0, 0, 0)}, "target"),
    ({"target": (True, False, False, False)}, "target"),
    ({"target": (1e300, 1e300, 0.0, 0.0)}, "target"),  # the norm overflows
    ({"target": (0.0, 0.0, 0.0, 0.0)}, "target"),
    ({"target": (1.0, 0.0, 0.0)}, "target"),
    ({"target": (1.0, 0.0, NAN, 0.0)}, "target"),
    ({"target": (1.0 + 1j, 0.0, 0.0, 0.0)}, "target"),
    ({"initial_attitude": ("1", "0", "0", "0")}, "initial_attitude"),
    ({"initial_attitude": (-1e308, 1e308, 1e308, 0.0)}, "initial_attitude"),
    ({"initial_attitude": (0.0, 0.0, 0.0, 1e-12)}, "initial_attitude"),
    # rewards, enums
    ({"reward_angle": -1.0}, "reward_angle"),
    ({"reward_rate": "0.1"}, "reward_rate"),
    ({"reward_torque": NAN}, "reward_torque"),
    ({"reward_success": True}, "reward_success"),
    ({"reward_failure": -10.0}, "reward_failure"),
    ({"frame": "lvlh"}, "frame"),
    ({"frame": 1}, "frame"),
    ({"obs_mode": "raw"}, "obs_mode"),
    # integers beyond float64 are not an OverflowError
    ({"control_dt": 10**400}, "control_dt"),
    ({"hold_time": -(10**400)}, "hold_time"),
    # counts and buffer lengths have an upper bound (the kernel's loops and row sizes)
    ({"n_substeps": 2**63}, "n_substeps"),  # not cast to int64 in the kernel (no integration at all)
    ({"n_substeps": 1e308}, "n_substeps"),
    ({"star_tracker_period": 10**7}, "star_tracker_period"),
    ({"actuator_delay": 10**6}, "actuator_delay"),  # a 24 MB state row per sub-env
    ({"actuator_delay": 1e308}, "actuator_delay"),  # not an OverflowError in gym.make
    ({"history_length": 10**6}, "history_length"),
    ({"history_length": 1e308}, "history_length"),  # not NumPy's "Maximum allowed dimension exceeded"
    # quantities the physics divides by, and constants derived from several fields, stay finite
    ({"inertia": (5e-324,) * 3}, "inertia"),  # J^-1 overflows
    ({"control_dt": 5e-324}, "control_dt"),
    ({"orbit_radius": 1e308}, "orbit_radius"),  # R^3 overflowed: OverflowError in gym.make
    ({"orbit_radius": 1e308, "frame": "orbital"}, "orbit_radius"),
    ({"max_torque": (1e308,) * 3}, "max_torque"),  # info["fuel"] became inf
    ({"reward_torque": 1e308}, "reward_torque"),  # NaN reward
    ({"reward_angle": 1e308}, "reward_angle"),  # -inf reward
    ({"reward_failure": 1e308, "reward_success": 1e308}, "reward_failure"),
    ({"wheels": "orthogonal", "wheel_inertia": 5e-324}, "wheel_inertia"),  # NaN wheel speeds
    ({"wheels": "orthogonal", "wheel_inertia": 1e308}, "wheel_inertia"),  # capacity overflows
    ({"wheels": "orthogonal", "wheel_max_speed": 5e-324}, "wheel_max_speed"),
    ({"wheels": "orthogonal", "wheel_friction_speed": 5e-324}, "wheel_friction_speed"),
    ({"wheels": "orthogonal", "wheel_inertia": 1e-200, "wheel_max_speed": 1e-200}, "wheel_max_speed"),
    ({"inertia": (1.5e308,) * 3, "inertia_uncertainty": 0.2}, "inertia_uncertainty"),  # drawn moments overflow
    ({"gyro_arw": 1e308}, "gyro_arw"),  # NaN measured rate
    ({"gyro_rrw": 1e308}, "gyro_rrw"),  # NaN gyro bias
    ({"gyro_arw": 1e10, "control_dt": 1e-300, "n_substeps": 1}, "control_dt"),  # sigma^2 / dt overflows
]


@pytest.mark.parametrize(("overrides", "name"), CONFIG, ids=[f"config-{i}-{n}" for i, (_, n) in enumerate(CONFIG)])
def test_bad_config_rejected(overrides, name):
    _raises(ValueError, name, AttitudeConfig, **overrides)


@pytest.mark.parametrize(("overrides", "name"), CONFIG[::7])
@pytest.mark.parametrize("maker", ["make", "make_vec"])
def test_bad_config_rejected_by_gym_make(overrides, name, maker):
    if maker == "make":
        _raises(ValueError, name, gym.make, REORIENT, **overrides)
    else:
        _raises(ValueError, name, gym.make_vec, REORIENT, num_envs=2, **overrides)


def test_valid_extremes_still_accepted():
    """The checks reject meaningless configs only: the edges of the valid ranges stay valid."""
    AttitudeConfig(success_angle=math.pi, success_rate=0.999, hold_time=0.0, initial_rate=0.0)
    AttitudeConfig(frame="orbital", orbit_radius=R_EARTH)
    AttitudeConfig(frame="orbital", mu=4.9048695e12, orbit_radius=1.8e6)  # the Moon: any radius > 0
    AttitudeConfig(control_dt=np.float32(0.1), n_substeps=np.int64(2), max_torque=np.array([1, 2, 3]))
    AttitudeConfig(n_substeps=2.0, inertia=[40, 20, 30], target=np.array([1, 0, 0, 0]))
    AttitudeConfig(n_substeps=1_000_000, star_tracker_period=1_000_000, actuator_delay=1000, history_length=1000)
    AttitudeConfig(control_dt=1e-300, max_torque=(1e300,) * 3, reward_angle=1e300, reward_torque=1e300)
    AttitudeConfig(wheels="pyramid", wheel_inertia=1e-300, wheel_friction_speed=1e-300, gyro_arw=1e100)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning from the checks
        J = AttitudeConfig(inertia=(1e308,) * 3).inertia_matrix
        AttitudeConfig(inertia=(1e308,) * 3, inertia_uncertainty=0.2, inertia_product_uncertainty=0.05)
    assert J[0, 0] == 1e308
    J = np.array([[40.0, 1.0, 0.5], [1.0, 20.0, 0.25], [0.5, 0.25, 30.0]])  # kept as given: exactly symmetric
    assert AttitudeConfig(inertia=J).inertia_matrix.tobytes() == J.tobytes()


@pytest.mark.parametrize(
    "call",
    [
        lambda: AttitudeConfig(foo=1),
        lambda: make_config(None, foo=1),
        lambda: AttitudeConfig().replace(foo=1),
        lambda: gym.make(REORIENT, foo=1),
        lambda: gym.make(ORBITAL, config={"foo": 1}),
        lambda: gym.make_vec(REORIENT, num_envs=2, foo=1),
        lambda: ReorientEnv(foo=1),
        lambda: OrbitalVectorEnv(num_envs=2, foo=1),
    ],
)
def test_unknown_option_is_type_and_value_error(call):
    for exc in (UnknownOptionError, TypeError, ValueError):
        msg = _raises(exc, "foo", call)
        assert re.match(r"got an unexpected keyword argument 'foo'; valid options: frame, inertia, ", msg), msg


def test_unknown_options_all_named():
    msg = _raises(UnknownOptionError, "'a'", AttitudeConfig, a=1, b=2, control_dt=0.1)
    assert "'b'" in msg and "valid options" in msg
    msg = _raises(TypeError, "max_episode_steps", make_config, None, max_episode_steps=3)
    assert "max_episode_steps is an argument" in msg


def test_torchrl_style_probe_of_an_optional_kwarg():
    """TorchRL's GymEnv passes ``frameskip=`` and falls back when the TypeError says it is unknown."""
    try:
        gym.make(REORIENT, frameskip=1)
    except TypeError as err:
        assert "unexpected keyword argument 'frameskip'" in str(err)
    else:
        pytest.fail("frameskip accepted")


# --- reset options ------------------------------------------------------------------------------
RESET = [
    ({"attitude": ("1", "0", "0", "0")}, "attitude"),
    ({"attitude": (True, False, False, False)}, "attitude"),
    ({"attitude": [True, 0, 0, 0]}, "attitude"),
    ({"attitude": np.array([1, 0, 0, 0], dtype=bool)}, "attitude"),
    ({"attitude": (1.0 + 0j, 0.0, 0.0, 0.0)}, "attitude"),
    ({"attitude": (1e300, 1e300, 0.0, 0.0)}, "attitude"),
    ({"attitude": (0.0, 0.0, 0.0, 0.0)}, "attitude"),
    ({"attitude": (NAN, 0.0, 0.0, 1.0)}, "attitude"),
    ({"attitude": (1.0, 0.0)}, "attitude"),
    ({"attitude": ("0.1", "0.2", "0.3")}, "attitude"),  # Krylov angles as strings
    ({"attitude": (0.1, INF, 0.3)}, "attitude"),
    ({"attitude": "identity"}, "attitude"),
    ({"attitude": [[1, 0, 0, 0], [1, 0]]}, "attitude"),
    ({"target": ("1", 0, 0, 0)}, "target"),
    ({"target": (False, True, False, False)}, "target"),
    ({"target": (0.0, 0.0, 0.0, 0.0)}, "target"),
    ({"target": None}, "target"),
    ({"rate": ("0", "0", "0")}, "rate"),
    ({"rate": (True, 0.0, 0.0)}, "rate"),
    ({"rate": (0.0, 0.0, 1j)}, "rate"),
    ({"rate": (NAN, 0.0, 0.0)}, "rate"),
    ({"rate": (1e300, 1e300, 0.0)}, "rate"),  # |w| overflows
    ({"rate": (0.0, 0.0)}, "rate"),
    ({"relative_rate": ("0.1", 0.0, 0.0)}, "relative_rate"),
    ({"relative_rate": (INF, 0.0, 0.0)}, "relative_rate"),
    ({"rate": (0.0, 0.0, 0.0), "relative_rate": (0.0, 0.0, 0.0)}, "relative_rate"),
    ({"atitude": (1.0, 0.0, 0.0, 0.0)}, "atitude"),
]


@pytest.mark.parametrize(("options", "name"), RESET, ids=[f"reset-{i}-{n}" for i, (_, n) in enumerate(RESET)])
def test_bad_reset_options_rejected(options, name):
    _raises(ValueError, name, gym.make(REORIENT).reset, seed=0, options=options)
    _raises(ValueError, name, ReorientVectorEnv(num_envs=2).reset, seed=0, options=options)


def test_bad_reset_options_container():
    _raises(ValueError, "options", ReorientEnv().reset, options=[("rate", (0, 0, 0))])
    venv = ReorientVectorEnv(num_envs=2)
    _raises(ValueError, "options", venv.reset, options="rate")
    _raises(ValueError, "reset_mask", venv.reset, options={"reset_mask": [True, False]})
    _raises(ValueError, "reset_mask", venv.reset, options={"reset_mask": np.array([True])})
    _raises(ValueError, "reset_mask", venv.reset, options={"reset_mask": np.zeros(2, bool)})


# --- actions ------------------------------------------------------------------------------------
ACTIONS = [
    (np.zeros(3, dtype=complex), "action"),
    ([0.0, 0.0, 1j], "action"),
    (["0", "0", "0"], "action"),
    (np.array(["0", "0", "0"]), "action"),
    ([True, False, True], "action"),
    (np.ones(3, dtype=bool), "action"),
    ([0.0, [0.0, 1.0], 0.0], "action"),  # ragged
    ([0.0, 0.0], "action"),
    (np.zeros((1, 3)), "action"),
    (0.5, "action"),
    (None, "action"),
    ("go", "action"),
    ([NAN, 0.0, 0.0], "action"),
    (np.array([0.0, INF, 0.0], dtype=np.float32), "action"),
    (np.array([0.0, 0.0, -INF]), "action"),
    ([object(), 0.0, 0.0], "action"),
]


@pytest.mark.parametrize(("action", "name"), ACTIONS, ids=[f"action-{i}" for i in range(len(ACTIONS))])
def test_bad_single_action_rejected_and_nothing_stepped(action, name):
    env = ReorientEnv()
    env.reset(seed=0)
    before = env._state.copy()
    _raises(ValueError, name, env.step, action)
    np.testing.assert_array_equal(env._state, before)
    env.step(np.zeros(3))  # the env is still usable


VECTOR_ACTIONS = [
    (np.zeros((2, 3), dtype=complex), "actions"),
    ([[0.0, 0.0, 0.0], [0.0, 0.0, 1j]], "actions"),
    ([["0", "0", "0"], ["0", "0", "0"]], "actions"),
    (np.ones((2, 3), dtype=bool), "actions"),
    ([[True, False, True], [0.0, 0.0, 0.0]], "actions"),
    ([[0.0, 0.0, 0.0], [0.0, 0.0]], "actions"),  # ragged
    ([[0.0, 0.0, 0.0]], "actions"),
    (np.zeros(6), "actions"),
    (np.zeros((2, 3, 1)), "actions"),
    (None, "actions"),
    (np.array([[0.0, 0.0, 0.0], [0.0, NAN, 0.0]]), "sub-env 1"),
    (np.array([[INF, 0.0, 0.0], [0.0, 0.0, 0.0]], dtype=np.float32), "sub-env 0"),
    ([[0.0, 0.0, 0.0], [0.0, 0.0, -INF]], "sub-env 1"),
    (np.zeros((2, 3), dtype=object), "actions"),
]


@pytest.mark.parametrize(("actions", "name"), VECTOR_ACTIONS, ids=[f"vactions-{i}" for i in range(len(VECTOR_ACTIONS))])
def test_bad_vector_actions_rejected_and_nothing_stepped(actions, name):
    venv = ReorientVectorEnv(num_envs=2)
    venv.reset(seed=0)
    before = venv._state.copy()
    _raises(ValueError, name, venv.step, actions)
    np.testing.assert_array_equal(venv._state, before)
    venv.step(np.zeros((2, 3)))


# --- seeds --------------------------------------------------------------------------------------
SEEDS = [
    (1.9, "seed"),
    (2.0, "seed"),
    ("3", "seed"),
    (True, "seed"),
    (np.bool_(False), "seed"),
    (-1, "seed"),
    (np.int64(-5), "seed"),
    (NAN, "seed"),
    ([1, 2], "seed"),
]


@pytest.mark.parametrize(("seed", "name"), SEEDS, ids=[f"seed-{i}" for i in range(len(SEEDS))])
def test_bad_single_seed_rejected(seed, name):
    msg = _raises(ValueError, name, ReorientEnv().reset, seed=seed)
    assert ">= 0" in msg


VECTOR_SEEDS = [
    ([1.9, 2.9], "seed[0]"),
    ([1, 2.5], "seed[1]"),
    (["1", "2"], "seed[0]"),
    ([True, False], "seed[0]"),
    ([0, -1], "seed[1]"),
    ([0, np.float64(1.0)], "seed[1]"),
    (True, "seed"),
    (1.5, "seed"),
    ("7", "seed"),
    (-3, "seed"),
    ([1, 2, 3], "seed"),  # one too many
    ([1], "seed"),
    (np.array([0.5, 1.5]), "seed[0]"),
    ({"a": 1}, "seed"),
]


@pytest.mark.parametrize(("seed", "name"), VECTOR_SEEDS, ids=[f"vseed-{i}" for i in range(len(VECTOR_SEEDS))])
def test_bad_vector_seed_rejected(seed, name):
    venv = ReorientVectorEnv(num_envs=2)
    _raises(ValueError, name, venv.reset, seed=seed)


def test_good_seeds_still_accepted():
    ReorientEnv().reset(seed=np.int64(3))
    venv = ReorientVectorEnv(num_envs=2)
    venv.reset(seed=np.int32(3))
    venv.reset(seed=[None, 4])
    venv.reset(seed=np.array([1, 2]))
    a = ReorientEnv().reset(seed=np.uint8(9))[0]
    np.testing.assert_array_equal(a, ReorientEnv().reset(seed=9)[0])


# --- API misuse ---------------------------------------------------------------------------------
def _terminated_env(**overrides):
    env = ReorientEnv(**overrides)
    env.reset(seed=0, options={"rate": (2.0, 0.0, 0.0)})  # above max_rate: fails on the first step
    _, _, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["is_failure"]
    return env


def test_step_after_terminated_raises_reset_needed():
    env = _terminated_env()
    _raises(gym.error.ResetNeeded, "reset()", env.step, np.zeros(3))
    env.reset(seed=1)
    env.step(np.zeros(3))  # fine again


def test_step_after_success_raises_even_with_hold_time_zero():
    env = ReorientEnv(hold_time=0.0)
    env.reset(seed=0, options={"attitude": (1, 0, 0, 0), "target": (1, 0, 0, 0)})
    _, reward, terminated, _, info = env.step(np.zeros(3))
    assert terminated and info["is_success"] and reward > 0
    _raises(gym.error.ResetNeeded, "reset()", env.step, np.zeros(3))


def test_hold_time_zero_needs_the_tolerances():
    """``hold_time=0`` succeeds on the first step inside the tolerances, not on every step."""
    venv = ReorientVectorEnv(num_envs=64, hold_time=0.0, max_episode_steps=None)
    venv.reset(seed=0)
    for _ in range(5):
        _, reward, terminated, _, info = venv.step(np.zeros((64, 3)))
        assert not terminated.any() and (reward < 0).all()  # random attitudes: far from the target


def test_step_and_render_before_reset():
    _raises(gym.error.ResetNeeded, "reset()", ReorientEnv().step, np.zeros(3))
    _raises(gym.error.ResetNeeded, "render()", ReorientEnv(render_mode="rgb_array").render)
    _raises(gym.error.ResetNeeded, "reset()", ReorientVectorEnv(num_envs=2).step, np.zeros((2, 3)))
    _raises(gym.error.ResetNeeded, "render()", ReorientVectorEnv(num_envs=2, render_mode="rgb_array").render)
    _raises(gym.error.ResetNeeded, "render()", gym.make(REORIENT, render_mode="rgb_array").render)
    assert ReorientEnv().render() is None  # no render mode: nothing to draw, as Gymnasium's envs


def test_vector_disabled_autoreset_needs_reset_of_ended_sub_envs():
    venv = ReorientVectorEnv(num_envs=3, autoreset_mode="Disabled")
    venv.reset(seed=0)
    venv.reset(options={"rate": (2.0, 0.0, 0.0), "reset_mask": np.array([False, True, False])})
    _, _, terminated, _, _ = venv.step(np.zeros((3, 3)))
    assert terminated.tolist() == [False, True, False]
    msg = _raises(gym.error.ResetNeeded, "reset_mask", venv.step, np.zeros((3, 3)))
    assert "[1]" in msg
    venv.reset(options={"reset_mask": terminated.copy()})
    venv.step(np.zeros((3, 3)))


MISUSE = [
    (lambda: ReorientVectorEnv(num_envs=0), ValueError, "num_envs"),
    (lambda: ReorientVectorEnv(num_envs=2.0), ValueError, "num_envs"),
    (lambda: ReorientVectorEnv(num_envs=True), ValueError, "num_envs"),
    (lambda: ReorientVectorEnv(num_envs=2, max_episode_steps=0), ValueError, "max_episode_steps"),
    (lambda: ReorientVectorEnv(num_envs=2, max_episode_steps=2.5), ValueError, "max_episode_steps"),
    (lambda: ReorientVectorEnv(num_envs=2, autoreset_mode="sometimes"), ValueError, "autoreset_mode"),
    (lambda: ReorientVectorEnv(num_envs=2, info_mode="verbose"), ValueError, "info_mode"),
    (lambda: ReorientVectorEnv(num_envs=2, parallel="yes"), ValueError, "parallel"),
    (lambda: ReorientVectorEnv(num_envs=2, render_mode="human"), ValueError, "render_mode"),
    (lambda: ReorientEnv(render_mode="human"), ValueError, "render_mode"),
    (lambda: ReorientVectorEnv(num_envs=2, copy="no"), ValueError, "copy"),
    (lambda: ReorientVectorEnv(num_envs="4"), ValueError, "num_envs"),
    (lambda: ReorientEnv(config=[("control_dt", 0.1)]), ValueError, "config"),
    (lambda: ReorientEnv(config={"control_dt": "0.1"}), ValueError, "control_dt"),
]


@pytest.mark.parametrize(("call", "exc", "name"), MISUSE, ids=[f"misuse-{n}" for _, _, n in MISUSE])
def test_api_misuse_rejected(call, exc, name):
    _raises(exc, name, call)


# --- non-finite states --------------------------------------------------------------------------
EXTREME = [
    (REORIENT, {"max_torque": (1e12,) * 3}, None),
    (REORIENT, {"inertia": (1e-300,) * 3}, None),
    (ORBITAL, {"inertia": (1e-300,) * 3}, None),
    (REORIENT, {}, {"rate": (1e150, 1e150, 0.0)}),
    (ORBITAL, {}, {"relative_rate": (1e100, 0.0, 0.0)}),
]


@pytest.mark.parametrize(("env_id", "overrides", "options"), EXTREME)
def test_non_finite_state_ends_the_episode_as_failure(env_id, overrides, options):
    env = gym.make(env_id, **overrides)
    obs0, _ = env.reset(seed=3, options=options)
    obs, reward, terminated, truncated, info = env.step(np.ones(3, dtype=np.float32))
    assert terminated and info["is_failure"] and not info["is_success"] and info["non_finite_state"] is True
    cfg = env.unwrapped.config
    assert reward == -(cfg.reward_angle + cfg.reward_rate + cfg.reward_torque) - cfg.reward_failure
    assert np.isfinite(obs).all() and np.isfinite(reward)
    np.testing.assert_array_equal(obs, obs0)  # the last finite state: the one before the step
    q = info["attitude"]
    assert np.isfinite(q).all() and abs(np.linalg.norm(q) - 1.0) < 1e-12  # never a zero quaternion
    assert np.isfinite(info["rate"]).all() and math.isfinite(info["error_angle"])
    _raises(gym.error.ResetNeeded, "reset()", env.step, np.zeros(3))


@pytest.mark.parametrize("parallel", [False, True])
@pytest.mark.parametrize("mode", ["SameStep", "NextStep", "Disabled"])
def test_non_finite_state_in_the_vector_env(mode, parallel):
    """One sub-env of three diverges (huge initial rate); the others run on, untouched (both
    kernel paths)."""
    n = 3
    cls_kwargs = dict(num_envs=n, max_episode_steps=None, autoreset_mode=mode, info_mode="full", parallel=parallel)
    venv, ref = ReorientVectorEnv(**cls_kwargs), ReorientVectorEnv(**cls_kwargs)
    venv.reset(seed=5)
    ref.reset(seed=5)
    venv.reset(options={"rate": (1e150, 1e150, 0.0), "reset_mask": np.array([False, True, False])})
    a = np.full((n, 3), 0.3)
    obs, reward, terminated, truncated, info = venv.step(a)
    robs, rreward, _, _, _ = ref.step(a)
    assert terminated.tolist() == [False, True, False] and not truncated.any()
    assert np.isfinite(obs).all() and np.isfinite(reward).all()
    np.testing.assert_array_equal(obs[[0, 2]], robs[[0, 2]])
    np.testing.assert_array_equal(reward[[0, 2]], rreward[[0, 2]])
    ended = info["final_info"] if mode == "SameStep" else info
    assert ended["is_failure"].tolist() == [False, True, False]
    assert ended["non_finite_state"][1] and ended["_non_finite_state"].tolist() == [False, True, False]
    q = ended["attitude"][1]
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    if mode == "SameStep":
        assert np.isfinite(info["final_obs"]).all()
    # no key when nothing diverged
    _, _, _, _, info2 = ref.step(a)
    assert "non_finite_state" not in info2


def test_non_finite_state_kernel_status():
    """The kernel's own status code, for code that reads it (``kernel.NONFINITE``)."""
    env = ReorientEnv(max_torque=(1e12,) * 3)
    env.reset(seed=0)
    env.step(np.ones(3))
    assert int(env._status[0]) == K.NONFINITE and K.NONFINITE != K.FAILURE


# --- command lines ------------------------------------------------------------------------------
# (module, argv, text the message must contain); each exits with status 2 before doing any work.
TRAIN = ["--algo", "ppo", "--env", REORIENT]
CLI = [
    ("agents.train", TRAIN + ["--n-timesteps", "nan"], "--n-timesteps"),
    ("agents.train", TRAIN + ["--n-timesteps", "-1"], "--n-timesteps"),
    ("agents.train", TRAIN + ["--n-timesteps", "inf"], "--n-timesteps"),
    ("agents.train", TRAIN + ["--n-envs", "0"], "--n-envs"),
    ("agents.train", TRAIN + ["--seed", "-1"], "--seed"),
    ("agents.train", TRAIN + ["--eval-episodes", "0"], "--eval-episodes"),
    ("agents.train", TRAIN + ["--eval-freq", "nan"], "--eval-freq"),
    ("agents.train", TRAIN + ["--checkpoint-freq", "-5"], "--checkpoint-freq"),
    ("agents.train", TRAIN + ["--time-budget", "0"], "--time-budget"),
    ("agents.train", TRAIN + ["--time-budget", "nan"], "--time-budget"),
    ("agents.train", TRAIN + ["--threads", "0"], "--threads"),
    ("agents.train", TRAIN + ["--run-name", "../../x"], "--run-name"),
    ("agents.train", TRAIN + ["--run-name", "a/b"], "--run-name"),
    ("agents.train", TRAIN + ["--output-dir", "/etc/passwd"], "--output-dir"),
    ("agents.train", TRAIN + ["--output-dir", "/etc/passwd/runs"], "--output-dir"),
    ("agents.train", TRAIN + ["--output-dir", "/proc/no-such/runs"], "--output-dir"),
    ("agents.train", TRAIN + ["--hyperparams-file", "/no/such.yml"], "--hyperparams-file"),
    ("agents.train", TRAIN + ["--hyperparams-file", "{bad_yaml}"], "--hyperparams-file"),
    ("agents.train", TRAIN + ["--hyperparams-file", "{list_yaml}"], "--hyperparams-file"),
    ("agents.train", TRAIN + ["--hyperparams-file", "{entry_yaml}"], "--hyperparams-file"),
    ("agents.train", TRAIN + ["--resume", "{bad_zip}"], "--resume"),
    ("agents.train", TRAIN + ["--resume", "/no/such.zip"], "--resume"),
    ("agents.train", TRAIN + ["--hyperparams", "learning_rate=abc"], "learning_rate"),
    ("agents.train", TRAIN + ["--hyperparams", "learning_rate=lin_abc"], "learning_rate"),
    ("agents.train", TRAIN + ["--hyperparams", "learning_rate=-3e-4"], "learning_rate"),
    ("agents.train", TRAIN + ["--hyperparams", "n_steps=0"], "n_steps"),
    ("agents.train", TRAIN + ["--hyperparams", "n_steps=2.5"], "n_steps"),
    ("agents.train", TRAIN + ["--hyperparams", "gamma=2"], "gamma"),
    ("agents.train", TRAIN + ["--hyperparams", "gamma=0"], "gamma"),
    ("agents.train", TRAIN + ["--hyperparams", "gae_lambda=1.5"], "gae_lambda"),
    ("agents.train", TRAIN + ["--hyperparams", "batch_size=0"], "batch_size"),
    ("agents.train", TRAIN + ["--hyperparams", "n_epochs=true"], "n_epochs"),
    ("agents.train", TRAIN + ["--hyperparams", "ent_coef=-0.1"], "ent_coef"),
    ("agents.train", TRAIN + ["--hyperparams", "clip_range=0"], "clip_range"),
    ("agents.train", TRAIN + ["--hyperparams", "max_grad_norm=nan"], "max_grad_norm"),
    ("agents.train", TRAIN + ["--hyperparams", "normalize=maybe"], "normalize"),
    ("agents.train", TRAIN + ["--hyperparams", "policy=NoSuchPolicy"], "policy"),
    ("agents.train", TRAIN + ["--hyperparams", "n_timesteps=abc"], "n_timesteps"),
    ("agents.train", TRAIN + ["--hyperparams", "curriculum=[{at: abc, env_kwargs: {}}]"], "curriculum"),
    ("agents.train", ["--algo", "sac", "--env", REORIENT, "--hyperparams", "tau=0"], "tau"),
    ("agents.train", ["--algo", "sac", "--env", REORIENT, "--hyperparams", "buffer_size=0"], "buffer_size"),
    ("agents.train", ["--algo", "sac", "--env", REORIENT, "--hyperparams", "train_freq=[1, hour]"], "train_freq"),
    ("agents.train", ["--algo", "sac", "--env", REORIENT, "--hyperparams", "gradient_steps=0"], "gradient_steps"),
    ("agents.train", ["--algo", "sac", "--env", REORIENT, "--hyperparams", "ent_coef=auto_x"], "ent_coef"),
    ("agents.train", TRAIN + ["--env-kwargs", "control_dt='0.2'"], "control_dt"),
    ("agents.train", TRAIN + ["--env-kwargs", "orbit_radius=1000"], "orbit_radius"),
    ("baselines.reproduce", ["--out", "/etc/passwd"], "--out"),
    ("baselines.reproduce", ["--out", "/etc/passwd/sub"], "--out"),
    ("baselines.reproduce", ["--out", "/proc/no-such/out"], "--out"),
    ("agents.trained_report", ["--out", "/no/such/folder"], "--out"),
    ("agents.trained_report", ["--out", "/etc/passwd"], "--out"),
    ("agents.trained_report", ["ship", "/no/such/run", "x"], "run_dir"),
    ("agents.trained_report", ["ship", "{run}", "../escape"], "name"),
    ("agents.trained_report", ["ship", "{run}", "x", "--checkpoint", "best"], "--checkpoint"),
    ("agents.trained_report", ["ship", "{run}", "x", "--checkpoint", "{bad_zip}"], "--checkpoint"),
    ("agents.trained_report", ["ship", "{bad_run}", "x"], "run_dir"),
    ("agents.learning_curves", ["/no/such/run"], "runs"),
    ("agents.learning_curves", ["{bad_run}"], "runs"),
    ("agents.learning_curves", ["{run}", "--out", "curves.txt"], "--out"),
    ("agents.learning_curves", ["{run}", "--out", "/etc/passwd/c.png"], "--out"),
    ("agents.learning_curves", ["{run}", "--label", "a", "--label", "b"], "--label"),
    ("agents.learning_curves", ["{run}", "--vline", "x:label"], "--vline"),
    ("agents.learning_curves", ["{run}", "--vline", "inf:label"], "--vline"),
    ("agents.learning_curves", [], "run dir"),
    ("agents.robust_check", ["--episodes", "0"], "--episodes"),
    ("agents.robust_check", ["--steps", "0"], "--steps"),
    ("agents.robust_check", ["--seed", "-1", "--episodes", "1", "--policy", "pid"], "--seed"),  # ran, then a traceback
    ("agents.robust_check", ["--hold-time", "inf", "--episodes", "1", "--policy", "pid"], "--hold-time"),  # traceback
    ("agents.robust_check", ["--hold-time", "nan"], "--hold-time"),
]


@pytest.fixture
def cli_files(tmp_path):
    """Files the CLI cases refer to: bad YAML, a corrupt zip, a run folder, a broken run folder."""
    (tmp_path / "bad.yml").write_text("default: [1, 2\n")
    (tmp_path / "list.yml").write_text("- 1\n- 2\n")
    (tmp_path / "entry.yml").write_text(f"default:\n  gamma: 0.9\n{REORIENT}: 3\n")
    (tmp_path / "bad.zip").write_bytes(b"PK\x03\x04 not really a zip")
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yml").write_text("algo: ppo\nenv_id: ScAttitude/Reorient-v0\nn_timesteps: 10\nn_envs: 1\nseed: 0\n")
    (run / "evaluations.csv").write_text(
        "timesteps,success_rate,mean_final_error_deg,mean_settle_ratio,mean_fuel,wall_time_s\n10,0.5,1.0,1.2,3.0,4\n"
    )
    bad_run = tmp_path / "bad_run"
    bad_run.mkdir()
    (bad_run / "evaluations.csv").write_text("timesteps\n")
    return {
        "bad_yaml": tmp_path / "bad.yml",
        "list_yaml": tmp_path / "list.yml",
        "entry_yaml": tmp_path / "entry.yml",
        "bad_zip": tmp_path / "bad.zip",
        "run": run,
        "bad_run": bad_run,
    }


@pytest.mark.parametrize(("module", "argv", "name"), CLI, ids=[f"cli-{m.split('.')[1]}-{n}" for m, _, n in CLI])
def test_bad_cli_input_exits_2_naming_the_flag(module, argv, name, cli_files, tmp_path, monkeypatch, capsys):
    import importlib

    monkeypatch.chdir(tmp_path)  # any output would land here: checked below
    mod = importlib.import_module(module)
    argv = [str(cli_files[a[1:-1]]) if a[1:-1] in cli_files and a[0] == "{" else a for a in argv]
    if module == "agents.train" and "--output-dir" not in argv:
        argv += ["--output-dir", str(tmp_path / "runs")]
    if module == "agents.trained_report" and argv[:1] == ["ship"]:
        monkeypatch.setattr(mod, "TRAINED", tmp_path / "trained")
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(SystemExit) as exc:
        mod.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert name in err.splitlines()[-1], err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no folder or file left behind


def test_train_failure_after_setup_leaves_no_run_folder(tmp_path, monkeypatch):
    """A run that fails once its folder exists (here: building the envs) removes that folder."""
    from agents import train

    def broken(*args, **kwargs):
        raise RuntimeError("envs could not be built")

    monkeypatch.setattr(train, "make_vec_env", broken)
    with pytest.raises(RuntimeError, match="envs could not be built"):
        train.main(TRAIN + ["--output-dir", str(tmp_path / "runs"), "--run-name", "r", "--n-timesteps", "64"])
    assert not (tmp_path / "runs" / "r").exists()


# --- the serial/parallel chooser on busy cores --------------------------------------------------
def _drive(chooser, cost, calls: int, t0: float = 0.0) -> tuple[list[float], float]:
    """Run ``calls`` steps with step times ``cost(path, call, first_of_burst)``; (time per path, end time)."""
    from sc_attitude_env.envs.vector import _PathChooser  # noqa: F401  (type of chooser)

    spent = [0.0, 0.0]
    t = t0
    last = None
    for k in range(calls):
        path = chooser.choose()
        dt = cost(path, k, path != last)
        chooser.record(path, dt)
        spent[path] += dt
        t += dt
        last = path
    return spent, t


def test_chooser_keeps_serial_when_a_core_is_busy():
    """Parallel steps 50x slower (a descheduled worker, the first of a burst slower still): the
    time spent re-measuring the parallel path stays within the chooser's budget (1 %)."""
    from sc_attitude_env.envs.vector import _PathChooser

    ch = _PathChooser()
    serial, parallel = 0.4e-3, 20e-3
    spent, total = _drive(ch, lambda p, k, first: serial if p == 0 else (3 * parallel if first else parallel), 200_000)
    assert ch.cost[0] == serial and ch.cost[1] == parallel
    assert spent[1] / total < 0.012, spent  # the previous fixed schedule (every 128 steps) spent ~60 %


def test_chooser_keeps_parallel_on_idle_cores_and_follows_load_changes():
    from sc_attitude_env.envs.vector import _PathChooser

    ch = _PathChooser()
    quiet = lambda p, k, first: 0.4e-3 if p == 0 else 0.22e-3  # noqa: E731
    spent, total = _drive(ch, quiet, 20_000)
    assert spent[0] / total < 0.02  # probes of the slower serial path: <= ~1 % (budget) + start-up
    # a busy process arrives: parallel becomes 50x slower; the chooser leaves it within a few probes
    busy = lambda p, k, first: 0.4e-3 if p == 0 else 20e-3  # noqa: E731
    _drive(ch, busy, 50)
    assert ch.choose() == 0 or ch.left > 0
    spent, total = _drive(ch, busy, 100_000)
    assert spent[1] / total < 0.02
    # and it goes away again: parallel wins back within a bounded number of steps
    for _ in range(100):
        spent, _ = _drive(ch, quiet, 1_000)
        if ch.cost[1] < ch.cost[0]:
            break
    assert ch.cost[1] < ch.cost[0] and ch.choose() in (0, 1)
    spent, total = _drive(ch, quiet, 5_000)
    assert spent[0] / total < 0.05


def test_non_finite_state_through_the_sb3_adapter():
    """SB3's infos carry ``non_finite_state`` only for the sub-env it happened to, as DummyVecEnv
    over single envs would."""
    from sc_attitude_env.sb3 import make_sb3_vec_env

    venv = make_sb3_vec_env(REORIENT, 3, 0, max_torque=(1e12,) * 3)
    venv.reset()
    obs, rewards, dones, infos = venv.step(np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]))
    assert dones.tolist() == [False, True, False] and np.isfinite(obs).all() and np.isfinite(rewards).all()
    assert infos[1]["is_failure"] and infos[1]["non_finite_state"] is True
    assert np.isfinite(infos[1]["terminal_observation"]).all()
    assert "non_finite_state" not in infos[0] and "non_finite_state" not in infos[2]


def test_step_after_truncation_is_documented_gymnasium_behaviour():
    """``TimeLimit`` (Gymnasium's wrapper) does not stop steps after a truncation; the env itself
    raises only after ``terminated`` (it cannot see the wrapper's step count). Documented."""
    env = gym.make(REORIENT, max_episode_steps=2)
    env.reset(seed=0)
    env.step(np.zeros(3))
    _, _, terminated, truncated, _ = env.step(np.zeros(3))
    assert truncated and not terminated
    _, _, _, truncated, _ = env.step(np.zeros(3))  # Gymnasium semantics: allowed, still truncated
    assert truncated
    assert "TimeLimit" in ReorientEnv.__doc__ and "ResetNeeded" in ReorientEnv.__doc__


# --- baselines (controllers built from an env) --------------------------------------------------
def _lyapunov(**kw):
    from baselines.lyapunov import LyapunovController

    return LyapunovController.from_env(ReorientEnv(), **kw)


def _orbital(**kw):
    from baselines.orbital import OrbitalController

    return OrbitalController.from_env(OrbitalEnv(), **kw)


def _slew(**kw):
    from baselines.slew import EigenaxisSlewController

    return EigenaxisSlewController.from_env(ReorientEnv(), **kw)


def _pid(**kw):
    from baselines.pid import QuaternionPIDController

    return QuaternionPIDController.from_env(ReorientEnv(), **kw)


def _mpc(**kw):
    from baselines.mpc import MPCController

    return MPCController.from_env(ReorientEnv(), **kw)  # the arguments are checked before CasADi is used


def _slew_wheels(h0):
    from baselines.slew import EigenaxisSlewController

    J, mt = np.diag([40.0, 20.0, 30.0]), np.ones(3)
    return EigenaxisSlewController(J, mt, 1.0, 0.2, wheel_axes=np.eye(3), wheel_capacity=8.0, wheel_initial_momentum=h0)


BASELINES = [
    (lambda: _lyapunov(alpha="1"), "alpha"),
    (lambda: _lyapunov(alpha=0.0), "alpha"),
    (lambda: _lyapunov(alpha=True), "alpha"),
    (lambda: _lyapunov(rho=1.5), "rho"),
    (lambda: _lyapunov(rho="x"), "rho"),
    (lambda: _lyapunov(K="30"), "K"),
    (lambda: _lyapunov(K=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]), "K"),
    (lambda: _lyapunov(K=-1.0), "K"),
    (lambda: _orbital(tau=0.0), "tau"),
    (lambda: _orbital(tau="2"), "tau"),
    (lambda: _orbital(gain=NAN), "gain"),
    (lambda: _slew(torque_margin=1.5), "torque_margin"),
    (lambda: _slew(rate_margin=0.0), "rate_margin"),
    (lambda: _slew(trim_damping="0.9"), "trim_damping"),
    (lambda: _slew(duration=-1.0), "duration"),
    # strings and booleans are not numbers; NaN weights and margins are rejected
    (lambda: _pid(ki="0.1"), "ki"),
    (lambda: _pid(ki=True), "ki"),
    (lambda: _pid(integral_zone="0.1"), "integral_zone"),
    (lambda: _pid(integral_limit=True), "integral_limit"),
    (lambda: _lyapunov(capacity_margin=NAN), "capacity_margin"),  # accepted without wheels
    (lambda: _pid(capacity_margin="0.9"), "capacity_margin"),
    (lambda: _mpc(n_intervals=2.5), "n_intervals"),  # not truncated to 2
    (lambda: _mpc(n_intervals=INF), "n_intervals"),  # not an OverflowError
    (lambda: _mpc(n_intervals=10**6), "n_intervals"),
    (lambda: _mpc(interval="2"), "interval"),
    (lambda: _mpc(interval=1e308), "interval"),  # not an OverflowError building the NLP
    (lambda: _mpc(q_att=NAN), "q_att"),
    (lambda: _mpc(q_rate=-1.0), "q_rate"),
    (lambda: _mpc(r=None), "r"),  # not a TypeError deep in CasADi
    (lambda: _mpc(q_final=True), "q_final"),
    (lambda: _mpc(rate_limit="0.5"), "rate_limit"),  # not a TypeError
    (lambda: _mpc(max_iter=-1), "max_iter"),  # not a RuntimeError from IPOPT
    (lambda: _mpc(max_iter="20"), "max_iter"),
    (lambda: _slew_wheels(["1", "0", "0"]), "wheel_initial_momentum"),
    (lambda: _slew_wheels([NAN, 0.0, 0.0]), "wheel_initial_momentum"),  # a NaN headroom is rejected
    (lambda: _slew_wheels([0.0, 0.0]), "wheel_initial_momentum"),
    (lambda: _slew(wheel_axes=np.eye(3)), "wheel_capacity"),  # axes without a capacity are rejected, not ignored
]


@pytest.mark.parametrize(("call", "name"), BASELINES, ids=[f"baseline-{n}" for _, n in BASELINES])
def test_bad_baseline_gains_rejected(call, name):
    _raises(ValueError, name, call)


def test_baseline_gains_at_the_float_limits_warn_nothing():
    """A gain of inf is a ValueError, not a RuntimeWarning and then an error; a huge finite one is
    checked without overflowing."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _raises(ValueError, "K", _lyapunov, K=INF)
        assert _lyapunov(K=1e308).K[0, 0] == 1e308


def test_chooser_recovers_from_a_bad_first_measurement():
    """The first serial timings are slow (the process was descheduled while they ran): the
    chooser starts on the parallel path but must come back to serial within a few probes, not
    stay on a 400x slower path for seconds."""
    from sc_attitude_env.envs.vector import _PathChooser

    ch = _PathChooser()
    calls = {"serial": 0}

    def cost(p, k, first):
        if p == 0:
            calls["serial"] += 1
            return 30e-3 if calls["serial"] <= 3 else 0.05e-3
        return 20e-3

    spent, total = _drive(ch, cost, 2_000)
    assert ch.cost[0] < ch.cost[1] and ch.choose() == 0 or ch.left > 0
    assert spent[1] < 0.5, spent  # seconds on the parallel path: a few probes, not the whole run


def test_non_finite_state_with_sensors_keeps_the_measurements():
    """Robust-v0, 20 sub-envs (a full block of 16 rows and a partial one), sub-env 1 diverges: its
    measured attitude, measured rate and gyro bias stay those of the step's start (and it draws no
    sensor noise); every other sub-env's step is that of a run without the diverged one."""
    robust = sc_attitude_env.ENV_IDS[3]
    n = 20
    kwargs = dict(num_envs=n, max_episode_steps=60, autoreset_mode="NextStep", info_mode="full")
    venv, ref = gym.make_vec(robust, **kwargs), gym.make_vec(robust, **kwargs)
    venv.reset(seed=5)
    ref.reset(seed=5)
    mask = np.zeros(n, dtype=bool)
    mask[1] = True
    _, info0 = venv.reset(options={"rate": (1e150, 1e150, 0.0), "reset_mask": mask})
    before = {k: info0[k][1].copy() for k in ("measured_attitude", "measured_rate", "gyro_bias")}
    pcg_before = venv.unwrapped._pcg[1].copy()
    a = np.full((n, 3), 0.3)
    obs, reward, terminated, _, info = venv.step(a)
    robs, rreward, _, _, rinfo = ref.step(a)
    assert terminated[1] and info["non_finite_state"][1]
    for k, v in before.items():
        np.testing.assert_array_equal(info[k][1], v)
    np.testing.assert_array_equal(venv.unwrapped._pcg[1], pcg_before)
    others = np.arange(n) != 1
    np.testing.assert_array_equal(obs[others], robs[others])
    np.testing.assert_array_equal(reward[others], rreward[others])
    for k in before:
        np.testing.assert_array_equal(info[k][others], rinfo[k][others])


_Q0, _W0, _J0 = np.array([1.0, 0.0, 0.0, 0.0]), np.zeros(3), np.diag([40.0, 20.0, 30.0])

CORE = [  # the public functions of sc_attitude_env.core: a ValueError, not a ZeroDivisionError, NaN or silence
    (lambda: SEN.gyro_coefficients(1e-4, 1e-6, 0.0), "dt"),
    (lambda: SEN.gyro_coefficients(1e-4, 1e-6, -1.0), "dt"),
    (lambda: SEN.gyro_coefficients(NAN, 1e-6, 0.2), "sigma_v"),
    (lambda: SEN.gyro_coefficients(1e-4, -1e-6, 0.2), "sigma_u"),
    (lambda: SEN.allan_deviation(np.ones(100), 0.0, np.array([1, 2])), "dt"),
    (lambda: SEN.allan_deviation(np.ones(100), 0.2, np.array([0])), "m"),
    (lambda: SEN.allan_deviation(np.ones(100), 0.2, np.array([51])), "m"),
    (lambda: SEN.allan_deviation([1.0, NAN, 2.0, 3.0], 0.2, [1]), "rate"),
    (lambda: DYN.orbital_rate(0.0), "radius"),
    (lambda: DYN.orbital_rate(NAN), "radius"),
    (lambda: DYN.orbital_rate(1e308), "radius"),  # R^3 overflows
    (lambda: DYN.orbital_rate(1e-120), "radius"),  # R^3 underflows to 0
    (lambda: DYN.orbital_rate(7e6, 0.0), "mu"),
    (lambda: DYN.gravity_gradient_coefficient(-7e6), "radius"),
    (lambda: DYN.derivatives(_Q0[None], _W0[None], np.zeros(3), np.diag([1.0, 1.0, 3.0])), "inertia"),
    (lambda: ACT.lag_factors(0.0, 1.0), "h"),
    (lambda: ACT.lag_factors(0.2, -1.0), "tau"),  # factors > 1: an unstable lag
    (lambda: WH.pyramid_axes(NAN), "elevation"),
    (lambda: WH.pyramid_axes(2.0), "elevation"),
    (lambda: WH.pyramid_axes(0.0), "elevation"),  # axes in a plane
    (lambda: WH.allocation_matrix(np.zeros((3, 3))), "A"),
    (lambda: WH.allocation_matrix(np.ones((4, 3))), "A"),
    (lambda: WH.allocation_matrix(np.ones((3, 4))), "A"),  # rank 1
    (lambda: SC.propagate(np.zeros(4), _W0, _J0, 0.2), "q"),
    (lambda: SC.propagate([1.0, NAN, 0.0, 0.0], _W0, _J0, 0.2), "q"),
    (lambda: SC.propagate(np.ones((2, 4)), _W0, _J0, 0.2), "q"),
    (lambda: SC.propagate(_Q0, [NAN, 0.0, 0.0], _J0, 0.2), "w"),
    (lambda: SC.propagate(_Q0, _W0, np.diag([1.0, 1.0, 3.0]), 0.2), "J"),
    (lambda: SC.propagate(_Q0, _W0, -_J0, 0.2), "J"),
    (lambda: SC.propagate(_Q0, _W0, _J0, -0.2), "dt"),
    (lambda: SC.propagate(_Q0, _W0, _J0, 0.2, 0), "n_substeps"),
    (lambda: SC.propagate(_Q0, _W0, _J0, 0.2, 2.5), "n_substeps"),
    (lambda: SC.derivatives(_Q0, _W0, np.diag([1.0, 1.0, 3.0])), "J"),
    (lambda: SC.wheel_params(0.0, 400.0), "inertia"),
    (lambda: SC.wheel_params(0.02, NAN), "max_speed"),
    (lambda: SC.wheel_params(0.02, 400.0, viscous=-1.0), "viscous"),
    (lambda: SC.wheel_params(0.02, 400.0, coulomb_speed=0.0), "coulomb_speed"),
]


@pytest.mark.parametrize(("call", "name"), CORE, ids=[f"core-{n}-{i}" for i, (_, n) in enumerate(CORE)])
def test_bad_input_to_core_functions_rejected(call, name):
    _raises(ValueError, name, call)


def test_core_functions_keep_their_numbers_on_valid_input():
    """The checks only reject: valid arguments give what the formulas give."""
    assert DYN.orbital_rate(7.07e6) == -math.sqrt(3.986004e14 / 7.07e6**3)
    assert DYN.gravity_gradient_coefficient(7.07e6) == 3.0 * 3.986004e14 / 7.07e6**3
    assert SEN.gyro_coefficients(1e-4, 1e-6, 0.2) == (1e-6 * math.sqrt(0.2), math.sqrt(1e-8 / 0.2 + 1e-12 * 0.2 / 12.0))
    assert ACT.lag_factors(0.1, 0.0) == (0.0, 0.0)
    assert ACT.lag_factors(0.2, 0.2) == (math.exp(-1.0), -math.expm1(-1.0))
    np.testing.assert_array_equal(WH.allocation_matrix(np.eye(3)), np.eye(3))
    q, w, _ = SC.propagate([2.0, 0.0, 0.0, 0.0], _W0, _J0, 0.2)  # a non-unit q is accepted (the step normalises)
    np.testing.assert_array_equal(q, [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(w, _W0)
