"""Every registered policy on the realistic envs: built with ``from_env`` (or the trained agents'
adapters) from the nominal config, it reads the env's observation through its exported layout
(``env.unwrapped.obs_layout``) and runs one episode on each env id and each effect's config;
trained networks are fed the slice of the observation they were trained on and refuse what they
cannot read."""

from __future__ import annotations

import numpy as np
import pytest

import sc_attitude_env  # noqa: F401
from agents.policies import (
    BASELINES,
    NEEDS_CASADI,
    SB3Policy,
    history_length,
    observation_indices,
    resolve_policy,
    trained_agents,
)
from agents.suites import Scenario
from baselines.optimal import INSTALL_HINT, is_available
from sc_attitude_env.envs.layout import core_observation_layout

CASES = {
    "reorient": ("ScAttitude/Reorient-v0", {}),
    "orbital": ("ScAttitude/Orbital-v0", {}),
    "wheels-id": ("ScAttitude/ReorientWheels-v0", {}),
    "robust-id": ("ScAttitude/Robust-v0", {}),
    "pyramid": ("ScAttitude/Reorient-v0", {"wheels": "pyramid"}),
    "lag-delay": ("ScAttitude/Reorient-v0", {"actuator_lag": 0.5, "actuator_delay": 1}),
    "sensors": ("ScAttitude/Reorient-v0", {"star_tracker_sigma": 10.0, "gyro_arw": 1e-4, "gyro_bias_sigma": 1e-4}),
    "fault": ("ScAttitude/Reorient-v0", {"fault_probability": 1.0, "fault_time": 2.0}),
    "history": ("ScAttitude/Reorient-v0", {"history_length": 3}),
    "wheels-history": ("ScAttitude/ReorientWheels-v0", {"history_length": 2}),
    "orbital-history": ("ScAttitude/Orbital-v0", {"history_length": 2}),
}


class Recorder:
    """A stand-in trained model with a ``(dim,)`` observation: records what it is fed, acts zero."""

    def __init__(self, dim: int):
        import gymnasium as gym

        self.observation_space = gym.spaces.Box(-1, 1, (dim,))

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.seen = np.array(observation)
        return np.zeros(observation.shape[:-1] + (3,), np.float32), state


INERTIAL_ONLY = {"lyapunov", "unwinding", "eigenaxis", "optimal", "mpc", "pid"}
TRAINED = {
    name: ("ScAttitude/Orbital-v0" if "orbital" in name else "ScAttitude/Reorient-v0") for name in trained_agents()
}
POLICIES = list(BASELINES) + list(TRAINED)


def _scenario(case: str, name: str) -> Scenario:
    env_id, config = CASES[case]
    steps = 15 if name == "mpc" else 120  # the MPC (15-25 ms a step) only shows that it runs
    return Scenario(f"{case}-000", env_id, {**config, "initial_angle": (0.6, 0.6)}, {}, 0, steps, rest_to_rest=True)


def _expected_applicable(case: str, name: str) -> bool:
    orbital = CASES[case][0] == "ScAttitude/Orbital-v0"
    if name in TRAINED:
        return (TRAINED[name] == "ScAttitude/Orbital-v0") == orbital
    return not (orbital and name in INERTIAL_ONLY)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("name", POLICIES)
def test_every_policy_runs_one_episode_on_every_env(name, case):
    if name in NEEDS_CASADI and not is_available():
        pytest.skip(INSTALL_HINT)
    spec = resolve_policy(name)
    sc = _scenario(case, name)
    assert spec.is_applicable(sc) == _expected_applicable(case, name)
    if not spec.is_applicable(sc):
        return
    env = sc.make_env(spec.required_env_kwargs)
    layout = env.unwrapped.obs_layout
    policy = spec.build(env, sc)
    if name in BASELINES:
        assert policy.obs_layout == layout and policy.obs_dim == layout.dim
    obs, _ = env.reset(seed=0)
    state, start, steps = None, np.array([True]), 0
    while True:
        action, state = policy.predict(obs, state, start)
        assert action.shape == (3,) and np.all(np.isfinite(action)) and np.all(np.abs(action) <= 1.0)
        start = np.array([False])
        obs, _, term, trunc, info = env.step(action)
        steps += 1
        if term or trunc:
            break
    assert steps >= 1
    if case in ("reorient", "orbital", "wheels-id", "pyramid", "history", "wheels-history", "orbital-history"):
        if name != "mpc":  # a noiseless 34 deg slew: every policy reaches the target
            assert info["is_success"], (name, case, steps)


def test_trained_networks_are_fed_their_training_slice():
    """A Reorient-v0 network on a wheel env with history gets exactly the 7 entries it was trained on."""
    import gymnasium as gym

    env = gym.make("ScAttitude/ReorientWheels-v0", history_length=2)
    lay = env.unwrapped.obs_layout
    idx = observation_indices(core_observation_layout(False), lay)
    np.testing.assert_array_equal(idx, np.arange(7))
    assert lay.dim == 10 + 2 * (10 + 3)

    model = Recorder(7)
    adapted = SB3Policy(model, name="rec").for_env(env)
    obs, _ = env.reset(seed=1)
    adapted.predict(obs)
    np.testing.assert_array_equal(model.seen, obs[:7])
    batch = np.stack([obs, obs])
    adapted.predict(batch)
    assert model.seen.shape == (2, 7)
    # the same network on its own env is used unwrapped
    assert SB3Policy(model, name="rec").for_env(gym.make("ScAttitude/Reorient-v0")).__class__ is SB3Policy


def test_trained_networks_refuse_another_frame_or_a_missing_field():
    import gymnasium as gym

    from sc_attitude_env.envs.config import Frame

    class Net:
        def __init__(self, n):
            self.observation_space = gym.spaces.Box(-1, 1, (n,))

    with pytest.raises(ValueError, match="trained in the inertial frame; the env's frame is 'orbital'"):
        SB3Policy(Net(7), name="r").for_env(gym.make("ScAttitude/Orbital-v0"))
    with pytest.raises(ValueError, match="trained in the orbital frame; the env's frame is 'inertial'"):
        SB3Policy(Net(13), name="o").for_env(gym.make("ScAttitude/ReorientWheels-v0"))
    wheels = gym.make("ScAttitude/ReorientWheels-v0").unwrapped.obs_layout
    pyramid = gym.make("ScAttitude/Reorient-v0", wheels="pyramid")
    with pytest.raises(ValueError, match="'wheel_momentum' \\(3 entries\\).*has 4 entries"):
        SB3Policy(Net(10), name="w").for_env(pyramid, Frame.INERTIAL, wheels)


def test_baselines_refuse_an_observation_without_their_fields():
    import gymnasium as gym

    from baselines import LyapunovController, OrbitalController

    ctrl = LyapunovController.from_env(gym.make("ScAttitude/Reorient-v0"))
    bad = core_observation_layout(False).extended(())
    from sc_attitude_env.envs.layout import Field, Layout

    with pytest.raises(ValueError, match="reads the observation field 'rate'"):
        ctrl.use_observation_layout(Layout((Field("error_quaternion", 4), Field("rate", 2))))
    orbital = OrbitalController.from_env(gym.make("ScAttitude/Orbital-v0"))
    with pytest.raises(ValueError, match="orbital frame\\) reads the observation field 'local_vertical'"):
        orbital.use_observation_layout(bad)
    with pytest.raises(ValueError, match="observation must have shape \\(7,\\)"):
        ctrl.predict(np.zeros(10, np.float32))


def test_history_networks_get_each_past_frame_and_zero_wheel_momenta_on_torquers():
    """A network trained on a 4-wheel pyramid with a 2-step history, on Reorient-v0 (no wheels) with
    the same history: each of its 3 frames is the env's frame with zero wheel momenta, the past
    actions copied; another history length or a wheel field of another size is refused."""
    import gymnasium as gym

    from sc_attitude_env.envs.config import Frame

    trained = gym.make("ScAttitude/Reorient-v0", wheels="pyramid", history_length=2).unwrapped.obs_layout
    assert trained.dim == 11 * 3 + 6 and history_length(trained) == 2
    env = gym.make("ScAttitude/Reorient-v0", history_length=2)
    lay = env.unwrapped.obs_layout
    assert lay.dim == 7 * 3 + 6
    idx = observation_indices(trained, lay)
    frame = [0, 1, 2, 3, 4, 5, 6, -1, -1, -1, -1]
    expect = frame + [i + 7 if i >= 0 else -1 for i in frame] + [i + 14 if i >= 0 else -1 for i in frame]
    np.testing.assert_array_equal(idx, expect + [21, 22, 23, 24, 25, 26])

    model = Recorder(trained.dim)
    adapted = SB3Policy(model, name="rec").for_env(env, Frame.INERTIAL, trained)
    obs, _ = env.reset(seed=3)
    for _ in range(3):  # a non-trivial history
        obs, *_ = env.step(np.array([0.5, -0.25, 1.0], np.float32))
    adapted.predict(np.stack([obs, obs]))
    seen = model.seen
    assert seen.shape == (2, trained.dim)
    for j in range(3):
        np.testing.assert_array_equal(seen[:, 11 * j : 11 * j + 7], np.stack([obs[7 * j : 7 * j + 7]] * 2))
        assert np.all(seen[:, 11 * j + 7 : 11 * j + 11] == 0.0)
    np.testing.assert_array_equal(seen[0, 33:], obs[21:])
    assert np.all(obs[21:24] == np.array([0.5, -0.25, 1.0], np.float32))
    with pytest.raises(ValueError, match="observation history of 2 steps; the env's observation has 0"):
        observation_indices(trained, gym.make("ScAttitude/Reorient-v0").unwrapped.obs_layout)
    with pytest.raises(
        ValueError, match="history of 2 steps; the env's observation has 3 \\(make it with history_length=2"
    ):
        observation_indices(trained, gym.make("ScAttitude/Reorient-v0", history_length=3).unwrapped.obs_layout)
    three = gym.make("ScAttitude/ReorientWheels-v0", history_length=2).unwrapped.obs_layout
    with pytest.raises(ValueError, match="'wheel_momentum' \\(4 entries\\).*has 3 entries"):
        observation_indices(trained, three)


def test_pyramid_networks_get_the_wheel_momenta_of_other_wheels_through_the_body_momentum():
    """A network trained on the 4-wheel pyramid (2-step history), flown on 3 orthogonal wheels with
    the same history: each frame's 4 wheel entries are ``A_p+ A_o obs_3`` (the pyramid momenta
    that store the same body momentum), the rest mapped by name; on its own pyramid it is used
    unwrapped, and a pyramid of another angle is mapped too."""
    import gymnasium as gym

    from agents.policies import WheelMix, needs_wheel_mix, training_wheels
    from sc_attitude_env.core.wheels import pyramid_axes
    from sc_attitude_env.envs.config import Frame

    kw = {"wheels": "pyramid", "history_length": 2}
    trained_env = gym.make("ScAttitude/Reorient-v0", **kw)
    trained = trained_env.unwrapped.obs_layout
    wheels = training_wheels("ScAttitude/Reorient-v0", kw)
    np.testing.assert_array_equal(wheels[0], pyramid_axes())
    assert wheels[1] == pytest.approx(8.0) and training_wheels("ScAttitude/Reorient-v0", {}) is None

    model = Recorder(trained.dim)
    assert SB3Policy(model, name="rec").for_env(trained_env, Frame.INERTIAL, trained, wheels).__class__ is SB3Policy
    env = gym.make("ScAttitude/ReorientWheels-v0", history_length=2)
    assert needs_wheel_mix(wheels, env.unwrapped.config)
    adapted = SB3Policy(model, name="rec").for_env(env, Frame.INERTIAL, trained, wheels)
    obs, _ = env.reset(seed=4)
    for a in ([1.0, -0.5, 0.25], [0.5, 1.0, -1.0], [-0.2, 0.3, 1.0]):  # wheels spun up, a real history
        obs, *_ = env.step(np.array(a, np.float32))
    adapted.predict(obs[None])
    seen = model.seen[0]
    M = np.linalg.pinv(pyramid_axes())  # A_o = I, equal capacities
    for j in range(3):
        o3 = obs[10 * j : 10 * j + 10]
        np.testing.assert_array_equal(seen[11 * j : 11 * j + 7], o3[:7])
        np.testing.assert_allclose(seen[11 * j + 7 : 11 * j + 11], M @ o3[7:10], rtol=1e-6, atol=1e-7)
        # the same body momentum: A_p obs_4 = A_o obs_3
        np.testing.assert_allclose(pyramid_axes() @ seen[11 * j + 7 : 11 * j + 11], o3[7:10], atol=1e-6)
    assert np.abs(obs[7:10]).min() > 0.005  # the check is not on zeros
    np.testing.assert_array_equal(seen[33:], obs[30:])
    tilted = gym.make("ScAttitude/Reorient-v0", wheel_pyramid_angle=0.5, **kw)
    mixed = SB3Policy(model, name="rec").for_env(tilted, Frame.INERTIAL, trained, wheels)
    assert len(mixed.mixes) == 3 and mixed.mixes[0].matrix.shape == (4, 4)
    np.testing.assert_allclose(
        mixed.mixes[0].matrix, WheelMix.matrix_for(pyramid_axes(), 8.0, pyramid_axes(0.5), 8.0), atol=1e-15
    )
    # without the training wheels the layouts alone still refuse another wheel count
    with pytest.raises(ValueError, match="'wheel_momentum' \\(4 entries\\).*has 3 entries"):
        SB3Policy(model, name="rec").for_env(env, Frame.INERTIAL, trained)
