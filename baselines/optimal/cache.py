"""Disk cache of solutions: each solve is done once per set of inputs.

Solutions are stored as ``.npz`` files (arrays plus a JSON ``meta`` entry, no pickle) in
``$SC_ATTITUDE_CACHE/optimal`` (default ``$XDG_CACHE_HOME/sc_attitude_env/optimal`` or
``~/.cache/sc_attitude_env/optimal``), named by a hash of every input of the solve, so that an
evaluation run twice solves each scenario once. Files are written atomically (concurrent
workers never read half a file); an unreadable file counts as a miss.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from baselines.optimal.problem import OptimalSlew, SlewKind

# Bump when the transcription or the solver settings change: old cache entries are then ignored.
_CACHE_VERSION = 1
_ARRAYS = ("times", "torques", "states", "inertia", "max_torque", "q0", "qf", "w0", "wf")
"""The array fields of :class:`OptimalSlew` stored in a cache file."""


def cache_dir() -> Path:
    """Directory of cached solutions: ``$SC_ATTITUDE_CACHE/optimal``, else the user cache dir."""
    root = os.environ.get("SC_ATTITUDE_CACHE")
    if root:
        return Path(root).expanduser() / "optimal"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "sc_attitude_env" / "optimal"


def _cache_path(cache: bool | str | os.PathLike | None, key: dict) -> Path | None:
    if cache is None or cache is False:
        return None
    root = cache_dir() if cache is True else Path(cache)
    blob = json.dumps({"version": _CACHE_VERSION, **key}, sort_keys=True)
    return root / f"{key['kind']}-{hashlib.sha256(blob.encode()).hexdigest()[:32]}.npz"


def _key_floats(a: ArrayLike) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=np.float64).ravel()]


def _problem_key(kind: SlewKind, J, mmax, q0, qf, w0, wf, **settings) -> dict:
    """The cache key of a solve: the problem's data and the solver ``settings`` (JSON-able)."""
    data = {"inertia": J, "max_torque": mmax, "q0": q0, "qf": qf, "w0": w0, "wf": wf}
    return {"kind": kind.value, **{k: _key_floats(v) for k, v in data.items()}, **settings}


def _save(slew: OptimalSlew, path: Path) -> None:
    """Write ``slew`` to ``path`` atomically."""
    meta = {
        "kind": slew.kind.value,
        "time": slew.time,
        "n_substeps": slew.n_substeps,
        "eigenaxis_time": slew.eigenaxis_time,
        "reference_time": slew.reference_time,
        "solve_seconds": slew.solve_seconds,
        "iterations": slew.iterations,
        "status": slew.status,
        "meta": slew.meta,
    }
    arrays = {k: getattr(slew, k) for k in _ARRAYS}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
        os.replace(tmp, path)  # atomic: concurrent workers never read half a file
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _load(path: Path) -> OptimalSlew | None:
    """The solution stored at ``path`` (``from_cache=True``), or None if it cannot be read."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: np.array(z[k]) for k in _ARRAYS}
    except (OSError, ValueError, KeyError):
        return None
    return OptimalSlew(
        kind=SlewKind(meta["kind"]),
        time=meta["time"],
        n_substeps=meta["n_substeps"],
        eigenaxis_time=meta["eigenaxis_time"],
        reference_time=meta["reference_time"],
        solve_seconds=meta["solve_seconds"],
        iterations=meta["iterations"],
        status=meta["status"],
        from_cache=True,
        meta=meta["meta"],
        **arrays,
    )


def _lookup(path: Path | None) -> OptimalSlew | None:
    """The cached solution at ``path`` if there is a readable one (None: solve)."""
    if path is None or not path.exists():
        return None
    return _load(path)


def _store(slew: OptimalSlew, path: Path | None) -> OptimalSlew:
    """Write ``slew`` to ``path`` (if caching) and return it."""
    if path is not None:
        _save(slew, path)
    return slew
