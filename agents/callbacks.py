"""Training callbacks: evaluation through the scoring harness, with a self-contained fallback.

:class:`HarnessEvalCallback` runs every ``eval_freq`` environment steps a deterministic evaluation
of the current policy on a small fixed set of episodes, appends one row to
``<run_dir>/evaluations.csv`` and keeps the best model (``best_model.zip`` and, with
``VecNormalize``, ``best_vecnormalize.pkl``). When the scoring harness is importable the episodes
are the harness's own scenarios (:func:`suite_evaluate`: a validation build of the ``slew`` suite,
generation seed :data:`VALIDATION_SEED`, so that the best model is not selected on the canonical
suite the results report), run batched with the harness's metric definitions; otherwise
:func:`fallback_evaluate` scores the same quantities on fixed-seed episodes of the evaluation env.
The ``evaluator`` column of the CSV says which one produced each row.

:class:`NormalizedPolicy` is the ``predict`` protocol (SB3's, also spoken by the baselines) for a
model trained under ``VecNormalize``: it applies a frozen copy of the observation statistics.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

__all__ = [
    "TRAINING_ONLY_FIELDS",
    "EVAL_COLUMNS",
    "NormalizedPolicy",
    "eval_env_kwargs",
    "fallback_evaluate",
    "suite_evaluate",
    "harness_evaluate",
    "HarnessEvalCallback",
    "LogStdCeiling",
    "FreezeActor",
]

TRAINING_ONLY_FIELDS = frozenset(
    {
        "reward_angle",
        "reward_rate",
        "reward_torque",
        "reward_success",
        "reward_failure",
        "initial_angle",
        "initial_rate",
        "success_angle",
        "success_rate",
        "hold_time",
        "max_episode_steps",
    }
)
"""Env kwargs that may differ between training and evaluation (reward weights, curriculum).

Everything else (dynamics, ``control_dt``, observation) is the same at training and evaluation;
the evaluation uses the env's defaults (or the suite's config) for these fields.
"""

EVAL_COLUMNS = (
    "timesteps",
    "wall_time_s",
    "evaluator",
    "n_episodes",
    "success_rate",
    "mean_final_error_deg",
    "mean_settle_time_s",
    "mean_settle_ratio",
    "mean_fuel",
    "mean_return",
)


def eval_env_kwargs(env_kwargs: dict[str, Any] | None) -> dict[str, Any]:
    """Training env kwargs without the training-only fields (see :data:`TRAINING_ONLY_FIELDS`)."""
    return {k: v for k, v in (env_kwargs or {}).items() if k not in TRAINING_ONLY_FIELDS}


class NormalizedPolicy:
    """``predict(obs, state, episode_start, deterministic) -> (action, state)`` of ``model``,
    with observations normalised by a frozen copy of ``vec_normalize``'s statistics (or raw)."""

    def __init__(self, model: Any, vec_normalize: VecNormalize | None = None):
        self.model = model
        self._rms = None
        if vec_normalize is not None and vec_normalize.norm_obs:
            self._rms = vec_normalize.obs_rms.copy()
            self._clip = float(vec_normalize.clip_obs)
            self._eps = float(vec_normalize.epsilon)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        if self._rms is None:
            return obs
        out = (obs - self._rms.mean) / np.sqrt(self._rms.var + self._eps)
        return np.clip(out, -self._clip, self._clip).astype(np.float32)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(
            self.normalize_obs(np.asarray(obs, dtype=np.float32)), state, episode_start, deterministic
        )


def _columns(summary: dict[str, float]) -> dict[str, float]:
    """The evaluation columns of a :func:`agents.evaluate.summarize` dict."""
    keys = (
        "success_rate",
        "mean_final_error_deg",
        "mean_settle_time_s",
        "mean_settle_ratio",
        "mean_fuel",
        "mean_return",
    )
    return {"n_episodes": int(summary["n_episodes"]), **{k: float(summary[k]) for k in keys}}


def fallback_evaluate(
    policy: Any, env_id: str, env_kwargs: dict[str, Any] | None = None, n_episodes: int = 32, seed: int = 12345
) -> dict[str, float]:
    """Deterministic episodes ``seed, seed+1, ...`` of ``env_id`` (the evaluation config), run as
    one batch by the harness's runner (:func:`agents.evaluate.runner.run_batch`) and scored with
    its metric definitions.

    Returns ``n_episodes``, ``success_rate``, ``mean_final_error_deg`` (error angle at the end of
    each episode), ``mean_settle_time_s`` (successes only), ``mean_settle_ratio`` (settle time /
    eigenaxis minimum time, rest-to-rest inertial episodes), ``mean_fuel`` [N m s], ``mean_return``.
    """
    import sc_attitude_env  # noqa: F401  (registers the ids)
    from agents.evaluate import run_batch, summarize
    from agents.evaluate.references import eigenaxis_time_between

    envs = [gym.make(env_id, **(env_kwargs or {})) for _ in range(n_episodes)]
    cfg = envs[0].unwrapped.config
    min_times: list[float | None] = []
    for i, env in enumerate(envs):  # the same reset the batch run does, to read the initial state
        _, info = env.reset(seed=seed + i)
        rest = cfg.initial_rate == 0.0 and not cfg.orbital
        min_times.append(eigenaxis_time_between(cfg, info["attitude"], info["target"]) if rest else None)
    try:
        resets = [{"seed": seed + i} for i in range(n_episodes)]
        names = [f"{env_id}#{seed + i}" for i in range(n_episodes)]
        eps = run_batch(policy, envs, resets, names, min_times=min_times, keep_history=False)
    finally:
        for env in envs:
            env.close()
    return _columns(summarize(eps))


VALIDATION_SEED = 1
"""Suite generation seed of the evaluation during training: the best model is selected on a
validation build of the suite (``get_suite(suite, n, seed=1)``), never on the canonical suite that
the results table reports."""


VALIDATION_SUITES = {"ScAttitude/Reorient-v0": "slew", "ScAttitude/Orbital-v0": "orbital"}
"""The suite whose validation build scores each env id's agents during training (``suite=None``)."""


def suite_evaluate(
    policy: Any, suite: str = "slew", n_episodes: int = 32, seed: int | None = VALIDATION_SEED
) -> dict[str, float] | None:
    """The harness's scenarios (``agents.suites``: the first ``n_episodes`` of ``suite`` generated
    from ``seed``, None = canonical), scored by the harness (:func:`agents.evaluate.evaluate`) as one
    batch (one ``predict`` per step for all episodes). Returns the keys of
    :func:`fallback_evaluate`, or None if the harness is not importable."""
    try:
        from agents.evaluate import evaluate
        from agents.policies import PolicySpec
    except Exception:  # noqa: BLE001  (harness absent or broken while being written)
        return None
    if isinstance(policy, PolicySpec):
        spec = policy
    else:
        spec = PolicySpec.from_object(policy, name="training")
        spec = dataclasses.replace(spec, batched=True)  # an SB3 model: predict takes batches
    res = evaluate(spec, suite, episodes=n_episodes, seed=seed, keep_history=False)
    return _columns(res.summary())


def harness_evaluate(
    policy: Any, suite: str = "slew", n_episodes: int = 32, seed: int | None = VALIDATION_SEED
) -> dict[str, float] | None:
    """Score ``policy`` with the scoring harness itself (``agents.evaluate.evaluate``) on the first
    ``n_episodes`` cases of ``suite`` regenerated from ``seed``, with the policy's own protocol
    (batched only if it says so).

    Returns the keys of :func:`fallback_evaluate`, or None when the harness is not importable.
    """
    try:
        from agents import evaluate as harness
    except Exception:  # noqa: BLE001
        return None
    res = harness.evaluate(policy, suite, episodes=n_episodes, seed=seed, keep_history=False)
    return _columns(res.summary())


class HarnessEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps: evaluate deterministically, log a CSV row, keep the best model.

    ``suite``: the harness suite of the validation episodes, default :data:`VALIDATION_SUITES` of
    ``env_id`` (``slew`` for Reorient-v0, ``orbital`` for Orbital-v0); without one (or without the
    harness) the fallback evaluation on the env's own episodes is used.

    Best = highest success rate, ties broken by lower mean settle ratio (or settle time), then by
    lower mean final pointing error.
    """

    def __init__(
        self,
        run_dir: str | Path,
        env_id: str,
        env_kwargs: dict[str, Any] | None,
        eval_freq: int,
        n_episodes: int = 32,
        seed: int = 12345,
        suite: str | None = None,
        use_harness: bool = True,
        verbose: int = 1,
    ):
        super().__init__(verbose)
        self.run_dir = Path(run_dir)
        self.env_id = env_id
        self.env_kwargs = eval_env_kwargs(env_kwargs)
        self.eval_freq = int(eval_freq)
        self.n_episodes = int(n_episodes)
        self.seed = int(seed)
        self.suite = VALIDATION_SUITES.get(env_id) if suite is None else suite
        self.use_harness = use_harness and self.suite is not None
        self.csv_path = self.run_dir / "evaluations.csv"
        self.best_key: tuple | None = None
        self._next = 0
        self._t0 = time.perf_counter()
        self._wall_offset = 0.0
        self._initialised = False

    def _init_callback(self) -> None:
        if self._initialised:  # a later stage of the same training (curriculum): keep going
            return
        self._initialised = True
        self.run_dir.mkdir(parents=True, exist_ok=True)
        if not self.csv_path.exists():
            with self.csv_path.open("w", newline="") as f:
                csv.writer(f).writerow(EVAL_COLUMNS)
        else:  # resumed run: continue the wall clock and the best score
            rows = list(csv.DictReader(self.csv_path.open()))
            if rows:
                self._wall_offset = float(rows[-1]["wall_time_s"])
                for row in rows:
                    self._update_best(
                        {
                            k: float(row[k])
                            for k in ("success_rate", "mean_settle_ratio", "mean_settle_time_s", "mean_final_error_deg")
                        }
                    )
        self._next = (self.model.num_timesteps // self.eval_freq + 1) * self.eval_freq

    def _key(self, r: dict[str, float]) -> tuple:
        settle = r["mean_settle_ratio"] if math.isfinite(r["mean_settle_ratio"]) else r["mean_settle_time_s"]
        settle = settle if math.isfinite(settle) else math.inf
        return (r["success_rate"], -settle, -r["mean_final_error_deg"])

    def _update_best(self, r: dict[str, float]) -> bool:
        key = self._key(r)
        if self.best_key is None or key > self.best_key:
            self.best_key = key
            return True
        return False

    def evaluate_now(self) -> dict[str, float]:
        from agents.residual import ResidualAgent, residual_of

        policy = NormalizedPolicy(self.model, self.model.get_vec_normalize_env())
        residual = residual_of(self.model)
        agent = (
            None
            if residual is None
            else ResidualAgent(policy, residual["scale"], name="training", base_kwargs=residual.get("base_kwargs"))
        )
        res, evaluator = None, "fallback"
        if self.use_harness:
            res = suite_evaluate(policy if agent is None else agent.spec(), self.suite, self.n_episodes)
            evaluator = f"suite:{self.suite}:seed{VALIDATION_SEED}"
        if res is None:
            if agent is not None:  # the base law of the evaluation config
                env = gym.make(self.env_id, **self.env_kwargs)
                policy = agent.for_env(env)
                env.close()
            res = fallback_evaluate(policy, self.env_id, self.env_kwargs, self.n_episodes, self.seed)
            evaluator = "fallback"
        res = dict(res, evaluator=evaluator)
        return res

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
        r = self.evaluate_now()
        wall = self._wall_offset + time.perf_counter() - self._t0
        row = dict(r, timesteps=self.num_timesteps, wall_time_s=round(wall, 2))
        with self.csv_path.open("a", newline="") as f:
            csv.writer(f).writerow([row[c] for c in EVAL_COLUMNS])
        for k in ("success_rate", "mean_final_error_deg", "mean_settle_ratio", "mean_fuel"):
            self.logger.record(f"eval/{k}", r[k])
        if self._update_best(r):
            self.model.save(self.run_dir / "best_model.zip")
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                vn.save(str(self.run_dir / "best_vecnormalize.pkl"))
        if self.verbose:
            print(
                f"[eval] t={self.num_timesteps} wall={wall:.0f}s success={r['success_rate']:.3f} "
                f"err={r['mean_final_error_deg']:.3f}deg settle_ratio={r['mean_settle_ratio']:.3f} "
                f"fuel={r['mean_fuel']:.2f} ({r['evaluator']})",
                flush=True,
            )
        return True


class LogStdCeiling(BaseCallback):
    """Cap a Gaussian policy's ``log_std`` (SB3's state-independent parameter) at a ceiling that
    falls linearly from ``start`` to ``end`` over ``n_timesteps`` env steps (then stays at ``end``):
    before each rollout, ``log_std = min(log_std, ceiling)``, so the learner may still lower it.

    Why: PPO optimises its stochastic policy, and the exploration noise that finds success early
    also slows a bang-bang slew down (``agents/hyperparams/ppo_gain_v3.yml``). Training only: the
    deterministic action (the mean) is what the harness scores.
    """

    def __init__(self, start: float, end: float, n_timesteps: float, verbose: int = 0):
        super().__init__(verbose)
        self.start, self.end, self.n_timesteps = float(start), float(end), float(n_timesteps)

    def ceiling(self, steps: float) -> float:
        frac = min(max(float(steps) / self.n_timesteps, 0.0), 1.0)
        return self.start + (self.end - self.start) * frac

    def _on_training_start(self) -> None:
        if not hasattr(self.model.policy, "log_std") or getattr(self.model, "use_sde", False):
            raise ValueError("log_std_ceiling needs a PPO policy with a diagonal Gaussian (use_sde false)")

    def _on_rollout_start(self) -> None:
        import torch

        with torch.no_grad():
            log_std = self.model.policy.log_std
            log_std.clamp_(max=self.ceiling(self.num_timesteps))

    def _on_step(self) -> bool:
        return True


class FreezeActor(BaseCallback):
    """Keep a PPO policy's actor (the Gaussian mean's parameters and ``log_std``) fixed for the first
    ``n_steps`` env steps, so that only the critic learns: a warm-up for the value function of a
    cloned actor (:mod:`agents.pretrain`), whose first policy updates would otherwise follow the
    advantages of an untrained critic. From ``n_steps`` on the actor trains as usual (checked
    before each rollout, so the switch happens at the first rollout that starts after it)."""

    def __init__(self, n_steps: float, verbose: int = 0):
        super().__init__(verbose)
        self.n_steps = float(n_steps)

    def _set(self, trainable: bool) -> None:
        from agents.pretrain import _actor_parameters

        policy = self.model.policy
        for p in [*_actor_parameters(policy), policy.log_std]:
            p.requires_grad_(trainable)

    def _on_training_start(self) -> None:
        if not hasattr(self.model.policy, "log_std") or getattr(self.model, "use_sde", False):
            raise ValueError("freeze_actor_steps needs a PPO policy with a diagonal Gaussian (use_sde false)")

    def _on_rollout_start(self) -> None:
        self._set(self.num_timesteps >= self.n_steps)

    def _on_training_end(self) -> None:
        self._set(True)

    def _on_step(self) -> bool:
        return True


class StopOnWallTime(BaseCallback):
    """Stop training once ``max_seconds`` of wall time have passed since training started
    (checked every step; the model is then saved as usual)."""

    def __init__(self, max_seconds: float, verbose: int = 1):
        super().__init__(verbose)
        self.max_seconds = float(max_seconds)
        self._t0 = 0.0

    def _on_training_start(self) -> None:
        if not self._t0:  # not again in a later curriculum stage
            self._t0 = time.perf_counter()

    def _on_step(self) -> bool:
        if time.perf_counter() - self._t0 < self.max_seconds:
            return True
        if self.verbose:
            print(
                f"[budget] stopping at {self.num_timesteps} steps: wall-time budget of {self.max_seconds:.0f} s "
                "reached",
                flush=True,
            )
        return False
