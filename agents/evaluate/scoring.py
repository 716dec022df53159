"""Scoring: a policy on a suite (:func:`evaluate`), every policy on every suite (:func:`evaluate_all`).

Each scenario runs in its own env (``scenario.make_env`` with the scenario's config updated by the
policy's ``required_env_kwargs``), reset with the scenario's seed and options. The policy is built
from the **nominal** model: an env with ``scenario.nominal_config`` (the same as the env's config
on the nominal suites; the unperturbed spacecraft on the robustness suites), so a controller never
learns the perturbation it is scored against. Scenarios whose policy is built the same way (same
policy, same nominal model and gains) share one policy object and run as one batch
(:func:`agents.evaluate.runner.run_batch`); policies that do not declare ``batched`` run one
episode at a time.
"""

from __future__ import annotations

import datetime as _dt
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluate.references import (
    DEFAULT_CACHE,
    OptimalReferences,
    ReferenceCache,
    eigenaxis_reference_time,
    needs_optimal_reference,
    optimal_references,
)
from agents.evaluate.report import Leaderboard
from agents.evaluate.results import EpisodeResult, EpisodeStatus, SuiteResult
from agents.evaluate.runner import run_batch
from agents.policies import PolicySpec, casadi_missing, default_policies, resolve_policy
from agents.suites import DEFAULT_SUITES, Scenario, Suite, get_suite

__all__ = ["evaluate", "evaluate_all", "run_episode", "progress_bar"]

REPO = Path(__file__).resolve().parents[2]


def progress_bar(total: int, enabled: bool | None, desc: str):
    """A tqdm bar on stderr (``enabled`` None: only on a terminal), or None."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=desc, unit="ep", leave=False, dynamic_ncols=True)


def _error(scenario: Scenario, reason: str) -> EpisodeResult:
    return EpisodeResult(scenario.name, EpisodeStatus.ERROR, {"success": 0.0}, reason)


def _build_key(spec: PolicySpec, scenario: Scenario) -> tuple:
    """Scenarios with equal keys get the same policy: built from the same model with the same gains."""
    return (
        scenario.env_id,
        repr(sorted(scenario.nominal_env_kwargs(spec.required_env_kwargs).items())),
        repr(scenario.policy_kwargs.get(spec.name)),
    )


def _run_group(
    spec: PolicySpec,
    scenarios: Sequence[Scenario],
    keep_history: bool,
    refs: OptimalReferences | None,
    cache: ReferenceCache,
    on_done: Any,
) -> dict[str, EpisodeResult | None]:
    """Run ``scenarios`` (one build key) with one policy; None for a scenario where it does not apply."""
    out: dict[str, EpisodeResult | None] = {}
    envs, ok = [], []
    try:
        for sc in scenarios:
            try:
                envs.append(sc.make_env(spec.required_env_kwargs))
                ok.append(sc)
            except Exception as exc:  # noqa: BLE001
                out[sc.name] = _error(
                    sc,
                    f"cannot make the env with {dict(spec.required_env_kwargs)}: {type(exc).__name__}: {exc}",
                )
                on_done(out[sc.name])
        if not ok:
            return out
        first = ok[0]
        try:
            if first.perturbed:
                model_env = first.make_nominal_env(spec.required_env_kwargs)
                try:
                    policy = spec.build(model_env, first)
                finally:
                    model_env.close()
            else:
                policy = spec.build(envs[0], first)
        except Exception as exc:  # noqa: BLE001
            for sc in ok:
                out[sc.name] = _error(sc, f"building the policy failed: {type(exc).__name__}: {exc}")
                on_done(out[sc.name])
            return out
        if policy is None:
            return {**out, **{sc.name: None for sc in ok}}
        cfgs = [env.unwrapped.config for env in envs]
        min_times = [eigenaxis_reference_time(sc, c, cache) for sc, c in zip(ok, cfgs)]
        opt_times = [None if refs is None else refs.get(sc.name) for sc in ok]
        resets = [{"seed": sc.seed, "options": sc.reset_options()} for sc in ok]
        chunks = [list(range(len(ok)))] if spec.batched else [[i] for i in range(len(ok))]
        for idx in chunks:
            results = run_batch(
                policy,
                [envs[i] for i in idx],
                [resets[i] for i in idx],
                [ok[i].name for i in idx],
                single=not spec.batched,
                min_times=[min_times[i] for i in idx],
                optimal_times=[opt_times[i] for i in idx],
                keep_history=keep_history,
                on_done=on_done,
            )
            for res in results:
                out[res.scenario] = res
        return out
    finally:
        for env in envs:
            env.close()


def run_episode(
    spec: PolicySpec | Any,
    scenario: Scenario,
    keep_history: bool = True,
    optimal_time: float | None = None,
) -> EpisodeResult | None:
    """Run ``spec`` on one ``scenario``; None if the policy does not apply (n/a). ``optimal_time``
    [s]: the scenario's optimal reference time (for ``settle_ratio_opt``), if any."""
    spec = resolve_policy(spec)
    if not spec.is_applicable(scenario):
        return None
    refs = None if optimal_time is None else OptimalReferences(times={scenario.name: optimal_time})
    return _run_group(spec, [scenario], keep_history, refs, DEFAULT_CACHE, lambda res: None)[scenario.name]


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
    cache: ReferenceCache | None = None,
    _bar: Any = None,
) -> SuiteResult:
    """Score ``policy`` on ``suite``.

    ``policy``: a baseline name (``"lyapunov"``, ``"unwinding"``, ``"orbital"``, ``"eigenaxis"``,
    ...), a shipped agent's name, a path to a saved model, a :class:`~agents.policies.PolicySpec`,
    or any object with ``predict(obs, state=None, episode_start=None, deterministic=True) ->
    (action, state)`` (used as is; its optional ``required_env_kwargs``, ``applies_to(scenario)``
    and ``batched`` are honoured). ``suite``: a name (see :data:`agents.suites.SUITES`) or a
    :class:`Suite`; ``episodes`` (alias ``n_episodes``) keeps the first that many scenarios,
    ``seed`` regenerates the suite from another seed. ``optimal``: True computes the optimal
    reference times of the suite (:func:`~agents.evaluate.references.optimal_references`; needs
    CasADi, else no ratio) for ``settle_ratio_opt``, or pass the
    :class:`~agents.evaluate.references.OptimalReferences` to use; False (default): no
    ``settle_ratio_opt``. ``cache``: the :class:`~agents.evaluate.references.ReferenceCache`
    (default: the process-wide one). Returns a :class:`SuiteResult`.
    """
    spec = resolve_policy(policy, algo=algo, name=name)
    if n_episodes is not None and episodes is None:
        episodes = n_episodes
    suite = get_suite(suite, episodes, seed)
    cache = DEFAULT_CACHE if cache is None else cache
    refs = optimal_references(suite, cache=cache) if optimal is True else (optimal or None)
    bar = _bar if _bar is not None else progress_bar(len(suite), progress, f"{spec.name}/{suite.name}")

    def on_done(res: EpisodeResult | None, scenario: str = "") -> None:
        if bar is not None:
            bar.update(1)
            bar.set_postfix_str(f"{spec.name}/{res.scenario if res else scenario}", refresh=False)

    groups: dict[tuple, list[Scenario]] = {}
    na: list[str] = []
    for sc in suite:
        if spec.is_applicable(sc):
            groups.setdefault(_build_key(spec, sc), []).append(sc)
        else:
            na.append(sc.name)
            on_done(None, sc.name)
    done: dict[str, EpisodeResult | None] = {}
    try:
        for group in groups.values():
            done.update(_run_group(spec, group, keep_history, refs, cache, on_done))
    finally:
        if bar is not None and _bar is None:
            bar.close()
    eps = []
    for sc in suite:
        if sc.name in done:
            if done[sc.name] is None:
                na.append(sc.name)
            else:
                eps.append(done[sc.name])
    na = [sc.name for sc in suite if sc.name in set(na)]
    return SuiteResult(suite, spec.name, eps, na, spec, refs)


def _load_average() -> str | None:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return None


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
    cache: ReferenceCache | None = None,
) -> Leaderboard:
    """Every policy on every suite (defaults: :func:`~agents.policies.default_policies` on
    :data:`~agents.suites.DEFAULT_SUITES`), with one progress bar over all episodes.

    ``optimal``: compute the optimal reference of each suite with rest-to-rest slews once
    (:func:`~agents.evaluate.references.optimal_references`, before the policies run; all policies
    share it) and include the ``optimal`` policy in the defaults, when CasADi is installed;
    otherwise (or with False) both are left out and, for a missing CasADi,
    :attr:`Leaderboard.notes` says so with the install hint.
    """
    t0 = time.perf_counter()
    cache = DEFAULT_CACHE if cache is None else cache
    missing = casadi_missing() if optimal else None
    use_optimal = optimal and missing is None
    if policies is None:
        specs = default_policies(optimal=use_optimal)
    else:
        specs = []
        for p in policies:
            if isinstance(p, str) and p == "all":  # every baseline (also the slow ones) and agent
                specs += default_policies(optimal=use_optimal, on_request=True)
            else:
                specs.append(resolve_policy(p, algo=algo))
    names = [s.name for s in specs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"policy names must be unique, got {dup} more than once")
    suite_objs = [get_suite(s, episodes, seed) for s in (DEFAULT_SUITES if suites is None else suites)]
    references: dict[str, OptimalReferences] = {}
    notes: list[str] = []
    has_reference = [s for s in suite_objs if needs_optimal_reference(s)]
    if optimal and missing is None:
        for suite in has_reference:
            if progress is not False and sys.stderr.isatty():
                print(
                    f"optimal reference of {suite.name} ({len(suite)} scenarios; cached after the first run)...",
                    file=sys.stderr,
                    flush=True,
                )
            references[suite.name] = optimal_references(suite, cache=cache)
    elif missing is not None:
        skipped = []
        if has_reference:
            skipped.append("the optimal reference (`Settle/opt` column)")
        if policies is None or "all" in policies:
            skipped.append("the `optimal` and `mpc` policies" if policies else "the `optimal` policy")
        if skipped:
            notes.append(f"Skipped {' and '.join(skipped)}: {missing}.")
    total = sum(len(s) for s in suite_objs) * len(specs)
    bar = progress_bar(total, progress, "evaluate")
    results: dict[str, dict[str, SuiteResult]] = {}
    try:
        for suite in suite_objs:
            refs = references.get(suite.name)
            results[suite.name] = {
                spec.name: evaluate(
                    spec, suite, keep_history=keep_history, optimal=refs or False, cache=cache, _bar=bar
                )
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
        "load_average": _load_average(),
    }
    if references:
        meta["optimal_reference"] = {n: r.cost() for n, r in references.items()}
        try:
            import casadi

            meta["casadi"] = casadi.__version__
        except ImportError:  # pragma: no cover  (references only exist with CasADi)
            pass
    board = Leaderboard({s.name: s for s in suite_objs}, specs, results, meta, references, notes)
    meta["compute_ms_per_step"] = {k: round(v, 4) for k, v in board.compute_per_step().items()}
    return board
