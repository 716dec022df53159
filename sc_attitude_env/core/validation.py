"""Validation of user input shared by the envs, the baselines and the command lines (pure NumPy).

The one home of the "finite positive number" style checks: every error is a ``ValueError`` whose
message names the argument and the accepted range. Numbers are taken only from real numbers:
strings (``"0.2"``), booleans (``True``) and complex numbers are rejected instead of being
coerced, in scalars as in arrays.
"""

from __future__ import annotations

import math
import numbers
import os
import sys
import tempfile
from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = [
    "UnknownOptionError",
    "check_options",
    "INVERTIBLE_MIN",
    "real_number",
    "finite",
    "positive",
    "divisor",
    "in_range",
    "integer",
    "float_array",
    "real_rows",
    "seed_value",
    "validate_inertia",
    "writable_dir",
    "plain_name",
]


class UnknownOptionError(TypeError, ValueError):
    """An unknown keyword option (config field, env argument).

    Both a ``TypeError``, as Python raises for an unexpected keyword argument (what wrappers such
    as TorchRL's ``GymEnv`` catch to probe optional arguments), and a ``ValueError``, as the docs
    promise for every bad argument. The message starts
    ``got an unexpected keyword argument 'foo'; valid options: ...``.
    """


def check_options(given: Iterable[str], valid: Iterable[str], hint: str = "") -> None:
    """Raise :class:`UnknownOptionError` if ``given`` holds a name that is not in ``valid``."""
    valid = tuple(valid)
    unknown = [k for k in given if k not in valid]
    if not unknown:
        return
    first, rest = unknown[0], sorted(set(unknown[1:]) - {unknown[0]})
    also = f" (and {', '.join(repr(k) for k in rest)})" if rest else ""
    raise UnknownOptionError(
        f"got an unexpected keyword argument {first!r}{also}; valid options: {', '.join(valid)}{hint}"
    )


INVERTIBLE_MIN = 1.0 / sys.float_info.max
"""The smallest positive float64 whose reciprocal is finite (about 5.56e-309): the lower bound of
quantities that the physics divides by (inertias, time steps, widths)."""


def _not_real(value: Any) -> bool:
    """True for a value that must not be read as a real number: bool, str, bytes, complex, None."""
    if isinstance(value, (bool, np.bool_, str, bytes, np.str_, np.bytes_)) or value is None:
        return True
    return isinstance(value, (complex, np.complexfloating))


def real_number(value: Any, name: str, what: str = "a finite number") -> float:
    """``float(value)`` for a real number (int, float, NumPy scalar or 0-d array), else ``ValueError``.

    Does not check finiteness: callers state the range (see :func:`positive`).
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if _not_real(value) or not isinstance(value, (numbers.Real, np.integer, np.floating)):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an int beyond float64 (10**400)
        raise ValueError(f"{name} must be {what}, got {value!r} (beyond float64)") from None


def finite(value: Any, name: str, unit: str = "") -> float:
    """A finite real number, or ``ValueError`` naming ``name``."""
    what = f"a finite number{' ' + unit if unit else ''}"
    v = real_number(value, name, what)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def positive(value: Any, name: str, *, allow_zero: bool = False, unit: str = "") -> float:
    """A finite real number ``> 0`` (``>= 0`` with ``allow_zero``), or ``ValueError`` naming ``name``."""
    rng = ">= 0" if allow_zero else "> 0"
    what = f"a finite number {rng}{' ' + unit if unit else ''}"
    v = real_number(value, name, what)
    if not (math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def divisor(value: Any, name: str, unit: str = "") -> float:
    """A finite number ``> 0`` whose reciprocal is finite too (``>= INVERTIBLE_MIN``, ~5.56e-309):
    for what the physics divides by. ``ValueError`` naming ``name`` otherwise."""
    what = f"a finite number > 0{' ' + unit if unit else ''} with a finite reciprocal (>= {INVERTIBLE_MIN:.3g})"
    v = real_number(value, name, what)
    if not (math.isfinite(v) and v >= INVERTIBLE_MIN):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def in_range(value: Any, name: str, lo: float, hi: float = math.inf, *, lo_open: bool = False, unit: str = "") -> float:
    """A finite real number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``), or ``ValueError``."""
    if math.isfinite(hi):
        rng = f"in {'(' if lo_open else '['}{lo:g}, {hi:g}]"
    else:
        rng = f"{'>' if lo_open else '>='} {lo:g}"
    what = f"a finite number {rng}{' ' + unit if unit else ''}"
    v = real_number(value, name, what)
    if not (math.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def integer(value: Any, name: str, lo: int = 1, hi: int | None = None) -> int:
    """An integer in ``[lo, hi]`` (integral floats such as ``2.0`` accepted), or ``ValueError``."""
    rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
    try:
        v = real_number(value, name, f"an integer {rng}")
    except ValueError:
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}") from None
    if not (math.isfinite(v) and v == int(v) and v >= lo and (hi is None or v <= hi)):
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    return int(v)


def _leaves_real(value: Any) -> bool:
    """No string, bool or complex anywhere in a (nested) list/tuple of scalars."""
    if isinstance(value, (list, tuple)):
        return all(_leaves_real(v) for v in value)
    return not _not_real(value)


def float_array(value: Any, name: str, what: str) -> np.ndarray:
    """``value`` as a float64 array, or a ``ValueError`` ``"{name} must be {what}, got ..."``.

    Only real numbers are accepted: arrays of strings, booleans, complex numbers or objects and
    lists holding any of them are rejected (``np.asarray(["1"], float)`` would parse the string,
    ``np.asarray([True], float)`` would read 1.0), as are ragged nestings.
    """
    try:
        if isinstance(value, np.ndarray):
            ok = value.dtype.kind in "iuf"
        else:
            ok = _leaves_real(value)
        if ok:
            return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        pass
    raise ValueError(f"{name} must be {what}, got {value!r}")


def real_rows(value: Any, shape: tuple[int, ...], name: str, shape_text: str | None = None) -> np.ndarray:
    """``value`` as an array of real numbers of exactly ``shape`` (not converted), or ``ValueError``.

    For actions: ragged sequences, strings, booleans and complex numbers raise an error naming
    ``name`` (the message shows the shape or dtype, never the whole value).
    """
    shape_text = shape_text or str(shape)
    if isinstance(value, np.ndarray):
        arr = value
    else:
        try:
            arr = np.asarray(value)
        except ValueError:  # ragged nesting (NumPy >= 1.24)
            raise ValueError(f"{name} must be an array of shape {shape_text}, got a ragged sequence") from None
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape_text}, got {arr.shape}")
    if arr.dtype.kind not in "iuf" or (arr is not value and not _leaves_real(value)):
        raise ValueError(f"{name} must be real numbers (int or float), got dtype {arr.dtype}")
    return arr


def seed_value(value: Any, name: str = "seed") -> int | None:
    """``None`` or a non-negative integer (Python or NumPy int; not a bool, float or string)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be None or an integer >= 0, got {value!r}")
    return int(value)


def validate_inertia(inertia: Any, name: str = "inertia") -> np.ndarray:
    """Return a (3, 3) float64 inertia matrix [kg m^2] or raise ``ValueError`` naming ``name``.

    Accepts 3 principal moments or a full 3x3 matrix. Requires finite entries, symmetry (relative
    1e-9), positive definiteness, physical realisability: the principal moments satisfy the
    triangle inequalities ``J1 + J2 >= J3`` (and permutations), to a relative 1e-9, and a finite
    inverse (the dynamics use ``J^-1``). The checks run on the matrix scaled by a power of two, so
    entries near the float64 limits neither overflow nor warn.
    """
    arr = float_array(inertia, name, "3 principal moments or a 3x3 matrix [kg m^2]")
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be 3 principal moments or a 3x3 matrix [kg m^2], got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    scale = float(np.max(np.abs(arr)))
    if scale == 0.0:
        raise ValueError(f"{name} must be symmetric and non-zero, got {arr.tolist()}")
    unit = math.ldexp(1.0, math.frexp(scale)[1] - 1)  # a power of two <= scale: scaling by it is exact
    scaled = arr / unit
    if not np.allclose(scaled, scaled.T, rtol=0.0, atol=1e-9 * scale / unit):
        raise ValueError(f"{name} must be symmetric and non-zero, got {arr.tolist()}")
    if not np.array_equal(arr, arr.T):  # an exactly symmetric matrix is kept as it is (same numbers)
        arr = 0.5 * (arr + arr.T)
        scaled = arr / unit
    m = np.linalg.eigvalsh(scaled)
    moments = (m * unit).tolist()
    if m[0] <= 0.0:
        raise ValueError(f"{name} must be positive definite (principal moments > 0), got moments {moments}")
    if m[0] + m[1] < m[2] * (1.0 - 1e-9):
        raise ValueError(
            f"{name} is not physical: principal moments {moments} violate the triangle inequality J1 + J2 >= J3"
        )
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        inverse_ok = bool(np.all(np.isfinite(np.linalg.inv(arr))))
    if not inverse_ok:
        raise ValueError(
            f"{name} must have a finite inverse (principal moments >= {INVERTIBLE_MIN:g} kg m^2), got moments {moments}"
        )
    return arr


def writable_dir(path: Any, name: str = "--out") -> None:
    """``path`` is a writable folder, or one that can be created; ``ValueError`` naming ``name``.

    Nothing is left behind: a probe file is created and removed in the nearest existing folder,
    and a missing folder is not created.
    """
    p = os.fspath(path)
    if os.path.exists(p) and not os.path.isdir(p):
        raise ValueError(f"{name}: {p!r} exists and is not a folder")
    probe = os.path.abspath(p)
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise ValueError(f"{name}: cannot create {p!r}: {probe!r} is not a folder")
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=".write-test-")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise ValueError(f"{name}: {p!r} is not writable ({exc.strerror or exc})") from None


def plain_name(value: Any, name: str) -> str:
    """A file or folder name without a path: not empty, no ``/`` or ``\\``, not ``.`` or ``..``."""
    if not isinstance(value, str) or not value or value in (".", "..") or any(c in value for c in "/\\\0"):
        raise ValueError(f"{name} must be a plain folder name (no '/', '\\', '..'), got {value!r}")
    return value
