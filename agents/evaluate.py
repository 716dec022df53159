"""The scoring harness: every policy on the same fixed, seeded scenarios; leaderboard and plots.

Usage::

    python -m agents.evaluate                      # all baselines + shipped agents, default suites
    python -m agents.evaluate --suite slew --policy lyapunov eigenaxis --episodes 10
    python -m agents.evaluate --policy runs/ppo_x/model.zip [--algo ppo] --out results/ppo_x
    python -m agents.evaluate --no-optimal         # without the CasADi optimum (reference and policy)
    python -m agents.evaluate --list               # suites and policies
    python -m agents.evaluate --describe           # the suites as a markdown table (README)

Writes ``<out>/leaderboard.md``, ``leaderboard.csv``, ``leaderboard.json`` and PNG plots
(``showcase_<suite>.png``: per-policy time histories of error angle, rates and torques on the
suite's showcase scenario; ``metrics_<suite>.png``: metric comparison with 95% intervals).

From code::

    from agents.evaluate import evaluate
    res = evaluate(my_policy, "slew")          # anything with predict(obs, state, episode_start, deterministic)
    res.aggregates["success"].mean, res.summary()

Each episode runs in its own env (``scenario.make_env`` with the scenario's config updated by the
policy's ``required_env_kwargs``), reset with the scenario's seed and options, stepped with
``deterministic=True`` until termination or truncation, recording the time history from ``info``.
A policy that raises, or returns a non-finite action or one of the wrong shape, yields a failed
episode (status ``error``) with the reason; the run goes on.

Rest-to-rest slews (scenarios with ``eigenaxis_reference``) are compared with two minimum times:
the eigenaxis slew of Petrov, Bodner & Alekseev (1970) (``Settle/eig``, closed form) and, when CasADi is installed, the
true minimum-time slew with per-axis torque bounds (``Settle/opt``; :func:`optimal_references`,
solved once per scenario before the policies run and cached on disk by
:mod:`baselines.optimal`). Without CasADi the leaderboard says that the optimal reference and the
``optimal`` policy were skipped, and everything else is unchanged.
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from agents.metrics import (
    METRIC_KEYS,
    METRICS,
    PERCENT_METRICS,
    Aggregate,
    History,
    aggregate,
    episode_metrics,
)
from agents.policies import PolicySpec, available_names, casadi_missing, default_policies, resolve_policy
from agents.suites import DEFAULT_SUITES, SUITES, Scenario, Suite, get_suite

__all__ = [
    "EpisodeStatus",
    "EpisodeResult",
    "SuiteResult",
    "Leaderboard",
    "OPTIMAL_INTERVALS",
    "OptimalReferences",
    "optimal_references",
    "eigenaxis_reference_time",
    "run_episode",
    "evaluate",
    "evaluate_all",
    "main",
]

REPO = Path(__file__).resolve().parent.parent
DEFAULT_OUT = Path("results")


class EpisodeStatus(str, Enum):
    SUCCESS = "success"
    """Within tolerance and held ``hold_time`` (terminated)."""
    FAILURE = "failure"
    """``|w_rel| > max_rate`` (terminated)."""
    TIMEOUT = "timeout"
    """``max_episode_steps`` reached (truncated)."""
    ERROR = "error"
    """The policy (or its construction) raised, or returned a non-finite or wrongly shaped action."""


@dataclass
class EpisodeResult:
    """One scored episode: ``metrics`` (see :mod:`agents.metrics`), ``reason`` for ``error``."""

    scenario: str
    status: EpisodeStatus
    metrics: dict[str, float | None]
    reason: str | None = None
    history: History | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "status": self.status.value,
            "reason": self.reason,
            "metrics": dict(self.metrics),
        }


@dataclass
class SuiteResult:
    """A policy's episodes on a suite (``not_applicable``: scenario names scored "n/a")."""

    suite: Suite
    policy: str
    episodes: list[EpisodeResult]
    not_applicable: list[str] = field(default_factory=list)
    spec: PolicySpec | None = None
    references: OptimalReferences | None = None
    """The optimal reference times the ``settle_ratio_opt`` of these episodes used (if any)."""

    @property
    def applicable(self) -> bool:
        return bool(self.episodes)

    @property
    def aggregates(self) -> dict[str, Aggregate]:
        return aggregate([ep.metrics for ep in self.episodes])

    @property
    def errors(self) -> list[EpisodeResult]:
        return [ep for ep in self.episodes if ep.status is EpisodeStatus.ERROR]

    def episode(self, scenario: str) -> EpisodeResult | None:
        return next((ep for ep in self.episodes if ep.scenario == scenario), None)

    def summary(self) -> dict[str, float]:
        """Flat means (NaN when undefined), e.g. for training logs: ``success_rate``,
        ``mean_final_error_deg``, ``mean_settle_time_s``, ``mean_settle_ratio``,
        ``mean_settle_ratio_opt``, ``mean_fuel``, ``mean_return``, ``mean_unwinding_index``,
        ``n_episodes``, ``n_errors``."""
        agg = self.aggregates
        val = lambda k, scale=1.0: math.nan if agg[k].mean is None else agg[k].mean * scale  # noqa: E731
        return {
            "n_episodes": len(self.episodes),
            "n_errors": len(self.errors),
            "success_rate": val("success"),
            "mean_final_error_deg": val("final_error", 1.0 / 3600.0),
            "mean_settle_time_s": val("settle_time"),
            "mean_settle_ratio": val("settle_ratio"),
            "mean_settle_ratio_opt": val("settle_ratio_opt"),
            "mean_fuel": val("fuel"),
            "mean_return": val("episode_return"),
            "mean_unwinding_index": val("unwinding_index"),
        }

    def to_dict(self) -> dict[str, Any]:
        return {
            "applicable": self.applicable,
            "n_episodes": len(self.episodes),
            "n_errors": len(self.errors),
            "not_applicable": list(self.not_applicable),
            "aggregates": {k: a.to_dict() for k, a in self.aggregates.items()},
            "episodes": [ep.to_dict() for ep in self.episodes],
        }


# --- running episodes ----------------------------------------------------------------------------

_MIN_TIME_CACHE: dict[tuple, float | None] = {}


def eigenaxis_reference_time(scenario: Scenario, cfg: Any) -> float | None:
    """Minimum time [s] of the shortest-eigenaxis rest-to-rest slew of the scenario (cached), or
    None when the scenario asks for none or the eigenaxis module is unavailable."""
    if not scenario.eigenaxis_reference:
        return None
    opts = scenario.options
    key = (tuple(np.ravel(cfg.inertia)), tuple(cfg.max_torque), opts["attitude"], opts["target"])
    if key not in _MIN_TIME_CACHE:
        try:
            from baselines.eigenaxis import eigenaxis_from_quaternions, eigenaxis_min_time
        except ImportError:
            return None
        axis, angle = eigenaxis_from_quaternions(scenario.options["attitude"], scenario.options["target"])
        t = None
        if angle > 0.0:
            t = float(eigenaxis_min_time(cfg.inertia_matrix, axis, angle, cfg.max_torque_array).time)
        _MIN_TIME_CACHE[key] = t
    return _MIN_TIME_CACHE[key]


OPTIMAL_INTERVALS = 40
"""Shooting intervals of the optimal reference. Measured on ``slew`` v1 (50 scenarios): within
0.045% (mean 0.027%) of the best optimum found with 20, 30, 40, 60 or 120 intervals on every
scenario; median 0.2-0.3 s, at most 0.7 s per solve (one core of a loaded 2-core machine, 12-15 s
for the 50). 60 intervals take 1.5 times as long and land twice in a local optimum 1.2% slower,
30 intervals once 1.1% slower, 120 intervals (3 times as long) once 0.9% slower."""

_OPTIMAL_MEMO: dict[tuple, tuple[float | None, str | None, bool]] = {}


@dataclass
class OptimalReferences:
    """Minimum times of a suite's rest-to-rest slews with per-axis torque bounds.

    ``times[scenario]`` [s] (None where the solve failed, reason in ``errors``),
    ``eigenaxis[scenario]`` [s] the eigenaxis minimum time of the same slew, ``n_intervals`` of
    the transcription, ``seconds`` wall time of computing them [s], ``solved`` how many were
    solved (not read from the cache), ``skipped`` why none was computed (CasADi missing), else None.
    """

    times: dict[str, float | None] = field(default_factory=dict)
    eigenaxis: dict[str, float | None] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)
    n_intervals: int = OPTIMAL_INTERVALS
    seconds: float = 0.0
    solved: int = 0
    skipped: str | None = None

    @property
    def available(self) -> bool:
        """True if at least one scenario has an optimal time."""
        return any(t is not None for t in self.times.values())

    def get(self, scenario: str) -> float | None:
        return self.times.get(scenario)

    def to_dict(self) -> dict[str, Any]:
        """The reproducible part (times, settings); the run's cost is in :meth:`cost`."""
        return {
            "solver": "baselines.optimal.optimal_reference (CasADi/IPOPT)",
            "n_intervals": self.n_intervals,
            "skipped": self.skipped,
            "optimal_time_s": dict(self.times),
            "eigenaxis_time_s": dict(self.eigenaxis),
            "errors": dict(self.errors),
        }

    def cost(self) -> dict[str, Any]:
        """Wall time [s] and number of solves (not from the cache) of this computation."""
        return {"wall_time_s": round(self.seconds, 2), "solved": self.solved, "scenarios": len(self.times)}


def optimal_references(suite: Suite, n_intervals: int = OPTIMAL_INTERVALS) -> OptimalReferences:
    """The minimum time [s] of every rest-to-rest slew of ``suite`` (scenarios with
    ``eigenaxis_reference`` in the inertial frame) by :func:`baselines.optimal.optimal_reference`
    (with the env's rate bound; ``n_intervals`` shooting intervals).

    Each scenario is solved once per process (memo) and once per machine (the disk cache of
    :mod:`baselines.optimal`, see :func:`baselines.optimal.cache_dir`). A failed solve gives None
    and the reason in ``errors``; without CasADi nothing is solved and ``skipped`` says why.
    """
    refs = OptimalReferences(n_intervals=int(n_intervals))
    scenarios = [sc for sc in suite if sc.eigenaxis_reference and sc.frame == "inertial"]
    if not scenarios:
        return refs
    missing = casadi_missing()
    if missing is not None:
        refs.skipped = missing
        return refs
    from baselines.optimal import optimal_reference

    t0 = time.perf_counter()
    for sc in scenarios:
        env = sc.make_env()
        cfg = env.unwrapped.config
        env.close()
        refs.eigenaxis[sc.name] = eigenaxis_reference_time(sc, cfg)
        opts = sc.options
        key = (
            tuple(np.ravel(cfg.inertia)),
            tuple(cfg.max_torque),
            cfg.n_substeps,
            cfg.max_rate,
            opts["attitude"],
            opts["target"],
            refs.n_intervals,
        )
        if key not in _OPTIMAL_MEMO:
            try:
                r = optimal_reference(cfg, opts["attitude"], opts["target"], n_intervals=refs.n_intervals)
                _OPTIMAL_MEMO[key] = (float(r.time), None, not r.from_cache)
            except Exception as exc:  # noqa: BLE001  (solver failure: no reference, the run goes on)
                _OPTIMAL_MEMO[key] = (None, f"{type(exc).__name__}: {exc}", True)
            refs.solved += _OPTIMAL_MEMO[key][2]
        t, err, _ = _OPTIMAL_MEMO[key]
        refs.times[sc.name] = t
        if err is not None:
            refs.errors[sc.name] = err
    refs.seconds = time.perf_counter() - t0
    return refs


class _PolicyError(Exception):
    pass


def _check_action(action: Any, step: int) -> np.ndarray:
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _PolicyError(f"action at step {step} is not numeric: {exc}") from None
    if a.shape == (1, 3):
        a = a[0]
    if a.shape != (3,):
        raise _PolicyError(f"action at step {step} has shape {a.shape}, expected (3,)")
    if not np.all(np.isfinite(a)):
        raise _PolicyError(f"non-finite action {a.tolist()} at step {step}")
    return a


def _history(infos: list[dict[str, Any]], rewards: list[float], cfg: Any) -> History:
    from sc_attitude_env.core.quaternion import dcm

    att = np.array([i["attitude"] for i in infos])
    w = np.array([i["rate"] for i in infos])
    w_rel = w - cfg.wstar3 * dcm(att)[..., :, 2]  # w_rel = w - S(L) w*  (SPEC section 2)
    torque = np.array([i["torque"] for i in infos[1:]]).reshape(-1, 3)
    return History(
        time=np.array([i["time"] for i in infos]),
        attitude=att,
        error_angle=np.array([i["error_angle"] for i in infos]),
        rate_rel=w_rel,
        torque=torque,
        reward=np.asarray(rewards, dtype=np.float64),
        dt=float(cfg.control_dt),
        fuel=np.array([i["fuel"] for i in infos]),
    )


def run_episode(
    spec: PolicySpec, scenario: Scenario, keep_history: bool = True, optimal_time: float | None = None
) -> EpisodeResult | None:
    """Run ``spec`` on ``scenario``; None if the policy does not apply (n/a). ``optimal_time``
    [s]: the scenario's optimal reference time (for ``settle_ratio_opt``), if any."""
    if not spec.is_applicable(scenario):
        return None
    try:
        env = scenario.make_env(spec.required_env_kwargs)
    except Exception as exc:  # noqa: BLE001
        return EpisodeResult(
            scenario.name,
            EpisodeStatus.ERROR,
            {"success": 0.0},
            f"cannot make the env with {dict(spec.required_env_kwargs)}: {type(exc).__name__}: {exc}",
        )
    try:
        try:
            policy = spec.build(env, scenario)
        except Exception as exc:  # noqa: BLE001
            return EpisodeResult(
                scenario.name,
                EpisodeStatus.ERROR,
                {"success": 0.0},
                f"building the policy failed: {type(exc).__name__}: {exc}",
            )
        if policy is None:
            return None
        cfg = env.unwrapped.config
        obs, info = env.reset(seed=scenario.seed, options=scenario.reset_options())
        infos, rewards = [info], []
        state, start, step = None, True, 0
        status = EpisodeStatus.TIMEOUT
        try:
            while True:
                try:
                    action, state = policy.predict(
                        obs, state=state, episode_start=np.array([start]), deterministic=True
                    )
                except Exception as exc:  # noqa: BLE001
                    raise _PolicyError(f"predict raised at step {step}: {type(exc).__name__}: {exc}") from None
                a = _check_action(action, step)
                obs, reward, terminated, truncated, info = env.step(a)
                infos.append(info)
                rewards.append(float(reward))
                start = False
                step += 1
                if terminated or truncated:
                    if info["is_success"]:
                        status = EpisodeStatus.SUCCESS
                    elif info["is_failure"]:
                        status = EpisodeStatus.FAILURE
                    break
        except _PolicyError as exc:
            hist = _history(infos, rewards, cfg) if keep_history else None
            return EpisodeResult(scenario.name, EpisodeStatus.ERROR, {"success": 0.0}, str(exc), hist)
        hist = _history(infos, rewards, cfg)
        metrics = episode_metrics(
            hist,
            success=status is EpisodeStatus.SUCCESS,
            success_angle=cfg.success_angle,
            success_rate=cfg.success_rate,
            max_torque=cfg.max_torque_array,
            min_time=eigenaxis_reference_time(scenario, cfg),
            optimal_time=optimal_time,
        )
        return EpisodeResult(scenario.name, status, metrics, None, hist if keep_history else None)
    finally:
        env.close()


def _progress(total: int, enabled: bool | None, desc: str):
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=desc, unit="ep", leave=False, dynamic_ncols=True)


def evaluate(
    policy: Any,
    suite: str | Suite = "slew",
    *,
    episodes: int | None = None,
    n_episodes: int | None = None,
    seed: int | None = None,
    name: str | None = None,
    algo: str | None = None,
    keep_history: bool = True,
    progress: bool | None = False,
    optimal: bool | OptimalReferences = False,
    _bar: Any = None,
) -> SuiteResult:
    """Score ``policy`` on ``suite``.

    ``policy``: a baseline name (``"lyapunov"``, ``"unwinding"``, ``"orbital"``, ``"eigenaxis"``), a
    shipped agent's name, a path to an SB3 zip, a :class:`~agents.policies.PolicySpec`, or any
    object with ``predict(obs, state=None, episode_start=None, deterministic=True) -> (action,
    state)`` (used as is; its optional ``required_env_kwargs`` and ``applies_to(scenario)`` are
    honoured). ``suite``: a name (see :data:`agents.suites.SUITES`) or a :class:`Suite`;
    ``episodes`` (alias ``n_episodes``) keeps the first that many scenarios, ``seed`` regenerates
    the suite from another seed. ``optimal``: True computes the optimal reference times of the
    suite (:func:`optimal_references`; needs CasADi, else no ratio) for ``settle_ratio_opt``, or
    pass the :class:`OptimalReferences` to use; False (default): no ``settle_ratio_opt``. Returns a
    :class:`SuiteResult`.
    """
    spec = resolve_policy(policy, algo=algo, name=name)
    if n_episodes is not None and episodes is None:
        episodes = n_episodes
    suite = get_suite(suite, episodes, seed)
    refs = optimal_references(suite) if optimal is True else (optimal or None)
    bar = _bar if _bar is not None else _progress(len(suite), progress, f"{spec.name}/{suite.name}")
    eps, na = [], []
    try:
        for scenario in suite:
            res = run_episode(spec, scenario, keep_history, None if refs is None else refs.get(scenario.name))
            if res is None:
                na.append(scenario.name)
            else:
                eps.append(res)
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(f"{spec.name}/{scenario.name}", refresh=False)
    finally:
        if bar is not None and _bar is None:
            bar.close()
    return SuiteResult(suite, spec.name, eps, na, spec, refs)


# --- leaderboard ---------------------------------------------------------------------------------


@dataclass
class Leaderboard:
    """Results of several policies on several suites: ``results[suite][policy]``."""

    suites: dict[str, Suite]
    policies: list[PolicySpec]
    results: dict[str, dict[str, SuiteResult]]
    meta: dict[str, Any] = field(default_factory=dict)
    references: dict[str, OptimalReferences] = field(default_factory=dict)
    """Optimal reference times per suite (suites with rest-to-rest slews)."""
    notes: list[str] = field(default_factory=list)
    """Printed under the heading (e.g. what was skipped and why)."""

    # ---- text
    def markdown(self) -> str:
        parts = ["# Leaderboard", ""]
        if self.meta:
            m = self.meta
            parts += [
                f"Generated {m.get('timestamp', '')} by `{m.get('command', '')}` "
                f"(sc-attitude-env {m.get('package_version', '?')}, git {m.get('git_revision', '?')}, "
                f"{m.get('wall_time_s', 0):.0f} s).",
                "",
            ]
        parts += [f"**Note**: {n}" for n in self.notes] + ([""] if self.notes else [])
        parts += [
            "Cells: mean ± 95% t-interval half-width over the episodes where the metric is defined "
            "(settle time and its ratios: successful episodes; a count in parentheses when that is not "
            "every episode); success: rate [95% Wilson interval], in percent. `n/a`: the policy does not "
            "apply to the suite. Suites of at most 5 episodes are shown episode by episode.",
            "",
        ]
        if any(r.available for r in self.references.values()):
            n = next(r.n_intervals for r in self.references.values() if r.available)
            parts += [
                "Rest-to-rest slews: `Settle/eig` is the settle time over the minimum time of the eigenaxis "
                "slew (Petrov, Bodner & Alekseev 1970), `Settle/opt` over the true minimum time with per-axis "
                "torque bounds "
                f"(trajectory optimisation, CasADi/IPOPT, {n} intervals, the env's rate bound; it turns about "
                "a moving axis and is faster than the eigenaxis slew, so `Settle/opt` >= `Settle/eig`). "
                "The settle time is when the error enters the tolerance for good, so a policy that flies "
                "the optimum can score slightly below 1.",
                "",
            ]
        for sname, suite in self.suites.items():
            parts += [suite_table(suite, self.results.get(sname, {}), self.policies, self.references.get(sname)), ""]
        return "\n".join(parts)

    def rows(self) -> list[dict[str, Any]]:
        """One flat row per (suite, policy) for the CSV."""
        rows = []
        for sname, suite in self.suites.items():
            for spec in self.policies:
                r = self.results.get(sname, {}).get(spec.name)
                row: dict[str, Any] = {
                    "suite": sname,
                    "suite_version": suite.version,
                    "suite_fingerprint": suite.fingerprint(),
                    "policy": spec.name,
                    "applicable": bool(r and r.applicable),
                    "episodes": len(r.episodes) if r else 0,
                    "errors": len(r.errors) if r else 0,
                }
                agg = r.aggregates if r and r.applicable else {}
                for key in METRIC_KEYS:
                    a = agg.get(key)
                    for part in ("mean", "lo", "hi", "n"):
                        row[f"{key}_{part}"] = "" if a is None or getattr(a, part) is None else getattr(a, part)
                rows.append(row)
        return rows

    def to_dict(self, include_meta: bool = True) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if include_meta:
            out["meta"] = self.meta
        out["suites"] = {
            n: {
                "version": s.version,
                "label": s.label,
                "seed": s.seed,
                "canonical": s.canonical,
                "episodes": len(s),
                "fingerprint": s.fingerprint(),
                "description": s.description,
                "scenarios": [sc.name for sc in s],
            }
            for n, s in self.suites.items()
        }
        for n, refs in self.references.items():
            if n in out["suites"]:
                out["suites"][n]["optimal_reference"] = refs.to_dict()
        if self.notes:
            out["notes"] = list(self.notes)
        out["policies"] = {
            p.name: {
                "kind": p.kind,
                "description": p.description,
                "source": p.source,
                "required_env_kwargs": dict(p.required_env_kwargs),
            }
            for p in self.policies
        }
        out["metrics"] = {
            m.key: {"label": m.label, "unit": m.unit, "better": m.better.value, "description": m.description}
            for m in METRICS
        }
        out["results"] = {s: {p: r.to_dict() for p, r in res.items()} for s, res in self.results.items()}
        return out

    def write(self, out: str | Path, plots: bool = True) -> list[Path]:
        """Write ``leaderboard.{md,csv,json}`` (and the plots) into ``out``; return the paths."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "leaderboard.md", out / "leaderboard.csv", out / "leaderboard.json"]
        paths[0].write_text(self.markdown() + "\n")
        rows = self.rows()
        with paths[1].open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["suite", "policy"])
            writer.writeheader()
            writer.writerows(rows)
        paths[2].write_text(json.dumps(_json_safe(self.to_dict()), indent=1) + "\n")
        if plots:
            from agents import plots as P

            for sname, suite in self.suites.items():
                res = self.results.get(sname, {})
                if not any(r.applicable for r in res.values()):
                    continue
                for k, sc in enumerate(suite.showcase_scenarios()):
                    name = f"showcase_{sname}.png" if k == 0 else f"showcase_{sname}_{sc.name}.png"
                    paths.append(P.plot_showcase(suite, res, out / name, sc))
                paths.append(P.plot_metrics(suite, res, out / f"metrics_{sname}.png"))
        return [p for p in paths if p is not None]


def _json_safe(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (np.floating, np.integer)):
        return _json_safe(x.item())
    if isinstance(x, Enum):
        return x.value
    return x


TABLE_METRICS = (
    "success",
    "settle_time",
    "settle_ratio",
    "settle_ratio_opt",
    "final_error",
    "final_rate",
    "unwinding_index",
    "fuel",
    "peak_torque",
    "saturation",
)
"""Columns of the markdown table (the CSV and JSON have every metric)."""


def format_aggregate(key: str, a: Aggregate | None) -> str:
    info = next(m for m in METRICS if m.key == key)
    if a is None or a.mean is None:
        return "–"
    scale = 100.0 if key in PERCENT_METRICS else 1.0
    mean = a.mean * scale
    if key == "success":
        return f"{mean:.0f} [{a.lo * scale:.0f}, {a.hi * scale:.0f}]"
    half = (a.hi - a.lo) * scale / 2.0
    shown = a.n > 1 and half > 1e-3 * abs(mean)  # no "1 ±0.0002" for quantities pinned at a bound
    text = f"{mean:{info.fmt}}" + (f" ±{half:{info.fmt}}" if shown else "")
    if a.n < a.total:
        text += f" ({a.n})"
    return text


def _table_keys(suite: Suite, references: OptimalReferences | None) -> list[str]:
    """Columns of the suite: the ratios only where the suite has their reference times."""
    keys = []
    for k in TABLE_METRICS:
        if k == "settle_ratio" and not any(sc.eigenaxis_reference for sc in suite):
            continue
        if k == "settle_ratio_opt" and not (references is not None and references.available):
            continue
        keys.append(k)
    return keys


def suite_table(
    suite: Suite,
    results: dict[str, SuiteResult],
    policies: Sequence[PolicySpec],
    references: OptimalReferences | None = None,
) -> str:
    """Markdown section of one suite: heading, description, one row per policy (``Settle/opt``
    only with ``references``)."""
    keys = _table_keys(suite, references)
    head = ["Policy", "n"] + [f"{m.label} [{m.unit}]" for k in keys for m in METRICS if m.key == k] + ["Errors"]
    size = f": {len(suite)} episodes" if suite.canonical else ""
    lines = [
        f"## {suite.label}{size} (fingerprint `{suite.fingerprint()}`)",
        "",
        suite.description + ".",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    notes = []
    small = len(suite) <= PER_EPISODE_MAX
    if small:  # a mean over a handful of different experiments means little: show each episode
        lines = lines[:4] + [episode_table(suite, results, policies, keys)]
    for spec in policies:
        r = results.get(spec.name)
        if r is None or not r.applicable:
            if not small:
                lines.append("| " + " | ".join([spec.name, "–"] + ["n/a"] * len(keys) + ["–"]) + " |")
            continue
        agg = r.aggregates
        cells = [spec.name, str(len(r.episodes))] + [format_aggregate(k, agg[k]) for k in keys] + [str(len(r.errors))]
        if not small:
            lines.append("| " + " | ".join(cells) + " |")
        if r.errors:
            notes.append(
                f"- {spec.name}: {len(r.errors)} failed episode(s), e.g. {r.errors[0].scenario}: {r.errors[0].reason}"
            )
    if small:
        shown = {spec.name for spec in policies if results.get(spec.name) and results[spec.name].applicable}
        missing = [spec.name for spec in policies if spec.name not in shown]
        if missing:
            lines += ["", f"n/a: {', '.join(missing)}."]
    if references is not None and references.available:
        t = [v for v in references.times.values() if v is not None]
        e = [references.eigenaxis.get(k) for k, v in references.times.items() if v is not None]
        ratio = [a / b for a, b in zip(t, e) if b]
        fresh = f", {references.solved} solved now" if references.solved else ", all from the cache"
        notes.append(
            f"- Optimal reference: {len(t)} of {len(suite)} scenarios, minimum time {min(t):.1f}-"
            f"{max(t):.1f} s"
            + (
                f", {min(ratio):.3f}-{max(ratio):.3f} (mean {np.mean(ratio):.3f}) of the eigenaxis time"
                if ratio
                else ""
            )
            + f" ({references.seconds:.1f} s{fresh})."
        )
        if references.errors:
            name, reason = next(iter(references.errors.items()))
            notes.append(
                f"- The optimal reference failed on {len(references.errors)} scenario(s) (no `Settle/opt` "
                f"there), e.g. {name}: {reason}"
            )
    if notes:
        lines += ["", *notes]
    return "\n".join(lines)


PER_EPISODE_MAX = 5
"""Suites this small (``paper``) also get a table of every episode."""


def _format_value(key: str, v: float | None) -> str:
    if v is None:
        return "–"
    info = next(m for m in METRICS if m.key == key)
    return f"{v * (100.0 if key in PERCENT_METRICS else 1.0):{info.fmt}}"


def episode_table(
    suite: Suite, results: dict[str, SuiteResult], policies: Sequence[PolicySpec], keys: Sequence[str]
) -> str:
    """Markdown table with one row per (scenario, policy) episode."""
    head = ["Scenario", "Policy", "Status"] + [f"{m.label} [{m.unit}]" for k in keys for m in METRICS if m.key == k]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for sc in suite:
        for spec in policies:
            r = results.get(spec.name)
            ep = r.episode(sc.name) if r is not None else None
            if ep is None:
                continue
            cells = [sc.name, spec.name, ep.status.value] + [_format_value(k, ep.metrics.get(k)) for k in keys]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _git_revision() -> str:
    try:
        rev = subprocess.run(
            ["git", "-C", str(REPO), "describe", "--always", "--dirty"], capture_output=True, text=True, timeout=5
        )
        return rev.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def evaluate_all(
    policies: Iterable[Any] | None = None,
    suites: Iterable[str | Suite] | None = None,
    *,
    episodes: int | None = None,
    seed: int | None = None,
    algo: str | None = None,
    keep_history: bool = True,
    progress: bool | None = None,
    optimal: bool = True,
) -> Leaderboard:
    """Every policy on every suite (defaults: :func:`~agents.policies.default_policies` on
    :data:`~agents.suites.DEFAULT_SUITES`), with one progress bar over all episodes.

    ``optimal``: compute the optimal reference of each suite with rest-to-rest slews once
    (:func:`optimal_references`, before the policies run; all policies share it) and include the
    ``optimal`` policy in the defaults, when CasADi is installed; otherwise (or with False) both
    are left out and, for a missing CasADi, :attr:`Leaderboard.notes` says so with the install hint.
    """
    t0 = time.perf_counter()
    missing = casadi_missing() if optimal else None
    use_optimal = optimal and missing is None
    specs = (
        default_policies(optimal=use_optimal) if policies is None else [resolve_policy(p, algo=algo) for p in policies]
    )
    names = [s.name for s in specs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"policy names must be unique, got {dup} more than once")
    suite_objs = [get_suite(s, episodes, seed) for s in (DEFAULT_SUITES if suites is None else suites)]
    references: dict[str, OptimalReferences] = {}
    notes: list[str] = []
    has_reference = [s for s in suite_objs if any(sc.eigenaxis_reference and sc.frame == "inertial" for sc in s)]
    if optimal and missing is None:
        for suite in has_reference:
            if progress is not False and sys.stderr.isatty():
                print(
                    f"optimal reference of {suite.name} ({len(suite)} scenarios; cached after the first run)...",
                    file=sys.stderr,
                    flush=True,
                )
            references[suite.name] = optimal_references(suite)
    elif missing is not None:
        skipped = []
        if has_reference:
            skipped.append("the optimal reference (`Settle/opt` column)")
        if policies is None:
            skipped.append("the `optimal` policy")
        if skipped:
            notes.append(f"Skipped {' and '.join(skipped)}: {missing}.")
    total = sum(len(s) for s in suite_objs) * len(specs)
    bar = _progress(total, progress, "evaluate")
    results: dict[str, dict[str, SuiteResult]] = {}
    try:
        for suite in suite_objs:
            refs = references.get(suite.name)
            results[suite.name] = {
                spec.name: evaluate(spec, suite, keep_history=keep_history, optimal=refs or False, _bar=bar)
                for spec in specs
            }
    finally:
        if bar is not None:
            bar.close()
    import sc_attitude_env

    meta = {
        "timestamp": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "git_revision": _git_revision(),
        "package_version": sc_attitude_env.__version__,
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "wall_time_s": round(time.perf_counter() - t0, 2),
    }
    if references:
        meta["optimal_reference"] = {n: r.cost() for n, r in references.items()}
        try:
            import casadi

            meta["casadi"] = casadi.__version__
        except ImportError:  # pragma: no cover  (references only exist with CasADi)
            pass
    return Leaderboard({s.name: s for s in suite_objs}, specs, results, meta, references, notes)


# --- command line --------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m agents.evaluate",
        description="Score baselines and trained agents on fixed, seeded scenario suites; write a leaderboard "
        "(md, csv, json) and plots.",
    )
    p.add_argument(
        "--suite",
        nargs="+",
        metavar="NAME",
        help=f"suites to run (default: {' '.join(DEFAULT_SUITES)}; known: {', '.join(SUITES)})",
    )
    p.add_argument(
        "--policy",
        nargs="+",
        metavar="NAME_OR_ZIP",
        help="policies: baseline names (lyapunov unwinding orbital eigenaxis optimal), shipped agents "
        "(agents/trained/<name>), or paths to SB3 model zips "
        "(default: all baselines and shipped agents)",
    )
    p.add_argument("--episodes", type=int, metavar="N", help="first N scenarios of each suite (default: all)")
    p.add_argument("--seed", type=int, help="regenerate the suites from this seed (default: the canonical seeds)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (default: results)")
    p.add_argument("--algo", help="SB3 algorithm of the model zips (default: detected)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--no-optimal",
        action="store_true",
        help="skip the CasADi minimum-time reference (Settle/opt) and the optimal policy",
    )
    p.add_argument(
        "--readme",
        type=Path,
        metavar="PATH",
        help="also replace the leaderboard section of this markdown file (between "
        f"{README_START} and {README_END}), e.g. README.md",
    )
    p.add_argument("--list", action="store_true", help="list suites and policies, then exit")
    p.add_argument("--describe", action="store_true", help="print the suites as markdown, then exit")
    return p


def _list() -> str:
    from agents.policies import BASELINES, NEEDS_CASADI, trained_agents

    lines = ["Suites:"]
    for name in SUITES:
        s = get_suite(name)
        lines.append(f"  {name:8s} v{s.version}  {len(s):3d} episodes  {s.description}")
    lines.append("Policies:")
    missing = casadi_missing()
    for name, (path, desc) in BASELINES.items():
        unavailable = "  (unavailable: CasADi is not installed)" if name in NEEDS_CASADI and missing else ""
        lines.append(f"  {name:10s} {desc}  [{path}]{unavailable}")
    trained = trained_agents()
    lines.append("Trained agents: " + (", ".join(trained) if trained else "none shipped (agents/trained/*/model.zip)"))
    return "\n".join(lines)


README_START = "<!-- leaderboard:start -->"
README_END = "<!-- leaderboard:end -->"


def update_readme(path: str | Path, markdown: str) -> None:
    """Replace the text between the leaderboard markers of ``path`` with ``markdown``.

    Headings are demoted two levels so that the leaderboard nests under the README's own section.
    Raises ``ValueError`` if the markers are missing or out of order.
    """
    path = Path(path)
    text = path.read_text()
    start, end = text.find(README_START), text.find(README_END)
    if start < 0 or end < start:
        raise ValueError(f"{path} has no '{README_START}' ... '{README_END}' section to replace")
    body = "\n".join("##" + line if line.startswith("#") else line for line in markdown.splitlines())
    path.write_text(text[: start + len(README_START)] + "\n" + body.strip() + "\n" + text[end:])


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.list:
        print(_list())
        return 0
    if args.describe:
        from agents.suites import describe_suites

        print(describe_suites(tuple(args.suite) if args.suite else DEFAULT_SUITES))
        return 0
    os.environ.setdefault("MPLBACKEND", "Agg")
    # One torch thread: batch-of-one inference is several times faster than with a thread pool
    # (SAC 0.4 ms vs 13 ms per step on a loaded 2-core machine). Set before torch is imported.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(int(os.environ["OMP_NUM_THREADS"]))
    try:
        if args.episodes is not None and args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        for s in args.suite or ():
            if s not in SUITES:
                raise ValueError(f"unknown suite {s!r}; known suites: {', '.join(SUITES)}")
        board = evaluate_all(
            args.policy,
            args.suite,
            episodes=args.episodes,
            seed=args.seed,
            algo=args.algo,
            progress=False if args.no_progress else None,
            optimal=not args.no_optimal,
        )
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not board.policies:
        print(f"error: no policy to score; {available_names()}", file=sys.stderr)
        return 2
    board.meta["command"] = " ".join(["python -m agents.evaluate", *(argv if argv is not None else sys.argv[1:])])
    paths = board.write(args.out, plots=not args.no_plots)
    if args.readme is not None:
        try:
            update_readme(args.readme, board.markdown())
        except (OSError, ValueError) as exc:
            print(f"error: --readme: {exc}", file=sys.stderr)
            return 2
        paths.append(args.readme)
    print(board.markdown())
    print("\nwrote " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
