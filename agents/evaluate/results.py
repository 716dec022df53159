"""Result types of the harness: one scored episode, a policy's episodes on a suite, their summary."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any

from agents.metrics import Aggregate, History, aggregate
from agents.policies import PolicySpec
from agents.suites import Suite

if TYPE_CHECKING:  # pragma: no cover
    from agents.evaluate.references import OptimalReferences

__all__ = ["EpisodeStatus", "EpisodeResult", "SuiteResult", "summarize"]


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
    compute_s: float = 0.0
    """Wall time of the policy's ``predict`` calls for this episode [s] (a batched call's time
    shared equally by the episodes it served); not part of :meth:`to_dict` (not reproducible)."""
    steps: int = 0
    """Control steps the policy was asked for."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "status": self.status.value,
            "reason": self.reason,
            "metrics": dict(self.metrics),
        }


def summarize(episodes: Sequence[EpisodeResult]) -> dict[str, float]:
    """Flat means (NaN when undefined), e.g. for training logs: ``success_rate``,
    ``mean_final_error_deg``, ``mean_settle_time_s``, ``mean_settle_ratio``,
    ``mean_settle_ratio_opt``, ``mean_fuel``, ``mean_return``, ``mean_unwinding_index``,
    ``n_episodes``, ``n_errors``."""
    agg = aggregate([ep.metrics for ep in episodes])
    val = lambda k, scale=1.0: math.nan if agg[k].mean is None else agg[k].mean * scale  # noqa: E731
    return {
        "n_episodes": len(episodes),
        "n_errors": sum(ep.status is EpisodeStatus.ERROR for ep in episodes),
        "success_rate": val("success"),
        "mean_final_error_deg": val("final_error", 1.0 / 3600.0),
        "mean_settle_time_s": val("settle_time"),
        "mean_settle_ratio": val("settle_ratio"),
        "mean_settle_ratio_opt": val("settle_ratio_opt"),
        "mean_fuel": val("fuel"),
        "mean_return": val("episode_return"),
        "mean_unwinding_index": val("unwinding_index"),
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

    @property
    def compute_per_step(self) -> float | None:
        """Mean wall time of the policy per control step and episode [s] (None: no step)."""
        steps = sum(ep.steps for ep in self.episodes)
        return sum(ep.compute_s for ep in self.episodes) / steps if steps else None

    def summary(self) -> dict[str, float]:
        """:func:`summarize` of the episodes."""
        return summarize(self.episodes)

    def to_dict(self) -> dict[str, Any]:
        return {
            "applicable": self.applicable,
            "n_episodes": len(self.episodes),
            "n_errors": len(self.errors),
            "not_applicable": list(self.not_applicable),
            "aggregates": {k: a.to_dict() for k, a in self.aggregates.items()},
            "episodes": [ep.to_dict() for ep in self.episodes],
        }
