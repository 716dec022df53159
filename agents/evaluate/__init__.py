"""The scoring harness: every policy on the same fixed, seeded scenarios; leaderboard and plots.

Usage::

    python -m agents.evaluate                      # baselines (mpc: --policy all) + shipped agents, default suites
    python -m agents.evaluate --suite slew --policy lyapunov eigenaxis --episodes 10
    python -m agents.evaluate --policy runs/ppo_x/model.zip [--algo ppo] --out results/ppo_x
    python -m agents.evaluate --no-optimal         # without the CasADi optimum (reference and policy)
    python -m agents.evaluate --list               # suites and policies
    python -m agents.evaluate --describe           # the suites as a markdown table (README)

Writes ``<out>/leaderboard.md``, ``leaderboard.csv``, ``leaderboard.json`` and PNG plots
(``showcase_<suite>.png``: per-policy time histories of error angle, rates and torques on the
suite's showcase scenario; ``metrics_<suite>.png``: metric comparison with 95% intervals).

The package, one module per job:

* :mod:`~agents.evaluate.results`: result types (``EpisodeStatus``, ``EpisodeResult``, ``SuiteResult``);
* :mod:`~agents.evaluate.references`: the eigenaxis and optimal reference minimum times, with an
  explicit :class:`~agents.evaluate.references.ReferenceCache`;
* :mod:`~agents.evaluate.runner`: the one batched episode runner (also used by the training callbacks);
* :mod:`~agents.evaluate.scoring`: ``evaluate(policy, suite)`` and ``evaluate_all``;
* :mod:`~agents.evaluate.report`: the leaderboard (markdown, CSV, JSON, plots) and the README section;
* :mod:`~agents.evaluate.validation` and :mod:`~agents.evaluate.cli`: the command line.

From code::

    from agents.evaluate import evaluate
    res = evaluate(my_policy, "slew")          # anything with predict(obs, state, episode_start, deterministic)
    res.aggregates["success"].mean, res.summary()

Each episode runs in its own env (``scenario.make_env`` with the scenario's config updated by the
policy's ``required_env_kwargs``), reset with the scenario's seed and options, stepped with
``deterministic=True`` until termination or truncation, recording the time history from ``info``;
the policy is built from the scenario's nominal model, and the episodes that share a policy run as
one batch (one ``predict`` per step for all of them).
A policy that raises, or returns a non-finite action or one of the wrong shape, yields a failed
episode (status ``error``) with the reason; the run goes on.

Rest-to-rest slews (scenarios with ``eigenaxis_reference``) are compared with two minimum times:
the eigenaxis slew of Petrov, Bodner & Alekseev (1970) (``Settle/eig``, closed form) and, when
CasADi is installed, the true minimum-time slew with per-axis torque bounds (``Settle/opt``;
:func:`optimal_references`, solved once per scenario before the policies run, kept in a
:class:`~agents.evaluate.references.ReferenceCache` and cached on disk by
:mod:`baselines.optimal`). Without CasADi the leaderboard says that the optimal reference and the
``optimal`` policy were skipped, and everything else is unchanged.
"""

from __future__ import annotations

from agents.evaluate.cli import DEFAULT_OUT, main
from agents.evaluate.references import (
    DEFAULT_CACHE,
    OPTIMAL_INTERVALS,
    OptimalReferences,
    ReferenceCache,
    eigenaxis_reference_time,
    optimal_references,
)
from agents.evaluate.report import (
    README_END,
    README_START,
    TABLE_METRICS,
    Leaderboard,
    episode_table,
    format_aggregate,
    suite_table,
    update_readme,
)
from agents.evaluate.results import EpisodeResult, EpisodeStatus, SuiteResult, summarize
from agents.evaluate.runner import run_batch
from agents.evaluate.scoring import evaluate, evaluate_all, run_episode

__all__ = [
    "EpisodeStatus",
    "EpisodeResult",
    "SuiteResult",
    "summarize",
    "Leaderboard",
    "OPTIMAL_INTERVALS",
    "OptimalReferences",
    "ReferenceCache",
    "DEFAULT_CACHE",
    "optimal_references",
    "eigenaxis_reference_time",
    "run_batch",
    "run_episode",
    "evaluate",
    "evaluate_all",
    "main",
    "DEFAULT_OUT",
    "README_START",
    "README_END",
    "TABLE_METRICS",
    "episode_table",
    "format_aggregate",
    "suite_table",
    "update_readme",
]
