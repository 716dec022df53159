"""Other RL frameworks use the envs unmodified: TorchRL's ``GymEnv`` (``check_env_specs`` on both
ids) and rl-baselines3-zoo (``python -m rl_zoo3.train`` with the shipped zoo files trains the
agent of ``agents.train``, curriculum included). The framework runs are skipped where the
framework is not installed (the ``[frameworks]`` extra); the zoo files and hooks are checked
everywhere SB3 is."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import sc_attitude_env

REPO = Path(__file__).resolve().parent.parent
ZOO_DIR = REPO / "agents" / "hyperparams" / "zoo"
IDS = pytest.mark.parametrize("env_id", sc_attitude_env.ENV_IDS)
V0_IDS = pytest.mark.parametrize("env_id", ("ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0"))  # the zoo files' ids


# --- TorchRL -------------------------------------------------------------------------------------


@IDS
def test_torchrl_gymenv_passes_check_env_specs(env_id):
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    env = GymEnv(f"sc_attitude_env:{env_id}", max_episode_steps=3)
    check_env_specs(env)
    td = env.rollout(7, break_when_any_done=False)  # crosses two episode ends: TorchRL resets
    assert td.batch_size == (7,)
    import gymnasium as gym

    obs_dim = gym.make(env_id).observation_space.shape[0]
    assert td["observation"].shape == (7, obs_dim) and td["next", "observation"].shape == (7, obs_dim)
    np.testing.assert_array_equal(td["next", "truncated"].squeeze(-1).numpy(), [0, 0, 1, 0, 0, 1, 0])


# --- rl-baselines3-zoo ---------------------------------------------------------------------------


def _zoo(algo: str) -> dict:
    return yaml.safe_load((ZOO_DIR / f"{algo}.yml").read_text())


@pytest.mark.parametrize("algo", ["ppo", "sac"])
@V0_IDS
def test_zoo_files_hold_the_agents_train_hyperparameters(algo, env_id):
    """The zoo entry and agents.train's resolved hyperparameters name the same values (PPO on
    Reorient-v0: the curriculum config, ``ppo_curriculum.yml``; zoo has no hook here for the action
    gain and reward shaping of ``ppo.yml``'s entry)."""
    pytest.importorskip("stable_baselines3")
    from agents.train import HYPERPARAMS_DIR, load_hyperparams

    path = HYPERPARAMS_DIR / "ppo_curriculum.yml" if (algo, env_id) == ("ppo", "ScAttitude/Reorient-v0") else None
    ours = load_hyperparams(algo, env_id, {}, path)
    zoo = _zoo(algo)[env_id]
    for key, value in ours.items():
        if key in ("policy", "features", "features_kwargs", "policy_kwargs", "curriculum", "normalize"):
            continue
        assert float(zoo[key]) == float(value) if isinstance(value, (int, float)) else zoo[key] == value, key
    assert zoo["policy"] == f"agents.zoo.MultiScale{algo.upper()}Policy" and ours["features"] == "multiscale"
    assert eval(zoo["policy_kwargs"], {"nn": __import__("torch").nn})["net_arch"] == ours["policy_kwargs"]["net_arch"]
    if ours.get("normalize"):
        assert eval(zoo["normalize"]) == ours["normalize"]
    else:
        assert "normalize" not in zoo
    stages = [next(iter(c.values()))["stages"] for c in zoo.get("callback") or []]
    assert stages == ([ours["curriculum"]] if ours.get("curriculum") else [])


def test_reward_curriculum_rebuilds_the_envs_at_the_stage(capsys):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.features import MultiScaleExtractor
    from agents.zoo import MultiScalePPOPolicy, RewardCurriculum

    venv = VecNormalize(make_vec_env("ScAttitude/Reorient-v0", n_envs=2, seed=0), norm_obs=False)
    model = PPO(MultiScalePPOPolicy, venv, n_steps=32, batch_size=32, n_epochs=1, seed=0, device="cpu")
    assert isinstance(model.policy.features_extractor, MultiScaleExtractor)
    cb = RewardCurriculum([{"at": 100, "env_kwargs": {"reward_torque": 0.25}}])
    model.learn(64, callback=cb)
    assert [e.unwrapped.config.reward_torque for e in venv.venv.envs] == [0.05, 0.05]  # not reached yet
    ret_rms = venv.ret_rms.mean
    model.learn(64, callback=cb, reset_num_timesteps=False)
    assert [e.unwrapped.config.reward_torque for e in venv.venv.envs] == [0.25, 0.25]
    assert venv.ret_rms.count > 64 and venv.ret_rms.mean != ret_rms  # statistics kept and updated
    assert "[curriculum] from step 128" in capsys.readouterr().out
    with pytest.raises(ValueError, match="may only change"):
        RewardCurriculum([{"at": 10, "env_kwargs": {"inertia": (1, 2, 3)}}])


def test_rl_zoo_trains_the_agent_and_the_harness_scores_it(tmp_path):
    # never import rl_zoo3 here: importing it replaces Gymnasium's TimeLimit process-wide
    # (rl_zoo3.gym_patches adds info["TimeLimit.truncated"]); zoo runs in its own process
    if importlib.util.find_spec("rl_zoo3") is None:
        pytest.skip("rl_zoo3 is not installed (the [frameworks] extra)")
    conf = _zoo("ppo")
    entry = conf["ScAttitude/Reorient-v0"]
    entry.update(n_envs=2, n_steps=64, batch_size=64, n_epochs=1)  # a short run of the shipped entry
    entry["callback"][0]["agents.zoo.RewardCurriculum"]["stages"][0]["at"] = 128
    short = tmp_path / "ppo.yml"
    short.write_text(yaml.safe_dump({"ScAttitude/Reorient-v0": entry}))
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "ScAttitude/Reorient-v0"]
    cmd += ["--gym-packages", "sc_attitude_env", "-conf", str(short), "-n", "256", "--eval-freq", "-1"]
    cmd += ["--seed", "0", "-f", str(tmp_path / "logs")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "[curriculum] from step 128: env kwargs {'reward_torque': 0.25}" in done.stdout
    model = tmp_path / "logs" / "ppo" / "ScAttitude-Reorient-v0_1" / "ScAttitude-Reorient-v0.zip"
    assert model.is_file()
    from agents.evaluate import evaluate

    res = evaluate(str(model), "slew", episodes=2, keep_history=False)
    assert len(res.episodes) == 2 and not res.errors
    from stable_baselines3 import PPO

    from agents.features import MultiScaleExtractor

    loaded = PPO.load(model, device="cpu")
    assert isinstance(loaded.policy.features_extractor, MultiScaleExtractor)
    assert loaded.n_steps == 64 and loaded.gamma == 0.995
    assert "rl_zoo3" not in sys.modules  # Gymnasium's TimeLimit in this process is still Gymnasium's
