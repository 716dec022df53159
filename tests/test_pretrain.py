"""Behaviour cloning from the optimal baseline (agents.pretrain): the option's validation, the expert
and DAgger data sets, the regression (only the actor's mean moves), the critic warm-up
(agents.callbacks.FreezeActor) and the ``pretrain`` hyperparameter of agents.train."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")
pytest.importorskip("casadi")

import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402

from agents import train  # noqa: E402
from agents.callbacks import FreezeActor  # noqa: E402
from agents.pretrain import (  # noqa: E402
    PRETRAIN_KEYS,
    ExpertData,
    _actor_parameters,
    _residual_error,
    behaviour_clone,
    check_pretrain,
    dagger_dataset,
    expert_dataset,
)

ENV = "ScAttitude/Reorient-v0"


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """One optimiser cache for the module (the tests plan the same slews)."""
    return tmp_path_factory.mktemp("optimal-cache")


def _model(n_envs: int = 2, **hp) -> PPO:
    from sc_attitude_env.sb3 import make_sb3_vec_env

    venv = make_sb3_vec_env(ENV, n_envs, 0)
    kw = dict(n_steps=32, batch_size=32, n_epochs=1, policy_kwargs={"net_arch": [16, 16]}, **hp)
    return PPO("MlpPolicy", venv, seed=0, device="cpu", **kw)


def test_check_pretrain_fills_defaults_and_names_bad_input():
    assert check_pretrain(None) is None
    spec = check_pretrain({"n_slews": 10})
    assert spec == {**PRETRAIN_KEYS, "n_slews": 10, "noise": [0.0, 0.1, 0.3], "learning_rate": 1e-3}
    assert check_pretrain({"expert_kwargs": {"trim_bandwidth": 1}})["expert_kwargs"] == {"trim_bandwidth": 1.0}
    bad = [
        ({"foo": 1}, "must be a mapping"),
        ({"expert": "pid"}, "expert must be one of optimal"),
        ({"n_slews": 0}, "n_slews must be an integer >= 1"),
        ({"n_slews": 2.5}, "n_slews must be an integer"),
        ({"noise": []}, "noise must be a non-empty list"),
        ({"noise": [-0.1]}, "noise must be a list of numbers >= 0"),
        ({"learning_rate": "abc"}, "learning_rate must be a number > 0"),
        ({"freeze_actor_steps": -1}, "freeze_actor_steps must be an integer >= 0"),
        ({"expert_kwargs": {"gain": 1}}, "expert_kwargs must be a mapping of trim_bandwidth, trim_damping"),
        ({"expert_kwargs": {"trim_damping": 0}}, "trim_damping must be a number > 0"),
        ({"dagger_every": 0}, "dagger_every must be an integer >= 1"),
        ({"loss": "l1"}, "loss must be one of mse, saturated"),
    ]
    for value, message in bad:
        with pytest.raises(ValueError, match=message):
            check_pretrain(value, "pretrain")


def test_expert_dataset_flies_the_optimal_slew_with_noise(cache):
    data = expert_dataset(ENV, n_slews=1, noise=[0.0, 0.3], cache=cache)
    assert data.episodes == 2 and data.successes == 2  # the expert succeeds with and without noise
    assert data.obs.shape[0] == data.actions.shape[0] > 50 and data.obs.shape[1] == 7
    assert data.obs.dtype == np.float32 and np.all(np.abs(data.actions) <= 1.0)
    # the noise-free flight's first pair is the env's first observation and the expert's first action
    import gymnasium as gym

    from baselines.optimal import OptimalSlewController

    env = gym.make(ENV)
    obs, _ = env.reset(seed=PRETRAIN_KEYS["seed_offset"])
    action, _ = OptimalSlewController.from_env(env, cache=cache).predict(obs, None, np.array([True]))
    np.testing.assert_array_equal(data.obs[0], obs)
    np.testing.assert_array_equal(data.actions[0], action)
    again = expert_dataset(ENV, n_slews=1, noise=[0.0, 0.3], cache=cache)
    np.testing.assert_array_equal(again.obs, data.obs)  # seeded: the same data set


def test_dagger_dataset_labels_the_states_a_policy_visits(cache):
    class Idle:  # a policy that never torques: the plans start from where it drifts (rest)
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros(3, dtype=np.float32), None

    data = dagger_dataset(Idle(), ENV, n_slews=1, every=200, cache=cache, max_steps=250)
    assert data.episodes == 1 and data.successes == 0
    assert data.obs.shape[0] == data.actions.shape[0] > 20 and np.all(np.abs(data.actions) <= 1.0)
    assert np.all(data.obs[:, 0] >= 0.0)  # canonical error quaternions
    np.testing.assert_allclose(np.linalg.norm(data.obs[:, :4], axis=1), 1.0, atol=1e-6)
    assert np.abs(data.actions).max() > 0.95  # the minimum-time plan saturates (to within the grid rounding of K)


def test_behaviour_clone_fits_the_mean_and_leaves_the_critic(cache):
    model = _model()
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (256, 7)).astype(np.float32)
    actions = np.tanh(obs[:, :3] * 2.0).astype(np.float32)
    critic = [p.detach().clone() for p in model.policy.value_net.parameters()]
    log_std = model.policy.log_std.detach().clone()
    losses = behaviour_clone(model.policy, ExpertData(obs, actions, 0, 0, 0.0, 0.0), epochs=30, batch_size=64)
    assert len(losses) == 30 and losses[-1] < 0.2 * losses[0]
    for before, after in zip(critic, model.policy.value_net.parameters()):
        torch.testing.assert_close(before, after)
    torch.testing.assert_close(log_std, model.policy.log_std)


def test_saturated_loss_frees_a_mean_beyond_the_bound_on_the_label_side():
    mean = torch.tensor([[1.7, -2.0, 0.3], [1.7, 0.5, -0.2]])
    target = torch.tensor([[1.0, -1.0, 0.5], [-1.0, 1.0, -0.2]])
    err = _residual_error(mean, target, "saturated")
    # beyond +-1 on the label's side: free; the wrong side: its full distance to the bound; inside: mean - a
    torch.testing.assert_close(err, torch.tensor([[0.0, 0.0, -0.2], [2.7, 0.5, 0.0]]))
    torch.testing.assert_close(_residual_error(mean, target, "mse"), mean - target)
    model = _model()
    obs = np.random.default_rng(1).uniform(-1, 1, (128, 7)).astype(np.float32)
    actions = np.sign(obs[:, :3]).astype(np.float32)  # bang-bang labels
    data = ExpertData(obs, actions, 0, 0, 0.0, 0.0)
    losses = behaviour_clone(model.policy, data, epochs=30, batch_size=16, loss="saturated")
    assert losses[-1] < 0.5 * losses[0]
    with pytest.raises(ValueError, match="loss must be one of"):
        behaviour_clone(model.policy, ExpertData(obs, actions, 0, 0, 0.0, 0.0), epochs=1, loss="huber")


def test_freeze_actor_keeps_the_actor_then_releases_it():
    model = _model()
    actor = [p.detach().clone() for p in _actor_parameters(model.policy)]
    critic = [p.detach().clone() for p in model.policy.value_net.parameters()]
    freeze = FreezeActor(128)
    model.learn(128, callback=freeze)
    for before, after in zip(actor, _actor_parameters(model.policy)):
        torch.testing.assert_close(before, after)
    assert any(not torch.equal(b, a) for b, a in zip(critic, model.policy.value_net.parameters()))
    assert all(p.requires_grad for p in _actor_parameters(model.policy))  # released at the end
    model.learn(64, callback=freeze, reset_num_timesteps=False)  # past n_steps: the actor trains
    assert any(not torch.equal(b, a) for b, a in zip(actor, _actor_parameters(model.policy)))


def test_train_pretrain_refuses_what_it_cannot_clone():
    def resolve(*hp: str, algo: str = "ppo"):
        args = train.build_parser().parse_args(["--algo", algo, "--env", ENV, "--hyperparams", *hp])
        return train.resolve(args)

    spec = "pretrain={n_slews: 1}"
    with pytest.raises(train.ConfigError, match="pretrain is for PPO"):
        resolve(spec, algo="sac")
    with pytest.raises(train.ConfigError, match="pretrain and residual cannot be combined"):
        resolve(spec, "residual={base: eigenaxis}")
    with pytest.raises(train.ConfigError, match="norm_obs false"):
        resolve(spec, "normalize=true")
    with pytest.raises(train.ConfigError, match="hyperparameter pretrain.n_slews"):
        resolve("pretrain={n_slews: 0}")
    with pytest.raises(train.ConfigError, match="the optimal expert does not suit"):
        argv = ["--algo", "ppo", "--env", "ScAttitude/Orbital-v0", "--hyperparams", spec]
        train.resolve(train.build_parser().parse_args(argv))


def test_train_with_pretrain_saves_the_clone_and_records_it(tmp_path, cache, monkeypatch):
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(cache))
    hp = (
        "pretrain={n_slews: 1, noise: [0.0], epochs: 2, dagger_rounds: 1, dagger_slews: 1, dagger_every: 100,"
        " freeze_actor_steps: 64}"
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
    assert record["episodes"] == 1 and record["expert_successes"] == 1 and record["pairs"] > 50
    assert record["dagger_pairs"] > 0 and record["loss_last"] <= record["loss_first"]
    train_s = float((run / "train_time_s.txt").read_text())
    assert train_s >= record["wall_s"] > 0  # the training time includes the cloning
    clone = PPO.load(run / "pretrained_model.zip", device="cpu")
    assert clone.policy.observation_space.shape == (7,)
