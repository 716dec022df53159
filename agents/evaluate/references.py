"""Reference minimum times of rest-to-rest slews, computed once and kept in an explicit cache.

Two references (SPEC section 5):

* the eigenaxis slew of Petrov, Bodner & Alekseev (1970) (closed form,
  :func:`baselines.eigenaxis.eigenaxis_min_time`): ``Settle/eig``;
* the true minimum-time slew with per-axis torque bounds (trajectory optimisation,
  :func:`baselines.optimal.optimal_reference`, needs CasADi): ``Settle/opt``.

Both are functions of the *true* plant of the scenario's env (its config), so on a perturbed
scenario they are the optimum of the plant the policy actually flies. A :class:`ReferenceCache`
keeps them for the process (the optimum is also cached on disk by :mod:`baselines.optimal`);
:data:`DEFAULT_CACHE` is the one the harness uses unless given another.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.policies import casadi_missing
from agents.suites import Scenario, Suite
from sc_attitude_env.envs.config import Frame

__all__ = [
    "OPTIMAL_INTERVALS",
    "ReferenceCache",
    "DEFAULT_CACHE",
    "OptimalReferences",
    "eigenaxis_reference_time",
    "eigenaxis_time_between",
    "needs_optimal_reference",
    "optimal_references",
]

OPTIMAL_INTERVALS = 40
"""Shooting intervals of the optimal reference. Measured on ``slew`` v1 (50 scenarios): within
0.045% (mean 0.027%) of the best optimum found with 20, 30, 40, 60 or 120 intervals on every
scenario; median 0.2-0.3 s, at most 0.7 s per solve (one core of a loaded 2-core machine, 12-15 s
for the 50). 60 intervals take 1.5 times as long and land twice in a local optimum 1.2% slower,
30 intervals once 1.1% slower, 120 intervals (3 times as long) once 0.9% slower."""


@dataclass
class ReferenceCache:
    """Reference times by plant and slew: ``eigenaxis[key] -> time or None``,
    ``optimal[key] -> (time or None, error or None, solved now)``."""

    eigenaxis: dict[tuple, float | None] = field(default_factory=dict)
    optimal: dict[tuple, tuple[float | None, str | None, bool]] = field(default_factory=dict)

    def clear(self) -> None:
        self.eigenaxis.clear()
        self.optimal.clear()


DEFAULT_CACHE = ReferenceCache()
"""The process-wide cache of :func:`eigenaxis_reference_time` and :func:`optimal_references`."""


def _plant_key(cfg: Any) -> tuple:
    return (tuple(np.ravel(cfg.inertia)), tuple(cfg.max_torque))


def eigenaxis_time_between(cfg: Any, attitude: Any, target: Any, cache: ReferenceCache | None = None) -> float | None:
    """Minimum time [s] of the shortest-eigenaxis rest-to-rest slew ``attitude -> target``
    (quaternions) with the plant ``cfg`` (cached); None for a zero slew or without the eigenaxis module."""
    cache = DEFAULT_CACHE if cache is None else cache
    key = (*_plant_key(cfg), tuple(np.asarray(attitude, float).tolist()), tuple(np.asarray(target, float).tolist()))
    if key not in cache.eigenaxis:
        try:
            from baselines.eigenaxis import eigenaxis_from_quaternions, eigenaxis_min_time
        except ImportError:
            return None
        axis, angle = eigenaxis_from_quaternions(attitude, target)
        t = None
        if angle > 0.0:
            t = float(eigenaxis_min_time(cfg.inertia_matrix, axis, angle, cfg.max_torque_array).time)
        cache.eigenaxis[key] = t
    return cache.eigenaxis[key]


def eigenaxis_reference_time(scenario: Scenario, cfg: Any, cache: ReferenceCache | None = None) -> float | None:
    """Minimum time [s] of the shortest-eigenaxis rest-to-rest slew of the scenario with the
    plant ``cfg`` (cached), or None when the scenario asks for none or the eigenaxis module is
    unavailable."""
    if not scenario.eigenaxis_reference:
        return None
    return eigenaxis_time_between(cfg, scenario.options["attitude"], scenario.options["target"], cache)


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


def needs_optimal_reference(suite: Suite) -> bool:
    """True if the suite has rest-to-rest slews in the inertial frame (where the optimum is defined)."""
    return any(sc.eigenaxis_reference and sc.frame is Frame.INERTIAL for sc in suite)


def optimal_references(
    suite: Suite, n_intervals: int = OPTIMAL_INTERVALS, cache: ReferenceCache | None = None
) -> OptimalReferences:
    """The minimum time [s] of every rest-to-rest slew of ``suite`` (scenarios with
    ``eigenaxis_reference`` in the inertial frame) by :func:`baselines.optimal.optimal_reference`
    (the true plant of the scenario's env, with its rate bound; ``n_intervals`` shooting intervals).

    Each scenario is solved once per ``cache`` (default :data:`DEFAULT_CACHE`) and once per
    machine (the disk cache of :mod:`baselines.optimal`, see :func:`baselines.optimal.cache_dir`).
    A failed solve gives None and the reason in ``errors``; without CasADi nothing is solved and
    ``skipped`` says why.
    """
    cache = DEFAULT_CACHE if cache is None else cache
    refs = OptimalReferences(n_intervals=int(n_intervals))
    scenarios = [sc for sc in suite if sc.eigenaxis_reference and sc.frame is Frame.INERTIAL]
    if not scenarios:
        return refs
    missing = casadi_missing()
    if missing is not None:
        refs.skipped = missing
        return refs
    from baselines.optimal import optimal_reference

    t0 = time.perf_counter()
    for sc in scenarios:
        cfg = sc.true_config()
        refs.eigenaxis[sc.name] = eigenaxis_reference_time(sc, cfg, cache)
        opts = sc.options
        key = (*_plant_key(cfg), cfg.n_substeps, cfg.max_rate, opts["attitude"], opts["target"], refs.n_intervals)
        if key not in cache.optimal:
            try:
                r = optimal_reference(cfg, opts["attitude"], opts["target"], n_intervals=refs.n_intervals)
                cache.optimal[key] = (float(r.time), None, not r.from_cache)
            except Exception as exc:  # noqa: BLE001  (solver failure: no reference, the run goes on)
                cache.optimal[key] = (None, f"{type(exc).__name__}: {exc}", True)
            refs.solved += cache.optimal[key][2]
        t, err, _ = cache.optimal[key]
        refs.times[sc.name] = t
        if err is not None:
            refs.errors[sc.name] = err
    refs.seconds = time.perf_counter() - t0
    return refs
