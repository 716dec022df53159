"""Leaderboard figures (matplotlib, Agg backend): showcase time histories and metric comparison.

* :func:`plot_showcase`: one column per policy on the suite's showcase scenario; rows: error angle
  [deg] (log scale, tolerance dashed), body rates ``w_rel`` [deg/s] per axis, torques ``M_i``
  [N m] per axis.
* :func:`plot_metrics`: one panel per metric, a bar per policy with its 95% interval.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from agents.metrics import METRICS, PERCENT_METRICS  # noqa: E402
from agents.suites import Suite  # noqa: E402

__all__ = ["plot_showcase", "plot_metrics"]

AXES = ("x", "y", "z")
PLOT_METRICS = (
    "success",
    "settle_time",
    "settle_ratio",
    "settle_ratio_opt",
    "final_error",
    "unwinding_index",
    "fuel",
    "saturation",
    "episode_return",
)


def plot_showcase(suite: Suite, results: Mapping[str, Any], path: str | Path, scenario: Any = None) -> Path | None:
    """Time histories of every policy that ran ``scenario`` (default: the suite's first showcase
    scenario); None if none ran it."""
    sc = suite.showcase_scenarios()[0] if scenario is None else scenario
    runs = [(name, r.episode(sc.name)) for name, r in results.items()]
    runs = [(name, ep) for name, ep in runs if ep is not None and ep.history is not None and ep.history.steps > 0]
    if not runs:
        return None
    tol = math.degrees(float(sc.config.get("success_angle", math.radians(1.0))))
    ncol = len(runs)
    fig, axes = plt.subplots(3, ncol, figsize=(max(5.0, 3.6 * ncol + 0.8), 7.5), sharex="col", squeeze=False)
    for j, (name, ep) in enumerate(runs):
        h = ep.history
        ax = axes[0, j]
        ax.semilogy(h.time, np.maximum(np.degrees(h.error_angle), 1e-6), color="k", lw=1.2)
        ax.axhline(tol, color="tab:red", ls="--", lw=0.8)
        ax.set_title(f"{name}: {ep.status.value}" + (f"\n{ep.reason[:60]}" if ep.reason else ""), fontsize=9)
        ax.set_ylim(bottom=max(1e-4, min(1e-2, float(np.degrees(h.error_angle).min()) / 2)))
        ax = axes[1, j]
        for i in range(3):
            ax.plot(h.time, np.degrees(h.rate_rel[:, i]), lw=1.0, label=f"$\\omega_{AXES[i]}$")
        ax = axes[2, j]
        tt = h.time[:-1] if h.torque.shape[0] == h.time.shape[0] - 1 else h.time[: h.torque.shape[0]]
        for i in range(3):
            ax.step(tt, h.torque[:, i], where="post", lw=1.0, label=f"$M_{AXES[i]}$")
        ax.set_xlabel("time [s]")
        for a in axes[:, j]:
            a.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("error angle [deg]")
    axes[1, 0].set_ylabel("$\\omega_{rel}$ [deg/s]")
    axes[2, 0].set_ylabel("torque [N m]")
    axes[1, -1].legend(loc="upper right", fontsize=8)
    axes[2, -1].legend(loc="upper right", fontsize=8)
    fig.suptitle(
        f"{suite.label}, scenario {sc.name} (initial error {math.degrees(sc.initial_error_angle()):.1f} deg)",
        fontsize=11,
    )
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_metrics(suite: Suite, results: Mapping[str, Any], path: str | Path) -> Path | None:
    """Bar chart per metric (mean and 95% interval) of every applicable policy on ``suite``."""
    runs = [(name, r.aggregates) for name, r in results.items() if r.applicable]
    if not runs:
        return None
    keys = [k for k in PLOT_METRICS if any(agg[k].mean is not None for _, agg in runs)]
    info = {m.key: m for m in METRICS}
    ncol = min(4, len(keys))
    nrow = math.ceil(len(keys) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.3 * ncol, 2.9 * nrow), squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    names = [n for n, _ in runs]
    for ax, key in zip(axes.ravel(), keys):
        scale = 100.0 if key in PERCENT_METRICS else 1.0
        means, errs = [], [[], []]
        for _, agg in runs:
            a = agg[key]
            m = np.nan if a.mean is None else a.mean * scale
            means.append(m)
            errs[0].append(0.0 if a.lo is None else max(0.0, m - a.lo * scale))
            errs[1].append(0.0 if a.hi is None else max(0.0, a.hi * scale - m))
        x = np.arange(len(runs))
        ax.bar(x, np.nan_to_num(means), yerr=errs, color=[colors[i % len(colors)] for i in x], capsize=3)
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        m = info[key]
        ax.set_title(f"{m.label} [{m.unit}]" + ("  (lower is better)" if m.better.value == "lower" else ""), fontsize=9)
        if key == "final_error" and np.nanmin(np.nan_to_num(means, nan=1.0)) > 0:
            ax.set_yscale("log")
        ax.grid(True, axis="y", alpha=0.3)
    for ax in axes.ravel()[len(keys) :]:
        ax.set_visible(False)
    fig.suptitle(f"{suite.label}: {len(suite)} episodes, means with 95% intervals", fontsize=11)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_robustness(suites: Any, results: Mapping[str, Any], policies: list[str], path: str | Path) -> Path | None:
    """Heatmap of the robustness suites: one row per policy, one column per (class, severity);
    colour and first line: success rate [%]; second line: mean ``Settle/opt`` (true plant; or
    ``Settle/eig`` without the optimum) over the successes, or the mean settle time [s] on the
    classes whose true plant has no known optimum (lag, delay, wheels, fault, robust)."""
    from agents.evaluate.robustness import has_reference, severity_aggregates, underactuated_severities

    cols = [(s, sev) for s in suites for sev in s.severities()]
    if not cols or not policies:
        return None
    succ = np.full((len(policies), len(cols)), np.nan)
    text = [["n/a"] * len(cols) for _ in policies]
    for j, (s, sev) in enumerate(cols):
        for i, name in enumerate(policies):
            r = results.get(s.name, {}).get(name)
            if r is None or not r.applicable:
                continue
            agg = severity_aggregates(s, r)[sev]
            if agg["success"].total == 0:  # scored on a subset that misses this severity
                continue
            succ[i, j] = 100.0 * agg["success"].mean
            ratio = agg["settle_ratio_opt"] if agg["settle_ratio_opt"].mean is not None else agg["settle_ratio"]
            if has_reference(s) and ratio.mean is not None:
                settle = f"\n{ratio.mean:.2f}"
            elif agg["settle_time"].mean is not None:
                settle = f"\n{agg['settle_time'].mean:.0f} s"
            else:
                settle = ""
            text[i][j] = f"{succ[i, j]:.0f}{settle}"
    fig, ax = plt.subplots(figsize=(2.0 + 0.75 * len(cols), 2.6 + 0.5 * len(policies)))
    im = ax.imshow(np.ma.masked_invalid(succ), cmap="RdYlGn", vmin=0.0, vmax=100.0, aspect="auto")
    for i in range(len(policies)):
        for j in range(len(cols)):
            ax.text(j, i, text[i][j], ha="center", va="center", fontsize=7)
    under = {(s.name, sev) for s in suites for sev in underactuated_severities(s)}
    ticks = [
        f"{s.name}\n{sev}" + ("\n(underactuated)" if (s.name, sev) in under and "underactuated" not in sev else "")
        for s, sev in cols
    ]
    ax.set_xticks(range(len(cols)), ticks, fontsize=7, rotation=60, ha="right")
    ax.set_yticks(range(len(policies)), policies, fontsize=8)
    fig.colorbar(im, ax=ax, label="success [%]", fraction=0.03)
    ax.set_title(
        "Robustness: success [%] (colour, first line) and settle time over the true-plant optimum,\n"
        "or in seconds where none is known (second line, successes)",
        fontsize=9,
    )
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
