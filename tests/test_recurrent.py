"""Recurrent policies (sb3-contrib's RecurrentPPO, the ``recurrent`` extra): ``agents.train --algo
recurrentppo``, the episodes of the eigenaxis expert kept as sequences and cloned into the LSTM actor
by truncated BPTT (agents.pretrain), and the harness's loading of a recurrent zip (its LSTM state
carried per env and reset at each episode start)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")
pytest.importorskip("sb3_contrib")

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402
from sb3_contrib import RecurrentPPO  # noqa: E402

import sc_attitude_env  # noqa: E402, F401
from agents import train  # noqa: E402
from agents.policies import detect_algo, load_sb3  # noqa: E402
from agents.pretrain import (  # noqa: E402
    ExpertData,
    ExpertSequences,
    _actor_parameters,
    _pack,
    base_expert_dataset,
    base_expert_sequences,
    behaviour_clone_recurrent,
    behaviour_clone_skip_flat,
    check_pretrain,
    is_recurrent,
    sequences_from_trace,
)
from agents.recurrent import SkipLstmPolicy  # noqa: E402

ENV = "ScAttitude/ReorientWheels-v0"
LOOPS = {"integral_gain": 0.03, "wheel_loop_gain": 0.3, "torque_margin": 0.6}


def _model(env_id: str = "ScAttitude/Reorient-v0", hidden: int = 16, policy: Any = "MlpLstmPolicy") -> RecurrentPPO:
    env = gym.make(env_id)
    return RecurrentPPO(
        policy, env, n_steps=8, batch_size=8, seed=0, device="cpu",
        policy_kwargs={"lstm_hidden_size": hidden, "net_arch": [16]},
    )  # fmt: skip


def test_check_pretrain_sequence_keys():
    spec = check_pretrain({"expert": "eigenaxis"})
    assert (spec["seq_len"], spec["seq_columns"], spec["fit_budget_s"]) == (64, 256, 0)
    for key, value, message in (
        ("seq_len", 0, "seq_len must be an integer >= 1"),
        ("seq_columns", 1.5, "seq_columns must be an integer >= 1"),
        ("fit_budget_s", -1, "fit_budget_s must be an integer >= 0"),
    ):
        with pytest.raises(ValueError, match=message):
            check_pretrain({"expert": "eigenaxis", key: value})


def test_sequences_from_trace_cuts_each_sub_env_at_its_episode_starts():
    # group 0: 3 steps of 2 sub-envs (sub-env 1 restarts at step 2); group 1: 2 steps of 2 sub-envs
    rows = np.arange(10, dtype=np.float32)[:, None]
    data = ExpertData(rows, np.repeat(rows, 3, axis=1), 3, 2, 0.0, 0.0)
    t, f = True, False
    steps = [(0, [t, t]), (0, [f, f]), (0, [f, t]), (1, [t, t]), (1, [f, f])]
    trace = [(g, np.array(s)) for g, s in steps]
    seqs = sequences_from_trace(data, trace)
    got = [s[:, 0].tolist() for s in seqs.obs]
    assert got == [[0, 2, 4], [1, 3], [5], [6, 8], [7, 9]]
    assert seqs.pairs == 10 and all(a.shape == (o.shape[0], 3) for o, a in zip(seqs.obs, seqs.actions))
    assert (seqs.episodes, seqs.successes) == (3, 2)


def test_base_expert_sequences_are_the_data_sets_rows_cut_into_episodes():
    kw = {"history_length": 2}
    common = dict(n_slews=2, noise=[0.0], expert_kwargs=LOOPS, groups=[{}, {"wheels": "none"}], n_envs=2)
    data = base_expert_dataset(ENV, kw, **common)
    seqs = base_expert_sequences(ENV, kw, **common)
    assert seqs.pairs == data.obs.shape[0] and seqs.episodes == data.episodes
    np.testing.assert_array_equal(np.sort(np.concatenate(seqs.obs), axis=0), np.sort(data.obs, axis=0))
    env = gym.make(ENV, **kw)
    first, _ = env.reset(seed=1_000_000)  # group 0's sub-env 0: its first episode starts the first sequence
    np.testing.assert_allclose(seqs.obs[0][0], first, atol=1e-6)
    # an episode's later rows are its continuation: each observation's newest history frame is the
    # next row's previous one (history_length 2: [newest obs, action, older obs, action])
    assert len(seqs.obs) >= 4 and min(len(o) for o in seqs.obs[:2]) > 10
    env.close()
    with pytest.raises(ValueError, match="no policy"):
        base_expert_sequences(ENV, kw, policy=object(), **common)


def test_pack_puts_episodes_on_whole_chunks_of_the_shortest_stream():
    packed = _pack([5, 64, 130, 1], 64, 2, np.arange(4))
    assert packed == [[(0, 0), (2, 1)], [(1, 0), (3, 1)]]


def test_recurrent_actor_parameters_include_the_actor_lstm_only():
    model = _model()
    policy = model.policy
    assert is_recurrent(policy)
    ids = {id(p) for p in _actor_parameters(policy)}
    assert all(id(p) in ids for p in policy.lstm_actor.parameters())
    assert not any(id(p) in ids for p in policy.lstm_critic.parameters())
    assert id(policy.log_std) not in ids


def _memory_task(dim: int, n_seq: int, seed: int = 0) -> ExpertSequences:
    """Label: the running sum of the first observation entry's sign (a memory no memoryless policy has)."""
    rng = np.random.default_rng(seed)
    obs, act = [], []
    for n in rng.integers(20, 90, n_seq):
        o = np.zeros((n, dim), np.float32)
        o[:, 0] = rng.choice([-0.5, 0.5], n)
        o[0, 0] = 0.5
        obs.append(o)
        a = np.zeros((n, 3), np.float32)
        a[:, 0] = np.clip(np.cumsum(np.sign(o[:, 0])) / 8.0, -0.9, 0.9)
        act.append(a)
    return ExpertSequences(obs, act, len(obs), len(obs), 0.0)


def _predicted(model: RecurrentPPO, obs: np.ndarray) -> np.ndarray:
    """``model``'s actions on one episode, stepped as the harness steps it (state, episode_start)."""
    state, out = None, []
    for k in range(obs.shape[0]):
        action, state = model.predict(obs[k][None], state=state, episode_start=np.array([k == 0]), deterministic=True)
        out.append(action[0])
    return np.array(out)


@pytest.mark.parametrize("policy", ["MlpLstmPolicy", SkipLstmPolicy])
def test_behaviour_clone_recurrent_fit_is_what_predict_flies(policy):
    """The fit's chunked forward (episodes packed on chunk boundaries, the state carried between
    chunks) computes exactly what ``predict`` gives stepped from each episode's start: after two
    epochs, a third with a vanishing learning rate reports the loss of ``predict``'s actions."""
    torch.manual_seed(0)
    model = _model(hidden=8, policy=policy)
    data = _memory_task(model.observation_space.shape[0], 6)
    critic = [p.detach().clone() for p in model.policy.lstm_critic.parameters()]
    fit = dict(batch_size=2, seq_len=16, columns=3)
    behaviour_clone_recurrent(model.policy, data, epochs=2, learning_rate=1e-2, **fit)
    assert all(torch.equal(a, b) for a, b in zip(critic, model.policy.lstm_critic.parameters()))
    (loss,) = behaviour_clone_recurrent(model.policy, data, epochs=1, learning_rate=1e-12, **fit)
    sq = np.concatenate([np.mean((_predicted(model, o) - a) ** 2, axis=1) for o, a in zip(data.obs, data.actions)])
    assert np.isclose(loss, sq.mean(), rtol=1e-4)  # predict clips to [-1, 1]: the means stay inside here


def test_skip_flat_fit_is_a_memoryless_clone_the_sequence_fit_starts_from():
    torch.manual_seed(0)
    model = _model(hidden=8, policy=SkipLstmPolicy)
    data = _memory_task(model.observation_space.shape[0], 6)
    data.actions = [np.tile(o[:, :1], (1, 3)) for o in data.obs]  # a memoryless label: the input itself
    losses = behaviour_clone_skip_flat(model.policy, data, epochs=30, batch_size=64, learning_rate=1e-2)
    assert losses[-1] < 0.1 * losses[0]
    hidden = model.policy.lstm_actor.hidden_size
    assert torch.all(model.policy.mlp_extractor.policy_net[0].weight[:, :hidden] == 0)
    o = data.obs[1]
    stepped = _predicted(model, o)  # the LSTM state moves, the action does not depend on it
    np.testing.assert_allclose(
        stepped, model.predict(o, deterministic=True, episode_start=np.ones(len(o)))[0], atol=1e-6
    )
    with pytest.raises(ValueError, match="SkipLstmPolicy"):
        behaviour_clone_skip_flat(_model(hidden=8).policy, data, epochs=1)
    assert check_pretrain({"expert": "eigenaxis", "flat_epochs": 3})["seq_learning_rate"] == 0.0
    with pytest.raises(ValueError, match="seq_learning_rate must be a number >= 0"):
        check_pretrain({"expert": "eigenaxis", "seq_learning_rate": -1})


@pytest.mark.slow
@pytest.mark.parametrize("policy", ["MlpLstmPolicy", SkipLstmPolicy])
def test_behaviour_clone_recurrent_learns_a_memory(policy):
    torch.manual_seed(0)
    model = _model(hidden=16, policy=policy)
    data = _memory_task(model.observation_space.shape[0], 24)
    losses = behaviour_clone_recurrent(
        model.policy, data, epochs=60, batch_size=4, seq_len=16, columns=8, learning_rate=1e-2
    )
    assert losses[-1] < 0.2 * losses[0]
    # a memoryless fit's best is the label's mean given the input, far worse than this
    assert float(np.mean((_predicted(model, data.obs[0])[:, 0] - data.actions[0][:, 0]) ** 2)) < 0.02


@pytest.mark.parametrize("policy", ["MlpLstmPolicy", SkipLstmPolicy])
def test_recurrent_zip_is_detected_and_scored_with_its_state(tmp_path, policy):
    model = _model(policy=policy)
    model.save(tmp_path / "model.zip")
    assert detect_algo(tmp_path / "model.zip") == "recurrentppo"
    (tmp_path / "config.yml").write_text(yaml.safe_dump({"algo": "recurrentppo", "env_id": "ScAttitude/Reorient-v0"}))
    spec = load_sb3(tmp_path / "model.zip")
    assert "RECURRENTPPO" in spec.description and spec.batched
    env = gym.make("ScAttitude/Reorient-v0")
    policy = spec.build(env, None)
    obs = np.stack([env.reset(seed=s)[0] for s in (0, 1)])
    a0, state = policy.predict(obs, None, np.array([True, True]))
    assert state[0].shape == (1, 2, 16)
    a1, state1 = policy.predict(obs, state, np.array([False, False]))
    a2, _ = policy.predict(obs, state1, np.array([True, False]))  # env 0 restarts: its state is reset
    np.testing.assert_allclose(a2[0], a0[0], atol=1e-6)
    np.testing.assert_allclose(a2[1], policy.predict(obs, state1, np.array([False, False]))[0][1], atol=1e-6)
    assert not np.allclose(a1, a0) or not np.allclose(state1[0], state[0])
    env.close()


def test_train_resolves_recurrentppo_and_refuses_what_it_cannot_clone(monkeypatch):
    args = train.build_parser().parse_args(["--algo", "recurrentppo", "--env", "ScAttitude/Reorient-v0"])
    cfg = train.resolve(args)
    assert cfg["algo"] == "recurrentppo" and cfg["hyperparams"]["policy"] == "MlpLstmPolicy"
    hp = "pretrain={expert: eigenaxis, dagger_rounds: 1, n_slews: 2}"
    args = train.build_parser().parse_args(
        ["--algo", "recurrentppo", "--env", ENV, "--hyperparams", hp, "normalize=false"]
    )
    with pytest.raises(train.ConfigError, match="dagger_rounds 0"):
        train.resolve(args)
    import builtins

    real = builtins.__import__

    def no_contrib(name, *a, **kw):
        if name.startswith("sb3_contrib"):
            raise ImportError(name)
        return real(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_contrib)
    with pytest.raises(train.ConfigError, match=r"recurrent\]"):
        train._algo_class("recurrentppo")


@pytest.mark.slow
def test_train_recurrentppo_with_an_eigenaxis_pretrain(tmp_path):
    hp = (
        "pretrain={expert: eigenaxis, n_slews: 2, n_envs: 2, noise: [0.0, 0.1], epochs: 2, batch_size: 2,"
        " seq_len: 16, seq_columns: 4, freeze_actor_steps: 128}"
    )
    argv = [
        "--algo", "recurrentppo", "--env", ENV, "--seed", "3", "--output-dir", str(tmp_path), "--run-name", "run",
        "--no-progress-bar", "--eval-freq", "64", "--eval-episodes", "2", "--no-harness", "--checkpoint-freq", "0",
        "--n-timesteps", "128", "--n-envs", "2", "--env-kwargs", "history_length=2",
        "--hyperparams", "n_steps=32", "batch_size=32", "n_epochs=1", "normalize=false",
        "policy_kwargs={lstm_hidden_size: 8, net_arch: [16]}", hp,
    ]  # fmt: skip
    train.main(argv)
    run = tmp_path / "run"
    assert (run / "pretrained_model.zip").exists() and (run / "model.zip").exists()
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == "recurrentppo" and "sb3_contrib" in cfg
    assert cfg["pretrain"]["sequences"] >= 2 and cfg["pretrain"]["epochs_fitted"] == 2
    # the clone's actor is unchanged by PPO (frozen throughout), and the zip loads as RecurrentPPO
    pre = RecurrentPPO.load(run / "pretrained_model.zip", device="cpu").policy
    post = RecurrentPPO.load(run / "model.zip", device="cpu").policy
    for a, b in zip(_actor_parameters(pre), _actor_parameters(post)):
        assert torch.equal(a, b)
    assert detect_algo(run / "model.zip") == "recurrentppo"


def test_skip_lstm_policy_feeds_the_mlps_the_features_too():
    policy = _model(hidden=16, policy=SkipLstmPolicy).policy
    assert policy.mlp_extractor.policy_net[0].in_features == 16 + policy.features_dim
    assert policy.mlp_extractor.value_net[0].in_features == 16 + policy.features_dim
    with pytest.raises(ValueError, match="enable_critic_lstm"):
        env = gym.make("ScAttitude/Reorient-v0")
        RecurrentPPO(SkipLstmPolicy, env, n_steps=8, batch_size=8, policy_kwargs={"enable_critic_lstm": False})
    args = train.build_parser().parse_args(
        ["--algo", "recurrentppo", "--env", "ScAttitude/Reorient-v0", "--hyperparams", "policy=SkipLstmPolicy"]
    )
    assert train.policy_class(train.resolve(args)["hyperparams"]) is SkipLstmPolicy
    curriculum = str(train.HYPERPARAMS_DIR / "ppo_curriculum.yml")  # ppo.yml's Reorient-v0 has action_gain
    args = train.build_parser().parse_args(
        ["--algo", "ppo", "--env", "ScAttitude/Reorient-v0", "--hyperparams-file", curriculum]
        + ["--hyperparams", "policy=SkipLstmPolicy"]
    )
    with pytest.raises(train.ConfigError, match="for --algo recurrentppo"):
        train.resolve(args)
