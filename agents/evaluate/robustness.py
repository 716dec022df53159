"""Robustness scoring: per-severity aggregates, the headline per policy, and their tables.

A robustness suite (``suite.group == "robustness"``) is one perturbation class (``inertia``,
``authority``, ...) at graded severities; every policy is built from the nominal model and flies
the perturbed plant, on the same scenarios and env seeds (paired). Per policy:

* **class success**: the success rate over all episodes of the class (every severity);
* **worst-class success**: the lowest class success, and **mean success** over the classes;
* per severity: success rate, mean ``Settle/opt`` against the optimum of the *true* plant (or
  ``Settle/eig`` where CasADi is missing), and the hold metrics (pointing error RMS and peak,
  rate jitter) over the successes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from agents.evaluate.results import SuiteResult
from agents.metrics import Aggregate, aggregate
from agents.policies import PolicySpec
from agents.suites import Suite

__all__ = [
    "HOLD_KEYS",
    "Headline",
    "severity_aggregates",
    "headline",
    "headline_table",
    "robustness_table",
    "is_robustness",
]

HOLD_KEYS = ("hold_error_rms", "hold_error_peak", "rate_jitter")


def is_robustness(suite: Suite) -> bool:
    return suite.group == "robustness"


def severity_aggregates(suite: Suite, result: SuiteResult) -> dict[str, dict[str, Aggregate]]:
    """Aggregates of ``result``'s episodes per severity label of ``suite`` (in increasing order)."""
    label = {sc.name: sc.meta.get("severity") for sc in suite}
    out = {}
    for sev in suite.severities():
        out[sev] = aggregate([ep.metrics for ep in result.episodes if label.get(ep.scenario) == sev])
    return out


@dataclass(frozen=True)
class Headline:
    """One policy's robustness summary: ``classes[name]`` success rate over the class's episodes
    (None: not applicable), ``worst_class`` and its success, ``mean_success`` over the classes
    that apply, ``settle_ratio`` mean settle time over the true-plant optimum (successes; the
    eigenaxis time where the optimum is unavailable), and which reference it is."""

    policy: str
    classes: dict[str, float | None]
    worst_class: str | None
    worst_success: float | None
    mean_success: float | None
    settle_ratio: float | None
    settle_reference: str

    def to_dict(self) -> dict[str, Any]:
        return dict(vars(self))


def _ratio_key(results: Mapping[str, Mapping[str, SuiteResult]], suites: Sequence[Suite]) -> str:
    for s in suites:
        for r in results.get(s.name, {}).values():
            if any(ep.metrics.get("settle_ratio_opt") is not None for ep in r.episodes):
                return "settle_ratio_opt"
    return "settle_ratio"


def headline(
    suites: Sequence[Suite], results: Mapping[str, Mapping[str, SuiteResult]], policies: Sequence[PolicySpec]
) -> list[Headline]:
    """The headline of every policy over the robustness ``suites``."""
    suites = [s for s in suites if is_robustness(s)]
    key = _ratio_key(results, suites)
    out = []
    for spec in policies:
        classes: dict[str, float | None] = {}
        ratios = []
        for s in suites:
            r = results.get(s.name, {}).get(spec.name)
            if r is None or not r.applicable:
                classes[s.name] = None
                continue
            classes[s.name] = r.aggregates["success"].mean
            ratios += [ep.metrics[key] for ep in r.episodes if ep.metrics.get(key) is not None]
        valid = {c: v for c, v in classes.items() if v is not None}
        worst = min(valid, key=lambda c: valid[c]) if valid else None
        out.append(
            Headline(
                spec.name,
                classes,
                worst,
                valid[worst] if worst else None,
                sum(valid.values()) / len(valid) if valid else None,
                sum(ratios) / len(ratios) if ratios else None,
                "optimal" if key == "settle_ratio_opt" else "eigenaxis",
            )
        )
    return out


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100.0 * v:.0f}"


def headline_table(
    suites: Sequence[Suite], results: Mapping[str, Mapping[str, SuiteResult]], policies: Sequence[PolicySpec]
) -> str:
    """Markdown: the headline per policy, sorted by worst-class then mean success; ``Classes``:
    how many of the classes the policy was scored on (a policy that is n/a on a class has no
    worst case there)."""
    suites = [s for s in suites if is_robustness(s)]
    rows = headline(suites, results, policies)
    ref = rows[0].settle_reference if rows else "optimal"
    ratio = "Settle/opt" if ref == "optimal" else "Settle/eig"
    head = ["Policy", "Worst class", "Worst-class success [%]", "Mean success [%]", "Classes"]
    head += [f"{s.name} [%]" for s in suites] + [f"{ratio} (true plant) [-]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    order = sorted(rows, key=lambda h: (-(h.worst_success or -1.0), -(h.mean_success or -1.0)))
    for h in order:
        scored = sum(v is not None for v in h.classes.values())
        cells = [h.policy, h.worst_class or "–", _pct(h.worst_success), _pct(h.mean_success)]
        cells.append(f"{scored}/{len(h.classes)}")
        cells += [_pct(h.classes.get(s.name)) for s in suites]
        cells.append("–" if h.settle_ratio is None else f"{h.settle_ratio:.2f}")
        lines.append("| " + " | ".join(cells) + " |")
    with_ref = [s.name for s in suites if has_reference(s)]
    lines += [
        "",
        f"`{ratio}` averages the successes of the classes whose true plant has a known minimum time "
        f"(a rigid body with torque bounds: {', '.join(with_ref) or 'none run'}); the other classes report "
        "the settle time in seconds.",
    ]
    under = [f"{s.name} {sev}" for s in suites for sev in underactuated_severities(s)]
    if under:
        lines.append(
            f"Underactuated severity (scored, counted in its class): {', '.join(under)}; no policy here "
            "is designed for an underactuated body."
        )
    return "\n".join(lines)


def has_reference(suite: Suite) -> bool:
    """True if the suite's settle times are compared with the true plant's minimum time."""
    return any(sc.eigenaxis_reference for sc in suite)


def underactuated_severities(suite: Suite) -> list[str]:
    """Severity labels of ``suite`` whose plant is underactuated (``meta["underactuated"]``)."""
    marked = {sc.meta["severity"] for sc in suite if sc.meta.get("underactuated")}
    return [s for s in suite.severities() if s in marked]


def has_wheels(suite: Suite) -> bool:
    """True if the suite's envs have reaction wheels (then the wheel metrics are reported)."""
    return any(sc.config.get("wheels", "none") != "none" for sc in suite)


def has_faults(suite: Suite) -> bool:
    """True if the suite's envs can fail an actuator (then the recovery time is reported)."""
    return any(float(sc.config.get("fault_probability", 0.0)) > 0.0 for sc in suite)


def na_reason(spec: PolicySpec, result: SuiteResult | None, suite: Suite) -> str:
    """Why ``spec`` has no score on (part of) ``suite``, for the report."""
    names = set(result.not_applicable) if result is not None else {sc.name for sc in suite}
    for sc in suite:
        if sc.name in names:
            return spec.na_reason(sc) or "the policy declined the scenario"
    return ""


def _mean(a: Aggregate | None, fmt: str, scale: float = 1.0) -> str:
    return "–" if a is None or a.mean is None else f"{a.mean * scale:{fmt}}"


def robustness_table(suite: Suite, results: Mapping[str, SuiteResult], policies: Sequence[PolicySpec]) -> str:
    """Markdown section of one robustness suite: per severity ``success % (Settle/opt)`` (or the
    mean settle time [s] where the true plant has no known optimum), then the hold metrics, the
    wheel metrics (wheel suites), the recovery time (fault suites) and fuel over all episodes."""
    sevs = suite.severities()
    key = "settle_ratio_opt"
    if not any(ep.metrics.get(key) is not None for r in results.values() for ep in r.episodes):
        key = "settle_ratio"
    if not has_reference(suite):
        key = "settle_time"
    rname = {"settle_ratio_opt": "Settle/opt", "settle_ratio": "Settle/eig", "settle_time": "Settle [s]"}[key]
    fmt = ".0f" if key == "settle_time" else ".2f"
    head = ["Policy"] + [f"{s} [% ({rname})]" for s in sevs]
    head += ["Hold RMS [arcsec]", "Hold peak [arcsec]", "Jitter [deg/s]"]
    extra = []
    if has_wheels(suite):
        extra += [
            ("peak_momentum", "Peak h/h_max [-]", ".2f", 1.0),
            ("momentum_saturation", "h saturated [%]", ".0f", 100.0),
        ]
    if has_faults(suite):
        extra += [("recovery_time", "Recovery [s]", ".1f", 1.0)]
    head += [label for _, label, _, _ in extra] + ["Fuel Q [N m s]", "Errors"]
    size = f": {len(suite)} episodes" if suite.canonical else ""
    lines = [
        f"### {suite.label}{size} (fingerprint `{suite.fingerprint()}`)",
        "",
        suite.description + ".",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    notes = []
    for spec in policies:
        r = results.get(spec.name)
        if r is None or not r.applicable:
            lines.append("| " + " | ".join([spec.name] + ["n/a"] * (len(head) - 2) + ["–"]) + " |")
            notes.append(f"- {spec.name}: n/a ({na_reason(spec, r, suite)}).")
            continue
        per = severity_aggregates(suite, r)
        cells = [spec.name]
        for s in sevs:
            a = per[s]
            cells.append("n/a" if a["success"].total == 0 else f"{_pct(a['success'].mean)} ({_mean(a[key], fmt)})")
        agg = r.aggregates
        cells += [
            _mean(agg["hold_error_rms"], ".0f"),
            _mean(agg["hold_error_peak"], ".0f"),
            _mean(agg["rate_jitter"], ".4f"),
        ]
        cells += [_mean(agg[k], f, scale) for k, _, f, scale in extra]
        cells += [_mean(agg["fuel"], ".1f"), str(len(r.errors))]
        lines.append("| " + " | ".join(cells) + " |")
        if r.not_applicable:
            notes.append(
                f"- {spec.name}: scored on {len(r.episodes)} of {len(suite)} episodes ({na_reason(spec, r, suite)})."
            )
        if r.errors:
            notes.append(
                f"- {spec.name}: {len(r.errors)} failed episode(s), e.g. {r.errors[0].scenario}: {r.errors[0].reason}"
            )
    under = underactuated_severities(suite)
    if under:
        notes.append(f"- Underactuated severity: {', '.join(under)} (scored and counted in the class).")
    if extra:
        notes.append(
            "- Wheel and recovery columns: means over every episode where defined (recovery: episodes "
            "whose fault struck and that ended inside the tolerance)."
        )
    if notes:
        lines += ["", *notes]
    return "\n".join(lines)
