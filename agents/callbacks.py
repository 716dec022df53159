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


def _min_time(cfg, q0: np.ndarray, target: np.ndarray) -> float:
    """Eigenaxis minimum time [s] of the rest-to-rest slew q0 -> target (nan if unavailable)."""
    try:
        from baselines.eigenaxis import eigenaxis_from_quaternions, eigenaxis_min_time
    except ImportError:
        return math.nan
    axis, angle = eigenaxis_from_quaternions(q0, target)
    if angle <= 0.0:
        return math.nan
    return float(eigenaxis_min_time(cfg.inertia_matrix, axis, angle, cfg.max_torque_array).time)


def _run_batched(policy: Any, envs: list, resets: list[dict[str, Any]], min_times: list[float | None]) -> dict:
    """Run one deterministic episode in each env (in lockstep, one batched ``predict`` per step).

    ``resets``: ``env.reset`` kwargs per env. Metrics as the harness defines them
    (:mod:`agents.metrics`): settle time = first sample time after which the error angle and
    ``|w_rel|`` stay within tolerance to the end (successes only); fuel = ``info["fuel"]``.
    """
    n = len(envs)
    cfg = envs[0].unwrapped.config
    obs = np.zeros((n,) + envs[0].observation_space.shape, dtype=np.float32)
    last_out = np.zeros(n)  # time of the last sample outside the tolerance
    for i, (env, kw) in enumerate(zip(envs, resets)):
        obs[i], info = env.reset(**kw)
    active = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    final_err = np.zeros(n)
    settle = np.full(n, math.nan)
    fuel = np.zeros(n)
    ret = np.zeros(n)
    while active.any():
        idx = np.flatnonzero(active)
        actions, _ = policy.predict(obs[idx], deterministic=True)
        for k, i in enumerate(idx):
            c = envs[i].unwrapped.config
            o, r, term, trunc, info = envs[i].step(actions[k])
            obs[i] = o
            ret[i] += r
            if not (info["error_angle"] <= c.success_angle and info["relative_rate_norm"] <= c.success_rate):
                last_out[i] = info["time"]
            if term or trunc:
                active[i] = False
                success[i] = info["is_success"]
                final_err[i] = math.degrees(info["error_angle"])
                fuel[i] = info["fuel"]
                if success[i]:
                    settle[i] = last_out[i] + c.control_dt
    t_min = np.array([math.nan if t is None else t for t in min_times], dtype=np.float64)
    ratio = settle / t_min
    return {
        "n_episodes": n,
        "success_rate": float(success.mean()),
        "mean_final_error_deg": float(final_err.mean()),
        "mean_settle_time_s": float(np.nanmean(settle)) if success.any() else math.nan,
        "mean_settle_ratio": float(np.nanmean(ratio)) if np.isfinite(ratio).any() else math.nan,
        "mean_fuel": float(fuel.mean()),
        "mean_return": float(ret.mean()),
        "config": cfg,
    }


def fallback_evaluate(
    policy: Any, env_id: str, env_kwargs: dict[str, Any] | None = None, n_episodes: int = 32, seed: int = 12345
) -> dict[str, float]:
    """Deterministic episodes ``seed, seed+1, ...`` of ``env_id`` (the evaluation config), batched.

    Returns ``success_rate``, ``mean_final_error_deg`` (error angle at the end of each episode),
    ``mean_settle_time_s`` (successes only), ``mean_settle_ratio`` (settle time / eigenaxis minimum
    time, rest-to-rest inertial episodes), ``mean_fuel`` [N m s], ``mean_return``.
    """
    import sc_attitude_env  # noqa: F401  (registers the ids)

    envs = [gym.make(env_id, **(env_kwargs or {})) for _ in range(n_episodes)]
    cfg = envs[0].unwrapped.config
    min_times: list[float | None] = []
    for i, env in enumerate(envs):  # the same reset the batch run does, to read the initial state
        _, info = env.reset(seed=seed + i)
        rest = cfg.initial_rate == 0.0 and not cfg.orbital
        min_times.append(_min_time(cfg, info["attitude"], info["target"]) if rest else None)
    try:
        res = _run_batched(policy, envs, [{"seed": seed + i} for i in range(n_episodes)], min_times)
    finally:
        for env in envs:
            env.close()
    res.pop("config")
    return res


VALIDATION_SEED = 1
"""Suite generation seed of the evaluation during training: the best model is selected on a
validation build of the suite (``get_suite(suite, n, seed=1)``), never on the canonical suite that
the results table reports."""


def suite_evaluate(
    policy: Any, suite: str = "slew", n_episodes: int = 32, seed: int | None = VALIDATION_SEED
) -> dict[str, float] | None:
    """The harness's scenarios (``agents.suites``: the first ``n_episodes`` of ``suite`` generated
    from ``seed``, None = canonical), each in its own env with the scenario's config, seed and
    reset options, run batched (one ``predict`` per step for all episodes, ~10x faster than the
    harness's episode-by-episode loop), with the harness's metric definitions and eigenaxis
    reference times. Returns the keys of :func:`fallback_evaluate`, or None if the harness is not
    importable."""
    try:
        from agents.evaluate import eigenaxis_reference_time
        from agents.suites import get_suite
    except Exception:  # noqa: BLE001  (harness absent or broken while being written)
        return None
    scenarios = list(get_suite(suite, n_episodes, seed))
    envs = [sc.make_env() for sc in scenarios]
    try:
        cfgs = [env.unwrapped.config for env in envs]
        min_times = [eigenaxis_reference_time(sc, c) for sc, c in zip(scenarios, cfgs)]
        resets = [{"seed": sc.seed, "options": sc.reset_options()} for sc in scenarios]
        res = _run_batched(policy, envs, resets, min_times)
    finally:
        for env in envs:
            env.close()
    res.pop("config")
    res["n_episodes"] = len(scenarios)
    return res


def harness_evaluate(
    policy: Any, suite: str = "slew", n_episodes: int = 32, seed: int | None = VALIDATION_SEED
) -> dict[str, float] | None:
    """Score ``policy`` with the scoring harness itself (``agents.evaluate.evaluate``, episode by
    episode) on the first ``n_episodes`` cases of ``suite`` regenerated from ``seed``.

    Returns the keys of :func:`fallback_evaluate`, or None when the harness is not importable.
    """
    try:
        from agents import evaluate as harness
    except Exception:  # noqa: BLE001
        return None
    res = harness.evaluate(policy, suite, episodes=n_episodes, seed=seed, keep_history=False)
    return _summarise_harness(res, n_episodes)


def _summarise_harness(res: Any, n_episodes: int) -> dict[str, float]:
    """Map a harness result onto the evaluation columns (``SuiteResult.summary()``)."""
    s = res.summary()
    keys = (
        "success_rate",
        "mean_final_error_deg",
        "mean_settle_time_s",
        "mean_settle_ratio",
        "mean_fuel",
        "mean_return",
    )
    return {"n_episodes": int(s["n_episodes"]), **{k: float(s[k]) for k in keys}}


class HarnessEvalCallback(BaseCallback):
    """Every ``eval_freq`` env steps: evaluate deterministically, log a CSV row, keep the best model.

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
        suite: str = "slew",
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
        self.suite = suite
        self.use_harness = use_harness and env_id == "ScAttitude/Reorient-v0"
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
        policy = NormalizedPolicy(self.model, self.model.get_vec_normalize_env())
        res, evaluator = None, "fallback"
        if self.use_harness:
            res = suite_evaluate(policy, self.suite, self.n_episodes)
            evaluator = f"suite:{self.suite}:seed{VALIDATION_SEED}"
        if res is None:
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
