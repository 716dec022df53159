"""``python -m baselines.optimal``: the minimum-time slew against the eigenaxis slew for one rotation.

Solves the rest-to-rest minimum-time problem for each number of shooting intervals given, and
prints the time, its ratio to the eigenaxis minimum time, the solve time and the re-integration
check (at the transcription's RK4 step and 8x finer). The default case is Bilimoria & Wie's
(1993): a symmetric body (``J = I``), unit bounds, 180 deg about a principal axis.

Every flag is checked before any work: a bad value exits with status 2 and a message naming the
flag and its accepted range. Without CasADi the command prints the install hint and exits 1.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

import numpy as np

from baselines.optimal.problem import INSTALL_HINT, is_available
from baselines.optimal.solver import optimal_min_time
from sc_attitude_env.core.quaternion import IDENTITY
from sc_attitude_env.core.validation import validate_inertia

__all__ = ["main", "parser"]

MAX_INTERVALS = 1000
"""Largest ``--intervals`` accepted (N = 240 takes a few seconds; the NLP grows linearly in N)."""
MAX_SUBSTEPS = 100
"""Largest ``--substeps`` accepted."""


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m baselines.optimal",
        description="Minimum-time slew vs eigenaxis slew (symmetric body, 180 deg about a principal axis by default).",
    )
    vectors = (  # flag, default, metavar, help
        (
            "--inertia",
            (1.0, 1.0, 1.0),
            ("J1", "J2", "J3"),
            "principal moments [kg m^2]: finite, > 0, triangle inequalities",
        ),
        ("--max-torque", (1.0, 1.0, 1.0), ("M1", "M2", "M3"), "per-axis torque bounds [N m]: finite, > 0"),
        ("--axis", (0.0, 0.0, 1.0), ("X", "Y", "Z"), "rotation axis in body axes: finite, not zero; normalised"),
    )
    for flag, default, metavar, text in vectors:
        shown = " ".join(f"{v:g}" for v in default)
        p.add_argument(flag, type=float, nargs=3, default=default, metavar=metavar, help=f"{text} (default {shown})")
    p.add_argument(
        "--angle",
        type=float,
        default=180.0,
        help="rotation angle [deg] in (0, 180] (larger angles reach the attitude of a shorter rotation; default 180)",
    )
    p.add_argument(
        "--intervals",
        type=int,
        nargs="+",
        default=[40, 60, 80],
        help=f"shooting intervals, each an integer in [2, {MAX_INTERVALS}] (default 40 60 80)",
    )
    p.add_argument(
        "--substeps",
        type=int,
        default=2,
        help=f"RK4 steps per interval, an integer in [1, {MAX_SUBSTEPS}] (default 2)",
    )
    return p


def _check_args(p: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exit 2 (``parser.error``) naming the first bad flag; nothing has been computed yet."""
    try:
        validate_inertia(args.inertia, "--inertia")
    except ValueError as exc:
        p.error(f"argument --inertia: {exc}")
    torque = np.asarray(args.max_torque)
    if not (np.all(np.isfinite(torque)) and np.all(torque > 0.0)):
        p.error(f"argument --max-torque: each bound must be a finite number > 0 [N m], got {list(args.max_torque)}")
    axis = np.asarray(args.axis)
    if not np.all(np.isfinite(axis)) or not np.linalg.norm(axis) > 0.0:
        p.error(f"argument --axis: must be 3 finite numbers, not all zero, got {list(args.axis)}")
    if not (math.isfinite(args.angle) and 0.0 < args.angle <= 180.0):
        p.error(f"argument --angle: must be in (0, 180] deg, got {args.angle:g}")
    bad = [n for n in args.intervals if not 2 <= n <= MAX_INTERVALS]
    if bad:
        p.error(f"argument --intervals: each must be an integer in [2, {MAX_INTERVALS}], got {bad[0]}")
    if not 1 <= args.substeps <= MAX_SUBSTEPS:
        p.error(f"argument --substeps: must be an integer in [1, {MAX_SUBSTEPS}], got {args.substeps}")


def main(argv: Sequence[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    _check_args(p, args)
    if not is_available():
        print(INSTALL_HINT)
        return 1
    axis = np.asarray(args.axis) / np.linalg.norm(args.axis)
    half = math.radians(args.angle) / 2.0
    qf = np.concatenate([[math.cos(half)], math.sin(half) * axis])
    for n in args.intervals:
        r = optimal_min_time(
            args.inertia, args.max_torque, IDENTITY, qf, n_intervals=n, n_substeps=args.substeps, cache=False
        )
        chk = r.verify()
        fine = r.verify(8 * args.substeps)
        print(
            f"N={n:4d}  T={r.time:.6f} s  eigenaxis={r.eigenaxis_time:.6f} s  ratio={r.ratio:.5f}  "
            f"solve={r.solve_seconds:.3f} s ({r.iterations} it)  verify: {chk.final_error_deg:.2e} deg, "
            f"{chk.final_rate_error:.2e} rad/s; 8x finer RK4: {fine.final_error_deg:.2e} deg, "
            f"{fine.final_rate_error:.2e} rad/s"
        )
    return 0
