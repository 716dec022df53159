"""Initial states: sampling from the config and explicit ``reset(options=...)``.

The sampling itself is compiled (``kernel._sample``, on NumPy's PCG64 stream reimplemented in
:mod:`.rng`) and shared by the single env and the vector env (each sub-env with its own generator
state), so that both draw the same numbers from the same seed. This module validates
``reset(options=...)`` into the kernel's options vector.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from sc_attitude_env.core.quaternion import as_quaternion, krylov_to_quat
from sc_attitude_env.core.validation import float_array
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.config import AttitudeConfig
from sc_attitude_env.envs.rng import pcg_state, set_pcg_state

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
    with np.errstate(over="ignore"):
        if not np.isfinite(np.linalg.norm(arr)):
            raise ValueError(f"options[{name!r}] must have a finite norm [rad/s] (its squares overflow), got {value!r}")
    return arr


def options_vector(options: Mapping[str, Any] | None) -> np.ndarray:
    """``reset(options=...)`` validated and packed as the kernel's options vector (``kernel.OV_*``).

    Raises ``ValueError`` naming the option for unknown keys and bad values.
    """
    ov = np.zeros(K.OV_DIM)
    if not options:
        return ov
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict with keys from {RESET_OPTIONS}, got {options!r}")
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; valid options: {', '.join(RESET_OPTIONS)}")
    if "rate" in options and "relative_rate" in options:
        raise ValueError("give options['rate'] (inertial) or options['relative_rate'], not both")
    if "target" in options:
        ov[K.OV_T] = 1.0
        ov[K.OV_T + 1 : K.OV_T + 5] = attitude_option(options["target"], "target")
    if "attitude" in options:
        ov[K.OV_A] = 1.0
        ov[K.OV_A + 1 : K.OV_A + 5] = attitude_option(options["attitude"], "attitude")
    for key, mode in (("rate", K.RATE_INERTIAL), ("relative_rate", K.RATE_RELATIVE)):
        if key in options:
            ov[K.OV_R] = mode
            ov[K.OV_R + 1 : K.OV_R + 4] = _rate_option(options[key], key)
    return ov


NO_OPTIONS = np.zeros(K.OV_DIM)
"""The options vector of a reset without options (everything the config leaves open is drawn;
never written to; left writeable so that the kernels see one array type)."""

_ROW0 = np.zeros(1, dtype=np.intp)


def reset_from_generator(
    rng: np.random.Generator,
    state: np.ndarray,
    episode: np.ndarray,
    params: np.ndarray,
    ov: np.ndarray,
    obs: np.ndarray,
    status: np.ndarray,
    spec: tuple,
) -> None:
    """Row 0 of ``state`` and ``episode`` (and ``obs``, ``status``) reset with draws from ``rng``,
    which advances.

    What the single env does on ``reset``. ``rng`` must be a ``PCG64`` Generator (Gymnasium's
    ``np_random``): the compiled sampler continues its stream exactly (see :mod:`.rng`).
    """
    pcg = pcg_state(rng)[None]
    K.reset_rows(state, episode, _ROW0, pcg, params, ov, obs, status, spec)
    set_pcg_state(rng, pcg[0])


def initial_state(cfg: AttitudeConfig, rng: np.random.Generator, options: dict[str, Any] | None = None) -> np.ndarray:
    """One state row (:func:`~sc_attitude_env.envs.layout.state_layout`) at time 0, drawn from ``rng`` (PCG64).

    Draw order (fixed, so seeds are reproducible): target (4 normals), attitude (4 normals, or 3
    normals and a uniform angle), rate (3 uniforms); an option given explicitly, or a value the
    config fixes, skips its draw. The same compiled sampler serves the single env and every
    sub-env of the vector env.
    """
    state, episode = K.new_rows(cfg, 1)
    obs = np.zeros((1, cfg.obs_dim), dtype=np.float32)
    spec = K.physics_spec(cfg)
    reset_from_generator(
        rng, state, episode, K.pack_params(cfg), options_vector(options), obs, np.zeros(1, np.int8), spec
    )
    return state[0]
