"""Initial states: sampling from the config and explicit ``reset(options=...)``.

Shared by the single env and the vector env (each sub-env with its own generator), so that both
draw the same numbers from the same seed. Randomness only from the generator passed in.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from sc_attitude_env.core.quaternion import (
    as_quaternion,
    axis_angle_to_quat,
    krylov_to_quat,
    quat_mul,
)
from sc_attitude_env.core.validation import float_array
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.config import AttitudeConfig

RESET_OPTIONS = ("attitude", "target", "rate", "relative_rate")
"""Accepted ``reset(options=...)`` keys."""


def attitude_option(value: Any, name: str) -> np.ndarray:
    """A quaternion (4,) or Krylov angles ``(v, g, p)`` (3,) [rad] -> unit quaternion (4,)."""
    arr = _float_array(value, name, "a quaternion (4,) or Krylov angles (3,) [rad]")
    if arr.shape == (3,):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"options[{name!r}] Krylov angles must be finite, got {arr.tolist()}")
        return krylov_to_quat(arr)
    if arr.shape == (4,):
        return as_quaternion(arr, f"options[{name!r}]")
    raise ValueError(f"options[{name!r}] must be a quaternion (4,) or Krylov angles (3,) [rad], got shape {arr.shape}")


def _float_array(value: Any, name: str, what: str) -> np.ndarray:
    return float_array(value, f"options[{name!r}]", what)


def _rate_option(value: Any, name: str) -> np.ndarray:
    arr = _float_array(value, name, "3 finite body rates [rad/s]")
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"options[{name!r}] must be 3 finite body rates [rad/s], got {value!r}")
    return arr


def _around(target: np.ndarray, angle_range: tuple[float, float], rng: np.random.Generator) -> np.ndarray:
    """``L = L_S (x) d`` with ``d`` a rotation about a random axis by an angle uniform in the range."""
    v = rng.standard_normal(3)
    axis = v / np.linalg.norm(v)
    angle = rng.uniform(*angle_range)
    return quat_mul(target, axis_angle_to_quat(axis, angle))


def _random_attitude(rng: np.random.Generator) -> np.ndarray:
    """:func:`random_quaternion` for one attitude, without its batch machinery (same draws)."""
    q = rng.standard_normal(4)
    q *= (1.0 if q[0] >= 0.0 else -1.0) / math.sqrt(q @ q)
    return q


def _frame_rate(cfg: AttitudeConfig, q: np.ndarray) -> np.ndarray:
    """``S(L) w* = w*3 s3`` [rad/s]: the reference frame's rate in body axes (0 in the inertial frame)."""
    ws = cfg.wstar3
    if ws == 0.0:
        return np.zeros(3)
    q0, q1, q2, q3 = q.tolist()
    return ws * np.array([2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3])


def initial_state(cfg: AttitudeConfig, rng: np.random.Generator, options: dict[str, Any] | None = None) -> np.ndarray:
    """One state row (see :mod:`sc_attitude_env.envs.kernel`) at time 0.

    Draw order (fixed, so seeds are reproducible): target, attitude, rate; an option given
    explicitly skips its draw. This runs on every autoreset of the vector env: keep it lean.
    """
    if not options:
        options = {}
    elif not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict with keys from {RESET_OPTIONS}, got {options!r}")
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; valid options: {', '.join(RESET_OPTIONS)}")
    if "rate" in options and "relative_rate" in options:
        raise ValueError("give options['rate'] (inertial) or options['relative_rate'], not both")

    if "target" in options:
        target = attitude_option(options["target"], "target")
    elif cfg.target is not None:
        target = np.array(cfg.target)
    else:
        target = _random_attitude(rng)

    if "attitude" in options:
        q = attitude_option(options["attitude"], "attitude")
    elif cfg.initial_attitude is not None:
        q = np.array(cfg.initial_attitude)
    elif cfg.initial_angle is not None:
        q = _around(target, cfg.initial_angle, rng)
    else:
        q = _random_attitude(rng)

    frame_rate = _frame_rate(cfg, q)
    if "rate" in options:
        w = _rate_option(options["rate"], "rate")
    elif "relative_rate" in options:
        w = _rate_option(options["relative_rate"], "relative_rate") + frame_rate
    else:
        w = rng.uniform(-cfg.initial_rate, cfg.initial_rate, 3) + frame_rate if cfg.initial_rate > 0 else frame_rate

    row = np.zeros(K.STATE_DIM)
    row[K.Q] = q
    row[K.W] = w
    row[K.TGT] = target
    return row
