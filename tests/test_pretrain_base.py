"""Behaviour cloning from the residual's batched eigenaxis law (agents.pretrain, ``expert: eigenaxis``):
the option's validation, the data set flown over groups of configs (mapped into the training
observation as the harness maps a scored env), DAgger flown by a policy, and agents.train's checks.
No CasADi needed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

import sc_attitude_env  # noqa: E402, F401
from agents import train  # noqa: E402
from agents.pretrain import PRETRAIN_KEYS, base_expert_dataset, check_pretrain  # noqa: E402
from agents.residual import EigenaxisBase  # noqa: E402

ENV = "ScAttitude/ReorientWheels-v0"
LOOPS = {"integral_gain": 0.03, "wheel_loop_gain": 0.3, "torque_margin": 0.6}


def test_check_pretrain_eigenaxis_expert_takes_the_base_kwargs_and_groups():
    spec = check_pretrain({"expert": "eigenaxis", "expert_kwargs": LOOPS, "groups": [{"wheels": "none"}]})
    assert spec["expert_kwargs"] == {k: float(v) for k, v in LOOPS.items()}
    assert spec["groups"] == [{"wheels": "none"}] and spec["n_envs"] == PRETRAIN_KEYS["n_envs"]
    # the optimal path is unchanged: no groups, its own two options
    assert check_pretrain({"n_slews": 3})["groups"] == []
    bad = [
        ({"groups": [{"wheels": "none"}]}, "groups needs expert eigenaxis"),
        ({"expert": "eigenaxis", "groups": {"wheels": "none"}}, "groups must be a list of env kwargs mappings"),
        ({"expert": "eigenaxis", "expert_kwargs": {"gain": 1}}, "expert_kwargs must be a mapping of torque_margin"),
        ({"expert": "eigenaxis", "expert_kwargs": {"integral_gain": 5.0}}, "integral_gain must be a number"),
        ({"expert": "eigenaxis", "n_envs": 0}, "n_envs must be an integer >= 1"),
        ({"expert": "eigenaxis", "groups": [{}, {"history_length": 2}]}, r"groups\[1\]: history_length must be"),
        ({"expert_kwargs": {"integral_gain": 0.03}}, "expert_kwargs must be a mapping of trim_bandwidth"),
    ]
    for value, message in bad:
        with pytest.raises(ValueError, match=message):
            check_pretrain(value, "pretrain")


def test_base_expert_dataset_labels_with_the_law_and_maps_other_layouts():
    kw = {"history_length": 2}
    data = base_expert_dataset(
        ENV, kw, n_slews=2, noise=[0.0], expert_kwargs=LOOPS, groups=[{}, {"wheels": "none"}], n_envs=2
    )
    env = gym.make(ENV, **kw)
    dim = env.observation_space.shape[0]
    assert data.obs.shape == (data.actions.shape[0], dim) and data.obs.dtype == np.float32
    assert data.episodes >= 4 and data.successes >= 1 and np.all(np.abs(data.actions) <= 1.0)
    # the first pair: the env's first observation (seed 1000000) and the law's first action
    obs, _ = env.reset(seed=PRETRAIN_KEYS["seed_offset"])
    base = EigenaxisBase.from_env(env, **LOOPS)
    np.testing.assert_allclose(data.obs[0], obs, atol=1e-6)
    np.testing.assert_allclose(data.actions[0], base.action(obs[None, :], base.start(obs[None, :], None))[0], atol=1e-6)
    env.close()
    # the wheel group's pairs come first, then the torquer group's: zero wheel momenta in every frame
    wheels = np.r_[7:10, 17:20, 27:30]  # the current frame, then the two past ones
    spinning = np.any(data.obs[:, wheels] != 0.0, axis=1)
    last = int(np.flatnonzero(spinning)[-1])
    assert 0 < last < len(data.obs) - 50 and not np.any(spinning[last + 1 :])
    assert np.any(data.obs[last + 1 :, 4:7] != 0.0)  # the torquers' slews


def test_base_expert_dataset_dagger_flies_the_policy():
    class Idle:  # never torques: the history shows the actions flown (zero), the labels are the law's
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros((len(obs), 3), dtype=np.float32), None

    kw = {"history_length": 1}
    data = base_expert_dataset(ENV, kw, n_slews=1, expert_kwargs=LOOPS, n_envs=2, policy=Idle())
    assert data.successes == 0 and np.abs(data.actions).max() > 0.5
    past_actions = data.obs[:, -3:]
    assert np.all(past_actions == 0.0)


def test_train_checks_an_eigenaxis_pretrain_without_casadi(tmp_path):
    def resolve(*hp: str, env: str = ENV):
        args = train.build_parser().parse_args(["--algo", "ppo", "--env", env, "--hyperparams", *hp])
        return train.resolve(args)

    cfg = resolve("pretrain={expert: eigenaxis, groups: [{wheels: none}]}")
    assert cfg["hyperparams"]["pretrain"]["expert"] == "eigenaxis"
    with pytest.raises(train.ConfigError, match=r"pretrain.groups\[0\]"):
        resolve("pretrain={expert: eigenaxis, groups: [{no_such_field: 1}]}")
    with pytest.raises(train.ConfigError, match="eigenaxis law does not suit"):
        resolve("pretrain={expert: eigenaxis}", env="ScAttitude/Orbital-v0")


@pytest.mark.slow
def test_train_with_an_eigenaxis_pretrain_saves_the_clone(tmp_path):
    hp = (
        "pretrain={expert: eigenaxis, n_slews: 2, n_envs: 2, noise: [0.0, 0.1], epochs: 2,"
        " dagger_rounds: 1, dagger_slews: 2}"
    )
    argv = [
        "--algo", "ppo", "--env", ENV, "--seed", "3", "--output-dir", str(tmp_path), "--run-name", "run",
        "--no-progress-bar", "--eval-freq", "0", "--checkpoint-freq", "0", "--n-timesteps", "128", "--n-envs", "2",
        "--hyperparams", "n_steps=64", "batch_size=64", "n_epochs=1", "normalize=false", hp,
    ]  # fmt: skip
    train.main(argv)
    run = tmp_path / "run"
    assert (run / "pretrained_model.zip").exists() and (run / "model.zip").exists()
    record = yaml.safe_load((run / "config.yml").read_text())["pretrain"]
    assert record["episodes"] >= 2 and record["pairs"] > 50 and record["dagger_pairs"] > 0
