"""Behaviour cloning from the time-optimal manoeuvre, as a warm start for PPO (``pretrain`` hyperparameter).

The minimum-time rest-to-rest reorientation is an autonomous problem, so its optimal control is a
feedback ``u*(d, w)`` of the state alone: a memoryless policy on the env's observation can
represent it. This module builds a data set of that feedback and fits the PPO actor's Gaussian
mean to it by supervised regression before reinforcement learning starts (distillation; Ross &
Bagnell's DAgger / Laskey et al. 2017's DART for the noise):

* :func:`expert_dataset`: ``n_slews`` episodes of the training env (its config, its own reset
  distribution, seeded ``seed_offset + i``: not the harness's suites), each planned once by
  :class:`baselines.optimal.OptimalSlewController` (CasADi/IPOPT on the env's control grid,
  cached on disk) and flown ``len(noise)`` times: once per entry of ``noise``, the env's action
  being the expert's plus Gaussian noise of that standard deviation (DART-style: the states
  visited drift off the plan, and the label there is the expert's correction: its plan torque
  plus its trim, then the capture law once the plan is over). Pairs ``(observation, expert
  action)``, the action normalised to ``[-1, 1]``.
* :func:`dagger_dataset`: one DAgger round, the states a policy (the clone) visits, replanned by
  the optimiser from there and labelled with the plans' torques.
* :func:`behaviour_clone`: Adam on the squared error between the actor's Gaussian mean and the
  expert's action (:data:`LOSSES`; the critic and ``log_std`` are not touched). PPO then fine-tunes the
  cloned actor with the run's reward (``agents.train``: the hyperparameter ``pretrain``; the
  cloned model is saved as ``pretrained_model.zip`` in the run folder before PPO starts).

The figures (solve and fit times, the cloned policy's and the fine-tuned agent's scores) are in
``agents/hyperparams/ppo_optimal.yml`` with the commands that reproduce them.

``expert: eigenaxis`` clones the residual's batched eigenaxis law with its loops instead
(:func:`base_expert_dataset`, groups of configs mapped into the training observation; figures in
``agents/hyperparams/ppo_robust_clone.yml``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "LOSSES",
    "PRETRAIN_KEYS",
    "ExpertData",
    "ExpertSequences",
    "base_expert_dataset",
    "base_expert_sequences",
    "behaviour_clone",
    "behaviour_clone_recurrent",
    "behaviour_clone_skip_flat",
    "check_pretrain",
    "dagger_dataset",
    "expert_dataset",
    "pretrain_model",
]

PRETRAIN_KEYS = {
    "expert": "optimal",
    "n_slews": 300,
    "noise": [0.0, 0.1, 0.3],
    "seed_offset": 1_000_000,
    "epochs": 60,
    "batch_size": 256,
    "learning_rate": 1.0e-3,
    "freeze_actor_steps": 0,
    "expert_kwargs": {},
    "dagger_rounds": 0,
    "dagger_slews": 40,
    "dagger_every": 8,
    "dagger_seed_offset": 2_000_000,
    "loss": "mse",
    "groups": [],
    "n_envs": 16,
    "seq_len": 64,
    "seq_columns": 256,
    "fit_budget_s": 0,
    "flat_epochs": 0,
    "flat_batch_size": 1024,
    "seq_learning_rate": 0.0,
}
"""The keys of the ``pretrain`` hyperparameter and their defaults.

``expert`` the policy imitated (``optimal``: :class:`baselines.optimal.OptimalSlewController`);
``n_slews`` training-env episodes planned; ``noise`` the action-noise standard deviations, one
flight per entry and slew (0: the expert's own flight; drawn from the run's seed); ``seed_offset``
the env seed of the first slew; ``epochs``, ``batch_size``, ``learning_rate`` the regression's;
``freeze_actor_steps``: PPO leaves the cloned actor (its network and ``log_std``) unchanged for this
many env steps, so that the critic learns the cloned policy's values first
(:class:`agents.callbacks.FreezeActor`); ``expert_kwargs`` options of the expert among
:data:`EXPERT_KWARGS` (its trim and capture law's ``trim_bandwidth`` [rad/s] and ``trim_damping``:
the labels off the plan); ``dagger_rounds`` rounds of :func:`dagger_dataset` after the first fit,
each on ``dagger_slews`` episodes (seeds ``dagger_seed_offset + round * dagger_slews + i``)
replanned every ``dagger_every`` steps, the fit continued for ``epochs`` on all the data so far
after each; ``loss`` the regression's, one of :data:`LOSSES`.

``expert: eigenaxis`` imitates the residual's batched eigenaxis law instead
(:class:`agents.residual.EigenaxisBase`, stateful: its plan clock, and the loops of
:class:`agents.residual.BaseLoops`), flown over ``n_envs`` native sub-envs at a time
(:func:`base_expert_dataset`); ``expert_kwargs`` are then its ``base_kwargs``
(:data:`agents.residual.BASE_KWARGS` and :data:`agents.residual.LOOP_KWARGS`), ``n_slews`` the
episodes per group, ``groups`` a list of env kwargs overrides of the training config whose
episodes are added to the data set, their observations mapped into the training layout as the
harness maps them (:func:`agents.policies.observation_indices`: e.g. zero wheel momenta on
torquers); ``dagger_every`` is unused (the law labels every step the clone flies).

A recurrent policy (sb3-contrib's ``RecurrentPPO``, ``MlpLstmPolicy``) is cloned on whole episodes
instead (:func:`base_expert_sequences`, :func:`behaviour_clone_recurrent`: truncated
backpropagation through time in chunks of ``seq_len`` steps, the LSTM state carried from chunk to
chunk of an episode, the episodes packed into ``seq_columns`` parallel streams; ``batch_size`` is
then the number of streams per minibatch; ``fit_budget_s`` > 0 stops the fit after the epoch that
passes that many seconds of wall time). With ``agents.recurrent.SkipLstmPolicy`` (the MLP reads
the LSTM output and the features), ``flat_epochs`` > 0 first fits the MLP alone on the pairs
(minibatches of ``flat_batch_size``, the LSTM's input to the MLP zeroed: a memoryless clone, as
:func:`behaviour_clone`), so that the sequence fit starts from that clone and the LSTM only adds
memory (:func:`behaviour_clone_skip_flat`); ``seq_learning_rate`` > 0 is then the sequence fit's
learning rate (0: ``learning_rate``). ``expert: eigenaxis`` only, no DAgger rounds."""

EXPERT_KWARGS = ("trim_bandwidth", "trim_damping")
"""Options of the ``optimal`` expert."""

EXPERTS = ("optimal", "eigenaxis")

LOSSES = ("mse", "saturated")
"""Regression losses of :func:`behaviour_clone`: ``mse`` the squared error of the Gaussian mean;
``saturated`` the squared error of the action the env flies, ``clip(mean, -1, 1)``, except that a
mean beyond the bound on the side of a saturated label (``|a*| = 1``) costs nothing, and one beyond
it on the other side costs its full distance (so the gradient never vanishes): the fit may then
make the mean as steep as the bang-bang labels are across a switching surface."""


def check_pretrain(value: Any, name: str = "pretrain") -> dict[str, Any] | None:
    """``None``, or the ``pretrain`` mapping with its defaults filled in (:data:`PRETRAIN_KEYS`);
    ``ValueError`` naming ``name`` and the offending key."""
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) - set(PRETRAIN_KEYS):
        raise ValueError(f"{name} must be a mapping of {', '.join(PRETRAIN_KEYS)}, got {value!r}")
    out = {**PRETRAIN_KEYS, **value}
    if out["expert"] not in EXPERTS:
        raise ValueError(f"{name}.expert must be one of {', '.join(EXPERTS)}, got {out['expert']!r}")

    def integer(key: str, lo: int) -> int:
        v = out[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v != int(v) or int(v) < lo:
            raise ValueError(f"{name}.{key} must be an integer >= {lo}, got {v!r}")
        return int(v)

    for key, lo in (
        ("n_slews", 1),
        ("seed_offset", 0),
        ("epochs", 0),
        ("batch_size", 1),
        ("freeze_actor_steps", 0),
        ("dagger_rounds", 0),
        ("dagger_slews", 1),
        ("dagger_every", 1),
        ("dagger_seed_offset", 0),
    ):
        out[key] = integer(key, lo)
    noise = out["noise"]
    if not isinstance(noise, (list, tuple)) or not noise:
        raise ValueError(f"{name}.noise must be a non-empty list of standard deviations >= 0, got {noise!r}")
    try:
        out["noise"] = [float(s) for s in noise]
    except (TypeError, ValueError):
        raise ValueError(f"{name}.noise must be a list of numbers >= 0, got {noise!r}") from None
    if not all(math.isfinite(s) and s >= 0.0 for s in out["noise"]):
        raise ValueError(f"{name}.noise must be a list of numbers >= 0, got {noise!r}")
    try:
        lr = float(out["learning_rate"])
    except (TypeError, ValueError):
        lr = math.nan
    if not (math.isfinite(lr) and lr > 0.0):
        raise ValueError(f"{name}.learning_rate must be a number > 0, got {out['learning_rate']!r}")
    out["learning_rate"] = lr
    if out["loss"] not in LOSSES:
        raise ValueError(f"{name}.loss must be one of {', '.join(LOSSES)}, got {out['loss']!r}")
    allowed = EXPERT_KWARGS
    if out["expert"] == "eigenaxis":
        from agents.residual import BASE_KWARGS, LOOP_KWARGS

        allowed = BASE_KWARGS + LOOP_KWARGS
    out["n_envs"] = integer("n_envs", 1)
    out["seq_len"] = integer("seq_len", 1)
    out["seq_columns"] = integer("seq_columns", 1)
    out["fit_budget_s"] = integer("fit_budget_s", 0)
    out["flat_epochs"] = integer("flat_epochs", 0)
    out["flat_batch_size"] = integer("flat_batch_size", 1)
    try:
        seq_lr = float(out["seq_learning_rate"])
    except (TypeError, ValueError):
        seq_lr = math.nan
    if not (math.isfinite(seq_lr) and seq_lr >= 0.0):
        raise ValueError(f"{name}.seq_learning_rate must be a number >= 0, got {out['seq_learning_rate']!r}")
    out["seq_learning_rate"] = seq_lr
    groups = out["groups"] or []
    if not isinstance(groups, (list, tuple)) or not all(isinstance(g, dict) for g in groups):
        raise ValueError(f"{name}.groups must be a list of env kwargs mappings, got {groups!r}")
    for i, g in enumerate(groups):
        if "history_length" in g:  # the observation size: the training config's in every group
            raise ValueError(f"{name}.groups[{i}]: history_length must be the training config's (set it in env_kwargs)")
    if groups and out["expert"] != "eigenaxis":
        raise ValueError(f"{name}.groups needs expert eigenaxis (the optimal expert flies the training config only)")
    out["groups"] = [dict(g) for g in groups]
    kw = out["expert_kwargs"] or {}
    if not isinstance(kw, dict) or set(kw) - set(allowed):
        raise ValueError(f"{name}.expert_kwargs must be a mapping of {', '.join(allowed)}, got {kw!r}")
    if out["expert"] == "eigenaxis":
        from agents.residual import check_residual

        try:
            check_residual({"base_kwargs": kw}, f"{name}.expert_kwargs")
        except ValueError as exc:
            raise ValueError(str(exc).replace(f"{name}.expert_kwargs.base_kwargs", f"{name}.expert_kwargs")) from None
        out["expert_kwargs"] = {k: float(v) for k, v in kw.items()}
        return out
    out["expert_kwargs"] = {}
    for key, v in kw.items():
        try:
            f = float(v)
        except (TypeError, ValueError):
            f = math.nan
        if isinstance(v, bool) or not (math.isfinite(f) and f > 0.0):
            raise ValueError(f"{name}.expert_kwargs.{key} must be a number > 0, got {v!r}")
        out["expert_kwargs"][key] = f
    return out


@dataclass
class ExpertData:
    """The cloning data set: ``obs`` (n, obs_dim) float32, ``actions`` (n, 3) float32 in [-1, 1]
    (the expert's, at each visited state), and how it was made: ``episodes`` flown, of which
    ``successes`` ended in success, ``solve_cpu_s`` / ``cpu_s`` process CPU time of the plans and
    of the whole build [s]."""

    obs: NDArray[np.float32]
    actions: NDArray[np.float32]
    episodes: int
    successes: int
    solve_cpu_s: float
    cpu_s: float

    def extended(self, extra: ExpertData) -> ExpertData:
        """This data set with ``extra``'s pairs appended (a DAgger round's); the build record stays
        this one's."""
        return ExpertData(
            np.concatenate([self.obs, extra.obs]),
            np.concatenate([self.actions, extra.actions]),
            self.episodes,
            self.successes,
            self.solve_cpu_s,
            self.cpu_s,
        )

    def summary(self) -> str:
        return (
            f"{self.obs.shape[0]} pairs from {self.episodes} episodes ({self.successes} successes), "
            f"plans {self.solve_cpu_s:.0f} s CPU, build {self.cpu_s:.0f} s CPU"
        )


def expert_dataset(
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    *,
    n_slews: int = PRETRAIN_KEYS["n_slews"],
    noise: list[float] | tuple[float, ...] = tuple(PRETRAIN_KEYS["noise"]),
    seed_offset: int = PRETRAIN_KEYS["seed_offset"],
    rng_seed: int = 0,
    cache: Any = True,
    max_steps: int | None = None,
    expert_kwargs: dict[str, float] | None = None,
) -> ExpertData:
    """Fly the minimum-time expert on ``n_slews`` episodes of ``env_id`` (see the module docstring).

    Episode ``i`` is the env's reset with seed ``seed_offset + i``; flight ``j`` of it adds
    ``N(0, noise[j]^2)`` to every action (drawn from ``default_rng(rng_seed)``, in order) and is
    clipped to the action box. ``cache``: the optimiser's disk cache (``True``: the default
    directory). ``max_steps``: an episode's cap (default: the env's time limit). Needs CasADi (or
    a cache holding every plan). ``expert_kwargs``: options of the expert's controller."""
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401  (registers the envs)
    from baselines.optimal import OptimalSlewController

    c0 = time.process_time()
    env = gym.make(env_id, **(env_kwargs or {}))
    limit = max_steps or getattr(env.spec, "max_episode_steps", None) or 500
    expert = OptimalSlewController.from_env(env, cache=cache, **(expert_kwargs or {}))
    rng = np.random.default_rng(rng_seed)
    obs_out: list[NDArray] = []
    act_out: list[NDArray] = []
    episodes = successes = 0
    solve_cpu = 0.0
    try:
        for i in range(int(n_slews)):
            for sigma in noise:
                obs, _ = env.reset(seed=int(seed_offset) + i)
                t = time.process_time()
                action, state = expert.predict(obs, None, np.array([True]), True)
                solve_cpu += time.process_time() - t
                for _ in range(limit):
                    obs_out.append(np.asarray(obs, dtype=np.float32))
                    act_out.append(np.asarray(action, dtype=np.float32))
                    flown = action if sigma == 0.0 else np.clip(action + sigma * rng.standard_normal(3), -1.0, 1.0)
                    obs, _, terminated, truncated, info = env.step(np.asarray(flown, dtype=np.float32))
                    if terminated or truncated:
                        successes += bool(info.get("is_success", False))
                        break
                    action, state = expert.predict(obs, state, np.array([False]), True)
                episodes += 1
    finally:
        env.close()
    return ExpertData(
        np.stack(obs_out).astype(np.float32),
        np.stack(act_out).astype(np.float32),
        episodes,
        successes,
        solve_cpu,
        time.process_time() - c0,
    )


def dagger_dataset(
    policy: Any,
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    *,
    n_slews: int = 50,
    every: int = 5,
    seed_offset: int = 2_000_000,
    cache: Any = True,
    max_steps: int | None = None,
    expert_kwargs: dict[str, float] | None = None,
) -> ExpertData:
    """One DAgger round (Ross, Gordon & Bagnell 2011): the states ``policy`` visits, labelled by the expert.

    ``policy`` (anything with SB3's ``predict``, deterministic) flies ``n_slews`` episodes of the
    env (seeds ``seed_offset + i``); every ``every`` steps the expert plans the minimum-time
    manoeuvre from the state reached (:meth:`baselines.optimal.OptimalSlewController.plan`, a
    non-zero initial rate included), and every node of that plan becomes a pair: the node's
    observation (error quaternion, scaled rate) and the plan's torque there, normalised. So the
    clone learns what the optimum does from where it actually goes (e.g. when it brakes too
    early), not only near the expert's own flights. Reorient-v0's observation only (error
    quaternion and rate: the nodes' observations are built from the planned states)."""
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401  (registers the envs)
    from baselines.optimal import OptimalSlewController
    from sc_attitude_env.core.quaternion import quat_canonical

    c0 = time.process_time()
    env = gym.make(env_id, **(env_kwargs or {}))
    limit = max_steps or getattr(env.spec, "max_episode_steps", None) or 500
    expert = OptimalSlewController.from_env(env, cache=cache, **(expert_kwargs or {}))
    lay = expert.obs_layout
    if expert.obs_dim != lay.error_quaternion.stop - lay.error_quaternion.start + 3:
        env.close()
        raise ValueError(f"dagger_dataset: {env_id}'s observation has more than the error quaternion and rate")
    obs_out: list[NDArray] = []
    act_out: list[NDArray] = []
    episodes = successes = 0
    solve_cpu = 0.0
    try:
        for i in range(int(n_slews)):
            obs, _ = env.reset(seed=int(seed_offset) + i)
            for k in range(limit):
                if k % int(every) == 0:
                    t = time.process_time()
                    plan = expert.plan(obs)
                    solve_cpu += time.process_time() - t
                    if plan.n_intervals:
                        x = plan.states[: plan.n_intervals]
                        o = np.zeros((x.shape[0], expert.obs_dim), dtype=np.float32)
                        o[:, lay.error_quaternion] = quat_canonical(x[:, :4])
                        o[:, lay.rate] = x[:, 4:7] / expert.max_rate
                        obs_out.append(o)
                        act_out.append(np.clip(plan.torques / expert.max_torque, -1.0, 1.0).astype(np.float32))
                action, _ = policy.predict(np.asarray(obs, dtype=np.float32), deterministic=True)
                obs, _, terminated, truncated, info = env.step(np.asarray(action, dtype=np.float32))
                if terminated or truncated:
                    successes += bool(info.get("is_success", False))
                    break
            episodes += 1
    finally:
        env.close()
    if not obs_out:
        obs_out, act_out = [np.zeros((0, expert.obs_dim), np.float32)], [np.zeros((0, 3), np.float32)]
    return ExpertData(
        np.concatenate(obs_out), np.concatenate(act_out), episodes, successes, solve_cpu, time.process_time() - c0
    )


def _training_layout(env_id: str, env_kwargs: dict[str, Any]) -> tuple[Any, Any]:
    """``(nominal config, observation layout)`` of the training env."""
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401  (registers the envs)
    from sc_attitude_env.envs.layout import observation_layout

    env = gym.make(env_id, **env_kwargs)
    try:
        cfg = env.unwrapped.config
    finally:
        env.close()
    return cfg, observation_layout(cfg)


def base_expert_dataset(
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    *,
    n_slews: int = 100,
    noise: list[float] | tuple[float, ...] = tuple(PRETRAIN_KEYS["noise"]),
    seed_offset: int = PRETRAIN_KEYS["seed_offset"],
    rng_seed: int = 0,
    expert_kwargs: dict[str, float] | None = None,
    groups: list[dict[str, Any]] | None = None,
    n_envs: int = PRETRAIN_KEYS["n_envs"],
    policy: Any = None,
    trace: list[tuple[int, NDArray[np.bool_]]] | None = None,
) -> ExpertData:
    """Fly the batched eigenaxis law (:class:`agents.residual.EigenaxisBase` with ``expert_kwargs``:
    its options and loops) on the training config and on each of ``groups`` (env kwargs merged over
    ``env_kwargs``; none: the training config alone), ``n_slews`` episodes each, over ``n_envs``
    native sub-envs (group ``g``'s sub-env ``i`` seeded ``seed_offset + 100000 g + i`` at its first
    reset, then the env's own resets: never the harness's suites).

    Sub-env ``i`` flies the law's action plus ``N(0, noise[i % len(noise)]^2)`` (DART; drawn from
    ``default_rng(rng_seed)``), or, with ``policy`` (SB3 ``predict`` on the training observation,
    deterministic: a DAgger round), the policy's action; the law's state advances with the action
    actually flown (its wheel loop sees it, as a residual's base does), and every visited state is
    labelled with the law's action there. A group whose observation layout differs from the
    training one (e.g. ``wheels: none``) is mapped into it as the harness maps a scored env
    (:func:`agents.policies.observation_indices`, wheel mixes included). Episodes still running
    when a group has finished ``n_slews`` are kept as far as they got.

    ``trace``: a list to which each step appends ``(group, starts)``, ``starts[i]`` true where
    sub-env ``i``'s row is the first of an episode (the rows are appended step by step, ``n_envs``
    at a time: :func:`base_expert_sequences` cuts them into episodes)."""
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401  (registers the envs)
    from agents.policies import needs_wheel_mix, observation_indices, sliced_observation, wheel_mixes
    from agents.residual import EigenaxisBase
    from sc_attitude_env.envs.layout import observation_layout
    from sc_attitude_env.sb3 import make_sb3_vec_env

    c0 = time.process_time()
    env_kwargs = dict(env_kwargs or {})
    t_cfg, t_layout = _training_layout(env_id, env_kwargs)
    t_wheels = (t_cfg.wheel_axes_matrix, float(t_cfg.wheel_capacity)) if t_cfg.n_wheels else None
    rng = np.random.default_rng(rng_seed)
    sig = np.array([float(noise[i % len(noise)]) for i in range(int(n_envs))])[:, None]
    obs_out: list[NDArray] = []
    act_out: list[NDArray] = []
    episodes = successes = 0
    for g, over in enumerate(groups or [{}]):
        kw = {**env_kwargs, **over}
        probe = gym.make(env_id, **kw)
        try:
            base = EigenaxisBase.from_env(probe, **(expert_kwargs or {}))
            cfg = probe.unwrapped.config
        finally:
            probe.close()
        e_layout = observation_layout(cfg)
        remap = needs_wheel_mix(t_wheels, cfg)
        indices = mixes = None
        if e_layout != t_layout or remap:
            indices = observation_indices(t_layout, e_layout, remap)
            mixes = wheel_mixes(t_layout, e_layout, t_wheels, cfg) if remap else ()
        venv = make_sb3_vec_env(env_id, int(n_envs), int(seed_offset) + 100_000 * g, monitor=False, **kw)
        try:
            obs = venv.reset()
            state = base.start(obs, np.ones(venv.num_envs, dtype=bool))
            starts = np.ones(venv.num_envs, dtype=bool)
            done_here = 0
            while done_here < int(n_slews):
                u = base.action(obs, state)
                fed = obs if indices is None else sliced_observation(obs, indices, mixes)
                fed = np.asarray(fed, dtype=np.float32)
                obs_out.append(fed)
                act_out.append(np.asarray(u, dtype=np.float32))
                if trace is not None:
                    trace.append((g, starts))
                if policy is None:
                    flown = np.clip(u + sig * rng.standard_normal(u.shape), -1.0, 1.0)
                else:
                    flown, _ = policy.predict(fed, deterministic=True)
                    flown = np.clip(np.asarray(flown, dtype=np.float64).reshape(u.shape), -1.0, 1.0)
                flown = flown.astype(np.float32)
                state = base.advance(state, obs, flown)
                obs, _, dones, infos = venv.step(flown)
                for i in np.flatnonzero(dones):
                    done_here += 1
                    successes += bool(infos[i].get("is_success", False))
                starts = np.asarray(dones, dtype=bool).copy()
                state = base.start(obs, starts, state)
            episodes += done_here
        finally:
            venv.close()
    return ExpertData(
        np.concatenate(obs_out), np.concatenate(act_out), episodes, successes, 0.0, time.process_time() - c0
    )


def _actor_parameters(policy: Any) -> list[Any]:
    """The parameters that make the Gaussian mean: the actor's MLP and ``action_net``, the actor's LSTM
    (a recurrent policy's ``lstm_actor``) and the actor's own features extractor (not one shared
    with the critic); not the critic's nor ``log_std``."""
    params = list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters())
    if getattr(policy, "lstm_actor", None) is not None:  # sb3-contrib's recurrent policy: the actor's LSTM
        params += list(policy.lstm_actor.parameters())
    if not getattr(policy, "share_features_extractor", True):
        params += list(policy.pi_features_extractor.parameters())
    return params


def _residual_error(mean: Any, target: Any, loss: str) -> Any:
    """The per-entry error whose square :func:`behaviour_clone` minimises (see :data:`LOSSES`)."""
    import torch

    if loss == "mse":
        return mean - target
    sat = torch.abs(target) >= 0.999
    side = torch.sign(target)
    beyond = torch.clamp(1.0 - side * mean, min=0.0)  # the saturated label's side: distance short of the bound
    return torch.where(sat, beyond, mean - target)


def behaviour_clone(
    policy: Any,
    data: ExpertData,
    *,
    epochs: int = PRETRAIN_KEYS["epochs"],
    batch_size: int = PRETRAIN_KEYS["batch_size"],
    learning_rate: float = PRETRAIN_KEYS["learning_rate"],
    seed: int = 0,
    loss: str = "mse",
) -> list[float]:
    """Fit ``policy``'s Gaussian mean (an SB3 ``ActorCriticPolicy``, e.g. PPO's ``model.policy``) to
    ``data.actions`` on ``data.obs`` by least squares (Adam, ``epochs`` passes of minibatches of
    ``batch_size``, shuffled by ``torch.Generator().manual_seed(seed)``; ``loss`` one of
    :data:`LOSSES`). Returns the mean loss of each epoch. Only the actor's mean moves (:func:`_actor_parameters`)."""
    import torch

    obs = torch.as_tensor(data.obs, dtype=torch.float32)
    target = torch.as_tensor(data.actions, dtype=torch.float32)
    return _fit_pairs(
        policy,
        _actor_parameters(policy),
        obs,
        target,
        lambda o: policy.get_distribution(o).distribution.mean,
        epochs=epochs,
        batch_size=batch_size,
        learning_rate=learning_rate,
        seed=seed,
        loss=loss,
    )


def _fit_pairs(
    policy: Any,
    params: list,
    obs: Any,
    target: Any,
    mean_of: Callable[[Any], Any],
    *,
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
    loss: str,
    after_step: Callable[[], None] | None = None,
) -> list[float]:
    """The least-squares fit of :func:`behaviour_clone` and :func:`behaviour_clone_skip_flat`: Adam
    on ``params``, ``epochs`` passes of minibatches of ``batch_size`` pairs shuffled by
    ``torch.Generator().manual_seed(seed)``, ``mean_of(obs batch)`` fitted to ``target`` under
    ``loss``; ``after_step`` runs after each optimiser step. Returns the mean loss of each epoch."""
    import torch

    if loss not in LOSSES:
        raise ValueError(f"loss must be one of {', '.join(LOSSES)}, got {loss!r}")
    opt = torch.optim.Adam(params, lr=float(learning_rate))
    gen = torch.Generator().manual_seed(int(seed))
    n = obs.shape[0]
    losses: list[float] = []
    policy.set_training_mode(True)
    for _ in range(int(epochs)):
        perm = torch.randperm(n, generator=gen)
        total = 0.0
        for start in range(0, n, int(batch_size)):
            idx = perm[start : start + int(batch_size)]
            value = torch.mean(_residual_error(mean_of(obs[idx]), target[idx], loss) ** 2)
            opt.zero_grad()
            value.backward()
            opt.step()
            if after_step is not None:
                after_step()
            total += float(value.detach()) * idx.shape[0]
        losses.append(total / n)
    policy.set_training_mode(False)
    return losses


def pretrain_model(model: Any, env_id: str, env_kwargs: dict[str, Any], spec: dict[str, Any], seed: int = 0) -> dict:
    """Clone the expert of ``spec`` (a :func:`check_pretrain` mapping) into ``model.policy`` (PPO)
    on the training config ``(env_id, env_kwargs)``; returns a record for the run's ``config.yml``
    (data set size and successes, CPU times, first and last epoch loss)."""
    c0 = time.process_time()
    if is_recurrent(model.policy):
        return _pretrain_recurrent(model, env_id, env_kwargs, spec, seed, c0)
    if spec["expert"] == "eigenaxis":
        return _pretrain_from_base(model, env_id, env_kwargs, spec, seed, c0)
    data = expert_dataset(
        env_id,
        env_kwargs,
        n_slews=spec["n_slews"],
        noise=spec["noise"],
        seed_offset=spec["seed_offset"],
        rng_seed=seed,
        expert_kwargs=spec["expert_kwargs"],
    )
    fit = dict(
        epochs=spec["epochs"], batch_size=spec["batch_size"], learning_rate=spec["learning_rate"], loss=spec["loss"]
    )
    losses = behaviour_clone(model.policy, data, seed=seed, **fit)
    dagger_pairs, dagger_cpu = 0, 0.0
    for r in range(spec["dagger_rounds"]):
        extra = dagger_dataset(
            model.policy,
            env_id,
            env_kwargs,
            n_slews=spec["dagger_slews"],
            every=spec["dagger_every"],
            seed_offset=spec["dagger_seed_offset"] + r * spec["dagger_slews"],
            expert_kwargs=spec["expert_kwargs"],
        )
        dagger_pairs += int(extra.obs.shape[0])
        dagger_cpu += extra.cpu_s
        data = data.extended(extra)
        losses += behaviour_clone(model.policy, data, seed=seed + 1 + r, **fit)
    return {
        "pairs": int(data.obs.shape[0]),
        "episodes": data.episodes,
        "expert_successes": data.successes,
        "plans_cpu_s": round(data.solve_cpu_s, 1),
        "data_cpu_s": round(data.cpu_s, 1),
        "dagger_pairs": dagger_pairs,
        "dagger_cpu_s": round(dagger_cpu, 1),
        "cpu_s": round(time.process_time() - c0, 1),
        "loss_first": round(losses[0], 6) if losses else None,
        "loss_last": round(losses[-1], 6) if losses else None,
    }


def _pretrain_from_base(
    model: Any, env_id: str, env_kwargs: dict[str, Any], spec: dict[str, Any], seed: int, c0: float
):
    """:func:`pretrain_model` for ``expert: eigenaxis`` (:func:`base_expert_dataset`, DAgger rounds
    flown by the clone itself and labelled by the law)."""
    common = dict(expert_kwargs=spec["expert_kwargs"], groups=spec["groups"], n_envs=spec["n_envs"])
    data = base_expert_dataset(
        env_id,
        env_kwargs,
        n_slews=spec["n_slews"],
        noise=spec["noise"],
        seed_offset=spec["seed_offset"],
        rng_seed=seed,
        **common,
    )
    fit = dict(
        epochs=spec["epochs"], batch_size=spec["batch_size"], learning_rate=spec["learning_rate"], loss=spec["loss"]
    )
    first = (data.episodes, data.successes)
    losses = behaviour_clone(model.policy, data, seed=seed, **fit)
    dagger_pairs, dagger_cpu, dagger_eps, dagger_succ = 0, 0.0, 0, 0
    for r in range(spec["dagger_rounds"]):
        extra = base_expert_dataset(
            env_id,
            env_kwargs,
            n_slews=spec["dagger_slews"],
            seed_offset=spec["dagger_seed_offset"] + 1000 * r,
            policy=model.policy,
            **common,
        )
        dagger_pairs += int(extra.obs.shape[0])
        dagger_cpu += extra.cpu_s
        dagger_eps += extra.episodes
        dagger_succ += extra.successes
        data = data.extended(extra)
        losses += behaviour_clone(model.policy, data, seed=seed + 1 + r, **fit)
    return {
        "pairs": int(data.obs.shape[0]),
        "episodes": first[0],
        "expert_successes": first[1],
        "data_cpu_s": round(data.cpu_s, 1),
        "dagger_pairs": dagger_pairs,
        "dagger_cpu_s": round(dagger_cpu, 1),
        "dagger_episodes": dagger_eps,
        "dagger_clone_successes": dagger_succ,
        "cpu_s": round(time.process_time() - c0, 1),
        "loss_first": round(losses[0], 6) if losses else None,
        "loss_last": round(losses[-1], 6) if losses else None,
    }


# -- recurrent policies (sb3-contrib's RecurrentPPO) ------------------------------------------------
def is_recurrent(policy: Any) -> bool:
    """Whether ``policy`` is sb3-contrib's ``RecurrentActorCriticPolicy`` (an actor LSTM)."""
    return getattr(policy, "lstm_actor", None) is not None


@dataclass
class ExpertSequences:
    """The cloning data set as whole episodes: ``obs[k]`` (T_k, obs_dim) float32 and ``actions[k]``
    (T_k, 3) float32 of episode ``k`` in flight order (the last episodes of a group may be cut
    where the group stopped); ``episodes`` finished, ``successes``, ``cpu_s`` as :class:`ExpertData`'s."""

    obs: list[NDArray[np.float32]]
    actions: list[NDArray[np.float32]]
    episodes: int
    successes: int
    cpu_s: float

    @property
    def pairs(self) -> int:
        return int(sum(o.shape[0] for o in self.obs))

    def summary(self) -> str:
        return (
            f"{self.pairs} pairs in {len(self.obs)} sequences from {self.episodes} episodes "
            f"({self.successes} successes), build {self.cpu_s:.0f} s CPU"
        )


def sequences_from_trace(data: ExpertData, trace: list[tuple[int, NDArray[np.bool_]]]) -> ExpertSequences:
    """Cut :func:`base_expert_dataset`'s step-ordered rows into episodes with its ``trace``."""
    obs_seq: list[NDArray] = []
    act_seq: list[NDArray] = []
    row = 0
    k = 0
    while k < len(trace):
        g, n = trace[k][0], trace[k][1].shape[0]
        end = k
        while end < len(trace) and trace[end][0] == g:
            end += 1
        steps = end - k
        block = slice(row, row + steps * n)
        o = data.obs[block].reshape(steps, n, -1)
        a = data.actions[block].reshape(steps, n, -1)
        starts = np.stack([t[1] for t in trace[k:end]])  # (steps, n)
        for i in range(n):
            cuts = [*np.flatnonzero(starts[:, i]).tolist(), steps]
            if cuts[0] != 0:
                cuts.insert(0, 0)
            for lo, hi in zip(cuts[:-1], cuts[1:]):
                if hi > lo:
                    obs_seq.append(np.ascontiguousarray(o[lo:hi, i]))
                    act_seq.append(np.ascontiguousarray(a[lo:hi, i]))
        row += steps * n
        k = end
    return ExpertSequences(obs_seq, act_seq, data.episodes, data.successes, data.cpu_s)


def base_expert_sequences(env_id: str, env_kwargs: dict[str, Any] | None = None, **kwargs: Any) -> ExpertSequences:
    """:func:`base_expert_dataset` (same arguments, no ``policy``) kept as episodes, for a recurrent
    policy's cloning (:func:`behaviour_clone_recurrent`)."""
    if kwargs.get("policy") is not None:
        raise ValueError("base_expert_sequences flies the expert only (no policy: no DAgger for a recurrent clone)")
    trace: list[tuple[int, NDArray[np.bool_]]] = []
    data = base_expert_dataset(env_id, env_kwargs, trace=trace, **kwargs)
    return sequences_from_trace(data, trace)


def _pack(lengths: list[int], seq_len: int, columns: int, order: NDArray[np.intp]) -> list[list[tuple[int, int]]]:
    """Episodes (in ``order``) packed into ``columns`` streams, each episode padded to a whole number
    of ``seq_len`` chunks and put on the shortest stream so far: per stream, ``(episode, first chunk)``."""
    import heapq

    heap = [(0, c) for c in range(columns)]
    out: list[list[tuple[int, int]]] = [[] for _ in range(columns)]
    for k in order:
        n_chunks = -(-int(lengths[k]) // seq_len)
        used, c = heapq.heappop(heap)
        out[c].append((int(k), used))
        heapq.heappush(heap, (used + n_chunks, c))
    return out


def behaviour_clone_recurrent(
    policy: Any,
    data: ExpertSequences,
    *,
    epochs: int = PRETRAIN_KEYS["epochs"],
    batch_size: int = 32,
    learning_rate: float = PRETRAIN_KEYS["learning_rate"],
    seed: int = 0,
    loss: str = "mse",
    seq_len: int = PRETRAIN_KEYS["seq_len"],
    columns: int = PRETRAIN_KEYS["seq_columns"],
    max_seconds: float | None = None,
    verbose: bool = False,
) -> list[float]:
    """Fit a recurrent policy's Gaussian mean (sb3-contrib's ``RecurrentActorCriticPolicy``: its
    features, actor LSTM, actor MLP and ``action_net``) to ``data``'s expert actions by truncated
    backpropagation through time.

    Each epoch the episodes (shuffled by ``numpy.random.default_rng(seed + epoch)``) are packed
    into ``columns`` streams (:func:`_pack`: an episode starts on a chunk boundary, padded to whole
    chunks of ``seq_len`` steps; the padding costs nothing). The streams are cut into chunks of
    ``seq_len`` steps, run in time order, ``batch_size`` streams per Adam step; the LSTM state is
    zero at an episode's first step (as ``RecurrentPPO.predict`` with ``episode_start``) and carried
    (detached) from one chunk of an episode to the next, so the clone learns to keep what the
    expert keeps over a whole episode. Returns the mean loss of each epoch. ``max_seconds``: stop
    after the epoch that passes this wall time."""
    import torch
    from stable_baselines3.common.policies import BasePolicy

    if loss not in LOSSES:
        raise ValueError(f"loss must be one of {', '.join(LOSSES)}, got {loss!r}")
    if not is_recurrent(policy):
        raise ValueError("behaviour_clone_recurrent needs a recurrent policy (sb3-contrib's MlpLstmPolicy)")
    lstm = policy.lstm_actor
    params = _actor_parameters(policy)
    opt = torch.optim.Adam(params, lr=float(learning_rate))
    lengths = [o.shape[0] for o in data.obs]
    dim, adim = data.obs[0].shape[1], data.actions[0].shape[1]
    seq_len, columns, batch = int(seq_len), int(columns), int(batch_size)
    losses: list[float] = []
    t0 = time.perf_counter()
    policy.set_training_mode(True)
    for epoch in range(int(epochs)):
        order = np.random.default_rng(int(seed) + epoch).permutation(len(lengths))
        packed = _pack(lengths, seq_len, columns, order)
        n_chunks = max((col[-1][1] + -(-lengths[col[-1][0]] // seq_len) for col in packed if col), default=0)
        steps = n_chunks * seq_len
        obs = np.zeros((steps, columns, dim), np.float32)
        act = np.zeros((steps, columns, adim), np.float32)
        mask = np.zeros((steps, columns), np.float32)
        start = np.zeros((n_chunks, columns), bool)
        for c, col in enumerate(packed):
            for k, first in col:
                lo = first * seq_len
                obs[lo : lo + lengths[k], c] = data.obs[k]
                act[lo : lo + lengths[k], c] = data.actions[k]
                mask[lo : lo + lengths[k], c] = 1.0
                start[first, c] = True
        obs_t, act_t, mask_t = torch.as_tensor(obs), torch.as_tensor(act), torch.as_tensor(mask)
        h = torch.zeros(lstm.num_layers, columns, lstm.hidden_size)
        cst = torch.zeros_like(h)
        total, count = 0.0, 0.0
        for j in range(n_chunks):
            rows = slice(j * seq_len, (j + 1) * seq_len)
            keep = torch.as_tensor(~start[j], dtype=torch.float32).view(1, columns, 1)
            h, cst = h * keep, cst * keep
            for lo in range(0, columns, batch):
                cols = slice(lo, min(lo + batch, columns))
                m = mask_t[rows, cols]
                if float(m.sum()) == 0.0:
                    continue
                x = obs_t[rows, cols]  # (L, B, dim)
                n_b = x.shape[1]
                # the policy's own sequence pass (batch-major rows; no start inside a chunk)
                x = x.transpose(0, 1).reshape(-1, dim)
                feats = BasePolicy.extract_features(policy, x, policy.pi_features_extractor)
                out, (h_new, c_new) = policy._process_sequence(
                    feats, (h[:, cols], cst[:, cols]), torch.zeros(x.shape[0]), lstm
                )
                latent = policy.mlp_extractor.forward_actor(out)
                mean = policy.action_net(latent).reshape(n_b, seq_len, -1).transpose(0, 1)
                err = _residual_error(mean, act_t[rows, cols], loss) ** 2
                value = (err.mean(-1) * m).sum() / m.sum()
                opt.zero_grad()
                value.backward()
                opt.step()
                h[:, cols], cst[:, cols] = h_new.detach(), c_new.detach()
                total += float(value.detach()) * float(m.sum())
                count += float(m.sum())
        losses.append(total / max(count, 1.0))
        if verbose:
            print(f"[pretrain] epoch {epoch + 1}: loss {losses[-1]:.5f}, {time.perf_counter() - t0:.0f} s", flush=True)
        if max_seconds is not None and time.perf_counter() - t0 > float(max_seconds):
            break
    policy.set_training_mode(False)
    return losses


def behaviour_clone_skip_flat(
    policy: Any,
    data: ExpertSequences,
    *,
    epochs: int = PRETRAIN_KEYS["epochs"],
    batch_size: int = PRETRAIN_KEYS["flat_batch_size"],
    learning_rate: float = PRETRAIN_KEYS["learning_rate"],
    seed: int = 0,
    loss: str = "mse",
) -> list[float]:
    """Fit an :class:`agents.recurrent.SkipLstmPolicy`'s actor MLP and ``action_net`` to ``data``'s
    pairs as a memoryless policy: the MLP's first-layer weights on the LSTM output are set to zero and
    the LSTM's output replaced by zeros, so the policy after the fit acts as this flat clone until
    the sequence fit (:func:`behaviour_clone_recurrent`) teaches the LSTM what to add. Minibatches
    of ``batch_size`` pairs shuffled by ``torch.Generator().manual_seed(seed)``. Returns the mean
    loss of each epoch."""
    import torch
    from stable_baselines3.common.policies import BasePolicy

    from agents.recurrent import SkipLstmPolicy

    if not isinstance(policy, SkipLstmPolicy):
        raise ValueError("flat_epochs needs policy SkipLstmPolicy (its MLP reads the features as well as the LSTM)")
    first = policy.mlp_extractor.policy_net[0]
    hidden = policy.lstm_actor.hidden_size
    with torch.no_grad():
        first.weight[:, :hidden] = 0.0
    obs = torch.as_tensor(np.concatenate(data.obs), dtype=torch.float32)
    target = torch.as_tensor(np.concatenate(data.actions), dtype=torch.float32)
    params = list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters())

    def mean_of(o: Any) -> Any:
        feats = BasePolicy.extract_features(policy, o, policy.pi_features_extractor)
        latent = torch.cat([torch.zeros(o.shape[0], hidden), feats], dim=1)
        return policy.action_net(policy.mlp_extractor.forward_actor(latent))

    def keep_zero() -> None:
        with torch.no_grad():  # Adam keeps zero-gradient weights at zero; this makes it explicit
            first.weight[:, :hidden] = 0.0

    return _fit_pairs(
        policy,
        params,
        obs,
        target,
        mean_of,
        epochs=epochs,
        batch_size=batch_size,
        learning_rate=learning_rate,
        seed=seed,
        loss=loss,
        after_step=keep_zero,
    )


def _pretrain_recurrent(
    model: Any, env_id: str, env_kwargs: dict[str, Any], spec: dict[str, Any], seed: int, c0: float
) -> dict[str, Any]:
    """:func:`pretrain_model` for a recurrent policy: the eigenaxis expert's episodes
    (:func:`base_expert_sequences`) fitted by :func:`behaviour_clone_recurrent`."""
    if spec["expert"] != "eigenaxis" or spec["dagger_rounds"]:
        raise ValueError("a recurrent policy is cloned from expert eigenaxis without DAgger rounds")
    data = base_expert_sequences(
        env_id,
        env_kwargs,
        n_slews=spec["n_slews"],
        noise=spec["noise"],
        seed_offset=spec["seed_offset"],
        rng_seed=seed,
        expert_kwargs=spec["expert_kwargs"],
        groups=spec["groups"],
        n_envs=spec["n_envs"],
    )
    print(f"[pretrain] {data.summary()}", flush=True)
    flat: list[float] = []
    if spec["flat_epochs"]:
        w1 = time.perf_counter()
        flat = behaviour_clone_skip_flat(
            model.policy,
            data,
            epochs=spec["flat_epochs"],
            batch_size=spec["flat_batch_size"],
            learning_rate=spec["learning_rate"],
            seed=seed,
            loss=spec["loss"],
        )
        took = time.perf_counter() - w1
        print(f"[pretrain] flat fit: loss {flat[0]:.5f} -> {flat[-1]:.5f}, {took:.0f} s", flush=True)
    w0 = time.perf_counter()
    losses = behaviour_clone_recurrent(
        model.policy,
        data,
        epochs=spec["epochs"],
        batch_size=spec["batch_size"],
        learning_rate=spec["seq_learning_rate"] or spec["learning_rate"],
        seed=seed,
        loss=spec["loss"],
        seq_len=spec["seq_len"],
        columns=spec["seq_columns"],
        max_seconds=spec["fit_budget_s"] or None,
        verbose=True,
    )
    return {
        "pairs": data.pairs,
        "sequences": len(data.obs),
        "episodes": data.episodes,
        "expert_successes": data.successes,
        "data_cpu_s": round(data.cpu_s, 1),
        "flat_loss_first": round(flat[0], 6) if flat else None,
        "flat_loss_last": round(flat[-1], 6) if flat else None,
        "fit_wall_s": round(time.perf_counter() - w0, 1),
        "epochs_fitted": len(losses),
        "cpu_s": round(time.process_time() - c0, 1),
        "loss_first": round(losses[0], 6) if losses else None,
        "loss_last": round(losses[-1], 6) if losses else None,
    }
