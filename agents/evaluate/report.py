"""The leaderboard: markdown, CSV and JSON of every (suite, policy), plots, and the README section.

The markdown is the README's leaderboard section (``--readme``), generated, never typed: the
text between :data:`README_START` and :data:`README_END` is replaced by :func:`update_readme`.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.evaluate import robustness as R
from agents.evaluate.references import OptimalReferences
from agents.evaluate.results import SuiteResult
from agents.metrics import METRIC_KEYS, METRICS, PERCENT_METRICS, Aggregate
from agents.policies import PolicySpec
from agents.suites import Suite
from sc_attitude_env.plain import to_plain

__all__ = [
    "Leaderboard",
    "TABLE_METRICS",
    "PER_EPISODE_MAX",
    "README_START",
    "README_END",
    "format_aggregate",
    "suite_table",
    "episode_table",
    "update_readme",
]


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
        nominal = {n: s for n, s in self.suites.items() if not R.is_robustness(s)}
        robust = [s for s in self.suites.values() if R.is_robustness(s)]
        for sname, suite in nominal.items():
            parts += [suite_table(suite, self.results.get(sname, {}), self.policies, self.references.get(sname)), ""]
        if robust:
            parts += [
                "## Robustness",
                "",
                "Acquire and hold: success means entering the tolerance and staying in it for the whole hold "
                "window (30 s). Every policy is built from the **nominal** spacecraft and flies the perturbed "
                "one, on the same slews and env seeds (paired). Class success: over all episodes of the "
                "class (every severity); worst class and mean over classes per policy. `Settle/opt`: settle "
                "time over the minimum time of the *true* (perturbed) plant, successes only. Hold metrics "
                "over the successes' hold windows. Heatmap: `robustness.png`.",
                "",
                R.headline_table(robust, self.results, self.policies),
                "",
            ]
            for suite in robust:
                parts += [R.robustness_table(suite, self.results.get(suite.name, {}), self.policies), ""]
        parts += [self.compute_line(), ""]
        return "\n".join(parts)

    def compute_per_step(self) -> dict[str, float]:
        """Mean wall time of each policy per control step [ms] over every suite it ran."""
        out = {}
        for spec in self.policies:
            eps = [ep for res in self.results.values() for ep in (res[spec.name].episodes if spec.name in res else [])]
            steps = sum(ep.steps for ep in eps)
            if steps:
                out[spec.name] = 1e3 * sum(ep.compute_s for ep in eps) / steps
        return out

    def compute_line(self) -> str:
        """One sentence: the policies' compute time per control step (this run, this machine)."""
        cps = self.compute_per_step()
        load = self.meta.get("load_average")
        cells = ", ".join(f"{k} {v:.2g}" for k, v in cps.items())
        where = f" (this run; load average {load})" if load else " (this run)"
        return f"Policy compute time per control step [ms]{where}: {cells}."

    def rows(self) -> list[dict[str, Any]]:
        """One flat row per (suite, policy) for the CSV (``severity`` ``all``), and on robustness
        suites one more per (suite, severity, policy)."""
        rows = []
        for sname, suite in self.suites.items():
            for spec in self.policies:
                r = self.results.get(sname, {}).get(spec.name)
                groups: list[tuple[str, dict[str, Aggregate]]] = [("all", r.aggregates if r and r.applicable else {})]
                if r is not None and r.applicable and R.is_robustness(suite):
                    groups += list(R.severity_aggregates(suite, r).items())
                for severity, agg in groups:
                    row: dict[str, Any] = {
                        "suite": sname,
                        "suite_version": suite.version,
                        "suite_fingerprint": suite.fingerprint(),
                        "policy": spec.name,
                        "severity": severity,
                        "applicable": bool(r and r.applicable),
                        "episodes": (len(r.episodes) if severity == "all" else agg["success"].total) if r else 0,
                        "errors": len(r.errors) if r else 0,
                    }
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
        robust = [s for s in self.suites.values() if R.is_robustness(s)]
        if robust:
            out["robustness"] = {
                "headline": {h.policy: h.to_dict() for h in R.headline(robust, self.results, self.policies)},
                "severities": {
                    s.name: {
                        p: {sev: {k: a.to_dict() for k, a in agg.items()} for sev, agg in per.items()}
                        for p, per in (
                            (p, R.severity_aggregates(s, r)) for p, r in self.results.get(s.name, {}).items()
                        )
                    }
                    for s in robust
                },
            }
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
        paths[2].write_text(json.dumps(to_plain(self.to_dict(), finite=True), indent=1) + "\n")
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
            robust = [s for s in self.suites.values() if R.is_robustness(s)]
            if robust:
                paths.append(
                    P.plot_robustness(robust, self.results, [p.name for p in self.policies], out / "robustness.png")
                )
        return [p for p in paths if p is not None]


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
