"""Validation of physical parameters shared by the envs and the baselines (pure NumPy)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["float_array", "validate_inertia"]


def float_array(value: Any, name: str, what: str) -> np.ndarray:
    """``np.asarray(value, float64)``, or a ``ValueError`` naming ``name`` for non-numeric input."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {value!r}") from None


def validate_inertia(inertia: Any, name: str = "inertia") -> np.ndarray:
    """Return a (3, 3) float64 inertia matrix [kg m^2] or raise ``ValueError`` naming ``name``.

    Accepts 3 principal moments or a full 3x3 matrix. Requires finite entries, symmetry (relative
    1e-9), positive definiteness and physical realisability: the principal moments satisfy the
    triangle inequalities ``J1 + J2 >= J3`` (and permutations), to a relative 1e-9.
    """
    arr = float_array(inertia, name, "3 principal moments or a 3x3 matrix [kg m^2]")
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be 3 principal moments or a 3x3 matrix [kg m^2], got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    scale = float(np.max(np.abs(arr)))
    if scale == 0.0 or not np.allclose(arr, arr.T, rtol=0.0, atol=1e-9 * scale):
        raise ValueError(f"{name} must be symmetric and non-zero, got {arr.tolist()}")
    arr = 0.5 * (arr + arr.T)
    moments = np.linalg.eigvalsh(arr)
    if moments[0] <= 0.0:
        raise ValueError(f"{name} must be positive definite (principal moments > 0), got moments {moments.tolist()}")
    if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9):
        raise ValueError(
            f"{name} is not physical: principal moments {moments.tolist()} violate the triangle "
            "inequality J1 + J2 >= J3"
        )
    return arr
