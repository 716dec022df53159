"""Training on several configs at once (agents.mixture, the ``env_groups`` hyperparameter): the
concatenated VecEnv is its groups side by side, bit for bit, and bad groups are refused."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents import train  # noqa: E402
from agents.mixture import ConcatVecEnv, split_envs  # noqa: E402

ENV = "ScAttitude/Robust-v0"
GROUPS = [{}, {"actuator_lag": 1.0}, {"actuator_delay": 2}]


def test_split_envs():
    assert split_envs(32, 4) == [8, 8, 8, 8]
    assert split_envs(7, 3) == [3, 2, 2]
    with pytest.raises(ValueError, match="1 <= number of env groups <= n_envs"):
        split_envs(2, 3)


def test_groups_run_side_by_side_bit_for_bit():
    """Groups of 2, 2 and 1 sub-envs (seeds 0.., each group its own config) against the same
    native vector envs made alone: observations, rewards, dones and terminal observations equal
    over a truncation; ``get_attr`` answers per sub-env."""
    kw = {"history_length": 2, "max_episode_steps": 40}
    venv, kind = train.make_vec_env(ENV, 5, 0, kw, "native", GROUPS)
    assert kind == "native" and isinstance(venv, ConcatVecEnv) and venv.num_envs == 5
    cfgs = venv.get_attr("config")
    assert [c.actuator_lag for c in cfgs] == [0.2, 0.2, 1.0, 1.0, 0.2]
    assert [c.actuator_delay for c in cfgs] == [0, 0, 0, 0, 2]
    assert [c.actuator_lag for c in venv.get_attr("config", [4, 2])] == [0.2, 1.0]
    alone = [train.make_vec_env(ENV, n, s, {**kw, **g}, "native")[0] for n, s, g in zip((2, 2, 1), (0, 2, 4), GROUPS)]
    np.testing.assert_array_equal(venv.reset(), np.concatenate([p.reset() for p in alone]))
    rng = np.random.default_rng(0)
    dones_seen = 0
    for _ in range(45):
        a = rng.uniform(-1, 1, (5, 3)).astype(np.float32)
        obs, rew, done, infos = venv.step(a)
        outs = [p.step(a[s]) for p, s in zip(alone, (slice(0, 2), slice(2, 4), slice(4, 5)))]
        np.testing.assert_array_equal(obs, np.concatenate([o[0] for o in outs]))
        np.testing.assert_array_equal(rew, np.concatenate([o[1] for o in outs]))
        np.testing.assert_array_equal(done, np.concatenate([o[2] for o in outs]))
        ref = [i for o in outs for i in o[3]]
        for k in np.flatnonzero(done):
            np.testing.assert_array_equal(infos[k]["terminal_observation"], ref[k]["terminal_observation"])
            dones_seen += 1
    assert dones_seen == 5  # every sub-env truncated once (40 steps)
    venv.close()


def test_env_groups_are_validated():
    def resolve(*hp):
        return train.resolve(train.build_parser().parse_args(["--algo", "ppo", "--env", ENV, "--hyperparams", *hp]))

    cfg = resolve("env_groups=[{}, {actuator_lag: 1.0}]")
    assert cfg["hyperparams"]["env_groups"] == [{}, {"actuator_lag": 1.0}]
    for bad, msg in (
        ("env_groups={actuator_lag: 1.0}", "env_groups must be a non-empty list"),
        ("env_groups=[]", "env_groups must be a non-empty list"),
        ("env_groups=[{actuator_lag: -1}]", "env_groups\\[0\\]: env kwargs: actuator_lag"),
        ("env_groups=[{}, {history_length: 3}]", "history_length must be the same in every group"),
    ):
        with pytest.raises(train.ConfigError, match=msg):
            resolve(bad)
    with pytest.raises(train.ConfigError, match="4 groups need n_envs >= 4, got 2"):
        resolve("env_groups=[{}, {}, {}, {}]", "n_envs=2")


def _resolve(*hp: str) -> dict:
    return train.resolve(
        train.build_parser().parse_args(["--algo", "ppo", "--env", ENV, "--n-timesteps", "100", "--hyperparams", *hp])
    )


def test_curriculum_stages_replace_env_groups():
    """A curriculum stage with ``env_groups`` replaces the groups from its ``at`` on (each merged over
    the kwargs updated so far); a stage without keeps them; the first stage has the run's own."""
    cfg = _resolve(
        "env_kwargs={history_length: 2}",
        "env_groups=[{}, {actuator_lag: 1.0}]",
        "curriculum=[{at: 20, env_kwargs: {reward_torque: 0.1}},"
        " {at: 10, env_groups: [{actuator_lag: 0.0}, {actuator_lag: 0.0, actuator_delay: 1}, {}]}]",
    )
    g0 = [{}, {"actuator_lag": 1.0}]
    g1 = [{"actuator_lag": 0.0}, {"actuator_lag": 0.0, "actuator_delay": 1}, {}]
    assert cfg["hyperparams"]["curriculum"] == [
        {"at": 10, "env_kwargs": {}, "env_groups": g1},
        {"at": 20, "env_kwargs": {"reward_torque": 0.1}},
    ]
    kw = {"history_length": 2}
    assert train.curriculum_stages(cfg) == [(10, kw, g0), (20, kw, g1), (100, {**kw, "reward_torque": 0.1}, g1)]
    # groups from a stage on, without top-level groups
    cfg = _resolve("curriculum=[{at: 50, env_groups: [{actuator_lag: 0.0}]}]")
    assert train.curriculum_stages(cfg) == [(50, {}, None), (100, {}, [{"actuator_lag": 0.0}])]


def test_curriculum_env_groups_are_validated():
    for bad, msg in (
        ("curriculum=[{at: 10}]", "env_kwargs, env_groups or both"),
        ("curriculum=[{at: 10, env_groups: []}]", "curriculum stage at 10: env_groups must be a non-empty list"),
        ("curriculum=[{at: 10, env_groups: [{actuator_lag: -1}]}]", "stage at 10: env_groups\\[0\\]: env kwargs"),
        ("curriculum=[{at: 10, env_groups: [{history_length: 3}]}]", "history_length must be the same"),
        ("curriculum=[{at: 10, env_kwargs: {actuator_lag: 0.0}}]", "curriculum may only change"),
    ):
        with pytest.raises(train.ConfigError, match=msg):
            _resolve(bad)
    with pytest.raises(train.ConfigError, match="SB3 engine only"):
        train.check_curriculum(ENV, {}, [{"at": 10, "env_groups": [{}]}], 100)  # an engine without groups


def test_curriculum_rebuilds_the_env_groups(tmp_path, monkeypatch, capsys):
    """A short run: the training envs are rebuilt at the stage with its groups (VecNormalize kept)."""
    made = []
    real = train.make_vec_env

    def spy(env_id, n_envs, seed, env_kwargs, kind="auto", groups=None):
        made.append((n_envs, dict(env_kwargs), groups))
        return real(env_id, n_envs, seed, env_kwargs, kind, groups)

    monkeypatch.setattr(train, "make_vec_env", spy)
    argv = ["--algo", "ppo", "--env", ENV, "--seed", "1", "--output-dir", str(tmp_path), "--run-name", "cur"]
    argv += ["--no-progress-bar", "--n-timesteps", "256", "--n-envs", "4", "--eval-freq", "0", "--checkpoint-freq", "0"]
    argv += ["--vec-env", "native", "--hyperparams", "n_steps=32", "batch_size=64", "n_epochs=1"]
    argv += ["normalize={norm_obs: false, norm_reward: true}", "env_groups=[{}, {actuator_lag: 1.0}]"]
    argv += ["curriculum=[{at: 128, env_groups: [{actuator_lag: 0.0}, {actuator_lag: 0.5}]}]"]
    train.main(argv)
    g1 = [{"actuator_lag": 0.0}, {"actuator_lag": 0.5}]
    assert [m[2] for m in made if m[2] is not None] == [[{}, {"actuator_lag": 1.0}], g1]
    assert [m[1] for m in made if m[2] is None] == [
        {},
        {"actuator_lag": 1.0},
        {"actuator_lag": 0.0},
        {"actuator_lag": 0.5},
    ]
    assert "[curriculum] steps 128..256: env kwargs {}, env groups " + str(g1) in capsys.readouterr().out
    from stable_baselines3 import PPO

    assert PPO.load(tmp_path / "cur" / "model.zip", device="cpu").num_timesteps == 256


def test_ppo_robust_hyperparams_resolve():
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", ENV, "--hyperparams-file", str(train.HYPERPARAMS_DIR / "ppo_robust.yml")]
    )
    cfg = train.resolve(args)
    hp = cfg["hyperparams"]
    assert hp["reward_shaping"] == {"time_cost": 0.2, "wheel_momentum_cost": 1.0}
    assert len(hp["env_groups"]) == 4 and cfg["n_envs"] % len(hp["env_groups"]) == 0


@pytest.mark.parametrize(
    "name",
    [
        "ppo_robust_dr.yml",
        "ppo_robust_mix.yml",
        "ppo_robust_smooth.yml",
        "ppo_robust_ft.yml",
        "ppo_robust_hold.yml",
        "ppo_robust_fast.yml",
        "ppo_robust_scaled.yml",
        "ppo_robust_explore.yml",
    ],
)
def test_ppo_robust_variants_resolve(name):
    """The robust-agent variants whose runs are recorded in their comments stay valid configs."""
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", ENV, "--hyperparams-file", str(train.HYPERPARAMS_DIR / name)]
    )
    cfg = train.resolve(args)
    groups = cfg["hyperparams"]["env_groups"]
    assert len(groups) == 8 and cfg["n_envs"] % len(groups) == 0
    assert cfg["env_kwargs"]["history_length"] == 4


def test_residual_env_groups_must_share_the_base_law(tmp_path):
    """A residual run has one base law (built from ``env_kwargs``): groups that change what the law
    cannot see (lag, authority, sensors) train side by side; a group or curriculum stage that
    changes the law's model (nominal inertia, success angle) is refused, naming it and the field."""
    res = "residual={base: eigenaxis, scale: 0.2, base_kwargs: {wheel_loop_gain: 0.3}}"
    ok = "env_groups=[{}, {actuator_lag: 2.0}, {torque_authority_min: 0.3, gyro_arw: 1.0e-3}]"
    cfg = _resolve(res, ok)
    assert len(cfg["hyperparams"]["env_groups"]) == 3
    for hp, msg in (
        ("env_groups=[{}, {inertia: [12.0, 10.0, 8.0]}]", r"env_groups\[1\] changes the base law's model \(inertia\)"),
        ("env_groups=[{success_angle: 0.02}]", r"env_groups\[0\] changes the base law's model \(success_angle\)"),
        (
            "curriculum=[{at: 50, env_groups: [{}, {inertia: [12.0, 10.0, 8.0]}]}]",
            r"curriculum stage 1 \(at 50\): env_groups\[1\] changes the base law's model \(inertia\)",
        ),
    ):
        with pytest.raises(train.ConfigError, match=msg):
            _resolve(res, hp)
    # a short run: the residual wrapper over the groups side by side
    argv = ["--algo", "ppo", "--env", ENV, "--seed", "0", "--output-dir", str(tmp_path), "--run-name", "res"]
    argv += ["--no-progress-bar", "--n-timesteps", "128", "--n-envs", "3", "--eval-freq", "0", "--checkpoint-freq", "0"]
    argv += ["--vec-env", "native", "--no-harness", "--hyperparams", "n_steps=32", "batch_size=32", "n_epochs=1"]
    argv += ["normalize={norm_obs: false, norm_reward: true}", res, ok]
    train.main(argv)
    from stable_baselines3 import PPO

    from agents.residual import residual_of

    model = PPO.load(tmp_path / "res" / "model.zip", device="cpu")
    assert residual_of(model) == {"base": "eigenaxis", "scale": 0.2, "base_kwargs": {"wheel_loop_gain": 0.3}}
    assert model.num_timesteps >= 128


@pytest.mark.parametrize("name, scale", [("ppo_robust_groups.yml", 0.2), ("ppo_robust_groups_small.yml", 0.1)])
def test_ppo_robust_groups_hyperparams_resolve(name, scale):
    """The residual robust configs with four groups (lag, authority, sensors) resolve: one base law."""
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", ENV, "--hyperparams-file", str(train.HYPERPARAMS_DIR / name)]
    )
    hp = train.resolve(args)["hyperparams"]
    assert len(hp["env_groups"]) == 4 and hp["residual"]["base_kwargs"]["rate_observer_gain"] == 0.3
    assert hp["residual"]["scale"] == scale
