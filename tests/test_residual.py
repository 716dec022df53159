"""Residual agent on the eigenaxis slew (agents.residual): the batched law equals the controller, the
wrapper and the policy compose ``clip(u_eig + s r)``, an untrained residual agent flies the eigenaxis
slew, and a trained zip is scored by the harness with no extra flag."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

import sc_attitude_env  # noqa: E402,F401
from agents.residual import (  # noqa: E402
    EigenaxisBase,
    ResidualActorCriticPolicy,
    ResidualAgent,
    ResidualPolicy,
    ResidualVecEnv,
    check_residual,
    residual_of,
)
from baselines.slew import EigenaxisSlewController  # noqa: E402

ENV = "ScAttitude/Reorient-v0"


def _envs(n: int, seed: int = 10, **kwargs):
    envs = [gym.make(ENV, hold_time=60.0, **kwargs) for _ in range(n)]  # no success termination in 200 steps
    obs = np.stack([env.reset(seed=seed + i)[0] for i, env in enumerate(envs)])
    return envs, obs


class _Constant:
    """A stand-in network: ``predict`` returns a fixed residual for every env, records what it was fed."""

    def __init__(self, r):
        self.r = np.asarray(r, dtype=np.float32)
        self.fed = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.fed.append(np.array(obs))
        return np.broadcast_to(self.r, (obs.shape[0], 3)).copy(), state


def test_batched_law_equals_the_controller_step_by_step():
    envs, obs = _envs(5)
    ctl = EigenaxisSlewController.from_env(envs[0])
    base = EigenaxisBase(ctl)
    state, bstate, starts = None, None, np.ones(5, dtype=bool)
    for step in range(200):  # the slew (~15 s) and the hold after it
        if step == 120:  # a new episode in env 2: replanned at its first observation
            obs[2] = envs[2].reset(seed=99)[0]
            starts[2] = True
        a, state = ctl.predict(obs, state, starts)
        bstate = base.start(obs, starts, bstate)
        np.testing.assert_array_equal(base.action(obs, bstate), a)
        bstate = base.advance(bstate)
        starts[:] = False
        obs = np.stack([env.step(a[i])[0] for i, env in enumerate(envs)])


@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_policy_composes_clip_of_base_plus_scaled_residual(scale):
    envs, obs = _envs(4)
    ctl = EigenaxisSlewController.from_env(envs[0])
    r = np.array([0.3, -0.7, 1.5], dtype=np.float32)  # the last entry beyond the box: clipped to 1
    net = _Constant(r)
    policy = ResidualPolicy(net, EigenaxisBase(ctl), scale)
    u, _ = ctl.predict(obs)
    a, state = policy.predict(obs)
    expected = np.clip(u.astype(np.float64) + scale * np.clip(r, -1, 1), -1, 1).astype(np.float32)
    np.testing.assert_array_equal(a, expected)
    np.testing.assert_array_equal(net.fed[0], np.concatenate([obs, u], axis=1).astype(np.float32))
    assert state[1].tolist() == [1, 1, 1, 1]  # the clock advanced
    one, _ = policy.predict(obs[0])  # a single observation
    assert one.shape == (3,)


def test_zero_residual_flies_the_eigenaxis_slew_through_the_native_vector_env():
    from sc_attitude_env.sb3 import make_sb3_vec_env

    n = 4
    venv = make_sb3_vec_env(ENV, n, 7)
    envs = [gym.make(ENV) for _ in range(n)]
    base = EigenaxisBase.from_env(envs[0])
    wrapped = ResidualVecEnv(venv, base, 1.0)
    assert wrapped.observation_space.shape == (10,) and wrapped.action_space.shape == (3,)
    obs = wrapped.reset()
    ref = np.stack([env.reset(seed=7 + i)[0] for i, env in enumerate(envs)])  # the adapter's seeds
    np.testing.assert_allclose(obs[:, :7], ref, atol=1e-6)
    ctl = EigenaxisSlewController.from_env(envs[0])
    state, done_any = None, False
    for _ in range(150):
        u, state = ctl.predict(obs[:, :7], state, np.zeros(n, bool) if state is not None else None)
        np.testing.assert_array_equal(obs[:, 7:], u)  # the observation carries the law's action
        obs, _, dones, infos = wrapped.step(np.zeros((n, 3), dtype=np.float32))
        for i in np.flatnonzero(dones):
            done_any = True
            assert infos[i]["is_success"] if "is_success" in infos[i] else True
            assert infos[i]["terminal_observation"].shape == (10,)
        if dones.any():  # replanned from the next episode's first observation
            state = np.array(state, dtype=object)
            for i in np.flatnonzero(dones):
                state[i] = ctl.plan(obs[i, :7])
    assert done_any  # the eigenaxis slew succeeds (and the episode ends) within 150 steps
    wrapped.close()


def test_check_residual():
    assert check_residual(None) is None
    assert check_residual({"base": "eigenaxis"}) == {"base": "eigenaxis", "scale": 1.0}
    assert check_residual({"scale": 2}) == {"base": "eigenaxis", "scale": 2.0}
    for bad, msg in (
        ({"base": "lyapunov"}, "base must be one of"),
        ({"scale": 0}, "scale must be a number in"),
        ({"scale": 3.0}, "scale must be a number in"),
        ({"scale": True}, "scale must be a number in"),
        ({"gain": 1}, "must be a mapping"),
        ("eigenaxis", "must be a mapping"),
    ):
        with pytest.raises(ValueError, match=msg):
            check_residual(bad)


def _tiny_run(tmp_path, *extra):
    from agents import train

    argv = [
        "--algo", "ppo", "--env", ENV, "--seed", "3", "--output-dir", str(tmp_path), "--run-name", "res",
        "--no-progress-bar", "--eval-episodes", "2", "--n-timesteps", "256", "--n-envs", "2",
        "--eval-freq", "128", "--checkpoint-freq", "0", "--vec-env", "native",
        "--hyperparams", "n_steps=64", "batch_size=64", "n_epochs=1", "residual={base: eigenaxis, scale: 2.0}",
        *extra,
    ]  # fmt: skip
    train.main(argv)
    return tmp_path / "res"


def test_trained_residual_zip_is_scored_as_is_and_untrained_equals_eigenaxis(tmp_path):
    """A residual run records ``residual`` in its config and model; the harness's loader builds the
    residual policy from the zip alone; with the action head at its zero start the agent's episodes
    are the eigenaxis baseline's."""
    from stable_baselines3 import PPO

    from agents.evaluate import evaluate
    from agents.policies import resolve_policy

    run = _tiny_run(tmp_path)
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["hyperparams"]["residual"] == {"base": "eigenaxis", "scale": 2.0}
    model = PPO.load(run / "model.zip", device="cpu")
    assert isinstance(model.policy, ResidualActorCriticPolicy)
    assert residual_of(model) == {"base": "eigenaxis", "scale": 2.0}
    spec = resolve_policy(str(run / "model.zip"))
    env = gym.make(ENV)
    policy = spec.build(env, None)
    assert isinstance(policy, ResidualPolicy) and policy.scale == 2.0
    res = evaluate(spec, "slew", episodes=2, keep_history=False).summary()
    assert res["n_episodes"] == 2 and res["n_errors"] == 0

    # zero the action head: the agent is the eigenaxis law (the untrained start)
    import torch

    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.zero_()
    model.save(tmp_path / "zero.zip")
    ours = evaluate(str(tmp_path / "zero.zip"), "slew", episodes=3, keep_history=False)
    eig = evaluate("eigenaxis", "slew", episodes=3, keep_history=False)
    for a, b in zip(ours.episodes, eig.episodes):
        assert a.metrics["settle_time"] == b.metrics["settle_time"]
        assert a.metrics["fuel"] == b.metrics["fuel"]


def test_fresh_residual_policy_starts_at_zero_residual():
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(ENV, n_envs=1)
    wrapped = ResidualVecEnv(venv, EigenaxisBase.from_env(gym.make(ENV)), 1.0)
    model = PPO(ResidualActorCriticPolicy, wrapped, n_steps=16, batch_size=16, device="cpu")
    obs = wrapped.reset()
    act, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(act, np.zeros_like(act))


def test_residual_applies_to_rest_to_rest_inertial_slews_only(tmp_path):
    from agents.suites import get_suite

    agent = ResidualAgent(_Constant([0.0, 0.0, 0.0]), 1.0)
    spec = agent.spec()
    slew = get_suite("slew").scenarios[0]
    assert spec.is_applicable(slew)
    orbital = get_suite("orbital").scenarios[0]
    assert not spec.is_applicable(orbital) and "inertial" in spec.na_reason(orbital)
    spinning = dataclasses.replace(slew, rest_to_rest=False)
    assert not spec.is_applicable(spinning) and "rest-to-rest" in spec.na_reason(spinning)


def test_bad_residual_config(capsys):
    from agents import train

    for extra, msg in (
        (["--algo", "sac", "--hyperparams", "residual={base: eigenaxis}"], "residual is for PPO"),
        (["--algo", "ppo", "--hyperparams", "residual={scale: 5}"], "scale must be a number in"),
    ):
        with pytest.raises(SystemExit) as exc:
            train.main(["--env", ENV, *extra])
        assert exc.value.code == 2
        assert msg in capsys.readouterr().err


def test_base_kwargs_are_saved_in_the_model_and_rebuilt_by_the_loader(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    from agents.evaluate import evaluate
    from agents.policies import resolve_policy

    venv = make_vec_env(ENV, n_envs=1)
    base = EigenaxisBase.from_env(gym.make(ENV), torque_margin=1.0)
    wrapped = ResidualVecEnv(venv, base, 1.0)
    kw = {"residual_base_kwargs": {"torque_margin": 1.0}}
    model = PPO(ResidualActorCriticPolicy, wrapped, n_steps=16, batch_size=16, device="cpu", policy_kwargs=kw)
    model.save(tmp_path / "m.zip")
    spec = resolve_policy(str(tmp_path / "m.zip"))
    assert "torque_margin 1" in spec.description
    policy = spec.build(gym.make(ENV), None)
    assert policy.base.controller.torque_margin == 1.0
    ours = evaluate(spec, "slew", episodes=2, keep_history=False)
    law = EigenaxisSlewController
    import dataclasses as dc

    from agents.policies import baseline_spec

    eig = dc.replace(baseline_spec("eigenaxis"), build=lambda env, sc: law.from_env(env, torque_margin=1.0))
    ref = evaluate(eig, "slew", episodes=2, keep_history=False)
    for a, b in zip(ours.episodes, ref.episodes):
        assert a.metrics["settle_time"] == b.metrics["settle_time"] and a.metrics["fuel"] == b.metrics["fuel"]
    with pytest.raises(ValueError, match="base_kwargs"):
        check_residual({"base_kwargs": {"torque_margin": 2.0}})
    with pytest.raises(ValueError, match="base_kwargs must be a mapping of"):
        check_residual({"base_kwargs": {"duration": 5.0}})


def test_trained_report_says_a_residual_agent_is_one():
    from agents.trained_report import _residual_lines

    cfg = {"hyperparams": {"residual": {"base": "eigenaxis", "scale": 1.0, "base_kwargs": {"torque_margin": 1.0}}}}
    (line,) = _residual_lines(cfg)
    assert "residual on the eigenaxis slew law" in line and "torque_margin=1" in line
    assert _residual_lines({"hyperparams": {"gamma": 0.99}}) == []


def test_agent_trained_on_wheels_is_fed_zero_or_mixed_wheel_momenta_on_other_envs():
    """A residual trained on the pyramid: on ideal torquers its wheel-momentum entries are zero (not
    another entry of the observation), on 3 orthogonal wheels they are the WheelMix of the env's."""
    from agents.policies import WheelMix, training_layout, training_wheels
    from sc_attitude_env.envs.layout import observation_layout

    kw = {"wheels": "pyramid"}
    wheels = training_wheels("ScAttitude/ReorientWheels-v0", kw)
    _, layout = training_layout("ScAttitude/ReorientWheels-v0", kw, (11,))
    assert layout is not None and layout.size("wheel_momentum") == 4
    net = _Constant([0.0, 0.0, 0.0])
    agent = ResidualAgent(net, 1.0, layout, wheels=wheels)
    env = gym.make(ENV)
    obs = env.reset(seed=3, options={"rate": np.array([0.01, -0.02, 0.03])})[0]
    assert obs[-1] != 0.0  # the entry a -1 index would have read
    agent.for_env(env).predict(obs)
    fed = net.fed[-1][0]
    sl = layout.slice("wheel_momentum")
    np.testing.assert_array_equal(fed[sl], np.zeros(4, np.float32))
    np.testing.assert_array_equal(fed[: sl.start], obs[: sl.start].astype(np.float32))
    orth = gym.make("ScAttitude/ReorientWheels-v0", wheels="orthogonal", wheel_initial_momentum=(2.0, -1.0, 0.5))
    obs = orth.reset(seed=3)[0]
    agent.for_env(orth).predict(obs)
    cfg = orth.unwrapped.config
    M = WheelMix.matrix_for(wheels[0], wheels[1], cfg.wheel_axes_matrix, cfg.wheel_capacity)
    e = observation_layout(cfg).slice("wheel_momentum")
    np.testing.assert_allclose(net.fed[-1][0][sl], M @ obs[e], rtol=1e-6, atol=1e-7)
    assert np.any(net.fed[-1][0][sl] != 0.0)


# -- the base's optional loops (agents.residual.BaseLoops) --------------------------------------------
WHEELS_ENV = "ScAttitude/ReorientWheels-v0"
LOOPS = {"integral_gain": 0.03, "wheel_loop_gain": 0.3, "wheel_loop_limit": 0.5}


class _Zero:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros((obs.shape[0], 3), dtype=np.float32), state


def test_loops_validate_and_default_off():
    from agents.residual import BaseLoops, split_base_kwargs

    assert not BaseLoops().active
    law, loops = split_base_kwargs({"torque_margin": 0.6, "capacity_margin": 0.5, **LOOPS})
    assert law == {"torque_margin": 0.6, "capacity_margin": 0.5}
    assert loops.integral and loops.wheel_loop and loops.integral_gain == 0.03
    spec = check_residual({"base_kwargs": {"capacity_margin": 0.5, **LOOPS}})
    assert spec["base_kwargs"]["wheel_loop_gain"] == 0.3
    for bad, msg in (
        ({"integral_gain": -1.0}, "integral_gain must be"),
        ({"wheel_loop_gain": 2.0}, "wheel_loop_gain must be"),
        ({"integral_zone": 0.0}, "integral_zone must be"),
        ({"capacity_margin": 0.0}, "capacity_margin"),
    ):
        with pytest.raises(ValueError, match=msg):
            check_residual({"base_kwargs": bad})
    # off: the state is the law's (tracks, steps), as before
    envs, obs = _envs(2)
    base = EigenaxisBase.from_env(envs[0])
    assert base.loops is None and len(base.start(obs, np.ones(2, bool))) == 2


def test_wheel_loop_makes_up_a_failed_wheels_shortfall():
    """Pyramid with wheel 0 off from t = 0: the env's pseudo-inverse allocation delivers only 0.25 of
    a command along that wheel's axis; the loop, measuring the delivered torque from the wheel
    momenta, brings it to the requested torque (by a factor 1 - 0.5 * 0.25 per step there)."""
    env = gym.make(WHEELS_ENV, wheels="pyramid", fault_probability=1.0, fault_actuator=0, fault_time=(0.0, 0.0))
    base = EigenaxisBase.from_env(env, wheel_loop_gain=0.5, wheel_loop_limit=1.0)
    assert base.loops.wheel_loop and base.n_wheels == 4
    A = base.wheels[0]
    obs, _ = env.reset(seed=1)
    request = 0.3 * A[:, 0]  # along the failed wheel's axis: the weak direction
    state, h_prev, delivered = base.start(obs[None, :], np.ones(1, bool)), None, []
    for _ in range(60):
        action = base.controller.normalise(request[None, :] + state[3])
        state = base.advance(state, obs[None, :], action)
        obs, *_ = env.step(action[0])
        state = base.start(obs[None, :], np.zeros(1, bool), state)
        h = base._momenta(base.controller.split(obs[None, :]))
        if h_prev is not None:
            delivered.append((-(h - h_prev) @ A.T / base.controller.control_dt)[0])
        h_prev = h
    shortfall = [float(np.linalg.norm(d - request)) for d in delivered]
    assert shortfall[0] > 0.5 * np.linalg.norm(request)  # the allocation alone: 0.25 of it
    assert shortfall[-1] < 1e-2 * np.linalg.norm(request)


def test_integral_removes_the_disturbance_offset():
    """A constant body torque of 10 % of the bound on every axis: the law's trim settles ~2 deg off
    (outside the 1 deg tolerance), with the integral it holds inside."""
    from agents.evaluate.runner import run_batch

    def final_error(**kw):
        env = gym.make(ENV, hold_time=60.0, disturbance_body_bias=(0.1, -0.1, 0.1))
        policy = ResidualPolicy(_Zero(), EigenaxisBase.from_env(gym.make(ENV), **kw))
        (res,) = run_batch(policy, [env], [{"seed": 4}], ["d"])
        return float(np.degrees(res.history.error_angle[-1]))

    assert final_error() > 1.0
    assert final_error(integral_gain=0.03) < 0.1


def test_wrapper_and_policy_fly_the_same_base_with_loops():
    """Training (ResidualVecEnv over the native vector env) and scoring (ResidualPolicy) give the
    same actions with both loops on, on a pyramid whose wheel sticks mid-slew."""
    from sc_attitude_env.sb3 import make_sb3_vec_env

    kw = dict(wheels="pyramid", hold_time=60.0, fault_probability=1.0, fault_mode="stuck", fault_stuck_level=0.2,
              fault_time=(3.0, 6.0))  # fmt: skip
    n = 2
    venv = make_sb3_vec_env(WHEELS_ENV, n, 7, **kw)
    base_kw = {"torque_margin": 0.6, "capacity_margin": 0.5, **LOOPS}
    wrapped = ResidualVecEnv(venv, EigenaxisBase.from_env(gym.make(WHEELS_ENV, **kw), **base_kw), 1.0)
    envs = [gym.make(WHEELS_ENV, **kw) for _ in range(n)]
    obs = np.stack([env.reset(seed=7 + i)[0] for i, env in enumerate(envs)])
    policy = ResidualAgent(_Zero(), 1.0, base_kwargs=base_kw).for_env(envs[0])
    wobs = wrapped.reset()
    state, start = None, np.ones(n, bool)
    for _ in range(80):
        a, state = policy.predict(obs, state, start)
        start[:] = False
        np.testing.assert_allclose(wobs[:, -3:], a, atol=1e-6)
        wobs, *_ = wrapped.step(np.zeros((n, 3), dtype=np.float32))
        obs = np.stack([env.step(a[i])[0] for i, env in enumerate(envs)])
    assert np.any(state[3] != 0.0)  # the wheel loop acted
    wrapped.close()


def test_ppo_robust_loops_config_resolves_and_builds_its_base():
    """The measured robust-residual config stays valid: its base on Robust-v0 (history 4) has both loops."""
    from agents import train

    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", "ScAttitude/Robust-v0", "--hyperparams-file",
         str(train.HYPERPARAMS_DIR / "ppo_robust_loops.yml")]
    )  # fmt: skip
    cfg = train.resolve(args)
    res = cfg["hyperparams"]["residual"]
    assert res["scale"] == 0.2 and cfg["env_kwargs"]["fault_stuck_level"] == 0.2
    base = train.check_residual_base(cfg["env_id"], cfg["env_kwargs"], res)
    assert base.loops.integral and base.loops.wheel_loop and base.loops.recovery and base.n_wheels == 4


def test_recovery_validates_its_options():
    from agents.residual import BaseLoops

    assert BaseLoops(recovery_torque=0.3).active and not BaseLoops().recovery
    for bad, msg in (
        ({"recovery_torque": -0.1}, r"recovery_torque must be a number in \[0, 1\]"),
        ({"recovery_torque": 1.5}, r"recovery_torque must be a number in \[0, 1\]"),
        ({"recovery_rate": 0.0}, r"recovery_rate must be a number in \(0, 1\]"),
        ({"recovery_rate": float("nan")}, "recovery_rate must be"),
        ({"rate_observer_gain": 1.5}, r"rate_observer_gain must be a number in \[0, 1\]"),
    ):
        with pytest.raises(ValueError, match=msg):
            check_residual({"base_kwargs": bad})


@pytest.mark.parametrize("n", [1, 2, 3])
def test_cone_rotations_reach_the_target_about_axes_inside_the_cone(n):
    """Every sequence returned composes to the target (d (x) R_1 (x) ... = +-1), turns by angles in
    (0, 2 pi) about axes that are positive combinations of the generators; random errors and cones."""
    from agents.residual import _rotation, cone_rotations
    from sc_attitude_env.core.quaternion import quat_canonical, quat_mul

    rng = np.random.default_rng(5)
    found_any = 0
    for _ in range(6):
        d = rng.normal(size=4)
        d /= np.linalg.norm(d)
        gens = rng.normal(size=(3, 3))
        if abs(np.linalg.det(gens)) < 0.2:
            continue
        for axes, angles in cone_rotations(d, gens, n):
            found_any += 1
            q = d
            for u, phi in zip(axes, angles):
                assert 0.0 < phi < 2.0 * np.pi
                assert abs(np.linalg.norm(u) - 1.0) < 1e-12
                coeffs = np.linalg.solve((gens / np.linalg.norm(gens, axis=1, keepdims=True)).T, u)
                assert np.all(coeffs > 0.0)
                q = quat_mul(q, _rotation(u, float(phi)))
            np.testing.assert_allclose(quat_canonical(q), [1.0, 0.0, 0.0, 0.0], atol=1e-8)
    if n >= 2:
        assert found_any > 0  # two rotations reach most targets from most cones


def test_cone_rotations_reject_bad_input():
    from agents.residual import cone_rotations

    d, gens = np.array([0.5, 0.5, 0.5, 0.5]), np.eye(3)
    for args, msg in (
        ((d, gens, 0), "n must be a positive integer"),
        ((d, np.ones((3, 3)), 2), "generators must be 3 finite, linearly independent"),
        ((d, gens[:2], 2), "generators must be"),
        ((np.zeros(4), gens, 2), "d must be a finite non-zero quaternion"),
        ((np.array([1.0, np.nan, 0.0, 0.0]), gens, 1), "d must be"),
    ):
        with pytest.raises(ValueError, match=msg):
            cone_rotations(*args)


def _fly_stuck_002(**loops):
    from agents.suites import get_suite

    (sc,) = [s for s in get_suite("fault") if s.name == "fault-stuck-002"]
    env = sc.make_env()
    obs, info = env.reset(seed=sc.seed, options=sc.reset_options())
    base = EigenaxisBase.from_env(sc.make_nominal_env(), torque_margin=0.6, capacity_margin=0.5, **LOOPS, **loops)
    state = base.start(obs[None], np.ones(1, bool))
    done, recovering_steps = False, 0
    while not done:
        recovering_steps += int(base.recovering(state)[0])
        action = base.action(obs[None], state)
        state = base.advance(state, obs[None], action)
        obs, _, term, trunc, info = env.step(action[0])
        state = base.start(obs[None], np.zeros(1, bool), state)
        done = term or trunc
    return info, state, recovering_steps


def test_recovery_brings_a_body_frozen_by_a_stuck_wheel_to_the_target():
    """fault-stuck-002 (wheel 1 stuck at 0.2 N m from 6 s, 161 deg slew): the base with the integral and
    the wheel loop freezes ~48 deg off with every wheel at capacity; with the recovery it names the
    stuck wheel from the torque mismatch (not from ``info``), turns the body to the target inside the
    cone and holds it there (success), with all four wheels still at capacity."""
    info, state, _ = _fly_stuck_002()
    assert not info["is_success"] and np.degrees(info["error_angle"]) > 40.0
    info, state, recovering_steps = _fly_stuck_002(recovery_torque=0.3)
    assert info["is_success"] and info["error_angle"] < np.radians(1.0)
    mismatch, recoveries = state[7][0], state[9][0]
    assert recoveries == 1 and int(np.argmax(mismatch)) == int(info["fault"][0]) == 1
    assert 200 < recovering_steps < 400  # the plan's ~54 s (270 steps) of flight
    np.testing.assert_allclose(np.abs(info["wheel_momentum"]), 8.0, rtol=0.03)


def test_residual_adds_nothing_while_the_base_recovers():
    """``_compose`` with ``off``: the base's action where a recovery plan flies, the sum elsewhere."""
    from agents.residual import _compose

    u = np.array([[0.5, -0.2, 0.1], [0.5, -0.2, 0.1]])
    r = np.array([[1.0, 1.0, -1.0], [1.0, 1.0, -1.0]])
    out = _compose(u, r, 0.2, np.array([True, False]))
    np.testing.assert_allclose(out[0], u[0].astype(np.float32))
    np.testing.assert_allclose(out[1], np.float32([0.7, 0.0, -0.1]), atol=1e-7)
    np.testing.assert_array_equal(_compose(u, r, 0.2), out[[1, 1]])


def test_rate_observer_passes_half_of_mems_x50_and_keeps_the_2s_lag():
    """The base with the rate observer (gain 0.3) on the canonical suites' hardest noise and lag:
    MEMS x50 from 0 to 5 of 10 (the gyro's white noise averaged against the nominal model), the
    2 s motor lag still 10 of 10."""
    from agents.evaluate import evaluate
    from agents.residual import ResidualAgent
    from agents.trained_report import _ZeroResidual

    kw = {"torque_margin": 0.6, "capacity_margin": 0.5, **LOOPS, "recovery_torque": 0.3}

    def successes(suite, prefix, **extra):
        agent = ResidualAgent(_ZeroResidual(), 1.0, None, "base", {**kw, **extra})
        from agents.policies import PolicySpec

        spec = PolicySpec(name="base", build=lambda env, sc: agent.for_env(env), kind="object", batched=True)
        res = evaluate(spec, suite, keep_history=False)
        return sum(e.status.value == "success" for e in res.episodes if e.scenario.startswith(prefix))

    assert successes("noise", "noise-50x") == 0
    assert successes("noise", "noise-50x", rate_observer_gain=0.3) == 5
    assert successes("lag", "lag-2-", rate_observer_gain=0.3) == 10
