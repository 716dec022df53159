"""Ray RLlib as the training engine: the native vector env inside RLlib's env runners (episode
lengths, i.e. the autoreset RLlib expects), checkpoints with provenance, and the scoring harness
scoring a restored checkpoint. The RLlib runs need the ``[distributed]`` extra (skipped without
it); the install hint, the features and the policy hook are tested everywhere."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.rllib_policy import INSTALL_HINT, is_rllib_checkpoint, multiscale_features

REPO = Path(__file__).resolve().parent.parent
REORIENT = "ScAttitude/Reorient-v0"


def test_engine_rllib_without_ray_exits_2_with_the_install_hint(monkeypatch, capsys):
    from agents import train

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError, Ray installed or not
    rc = train.main(["--engine", "rllib", "--algo", "ppo", "--env", REORIENT])
    err = capsys.readouterr().err
    assert rc == 2
    assert INSTALL_HINT in err and ".[all,distributed]" in err


def test_sb3_engine_is_the_default_and_unknown_engines_are_rejected(capsys):
    from agents import train

    assert train._engine(["--algo", "ppo"]) == "sb3"
    assert train._engine(["--engine", "rllib"]) == "rllib"
    with pytest.raises(SystemExit) as exc:
        train.main(["--engine", "jax", "--algo", "ppo", "--env", REORIENT])
    assert exc.value.code == 2 and "sb3" in capsys.readouterr().err


def test_multiscale_features_equal_the_sb3_feature_layer():
    torch = pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    from agents.features import MultiScaleExtractor

    obs = np.random.default_rng(0).uniform(-1, 1, (5, 7)).astype(np.float32)
    obs[0, :3] = (0.0, 0.004, -0.0087)  # fine-pointing scale
    layer = MultiScaleExtractor(gym.spaces.Box(-1.0, 1.0, (7,), np.float32))
    want = layer(torch.from_numpy(obs)).numpy()
    got = multiscale_features(obs)
    assert got.shape == (5, 21) and got.dtype == np.float32
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(multiscale_features(obs[2]), got[2])


def test_policy_hook_recognises_only_rllib_checkpoints(tmp_path):
    from agents.policies import resolve_policy

    assert not is_rllib_checkpoint(tmp_path)
    with pytest.raises(ValueError, match="RLlib checkpoint folder"):
        resolve_policy(str(tmp_path))
    (tmp_path / "checkpoint").mkdir()
    (tmp_path / "checkpoint" / "rllib_checkpoint.json").write_text("{}")
    assert is_rllib_checkpoint(tmp_path) and is_rllib_checkpoint(tmp_path / "checkpoint")
    with pytest.raises(ValueError, match="RLlib"):  # recognised, but not loadable (empty)
        resolve_policy(str(tmp_path))


# --- with Ray RLlib installed ----------------------------------------------------------------------

EPISODE = 20  # steps: no episode can end earlier (1 N m against J = 20 kg m^2 reaches 0.2 rad/s; 1 deg held 2 s)


def test_hyperparams_files_resolve_and_bad_keys_name_the_valid_ones():
    pytest.importorskip("ray.rllib")
    from agents import rllib_train as R

    for algo in R.ALGOS:
        for env_id in ("ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0"):
            hp = R.load_hyperparams(algo, env_id, {})
            assert hp["features"] == "multiscale" and hp["model"]["fcnet_hiddens"] == [128, 128]
    hp = R.load_hyperparams("ppo", REORIENT, R.parse_overrides(["training.lr=1e-4", "model.fcnet_hiddens=[8]"], "x"))
    assert hp["training"]["lr"] == 1e-4 and hp["training"]["num_epochs"] == 10 and hp["model"]["fcnet_hiddens"] == [8]
    with pytest.raises(R.ConfigError, match="valid: .*clip_param"):
        R.load_hyperparams("ppo", REORIENT, {"training": {"n_steps": 256}})
    with pytest.raises(R.ConfigError, match="valid: training, env_runners"):
        R.load_hyperparams("ppo", REORIENT, {"gamma": 0.9})


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    """Two PPO iterations, 2 env runners x 2 native sub-envs, 1 CPU each (~40 s with Ray's start-up)."""
    pytest.importorskip("ray.rllib")
    from agents import rllib_train

    out = tmp_path_factory.mktemp("rllib")
    argv = [
        "--engine", "rllib", "--algo", "ppo", "--env", REORIENT, "--seed", "3",
        "--n-timesteps", "400", "--num-env-runners", "2", "--num-envs-per-env-runner", "2",
        "--num-cpus-per-env-runner", "1", "--num-cpus", "2",
        "--hyperparams", "training.train_batch_size_per_learner=200", "training.minibatch_size=100",
        "training.num_epochs=1", "model.fcnet_hiddens=[16,16]",
        "--env-kwargs", f"max_episode_steps={EPISODE}",
        "--eval-freq", "400", "--eval-episodes", "2", "--checkpoint-freq", "200",
        "--output-dir", str(out), "--run-name", "ppo",
    ]  # fmt: skip
    assert rllib_train.main(argv) == 0
    return out / "ppo"


def test_rllib_ppo_runs_on_the_native_vector_env_with_full_episodes(ppo_run):
    rows = list(csv.DictReader((ppo_run / "progress.csv").open()))
    assert len(rows) == 2 and int(rows[-1]["timesteps"]) >= 400
    # 4 sub-envs x 100 steps each: 5 episodes per sub-env, so most began after an autoreset; a
    # wrong autoreset mode gives 19-step episodes after the first (and a non-reset first obs)
    for r in rows:
        assert float(r["num_episodes"]) >= 1
        assert float(r["episode_len_min"]) == float(r["episode_len_max"]) == EPISODE, r
    cfg = yaml.safe_load((ppo_run / "config.yml").read_text())
    assert cfg["hyperparams"]["env_runners"]["gym_env_vectorize_mode"] == "vector_entry_point"
    assert cfg["hyperparams"]["env_runners"]["num_env_runners"] == 2
    assert cfg["engine"] == "rllib" and cfg["trained_timesteps"] >= 400 and cfg["train_cpu_s"] > 0
    assert cfg["env_runner_cpu_s"] > 0  # the remote runners did the sampling


def test_rllib_run_records_provenance_and_checkpoints(ppo_run):
    for name in ("config.yml", "command.txt", "git_revision.txt", "train_time_s.txt", "train_cpu_s.txt"):
        assert (ppo_run / name).read_text().strip(), name
    assert "--engine rllib" in (ppo_run / "command.txt").read_text()
    assert float((ppo_run / "train_time_s.txt").read_text()) > 0
    for ckpt in ("checkpoint", "best_checkpoint", "checkpoints/step_200"):
        assert is_rllib_checkpoint(ppo_run / ckpt), ckpt
    meta = yaml.safe_load((ppo_run / "checkpoint" / "policy.yml").read_text())
    assert meta["env_id"] == REORIENT and meta["features"] == "multiscale" and meta["algo"] == "ppo"
    evals = list(csv.DictReader((ppo_run / "evaluations.csv").open()))
    assert len(evals) == 1 and evals[0]["evaluator"].startswith("suite:slew") and evals[0]["n_episodes"] == "2"


def test_rllib_checkpoint_is_scored_by_the_harness(ppo_run, tmp_path):
    from agents.evaluate import evaluate
    from agents.policies import resolve_policy

    spec = resolve_policy(str(ppo_run / "checkpoint"))
    policy = spec.build(None, None)
    assert spec.kind == "rllib" and policy.observation_shape == (7,)
    obs = np.random.default_rng(1).uniform(-1, 1, (3, 7)).astype(np.float32)
    a1, _ = policy.predict(obs, deterministic=True)
    a2, _ = policy.predict(obs, deterministic=True)
    assert a1.shape == (3, 3) and a1.dtype == np.float32 and np.all(np.abs(a1) <= 1.0)
    np.testing.assert_array_equal(a1, a2)  # deterministic
    np.testing.assert_allclose(policy.predict(obs[1])[0], a1[1], atol=1e-6)  # one obs = a batch of one
    res = evaluate(str(ppo_run), "slew", episodes=2, keep_history=False)  # the run folder works too
    assert len(res.episodes) == 2 and not res.errors
    # the documented command line
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    cmd = [sys.executable, "-m", "agents.evaluate", "--policy", str(ppo_run / "checkpoint"), "--suite", "slew"]
    cmd += ["--episodes", "2", "--no-plots", "--no-optimal", "--out", str(tmp_path)]
    done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "| ppo |" in (tmp_path / "leaderboard.md").read_text()


@pytest.mark.parametrize(
    ("flags", "name"),
    [
        (["--seed", "-1"], "--seed"),
        (["--n-timesteps", "nan"], "--n-timesteps"),  # not int(nan): a ValueError traceback
        (["--eval-freq", "-5"], "--eval-freq"),
        (["--eval-episodes", "0"], "--eval-episodes"),
        (["--checkpoint-freq", "nan"], "--checkpoint-freq"),
        (["--time-budget", "nan"], "--time-budget"),
        (["--threads", "0"], "--threads"),
        (["--num-cpus-per-env-runner", "nan"], "--num-cpus-per-env-runner"),
        (["--run-name", "../x"], "--run-name"),
        (["--output-dir", "/etc/passwd"], "--output-dir"),
    ],
)
def test_rllib_flags_are_checked_before_anything_runs(flags, name):
    """Without Ray too: ``resolve`` checks the flags before the hyperparameters or Ray."""
    from agents import rllib_train as R

    args = R.build_parser().parse_args(["--algo", "ppo", "--env", REORIENT, *flags])
    with pytest.raises(R.ConfigError, match=name):
        R.resolve(args)
