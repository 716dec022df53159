"""Training CLI (agents.train): smoke runs, outputs, reload + harness scoring, resume, bad input,
learning curves, and the shipped agents' documented scores."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from agents import train  # noqa: E402

ENV = "ScAttitude/Reorient-v0"
TRAINED = Path(__file__).resolve().parent.parent / "agents" / "trained"
SHIPPED = tuple(sorted(p.name for p in TRAINED.iterdir() if (p / "model.zip").exists())) or ("none",)


def _run(tmp_path: Path, *extra: str, algo: str = "ppo", name: str = "run") -> Path:
    argv = [
        "--algo",
        algo,
        "--env",
        ENV,
        "--seed",
        "3",
        "--output-dir",
        str(tmp_path),
        "--run-name",
        name,
        "--no-progress-bar",
        "--eval-episodes",
        "2",
        *extra,
    ]
    train.main(argv)
    return tmp_path / name


PPO_TINY = (
    "--n-timesteps",
    "256",
    "--n-envs",
    "2",
    "--eval-freq",
    "128",
    "--checkpoint-freq",
    "128",
    "--hyperparams",
    "n_steps=64",
    "batch_size=64",
    "n_epochs=1",
)


def test_ppo_smoke_outputs_and_reload(tmp_path):
    run = _run(tmp_path, *PPO_TINY, "--env-kwargs", "reward_torque=0.2")
    for f in (
        "model.zip",
        "vecnormalize.pkl",
        "config.yml",
        "command.txt",
        "git_revision.txt",
        "train_time_s.txt",
        "evaluations.csv",
        "best_model.zip",
    ):
        assert (run / f).exists(), f
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == "ppo" and cfg["env_id"] == ENV and cfg["seed"] == 3 and cfg["n_timesteps"] == 256
    assert cfg["env_kwargs"] == {**train.load_hyperparams("ppo", ENV, {})["env_kwargs"], "reward_torque": 0.2}
    assert cfg["hyperparams"]["n_steps"] == 64  # the override reached the resolved config
    assert "--algo ppo" in (run / "command.txt").read_text()
    assert float((run / "train_time_s.txt").read_text()) > 0.0
    rows = list(csv.DictReader((run / "evaluations.csv").open()))
    assert [int(r["timesteps"]) for r in rows] == [128, 256]
    assert all(0.0 <= float(r["success_rate"]) <= 1.0 for r in rows)
    assert any((run / "checkpoints").glob("rl_model_*_steps.zip"))

    # a saved model reloads and is scored by the harness (policy registry path: zip + vecnormalize.pkl)
    evaluate = pytest.importorskip("agents.evaluate")
    res = evaluate.evaluate(str(run / "model.zip"), "slew", episodes=2, keep_history=False)
    s = res.summary()
    assert s["n_episodes"] == 2 and s["n_errors"] == 0
    assert 0.0 <= s["success_rate"] <= 1.0

    # and through NormalizedPolicy (what the training callback scores) the actions agree
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import NormalizedPolicy
    from agents.policies import resolve_policy

    model = PPO.load(run / "model.zip", device="cpu")
    import gymnasium as gym

    env = gym.make(ENV)
    import pickle

    vn = pickle.loads((run / "vecnormalize.pkl").read_bytes())
    assert isinstance(vn, VecNormalize)
    ours = NormalizedPolicy(model, vn)
    obs, _ = env.reset(seed=0)
    theirs = resolve_policy(str(run / "model.zip")).build(env, None)
    np.testing.assert_allclose(ours.predict(obs)[0], theirs.predict(obs)[0], atol=1e-6)


def test_action_gain_is_saved_and_scored_as_clip_of_gain_times_mean(tmp_path):
    """``action_gain`` g: the saved model's deterministic action is clip(g * action_net(latent)),
    through the harness's loader (no extra flag), and the config records g."""
    import gymnasium as gym
    import torch

    from agents.action_gain import GainActorCriticPolicy
    from agents.policies import resolve_policy

    run = _run(tmp_path, *PPO_TINY, "action_gain=4")
    assert yaml.safe_load((run / "config.yml").read_text())["hyperparams"]["action_gain"] == 4.0
    env = gym.make(ENV)
    policy = resolve_policy(str(run / "model.zip")).build(env, None)
    net = policy.model.policy
    assert isinstance(net, GainActorCriticPolicy) and net.action_gain == 4.0
    with torch.no_grad():  # make the raw output large enough that the gain saturates some entries
        net.action_net.weight.mul_(200.0)
    obs = np.stack([env.reset(seed=s)[0] for s in range(16)])
    with torch.no_grad():
        x = torch.as_tensor(policy.normalize_obs(obs))
        raw = net.action_net(net.mlp_extractor.forward_actor(net.extract_features(x, net.pi_features_extractor)))
    expected = np.clip(4.0 * raw.numpy(), -1.0, 1.0)
    got = policy.predict(obs)[0]
    np.testing.assert_allclose(got, expected, atol=1e-6)
    assert np.any(np.abs(got) == 1.0) and np.any(np.abs(got) < 1.0)  # both regimes exercised
    assert not np.allclose(got, np.clip(raw.numpy(), -1.0, 1.0))  # the gain is applied


def test_resume_action_scale_multiplies_the_mean(tmp_path):
    """``--resume ... --resume-action-scale k``: the resumed model's deterministic action is
    ``clip(k * mu)`` of the checkpoint's mean (here saved with no further step), the config records k."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    from agents.action_gain import scale_policy_mean

    run = _run(tmp_path, *PPO_TINY)
    before = PPO.load(run / "model.zip", device="cpu")
    env = gym.make(ENV)
    obs = np.stack([env.reset(seed=s)[0] for s in range(16)])
    import torch

    with torch.no_grad():
        mu = before.policy.get_distribution(torch.as_tensor(obs)).distribution.mean.numpy()
    _run(tmp_path, *PPO_TINY, "--resume", str(run / "model.zip"), "--resume-action-scale", "0.25")
    after = PPO.load(run / "model.zip", device="cpu")
    assert after.num_timesteps == before.num_timesteps == 256  # nothing trained after the scaling
    np.testing.assert_allclose(after.predict(obs, deterministic=True)[0], np.clip(0.25 * mu, -1, 1), atol=1e-6)
    assert yaml.safe_load((run / "config.yml").read_text())["resume_action_scale"] == 0.25
    for bad in (0.0, -1.0, float("nan"), True, "x"):
        with pytest.raises(ValueError, match="action scale must be a number in"):
            scale_policy_mean(after, bad)
    with pytest.raises(ValueError, match="linear action_net"):
        scale_policy_mean(object(), 0.5)


def test_resume_std_sets_the_policy_noise(tmp_path):
    """``--resume ... --resume-std s``: the resumed policy's Gaussian std is s on every entry, recorded."""
    from stable_baselines3 import PPO

    from agents.action_gain import set_policy_std

    run = _run(tmp_path, *PPO_TINY)
    _run(tmp_path, *PPO_TINY, "--resume", str(run / "model.zip"), "--resume-std", "0.2")
    after = PPO.load(run / "model.zip", device="cpu")
    np.testing.assert_allclose(after.policy.log_std.detach().exp().numpy(), [0.2, 0.2, 0.2], rtol=1e-6)
    assert yaml.safe_load((run / "config.yml").read_text())["resume_std"] == 0.2
    for bad in (0.0, 1.5, float("inf"), False):
        with pytest.raises(ValueError, match="policy std must be a number in"):
            set_policy_std(after, bad)
    with pytest.raises(ValueError, match="state-independent log_std"):
        set_policy_std(object(), 0.2)


def test_log_std_ceiling_caps_the_noise_before_each_rollout(tmp_path):
    """``log_std_ceiling: [start, end]``: before each rollout ``log_std <= start + (end - start) *
    steps / n_timesteps``; the config records it; bad values and SAC are refused."""
    import torch
    from stable_baselines3 import PPO

    from agents.callbacks import LogStdCeiling

    run = _run(tmp_path, *PPO_TINY, "log_std_ceiling=[0.0,-3.0]", "policy_kwargs={log_std_init: 0.5}")
    assert yaml.safe_load((run / "config.yml").read_text())["hyperparams"]["log_std_ceiling"] == [0.0, -3.0]
    log_std = PPO.load(run / "model.zip", device="cpu").policy.log_std.detach()
    # the last of the 2 rollouts of 128 steps starts at step 128 of 256: ceiling -1.5, then one update
    assert torch.all(log_std < -1.0), log_std
    cb = LogStdCeiling(-0.5, -2.5, 1000)
    assert [cb.ceiling(s) for s in (0, 500, 1000, 2000)] == [-0.5, -1.5, -2.5, -2.5]
    for bad in ("[-1.0,-0.5]", "[0.0]", "abc", "[0.0,.nan]"):
        with pytest.raises(train.ConfigError, match="log_std_ceiling"):
            train.check_hyperparam_values(train.parse_overrides([f"log_std_ceiling={bad}"], "--hyperparams"))
    with pytest.raises(train.ConfigError, match="log_std_ceiling"):
        train.sb3_kwargs("sac", {"log_std_ceiling": [0.0, -1.0]})


def test_resume_from_checkpoint(tmp_path):
    run = _run(tmp_path, *PPO_TINY)
    ckpt = sorted((run / "checkpoints").glob("rl_model_*_steps.zip"))[0]
    # the resumed run adds its times to the recorded ones: large recorded values make that visible
    # whatever the machine's speed (a tiny run's own time rounds to 0.0-0.2 s)
    (run / "train_time_s.txt").write_text("1000.0\n")
    (run / "train_cpu_s.txt").write_text("500.0\n")
    train.main(
        [
            "--algo",
            "ppo",
            "--env",
            ENV,
            "--output-dir",
            str(tmp_path),
            "--run-name",
            "run",
            "--no-progress-bar",
            "--n-timesteps",
            "384",
            "--n-envs",
            "2",
            "--eval-freq",
            "0",
            "--checkpoint-freq",
            "0",
            "--hyperparams",
            "n_steps=64",
            "batch_size=64",
            "n_epochs=1",
            "--resume",
            str(ckpt),
        ]
    )
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["resumed_from"] == str(ckpt)
    wall, cpu = (float((run / f"train_{k}_s.txt").read_text()) for k in ("time", "cpu"))
    assert 1000.0 <= wall < 1600.0 and 500.0 <= cpu < 1100.0, (wall, cpu)
    assert cfg["train_time_s"] == round(wall, 1) and cfg["train_cpu_s"] == round(cpu, 1)
    from stable_baselines3 import PPO

    assert PPO.load(run / "model.zip", device="cpu").num_timesteps >= 384


def test_reward_curriculum_and_time_budget(tmp_path, capsys):
    run = _run(
        tmp_path,
        "--n-timesteps",
        "256",
        "--n-envs",
        "2",
        "--eval-freq",
        "0",
        "--checkpoint-freq",
        "0",
        "--time-budget",
        "10",
        "--hyperparams-file",
        str(train.HYPERPARAMS_DIR / "ppo_curriculum.yml"),  # env kwargs {reward_torque: 0.05}
        "--hyperparams",
        "n_steps=64",
        "batch_size=64",
        "n_epochs=1",
        "curriculum=[{at: 128, env_kwargs: {reward_torque: 0.5}}]",
    )
    out = capsys.readouterr().out
    assert "[curriculum] steps 0..128: env kwargs {'reward_torque': 0.05}" in out
    assert "[curriculum] steps 128..256: env kwargs {'reward_torque': 0.5}" in out
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["hyperparams"]["curriculum"] == [{"at": 128, "env_kwargs": {"reward_torque": 0.5}}]
    assert cfg["trained_timesteps"] == 256


def test_sac_smoke(tmp_path):
    run = _run(
        tmp_path,
        "--n-timesteps",
        "300",
        "--n-envs",
        "2",
        "--eval-freq",
        "300",
        "--checkpoint-freq",
        "0",
        "--hyperparams",
        "learning_starts=100",
        "batch_size=32",
        "buffer_size=1000",
        algo="sac",
    )
    assert (run / "model.zip").exists() and (run / "best_model.zip").exists()
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == "sac" and cfg["hyperparams"]["features"] == "multiscale"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--algo", "dqn", "--env", ENV], "unknown algo 'dqn'; valid: ppo, sac"),
        (
            ["--algo", "ppo", "--env", "ScAttitude/Nope-v0"],
            "unknown env id 'ScAttitude/Nope-v0'; valid: ScAttitude/Reorient-v0",
        ),
        (["--algo", "ppo", "--env", ENV, "--hyperparams", "n_steps"], "expected key=value, got 'n_steps'"),
        (
            ["--algo", "ppo", "--env", ENV, "--hyperparams", "n_stepz=3"],
            "unknown ppo hyperparameter(s) ['n_stepz']; valid:",
        ),
        (
            ["--algo", "ppo", "--env", ENV, "--hyperparams", "curriculum=[{at: 10, env_kwargs: {inertia: [1, 1, 1]}}]"],
            "curriculum may only change",
        ),
        (["--algo", "ppo", "--env", ENV, "--time-budget", "0"], "--time-budget must be a finite number > 0"),
        (
            ["--algo", "ppo", "--env", ENV, "--env-kwargs", "reward_tork=1"],
            "unexpected keyword argument 'reward_tork'",
        ),
        (["--algo", "ppo", "--env", ENV, "--env-kwargs", "control_dt=-1"], "control_dt must be"),
        (["--algo", "ppo", "--env", ENV, "--hyperparams", "n_steps=[1"], "cannot parse value of 'n_steps'"),
        (["--algo", "ppo", "--env", ENV, "--hyperparams", "features=magic"], "features must be one of"),
        (["--algo", "ppo", "--env", ENV, "--hyperparams", "action_gain=0.5"], "action_gain must be a number in"),
        (["--algo", "sac", "--env", ENV, "--hyperparams", "action_gain=3"], "action_gain is for PPO"),
        (["--algo", "ppo", "--env", ENV, "--resume-action-scale", "0.5"], "--resume-action-scale needs --resume"),
        (["--algo", "ppo", "--env", ENV, "--resume-std", "0.2"], "--resume-std needs --resume"),
    ],
)
def test_bad_cli_input(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        train.main(argv + ["--output-dir", "/nonexistent/never-written"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err, err


def test_bad_cli_input_lists_valid_env_kwargs(capsys):
    with pytest.raises(SystemExit):
        train.main(["--algo", "sac", "--env", ENV, "--env-kwargs", "foo=1"])
    err = capsys.readouterr().err
    assert "reward_torque" in err and "initial_angle" in err


def test_hyperparams_files_resolve():
    files = [(algo, None) for algo in train.ALGOS] + [
        ("ppo", train.HYPERPARAMS_DIR / f)
        for f in (
            "ppo_time.yml",
            "ppo_fast.yml",
            "ppo_fast_v2.yml",
            "ppo_gain.yml",
            "ppo_gain_v2.yml",
            "ppo_gain_v3.yml",
            "ppo_curriculum.yml",
        )
    ]
    for algo, path in files:
        for env_id in ("ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0"):
            hp = train.load_hyperparams(algo, env_id, {}, path)
            train.sb3_kwargs(algo, hp)
            assert "n_timesteps" in hp and "n_envs" in hp
            args = train.build_parser().parse_args(
                ["--algo", algo, "--env", env_id] + (["--hyperparams-file", str(path)] if path else [])
            )
            train.resolve(args)  # env kwargs, curriculum and reward shaping validate
    # the residual agent's config: Reorient-v0 (its base law, the eigenaxis slew, is inertial only)
    path = train.HYPERPARAMS_DIR / "ppo_residual.yml"
    args = train.build_parser().parse_args(["--algo", "ppo", "--env", ENV, "--hyperparams-file", str(path)])
    assert train.resolve(args)["hyperparams"]["residual"]["base_kwargs"] == {"torque_margin": 1.0}
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", "ScAttitude/Orbital-v0", "--hyperparams-file", str(path)]
    )
    with pytest.raises(train.ConfigError, match="does not suit"):
        train.resolve(args)


def test_default_ppo_reorient_config_is_ppo_gain_and_the_curriculum_config_is_kept():
    """``ppo.yml``'s Reorient-v0 entry resolves to exactly ``ppo_gain.yml``'s config (the shipped
    ``ppo-reorient-fast``'s); the reward-curriculum config stays reproducible as ``ppo_curriculum.yml``."""

    def resolved(env_id: str, name: str | None = None) -> dict:
        extra = ["--hyperparams-file", str(train.HYPERPARAMS_DIR / name)] if name else []
        return train.resolve(train.build_parser().parse_args(["--algo", "ppo", "--env", env_id, *extra]))

    default, gain = resolved(ENV), resolved(ENV, "ppo_gain.yml")
    assert default == gain
    assert (default["n_envs"], default["n_timesteps"], default["hyperparams"]["action_gain"]) == (32, 3_000_000, 3.0)
    assert "curriculum" not in default["hyperparams"]
    cur = resolved(ENV, "ppo_curriculum.yml")
    assert (cur["n_envs"], cur["n_timesteps"], cur["hyperparams"]["n_steps"], cur["hyperparams"]["gamma"]) == (
        16,
        1_000_000,
        256,
        0.995,
    )
    assert cur["env_kwargs"] == {"reward_torque": 0.05}
    assert cur["hyperparams"]["curriculum"] == [{"at": 500_000, "env_kwargs": {"reward_torque": 0.25}}]
    assert not {"action_gain", "reward_shaping"} & set(cur["hyperparams"])
    # the other env ids keep ppo.yml's `default` (the curriculum file's, without its Reorient-v0 entry)
    orbital = resolved("ScAttitude/Orbital-v0")
    assert (orbital["n_envs"], orbital["n_timesteps"], orbital["hyperparams"]["n_steps"]) == (16, 3_000_000, 256)
    assert orbital["env_kwargs"] == {} and "action_gain" not in orbital["hyperparams"]


def test_learning_curves(tmp_path):
    from agents.callbacks import EVAL_COLUMNS
    from agents.learning_curves import aggregate, main, read_evaluations

    for seed in range(3):
        d = tmp_path / f"s{seed}"
        d.mkdir()
        with (d / "evaluations.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(EVAL_COLUMNS)
            for k in range(1, 5 + seed):
                w.writerow([k * 100, k, "fallback", 8, min(1.0, 0.2 * k + 0.1 * seed), 10.0 / k, 20, 1.2, 25, -10])
    runs = [read_evaluations(tmp_path / f"s{s}") for s in range(3)]
    t, mean, lo, hi = aggregate(runs, "success_rate")
    assert list(t) == [100, 200, 300, 400]  # clipped to the shortest run
    assert np.all(lo <= mean) and np.all(mean <= hi)
    out = tmp_path / "lc.png"
    assert main([str(tmp_path / f"s{s}") for s in range(3)] + ["--label", "PPO", "--out", str(out)]) == 0
    assert out.stat().st_size > 1000


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_agent_reaches_documented_success(name):
    folder = TRAINED / name
    if not (folder / "model.zip").exists():
        pytest.skip(f"{name} not shipped")
    for f in ("config.yml", "command.txt", "git_revision.txt", "train_time_s.txt", "README.md", "scores.json"):
        assert (folder / f).exists(), f
    cfg = yaml.safe_load((folder / "config.yml").read_text())
    assert cfg["env_id"] in ("ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0", "ScAttitude/Robust-v0")
    documented = json.loads((folder / "scores.json").read_text())["subset"]
    evaluate = pytest.importorskip("agents.evaluate")
    res = evaluate.evaluate(name, documented["suite"], episodes=documented["episodes"], keep_history=False)
    assert res.summary()["success_rate"] >= documented["success_rate"] - 1e-9


def test_tensorboard_logging_reads_back_scalars(tmp_path):
    """With the ``tensorboard`` extra installed, a run writes event files under ``<run>/tb/`` whose
    scalars (SB3's training losses and the harness evaluation) read back with TensorBoard's own reader."""
    pytest.importorskip("tensorboard", reason="the tensorboard extra: pip install 'sc-attitude-env[tensorboard]'")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run = _run(
        tmp_path,
        "--n-timesteps",
        "384",
        "--n-envs",
        "2",
        "--eval-freq",
        "128",
        "--checkpoint-freq",
        "0",
        "--hyperparams",
        "n_steps=64",
        "batch_size=64",
        "n_epochs=1",
        name="tb",
    )
    event_dirs = sorted({p.parent for p in (run / "tb").rglob("events.out.tfevents.*")})
    assert len(event_dirs) == 1, event_dirs
    acc = EventAccumulator(str(event_dirs[0]))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"train/value_loss", "eval/success_rate", "time/fps"} <= tags, tags
    fps = acc.Scalars("time/fps")
    assert [e.step for e in fps] == [128, 256, 384]  # one record per rollout of 2 x 64 steps
    assert all(e.value > 0 for e in fps)
    loss = acc.Scalars("train/value_loss")
    assert loss and all(np.isfinite(e.value) for e in loss)
    rows = list(csv.DictReader((run / "evaluations.csv").open()))
    success = acc.Scalars("eval/success_rate")
    # the evaluation scalar is the CSV's value, logged with the next dump
    assert success and success[0].value == pytest.approx(float(rows[0]["success_rate"]))
