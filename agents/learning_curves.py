"""Learning curves from the ``evaluations.csv`` of several training runs (mean +- band over seeds).

Usage::

    python -m agents.learning_curves runs/ppo-reorient-s0 runs/ppo-reorient-s1 runs/ppo-reorient-s2 \\
        --label PPO [--runs runs/sac-reorient-s0 --label SAC] --out agents/trained/learning_curves.png

Each group of run dirs (one ``--label`` per group, in order) is one curve: the runs' evaluations
are aligned on their common timesteps (linear interpolation onto the first run's grid, clipped to
the shortest run), then the mean and the min-max band over the runs are drawn, with each run as a
thin line over its whole length. Two panels: success rate and mean final pointing error [deg]
(log scale) vs environment steps. Also writes ``<out>.md``: each run's last evaluation as a
markdown table.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

__all__ = ["read_evaluations", "aggregate", "plot_learning_curves", "main"]


def read_evaluations(run_dir: str | Path) -> dict[str, np.ndarray]:
    """Columns of ``<run_dir>/evaluations.csv`` as float arrays (non-numeric columns skipped)."""
    path = Path(run_dir) / "evaluations.csv"
    if not path.exists():
        raise ValueError(f"run_dir {run_dir}: no evaluations.csv")
    rows = list(csv.DictReader(path.open()))
    if not rows:
        raise ValueError(f"{path}: no evaluation rows")
    out = {}
    for key in rows[0]:
        try:
            out[key] = np.array([float(r[key]) for r in rows])
        except ValueError:
            continue
    return out


def aggregate(runs: list[dict[str, np.ndarray]], key: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(timesteps, mean, lo, hi)`` of column ``key`` over runs, on the first run's grid."""
    t_end = min(r["timesteps"][-1] for r in runs)
    grid = runs[0]["timesteps"][runs[0]["timesteps"] <= t_end]
    vals = np.stack([np.interp(grid, r["timesteps"], r[key]) for r in runs])
    return grid, vals.mean(axis=0), vals.min(axis=0), vals.max(axis=0)


def plot_learning_curves(
    groups: dict[str, list[str | Path]],
    out: str | Path,
    budgets: dict[str, str] | None = None,
    vlines: dict[float, str] | None = None,
):
    """Two-panel PNG (success rate, final pointing error) with one curve per group: the mean over
    its runs (thick), the min-max band, and each run (thin). ``vlines``: step -> label (e.g. a
    curriculum switch)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for label, dirs in groups.items():
        runs = [read_evaluations(d) for d in dirs]
        name = f"{label} ({len(runs)} seed{'s' if len(runs) > 1 else ''})"
        if budgets and label in budgets:
            name += f", {budgets[label]}"
        for ax, key in zip(axes, ("success_rate", "mean_final_error_deg")):
            t, m, lo, hi = aggregate(runs, key)
            (line,) = ax.plot(t, m, label=name, linewidth=2)
            if len(runs) > 1:
                ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
                for r in runs:  # each seed, thin, over its whole length
                    ax.plot(r["timesteps"], r[key], color=line.get_color(), linewidth=0.6, alpha=0.6)
    for x, text in (vlines or {}).items():
        for ax in axes:
            ax.axvline(x, color="0.4", linestyle=":", linewidth=1)
        axes[0].annotate(text, (x, 0.02), rotation=90, fontsize=7, color="0.3", ha="right", va="bottom")
    axes[0].set_ylabel("success rate (deterministic eval)")
    axes[0].set_ylim(-0.02, 1.02)
    axes[1].set_ylabel("mean final pointing error [deg]")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("environment steps")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="lower right", fontsize=8)
    fig.suptitle("ScAttitude/Reorient-v0: mean and min-max band over seeds")
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.learning_curves", description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="*", type=Path, help="run dirs of the first group")
    p.add_argument("--label", action="append", default=[], help="label of each group, in order")
    p.add_argument(
        "--runs", dest="more", action="append", nargs="+", type=Path, default=[], help="run dirs of a further group"
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("learning_curves.png"),
        help="figure (.png, .pdf or .svg; default learning_curves.png); <out>.md gets each run's last evaluation",
    )
    p.add_argument(
        "--vline",
        action="append",
        default=[],
        metavar="STEPS:LABEL",
        help="vertical marker, e.g. 5e5:'reward_torque 0.05 -> 0.25'",
    )
    args = p.parse_args(argv)
    groups_dirs = ([args.runs] if args.runs else []) + args.more
    if not groups_dirs:
        p.error("give at least one run dir")
    if len(args.label) > len(groups_dirs):
        p.error(f"--label given {len(args.label)} times for {len(groups_dirs)} group(s) of runs")
    need = ("timesteps", "success_rate", "mean_final_error_deg", "mean_settle_ratio", "mean_fuel", "wall_time_s")
    for d in (d for g in groups_dirs for d in g):
        try:
            cols = read_evaluations(d)
        except (ValueError, OSError, UnicodeDecodeError, csv.Error) as exc:
            p.error(f"runs: {exc}")
        missing = [c for c in need if c not in cols]
        if missing:
            p.error(f"runs: {Path(d) / 'evaluations.csv'} lacks the numeric column(s) {missing}")
    if args.out.suffix.lower() not in (".png", ".pdf", ".svg"):
        p.error(f"--out must be a .png, .pdf or .svg file, got {str(args.out)!r}")
    try:
        from sc_attitude_env.core import validation as V

        V.writable_dir(args.out.parent, "--out")
    except ValueError as exc:
        p.error(str(exc))
    labels = args.label + [f"group {i}" for i in range(len(args.label), len(groups_dirs))]
    vlines = {}
    for v in args.vline:
        x, _, text = v.partition(":")
        try:
            vlines[float(x)] = text
        except ValueError:
            p.error(f"--vline must be STEPS:LABEL, got {v!r}")
        if not np.isfinite(float(x)) or float(x) < 0:
            p.error(f"--vline STEPS must be a finite number >= 0, got {v!r}")
    try:
        out = plot_learning_curves(dict(zip(labels, groups_dirs)), args.out, vlines=vlines)
    except ValueError as exc:
        p.error(str(exc))
    summary = out.with_suffix(".md")
    summary.write_text(runs_table(dict(zip(labels, groups_dirs))) + "\n")
    print(f"wrote {out} and {summary}")
    return 0


def runs_table(groups: dict[str, list[str | Path]]) -> str:
    """Markdown table: each run's last evaluation (steps, success, final error, settle ratio, fuel, wall time)."""
    lines = [
        "| curve | run | env steps | success | final error [deg] | settle / eigenaxis | fuel [N m s] | wall [s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, dirs in groups.items():
        for d in dirs:
            r = read_evaluations(d)
            lines.append(
                f"| {label} | `{Path(d).name}` | {int(r['timesteps'][-1]):,} | {r['success_rate'][-1]:.0%} | "
                f"{r['mean_final_error_deg'][-1]:.3f} | {r['mean_settle_ratio'][-1]:.3f} | "
                f"{r['mean_fuel'][-1]:.2f} | {r['wall_time_s'][-1]:.0f} |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
