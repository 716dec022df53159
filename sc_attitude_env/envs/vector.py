"""Native batched vector envs: ``gym.make_vec("ScAttitude/Reorient-v0", num_envs=N)``.

The whole batch is one ``(N, STATE_DIM)`` array stepped by the same compiled kernel as the single
env (:func:`sc_attitude_env.envs.kernel.step_batch`), and every sub-env draws its initial states
from its own generator with :func:`sc_attitude_env.envs.reset.initial_state`, seeded as a single
env reset with ``seed + i``. So sub-env ``i`` is, number for number, the single env
``gym.make(id, max_episode_steps=T)`` reset with ``seed + i`` and driven by the same actions,
including across automatic resets. See :class:`AttitudeVectorEnv`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from enum import Enum
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sc_attitude_env import DEFAULT_MAX_EPISODE_STEPS
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.attitude import ACTION_SPACE, INFO_FIELDS, build_config, observation_space
from sc_attitude_env.envs.config import AttitudeConfig, Frame
from sc_attitude_env.envs.render import render_axes
from sc_attitude_env.envs.reset import initial_state

__all__ = ["InfoMode", "AttitudeVectorEnv", "ReorientVectorEnv", "OrbitalVectorEnv"]


class InfoMode(str, Enum):
    """What the vector env's ``info`` holds."""

    FULL = "full"
    """The single env's keys (``attitude``, ``rate``, ``target``, ``error_angle``,
    ``relative_rate_norm``, ``torque``, ``time``, ``fuel``, ``is_success``, ``is_failure``), batched.
    Costs one copy of the state per step (about 160 bytes per sub-env)."""
    MINIMAL = "minimal"
    """Only ``is_success`` and ``is_failure``: what training loggers read. The fast choice for large N."""


_INFO_KEYS_FULL = tuple(k for k, _ in INFO_FIELDS) + ("is_success", "is_failure")


def _batched_info(
    state: np.ndarray, status: np.ndarray, mode: InfoMode, mask: np.ndarray, copy: bool = True
) -> dict[str, Any]:
    """The batched ``info`` of the rows ``state`` (N, STATE_DIM) with ``status`` (N,).

    Same keys and values as :func:`sc_attitude_env.envs.attitude.make_info` row by row; every key
    ``k`` comes with its Gymnasium mask ``_k`` (a copy of ``mask``). The arrays are fresh (views on
    one copy of ``state``, or on ``state`` itself if ``copy`` is False), so later steps never
    change them.
    """
    info: dict[str, Any] = {}
    if mode is InfoMode.FULL:
        s = state.copy() if copy else state
        for key, index in INFO_FIELDS:
            info[key] = s[:, index]
    info["is_success"] = status == K.SUCCESS
    info["is_failure"] = status == K.FAILURE
    for key in list(info):
        info["_" + key] = mask.copy()
    return info


class _PathChooser:
    """Keeps the faster of the kernel's serial and parallel paths, from measured step times.

    Both paths give the same numbers, so switching only changes speed. Parallel wins on idle
    cores; on cores shared with other busy processes it can wait milliseconds for a descheduled
    worker thread, and serial wins. The slower path is re-timed every ``probe_every`` steps.
    """

    def __init__(self, probe_every: int = 64):
        self.cost: list[float | None] = [None, None]  # seconds per step: serial, parallel (moving average)
        self.probe_every = probe_every
        self.calls = 0

    def choose(self) -> int:
        """0: serial, 1: parallel."""
        self.calls += 1
        serial, parallel = self.cost
        if serial is None:
            return 0
        if parallel is None:
            return 1
        best = 0 if serial <= parallel else 1
        return 1 - best if self.calls % self.probe_every == 0 else best

    def record(self, path: int, seconds: float) -> None:
        c = self.cost[path]
        self.cost[path] = seconds if c is None else 0.7 * c + 0.3 * seconds


class AttitudeVectorEnv(VectorEnv):
    """``N`` attitude-control envs stepped as one batch (Gymnasium ``VectorEnv``).

    Each sub-env is the single env of :class:`~sc_attitude_env.envs.attitude.AttitudeEnv` (same
    dynamics, observation, reward, termination: same compiled kernel), with its own random
    generator. Created by ``gym.make_vec(id, num_envs=N, **kwargs)`` or directly.

    ## Spaces
    ``observation_space`` ``Box(-1, 1, (N, obs_dim), float32)``, ``action_space``
    ``Box(-1, 1, (N, 3), float32)``; ``single_observation_space`` / ``single_action_space`` as the
    single env.

    ## Autoreset (``metadata["autoreset_mode"]``)
    Default :attr:`AutoresetMode.SAME_STEP <gymnasium.vector.AutoresetMode>`: a sub-env whose
    episode ends is reset within the same ``step``: the returned observation and ``info`` are the
    ones of the new episode's reset, and ``info["final_obs"]`` (N, obs_dim) float32 /
    ``info["final_info"]`` (batched dict) hold the last observation and info of the ended episode,
    valid where ``info["_final_obs"]`` / ``info["_final_info"]`` is True. ``reward``, ``terminated``,
    ``truncated`` are those of the ending step. No step is wasted and it is what SB3 expects.
    ``autoreset_mode="NextStep"`` (Gymnasium's default) resets on the following ``step``, which
    ignores that sub-env's action and returns its reset observation with reward 0;
    ``"Disabled"`` never resets (use ``reset(options={"reset_mask": done})``).

    ## Truncation
    After ``max_episode_steps`` control steps (default 500, as registered; ``None``: never), like
    ``TimeLimit`` in ``gym.make``: ``truncated`` is set on that step even if it also terminates.

    ## Info
    Dict of arrays over the sub-envs, each key ``k`` with a boolean mask ``_k`` (Gymnasium's
    convention). ``info_mode="full"`` (default): the single env's keys; ``"minimal"``:
    ``is_success`` and ``is_failure`` only (cheaper: no state copy), see :class:`InfoMode`.

    ## Seeding
    ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (a list gives one seed, or None, per sub-env),
    exactly as ``gym.make(id).reset(seed=s + i)``; ``reset()`` and automatic resets continue each
    sub-env's own generator. ``options`` apply to every sub-env reset, or only where
    ``options["reset_mask"]`` (bool array (N,)) is True.

    ## Errors
    ``actions`` of a shape other than ``(N, 3)``, non-real or non-finite actions raise ``ValueError``
    (naming the sub-env); nothing is stepped then. ``step`` before ``reset`` raises ``ResetNeeded``.

    ## Arguments
    ``num_envs``; ``render_mode`` (None or ``"rgb_array"``: ``render()`` returns one image per
    sub-env); ``config`` (:class:`~sc_attitude_env.envs.config.AttitudeConfig` or dict) and any
    config field as keyword; ``max_episode_steps``; ``autoreset_mode``; ``info_mode``; ``copy``
    (default True: returned arrays are fresh; False: ``obs``, ``reward``, ``terminated``,
    ``truncated`` are the env's buffers, overwritten by the next call); ``parallel``: None
    (default: serial below ``kernel.PARALLEL_MIN_ROWS`` sub-envs, above it whichever of the serial
    and the multi-threaded kernel path measures faster on this machine), True or False to force
    one. The numbers never depend on ``parallel``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5, "autoreset_mode": AutoresetMode.SAME_STEP}
    default_config = AttitudeConfig()

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        config: AttitudeConfig | dict | None = None,
        *,
        max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        info_mode: InfoMode | str = InfoMode.FULL,
        copy: bool = True,
        parallel: bool | None = None,
        **overrides: Any,
    ):
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if max_episode_steps is not None and (
            isinstance(max_episode_steps, (bool, np.bool_))
            or not isinstance(max_episode_steps, (int, np.integer))
            or max_episode_steps < 1
        ):
            raise ValueError(f"max_episode_steps must be None or an integer >= 1, got {max_episode_steps!r}")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            choices = ", ".join(repr(m.value) for m in AutoresetMode)
            raise ValueError(f"autoreset_mode must be one of {choices}, got {autoreset_mode!r}") from None
        try:
            self.info_mode = InfoMode(info_mode)
        except ValueError:
            choices = ", ".join(repr(m.value) for m in InfoMode)
            raise ValueError(f"info_mode must be one of {choices}, got {info_mode!r}") from None

        n = int(num_envs)
        self.num_envs = n
        self.render_mode = render_mode
        self.copy = bool(copy)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.config = build_config(self.default_config, config, overrides)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.single_observation_space = observation_space(self.config)
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)

        self._params = K.pack_params(self.config, self.max_episode_steps)
        self._state = np.zeros((n, K.STATE_DIM))
        self._obs = np.zeros((n, self.config.obs_dim), dtype=np.float32)
        self._reward = np.zeros(n)
        self._term = np.zeros(n, dtype=np.bool_)
        self._trunc = np.zeros(n, dtype=np.bool_)
        self._status = np.zeros(n, dtype=np.int8)
        self._action = np.zeros((n, 3))
        self._autoreset = np.zeros(n, dtype=np.bool_)  # NEXT_STEP: reset on the coming step
        self._was_reset = np.zeros(n, dtype=np.bool_)  # every sub-env must be reset before stepping
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._seeds: list[int | None] = [None] * n
        self._ready = False  # all sub-envs reset at least once
        if parallel not in (None, True, False):
            raise ValueError(f"parallel must be None, True or False, got {parallel!r}")
        self.parallel = parallel
        self._chooser = _PathChooser() if parallel is None and n >= K.PARALLEL_MIN_ROWS else None
        self._step_fn = {None: K.step_batch, True: K.step_batch_parallel, False: K.step_batch_serial}[parallel]

    # -- randomness ------------------------------------------------------------------------------
    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The sub-envs' generators (created unseeded on first use, as ``gym.Env.np_random``)."""
        for i, rng in enumerate(self._rngs):
            if rng is None:
                self._rngs[i], self._seeds[i] = seeding.np_random()
        return tuple(self._rngs)

    @property
    def np_random_seed(self) -> tuple[int | None, ...]:
        """The seed of each sub-env's generator (from ``reset(seed=...)`` or drawn)."""
        self.np_random  # noqa: B018  (creates missing generators)
        return tuple(self._seeds)

    # -- reset -----------------------------------------------------------------------------------
    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, np.ndarray):
            seed = seed.tolist()
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
            return [int(seed) + i for i in range(n)]
        if isinstance(seed, Sequence) and not isinstance(seed, str) and len(seed) == n:
            return list(seed)
        raise ValueError(f"seed must be None, an int, or a list of {n} ints or None (one per sub-env), got {seed!r}")

    def _reset_mask(self, mask: Any) -> np.ndarray:
        n = self.num_envs
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
            got = f"{type(mask).__name__} {getattr(mask, 'dtype', '')} {np.shape(mask)}"
            raise ValueError(f"options['reset_mask'] must be a bool numpy array of shape ({n},), got {got}")
        if not mask.any():
            raise ValueError("options['reset_mask'] must select at least one sub-env")
        return mask.copy()

    def _reset_rows(self, rows: np.ndarray, options: dict[str, Any] | None) -> None:
        """Fresh episodes for the sub-envs ``rows`` from their own generators (their seeds are set)."""
        cfg = self.config
        for i in rows:
            rng = self._rngs[i]
            if rng is None:
                rng = self._rngs[i] = seeding.np_random()[0]
            self._state[i] = initial_state(cfg, rng, options)
        if len(rows) == self.num_envs:
            K.observe_batch(self._state, self._params, self._obs)
        else:
            sub, obs = self._state[rows], self._obs[rows]
            K.observe_batch(sub, self._params, obs)
            self._state[rows], self._obs[rows] = sub, obs
        self._status[rows] = K.RUNNING

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-envs (or those of ``options["reset_mask"]``); returns ``(obs, info)``.

        ``seed``: None (continue each generator), an int (sub-env ``i`` gets ``seed + i``) or one
        seed (or None) per sub-env. Other ``options`` (``attitude``, ``target``, ``rate``,
        ``relative_rate``) apply to every sub-env reset.
        """
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict or None, got {options!r}")
        options = dict(options) if options else {}
        mask = self._reset_mask(options.pop("reset_mask")) if "reset_mask" in options else None
        seeds = self._seed_list(seed)
        rows = np.arange(self.num_envs) if mask is None else np.flatnonzero(mask)
        for i in rows:
            if seeds[i] is not None:
                self._rngs[i], self._seeds[i] = seeding.np_random(int(seeds[i]))
        self._reset_rows(rows, options or None)
        self._term[rows] = False
        self._trunc[rows] = False
        self._autoreset[rows] = False
        self._was_reset[rows] = True
        self._ready = bool(self._was_reset.all())
        mask = np.ones(self.num_envs, dtype=np.bool_) if mask is None else mask
        info = _batched_info(self._state, self._status, self.info_mode, mask)
        return (self._obs.copy() if self.copy else self._obs), info

    # -- step ------------------------------------------------------------------------------------
    def _check_actions(self, actions: Any) -> None:
        n = self.num_envs
        if np.shape(actions) != (n, 3):
            raise ValueError(f"actions must have shape (num_envs, 3) = ({n}, 3), got {np.shape(actions)}")
        try:
            np.copyto(self._action, actions, casting="same_kind")
        except (TypeError, ValueError):
            raise ValueError(f"actions must be real numbers, got dtype {np.asarray(actions).dtype}") from None

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env with ``actions`` (N, 3) in [-1, 1] (clipped); see the class docstring."""
        if not self._ready:
            raise gym.error.ResetNeeded(
                f"call reset() before step(): sub-env(s) {np.flatnonzero(~self._was_reset)[:10].tolist()} never reset"
            )
        self._check_actions(actions)
        pending = None
        if self.autoreset_mode is AutoresetMode.NEXT_STEP and self._autoreset.any():
            pending = np.flatnonzero(self._autoreset)
            self._action[pending] = 0.0  # ignored: these sub-envs are reset instead of stepped
        buffers = (
            self._state,
            self._action,
            self._params,
            self._obs,
            self._reward,
            self._term,
            self._trunc,
            self._status,
        )
        if self._chooser is None:
            bad = self._step_fn(*buffers)
        else:
            path = self._chooser.choose()
            t0 = time.perf_counter()
            bad = (K.step_batch_parallel if path else K.step_batch_serial)(*buffers)
            self._chooser.record(path, time.perf_counter() - t0)
        if bad >= 0:
            raise ValueError(f"actions[{bad}] (sub-env {bad}) must be finite, got {self._action[bad].tolist()}")

        final_obs = final_info = None
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            if pending is not None:
                self._reset_rows(pending, None)
                self._reward[pending] = 0.0
                self._term[pending] = False
                self._trunc[pending] = False
            np.logical_or(self._term, self._trunc, out=self._autoreset)
        elif self.autoreset_mode is AutoresetMode.SAME_STEP:
            done = self._term | self._trunc
            if done.any():
                rows = np.flatnonzero(done)
                final_obs = self._obs.copy()
                ended = self._state
                if self.info_mode is InfoMode.FULL:
                    ended = np.zeros_like(self._state)  # only the ended rows are filled (and read)
                    ended[rows] = self._state[rows]
                final_info = _batched_info(ended, self._status, self.info_mode, done, copy=False)
                self._reset_rows(rows, None)

        mask = np.ones(self.num_envs, dtype=np.bool_)
        info = _batched_info(self._state, self._status, self.info_mode, mask)
        if final_obs is not None:
            info["final_obs"], info["_final_obs"] = final_obs, done
            info["final_info"], info["_final_info"] = final_info, done.copy()
        if self.copy:
            return self._obs.copy(), self._reward.copy(), self._term.copy(), self._trunc.copy(), info
        return self._obs, self._reward, self._term, self._trunc, info

    # -- rendering -------------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """One ``rgb_array`` image (H, W, 3) uint8 per sub-env, or None without a render mode."""
        if self.render_mode != "rgb_array":
            return None
        return tuple(render_axes(row[K.Q], row[K.TGT]) for row in self._state)

    def array_nbytes(self) -> int:
        """Bytes of the env's per-sub-env arrays (state, buffers, actions), excluding generators."""
        arrays = (
            self._state,
            self._obs,
            self._reward,
            self._term,
            self._trunc,
            self._status,
            self._action,
            self._autoreset,
            self._was_reset,
        )
        return int(sum(a.nbytes for a in arrays))


class ReorientVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/Reorient-v0`` (inertial frame)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.INERTIAL)


class OrbitalVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/Orbital-v0`` (orbital frame, gravity gradient)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.ORBITAL)
