"""Provenance of generated files: the exact command that wrote them and the git revision of the code.

Every generated artefact (training runs, ``agents/trained/RESULTS.md``, leaderboards) names the
command that reproduces it (:func:`command_line`) and the revision of the code
(:func:`git_revision`). A revision ending in ``-dirty`` means the tree had uncommitted changes,
so the revision alone does not identify the code: :func:`describe_revision` says so in the text,
and the generators warn on stderr.
"""

from __future__ import annotations

import shlex
import subprocess
from collections.abc import Sequence
from pathlib import Path

__all__ = ["REPO", "command_line", "describe_revision", "git_revision", "is_dirty"]

REPO = Path(__file__).resolve().parent.parent
"""The checkout (``agents/`` is used from it, never installed)."""

DIRTY_NOTE = "uncommitted changes: the revision does not identify the code that wrote this"


def git_revision(abbrev: int = 12) -> str:
    """``git describe --always --dirty`` of the checkout (``-dirty``: uncommitted changes), or ``"unknown"``."""
    try:
        out = subprocess.run(
            ["git", "-C", str(REPO), "describe", "--always", "--dirty", f"--abbrev={int(abbrev)}"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def is_dirty(revision: str) -> bool:
    """True if ``revision`` (from :func:`git_revision`) was taken from a tree with uncommitted changes."""
    return revision.endswith("-dirty")


def describe_revision(revision: str) -> str:
    """``git <revision>``, marked when the tree was dirty or the revision is unknown."""
    if is_dirty(revision):
        return f"git {revision} ({DIRTY_NOTE})"
    if revision == "unknown":
        return "git revision unknown (not a git checkout)"
    return f"git {revision}"


def command_line(module: str, argv: Sequence[str]) -> str:
    """The shell command ``python -m <module> <argv...>``, each argument quoted as the shell needs."""
    return " ".join([f"python -m {module}", *(shlex.quote(str(a)) for a in argv)])
