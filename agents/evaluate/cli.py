"""The command line: ``python -m agents.evaluate`` (see :mod:`agents.evaluate` for the flags).

Every argument is checked before any work (:mod:`agents.evaluate.validation`): a bad value exits
with status 2 and a message naming the flag.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from agents.evaluate.report import README_END, README_START, update_readme
from agents.evaluate.scoring import evaluate_all
from agents.evaluate.validation import ArgumentError, validate_args
from agents.policies import BASELINES, ON_REQUEST, available_names, casadi_missing
from agents.suites import DEFAULT_SUITES, SUITES, get_suite

__all__ = ["DEFAULT_OUT", "main"]

DEFAULT_OUT = Path("results")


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
        help=f"suites to run (default: {' '.join(DEFAULT_SUITES)}; known: {', '.join(SUITES)}; all: every one)",
    )
    slow = " ".join(sorted(ON_REQUEST))
    p.add_argument(
        "--policy",
        nargs="+",
        metavar="NAME_OR_ZIP",
        help=f"policies: baseline names ({' '.join(BASELINES)}), shipped agents (agents/trained/<name>), "
        f"paths to SB3 model zips or RLlib checkpoint folders, or all (every baseline, the slow {slow} "
        f"included, and every shipped agent) (default: every baseline but {slow}, and every shipped agent)",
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


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        validate_args(args)
    except ArgumentError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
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
