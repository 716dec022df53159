"""Input validation of the command line, all before any work: each error names the flag and the
accepted values (exit status 2), so that a bad ``--out`` or ``--readme`` never costs a scoring run."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from agents.evaluate.report import README_END, README_START
from agents.suites import SUITE_REGISTRY
from sc_attitude_env.core.validation import writable_dir

__all__ = ["ArgumentError", "validate_args", "check_writable_dir", "check_readme", "check_suites"]


class ArgumentError(ValueError):
    """A command-line argument is out of range; the message names the flag."""


def check_suites(names: list[str] | None, flag: str = "--suite") -> list[str] | None:
    """Known suite names (``all``: every registered suite); ArgumentError listing them otherwise."""
    if names is None:
        return None
    if "all" in names:
        return list(SUITE_REGISTRY)
    for s in names:
        if s not in SUITE_REGISTRY:
            raise ArgumentError(f"{flag}: unknown suite {s!r}; known suites: {', '.join(SUITE_REGISTRY)} (or all)")
    return list(dict.fromkeys(names))


def check_writable_dir(path: Path, flag: str = "--out") -> None:
    """``path`` is a folder that exists and can be written, or can be created; ArgumentError otherwise.

    Nothing is left behind (:func:`sc_attitude_env.core.validation.writable_dir` probes it).
    """
    try:
        writable_dir(path, flag)
    except ValueError as exc:
        raise ArgumentError(str(exc)) from None


def check_readme(path: Path, flag: str = "--readme") -> None:
    """``path`` is a writable markdown file with the leaderboard markers, in order."""
    p = Path(path)
    if not p.is_file():
        raise ArgumentError(f"{flag}: no file {str(p)!r}")
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ArgumentError(f"{flag}: cannot read {str(p)!r}: {exc}") from None
    start, end = text.find(README_START), text.find(README_END)
    if start < 0 or end < start:
        raise ArgumentError(f"{flag}: {str(p)!r} has no '{README_START}' ... '{README_END}' section to replace")
    if not os.access(p, os.W_OK):
        raise ArgumentError(f"{flag}: {str(p)!r} is not writable")


def _check_int(value: int | None, flag: str, minimum: int) -> None:
    if value is not None and value < minimum:
        raise ArgumentError(f"{flag} must be an integer >= {minimum}, got {value}")


def validate_args(args: argparse.Namespace) -> argparse.Namespace:
    """Check every argument (ranges, names, files, folders) before anything runs; return ``args``
    with ``suite`` resolved (``all`` expanded). Raises :class:`ArgumentError`."""
    args.suite = check_suites(args.suite)
    _check_int(args.episodes, "--episodes", 1)
    _check_int(args.seed, "--seed", 0)
    if getattr(args, "algo", None) is not None:
        from agents.policies import SB3_ALGOS

        if args.algo.lower() not in SB3_ALGOS:
            raise ArgumentError(f"--algo must be one of {', '.join(SB3_ALGOS)}, got {args.algo!r}")
    if not (args.list or args.describe):
        check_writable_dir(args.out)
        if args.readme is not None:
            check_readme(args.readme)
    return args
