"""Training-side reward shaping (agents.shaping): potential from the observation, the shaped reward
step by step and summed over an episode, terminal potential, and the training CLI's hook."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents.shaping import ShapedRewardVecEnv, check_shaping, potential  # noqa: E402
from sc_attitude_env.sb3 import make_sb3_vec_env  # noqa: E402

ENV = "ScAttitude/Reorient-v0"


@pytest.mark.parametrize("env_id", [ENV, "ScAttitude/Orbital-v0"])
def test_potential_reads_error_angle_and_rate_from_obs(env_id):
    venv = make_sb3_vec_env(env_id, 4, 0, initial_rate=0.05)
    obs = venv.reset()
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs, _, _, infos = venv.step(rng.uniform(-1, 1, (4, 3)).astype(np.float32))
        angle = np.array([i["error_angle"] for i in infos])
        rate = np.array([i["relative_rate_norm"] for i in infos])
        np.testing.assert_allclose(potential(obs, 1.0, 0.0), -angle / math.pi, atol=1e-6)
        np.testing.assert_allclose(potential(obs, 0.0, 1.0), -rate / 1.0, atol=1e-6)  # max_rate 1 rad/s
    venv.close()


def _rollout(venv, steps, seed=0):
    rng = np.random.default_rng(seed)
    obs = venv.reset()
    out = []
    for _ in range(steps):
        a = rng.uniform(-1, 1, (venv.num_envs, 3)).astype(np.float32)
        obs2, r, d, infos = venv.step(a)
        out.append((obs, obs2, r, d, infos))
        obs = obs2
    return out


def test_shaped_reward_step_by_step_matches_the_formula():
    kw = {"max_episode_steps": 7, "initial_rate": 0.02}
    plain = make_sb3_vec_env(ENV, 3, 5, **kw)
    shaped = ShapedRewardVecEnv(
        make_sb3_vec_env(ENV, 3, 5, **kw), gamma=0.9, time_cost=0.3, angle_potential=2.0, rate_potential=0.5
    )
    a, b = _rollout(plain, 20), _rollout(shaped, 20)
    saw_done = False
    for (obs, obs2, r, d, infos), (_, obs2s, rs, ds, _) in zip(a, b):
        np.testing.assert_array_equal(obs2, obs2s)  # observations untouched
        np.testing.assert_array_equal(d, ds)
        nxt = obs2.copy()
        for i in np.flatnonzero(d):  # truncation here (7 steps): the last state's own potential
            assert infos[i]["TimeLimit.truncated"]
            nxt[i] = infos[i]["terminal_observation"]
            saw_done = True
        want = r - 0.3 + 0.9 * potential(nxt, 2.0, 0.5) - potential(obs, 2.0, 0.5)
        np.testing.assert_allclose(rs, want, rtol=1e-5, atol=1e-5)
    assert saw_done


def test_terminal_potential_is_zero_and_episode_sum_telescopes():
    # full torque against a low rate bound: every episode terminates (failure) within a few steps
    kw = {"max_rate": 0.02, "max_episode_steps": 50}
    plain = make_sb3_vec_env(ENV, 2, 1, **kw)
    shaped = ShapedRewardVecEnv(make_sb3_vec_env(ENV, 2, 1, **kw), gamma=1.0, time_cost=0.1, angle_potential=3.0)
    obs0 = shaped.reset()
    plain.reset()
    phi0 = potential(obs0, 3.0, 0.0)
    total, total_plain, steps = np.zeros(2), np.zeros(2), np.zeros(2)
    done_once = np.zeros(2, dtype=bool)
    for _ in range(50):
        a = np.ones((2, 3), dtype=np.float32)
        _, rs, d, infos = shaped.step(a)
        _, r, _, _ = plain.step(a)
        live = ~done_once
        total[live] += rs[live]
        total_plain[live] += r[live]
        steps[live] += 1
        for i in np.flatnonzero(d & live):
            assert infos[i]["is_failure"] and not infos[i]["TimeLimit.truncated"]
        done_once |= d
        if done_once.all():
            break
    assert done_once.all()
    # gamma = 1, Phi(terminal) = 0: sum = env return - time_cost * steps - Phi(s_0)
    np.testing.assert_allclose(total, total_plain - 0.1 * steps - phi0, rtol=1e-5, atol=1e-4)


def test_check_shaping_rejects_bad_input():
    assert check_shaping({"time_cost": "0.1"}) == {"time_cost": 0.1}
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['time'\]"):
        check_shaping({"time": 1})
    with pytest.raises(ValueError, match="reward_shaping.time_cost must be a finite number >= 0"):
        check_shaping({"time_cost": -1})
    with pytest.raises(ValueError, match="must be a mapping"):
        check_shaping(0.1)
    with pytest.raises(ValueError, match="gamma must be in"):
        ShapedRewardVecEnv(make_sb3_vec_env(ENV, 1, 0), gamma=0.0)


def test_train_cli_validates_and_records_reward_shaping(tmp_path, capsys):
    from agents import train

    with pytest.raises(SystemExit) as exc:
        train.main(["--algo", "ppo", "--env", ENV, "--hyperparams", "reward_shaping={time: 1}"])
    assert exc.value.code == 2 and "reward_shaping: unknown key(s) ['time']" in capsys.readouterr().err
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", ENV, "--hyperparams", "reward_shaping={time_cost: 0.05, angle_potential: 2}"]
    )
    cfg = train.resolve(args)
    assert cfg["hyperparams"]["reward_shaping"] == {"time_cost": 0.05, "angle_potential": 2.0}
    venv = train.shape_rewards(make_sb3_vec_env(ENV, 1, 0), cfg["hyperparams"])
    assert isinstance(venv, ShapedRewardVecEnv) and venv.gamma == cfg["hyperparams"]["gamma"]
    assert venv.time_cost == 0.05 and venv.angle_potential == 2.0


def test_time_to_go_at_rest_is_the_double_integrator_minimum_time():
    import gymnasium as gym

    from agents.shaping import TimeToGo, time_to_go

    cfg = gym.make(ENV).unwrapped.config
    c = TimeToGo(cfg)
    theta = np.radians([0.2, 10.0, 90.0, 179.0])
    obs = np.zeros((4, 7))
    obs[:, 0] = np.cos(theta / 2)
    obs[:, 1] = np.sin(theta / 2)  # about body x: a = M_1 / J_1
    x = np.maximum(theta - cfg.success_angle / 2, 0.0)
    a = cfg.max_torque[0] / cfg.inertia[0]
    np.testing.assert_allclose(time_to_go(obs, c), 2.0 * np.sqrt(x / a), rtol=1e-12)
    obs[:, 4] = -0.01  # closing at 0.01 rad/s: sooner; opening: later
    closing = time_to_go(obs, c)
    obs[:, 4] = 0.01
    opening = time_to_go(obs, c)
    assert np.all(closing[1:] < 2.0 * np.sqrt(x[1:] / a)) and np.all(opening > 2.0 * np.sqrt(x / a))
    obs[:, 4], obs[:, 5] = 0.0, 0.01  # a rate across the axis adds |w_perp| / min(M_i / J_i)
    np.testing.assert_allclose(time_to_go(obs, c), 2.0 * np.sqrt(x / a) + 0.01 / a, rtol=1e-12)


def test_time_to_go_falls_by_about_one_step_per_step_along_the_eigenaxis_slew():
    import gymnasium as gym

    from agents.shaping import TimeToGo, time_to_go
    from baselines.slew import EigenaxisSlewController

    env = gym.make(ENV)
    c = TimeToGo(env.unwrapped.config)
    obs, _ = env.reset(seed=1)
    ctl = EigenaxisSlewController.from_env(env)
    tgo, state, start = [], None, np.array([True])
    for _ in range(60):  # the slew phase of a 100-step episode (before the capture)
        tgo.append(time_to_go(obs[None], c)[0])
        a, state = ctl.predict(obs[None], state, start, deterministic=True)
        start = np.array([False])
        obs, *_ = env.step(a[0])
    drop = -np.diff(tgo[5:]) / env.unwrapped.config.control_dt
    assert 0.8 < drop.mean() < 1.1 and drop.min() > 0.5


def test_time_to_go_potential_in_the_wrapper():
    from agents.shaping import TimeToGo, time_to_go

    kw = {"max_episode_steps": 7}
    plain = make_sb3_vec_env(ENV, 3, 5, **kw)
    shaped = ShapedRewardVecEnv(make_sb3_vec_env(ENV, 3, 5, **kw), gamma=0.99, time_cost=0.5, time_to_go_potential=0.5)
    c = TimeToGo(plain.get_attr("config")[0])

    def phi(o):
        return -0.5 * time_to_go(o, c) / 0.2

    for (obs, obs2, r, d, infos), (_, _, rs, _, _) in zip(_rollout(plain, 20), _rollout(shaped, 20)):
        nxt = obs2.copy()
        for i in np.flatnonzero(d):
            nxt[i] = infos[i]["terminal_observation"]
        np.testing.assert_allclose(rs, r - 0.5 + 0.99 * phi(nxt) - phi(obs), rtol=1e-5, atol=1e-4)
    with pytest.raises(ValueError, match="reward_shaping.time_to_go_potential must be a finite number >= 0"):
        check_shaping({"time_to_go_potential": -1})


@pytest.mark.parametrize("env_id", [ENV, "ScAttitude/Orbital-v0"])
def test_ppo_fast_hyperparams_resolve_with_the_time_to_go_potential(env_id):
    from agents import train

    path = train.HYPERPARAMS_DIR / "ppo_fast.yml"
    args = train.build_parser().parse_args(["--algo", "ppo", "--env", env_id, "--hyperparams-file", str(path)])
    cfg = train.resolve(args)
    assert cfg["hyperparams"]["reward_shaping"]["time_to_go_potential"] > 0.0


def test_wheel_momentum_cost_is_zero_below_the_margin_and_full_at_capacity():
    """The per-step wheel cost on the 4-wheel pyramid (with an observation history: the current
    frame's wheel entries are read): 0 while every wheel is below the margin, then
    ``c (s - m) / (1 - m)``, ``c`` once a wheel is at its speed limit (a constant full command
    saturates the pyramid's first wheel in ~40 steps)."""
    from agents.shaping import wheel_momentum_excess

    kw = {"wheels": "pyramid", "history_length": 2, "max_episode_steps": 300}
    plain = make_sb3_vec_env(ENV, 2, 3, **kw)
    shaped = ShapedRewardVecEnv(make_sb3_vec_env(ENV, 2, 3, **kw), gamma=0.99, wheel_momentum_cost=2.0)
    assert shaped._wheels == slice(7, 11)
    plain.reset(), shaped.reset()
    act = np.ones((2, 3), dtype=np.float32)
    saw = {"below": False, "between": False, "at": False}
    for _ in range(120):
        obs, r, d, _ = plain.step(act)
        obs_s, rs, ds, _ = shaped.step(act)
        np.testing.assert_array_equal(obs, obs_s)
        assert not d.any() and not ds.any()
        s = np.abs(obs[:, 7:11].astype(np.float64)).max(axis=1)
        expect = 2.0 * np.clip((s - 0.8) / 0.2, 0.0, None)
        np.testing.assert_allclose(rs, r - expect, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(wheel_momentum_excess(obs, slice(7, 11), 0.8), expect / 2.0, atol=1e-12)
        saw["below"] |= bool((s < 0.8).any())
        saw["between"] |= bool(((s > 0.8) & (s < 0.999)).any())
        saw["at"] |= bool((s >= 1.0 - 1e-6).any())
    assert all(saw.values()), saw
    plain.close(), shaped.close()
    with pytest.raises(ValueError, match="wheel_momentum_cost needs an env with wheels"):
        ShapedRewardVecEnv(make_sb3_vec_env(ENV, 1, 0), gamma=0.99, wheel_momentum_cost=1.0)
    with pytest.raises(ValueError, match=r"wheel_momentum_margin must be in \[0, 1\)"):
        check_shaping({"wheel_momentum_margin": 1.0})


def test_action_rate_cost_charges_the_change_of_the_command_not_the_first_step():
    """``action_rate_cost = c``: ``r' = r - c mean_i |a_i(t) - a_i(t-1)| / 2``, 0 for a held command
    and on each episode's first step (after reset and after an autoreset); observations untouched."""
    from agents.shaping import action_rate

    kw = {"max_episode_steps": 5, "initial_rate": 0.02}
    plain = make_sb3_vec_env(ENV, 2, 9, **kw)
    shaped = ShapedRewardVecEnv(make_sb3_vec_env(ENV, 2, 9, **kw), gamma=0.99, action_rate_cost=3.0)
    plain.reset(), shaped.reset()
    rng = np.random.default_rng(0)
    prev, first, saw_reset = None, np.ones(2, bool), False
    for t in range(12):
        act = (rng.uniform(-1, 1, (2, 3)) if t % 3 else np.full((2, 3), 0.5)).astype(np.float32)
        obs, r, d, _ = plain.step(act)
        obs_s, rs, ds, _ = shaped.step(act)
        np.testing.assert_array_equal(obs, obs_s)
        np.testing.assert_array_equal(d, ds)
        cost = np.zeros(2) if prev is None else np.mean(np.abs(act.astype(np.float64) - prev), axis=1) / 2.0
        cost[first] = 0.0
        np.testing.assert_allclose(rs, r - 3.0 * cost, rtol=1e-6, atol=1e-6)
        saw_reset |= bool(d.any() and (cost > 0).any())
        prev, first = act.astype(np.float64), d.astype(bool)
    assert saw_reset  # an autoreset happened while the other sub-env was charged
    np.testing.assert_allclose(action_rate(np.ones((1, 3)), -np.ones((1, 3))), [1.0])
    np.testing.assert_allclose(action_rate(np.zeros((1, 3)), np.zeros((1, 3))), [0.0])
    plain.close(), shaped.close()
    with pytest.raises(ValueError, match="action_rate_cost"):
        check_shaping({"action_rate_cost": -1.0})
