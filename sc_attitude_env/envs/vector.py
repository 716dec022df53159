"""Native batched vector envs: ``gym.make_vec("ScAttitude/Reorient-v0", num_envs=N)``.

The whole batch is one ``(N, state dim)`` array of state rows and one of episode rows
(:mod:`~sc_attitude_env.envs.layout`; column-major, as :func:`~sc_attitude_env.envs.kernel.new_rows`
makes them), stepped by the same compiled kernel as the single env
(:func:`sc_attitude_env.envs.kernel.step`), and every sub-env draws its initial states
from its own generator, seeded as a single env reset with ``seed + i``, inside the same compiled
sampler (``kernel.reset_rows`` / ``kernel.autoreset``: no Python call per reset sub-env). So
sub-env ``i`` is, number for number, the single env ``gym.make(id, max_episode_steps=T)`` reset
with ``seed + i`` and driven by the same actions, including across automatic resets. See :class:`AttitudeVectorEnv`.
"""

from __future__ import annotations

import collections
import sys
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
from sc_attitude_env.core.validation import real_rows, seed_value
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.attitude import (
    ACTION_SPACE,
    EPISODE_PARAMS_KEY,
    REORIENT_WHEELS_CONFIG,
    ROBUST_CONFIG,
    build_config,
    episode_info,
    info_fields,
    observation_space,
    render_fps,
    reports_episode,
)
from sc_attitude_env.envs.config import AttitudeConfig, Frame
from sc_attitude_env.envs.layout import observation_layout
from sc_attitude_env.envs.render import render_axes
from sc_attitude_env.envs.reset import NO_OPTIONS, options_vector
from sc_attitude_env.envs.rng import PCG_DIM, pcg_state, set_pcg_state

__all__ = [
    "InfoMode",
    "AttitudeVectorEnv",
    "ReorientVectorEnv",
    "ReorientWheelsVectorEnv",
    "OrbitalVectorEnv",
    "RobustVectorEnv",
]


class InfoMode(str, Enum):
    """What the vector env's ``info`` holds."""

    MINIMAL = "minimal"
    """The default: ``is_success`` and ``is_failure`` (what training loggers and SB3 read), plus
    ``final_obs``/``final_info`` on autoresets. Like Gymnasium's own native vector envs (whose
    ``CartPoleVectorEnv`` returns an empty ``info``), the per-step state is not copied out."""
    FULL = "full"
    """The single env's keys (``attitude``, ``rate``, ``target``, ``error_angle``,
    ``relative_rate_norm``, ``torque``, ``time``, ``fuel``, ``is_success``, ``is_failure``, and
    the effects' keys of :func:`~sc_attitude_env.envs.attitude.effect_info_fields`), batched, and
    at reset and on autoresets ``episode_params`` (:func:`~sc_attitude_env.envs.attitude.episode_info`,
    for the sub-envs reset) when the config draws per-episode parameters. They are views of the
    state array of that step: each step writes its new states to a fresh array (160 bytes per
    sub-env for the v0 ids) instead of overwriting the previous one. 5-30 % lower throughput than
    ``minimal`` at N = 8192 in the README's runs of ``python benchmarks/bench_vector.py``."""


def _batched_info(
    state: np.ndarray, status: np.ndarray, mode: InfoMode, mask: np.ndarray, fields: tuple = ()
) -> dict[str, Any]:
    """The batched ``info`` of the rows ``state`` (N, STATE_DIM) with ``status`` (N,).

    Same keys and values as :func:`sc_attitude_env.envs.attitude.make_info` row by row (views of
    ``state``, which the caller never modifies afterwards); every key ``k`` comes with its
    Gymnasium mask ``_k``: ``mask`` itself, read-only and shared by all keys.
    """
    info: dict[str, Any] = {}
    if mode is InfoMode.FULL:
        for key, index in fields:
            info[key] = state[:, index]
            info["_" + key] = mask
    info["is_success"] = status == K.SUCCESS
    info["_is_success"] = mask
    failed = info["is_failure"] = status >= K.FAILURE
    info["_is_failure"] = mask
    if failed.any():
        nonfinite = status == K.NONFINITE
        if nonfinite.any():  # only present where a state became non-finite (see the class doc)
            info["non_finite_state"] = info["_non_finite_state"] = _read_only(nonfinite)
    return info


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class _Recycled:
    """A fresh array per call, recycled once nothing outside the env references it any more.

    The vector env hands its output arrays (the state behind ``info``, ``obs``, ``final_obs``,
    ``final_info``) to the caller and never writes to them again. Allocating ~1 MB per step costs
    page faults, though, so an array whose only remaining reference is this pool's (the caller
    dropped it: ``sys.getrefcount``) is reused instead; nobody can tell the difference. The pool
    keeps the last ``depth`` arrays handed out: in ``obs, r, term, trunc, info = env.step(a)`` the
    previous step's arrays are still referenced while the next step runs. With ``zero``, a reused
    array is re-zeroed only in the rows written since.
    """

    __slots__ = ("like", "zero", "depth", "spares")

    def __init__(self, like: np.ndarray, zero: bool = False, depth: int = 3):
        self.like, self.zero, self.depth = like, zero, depth
        self.spares: list[tuple[np.ndarray, np.ndarray | None]] = []  # (array, rows written), oldest first

    def take(self) -> np.ndarray:
        """An array shaped like ``like``: uninitialised, or all zeros in zero mode."""
        for k in range(len(self.spares) - 1, -1, -1):  # newest first: the cache-warm one
            # references: the tuple in the list, and getrefcount's argument
            if sys.getrefcount(self.spares[k][0]) == 2:
                a, rows = self.spares.pop(k)
                if self.zero and rows is not None:
                    a[rows] = 0  # fancy indexing with row numbers: cheap for the few ended rows
                return a
        return np.zeros_like(self.like) if self.zero else np.empty_like(self.like)

    def give(self, a: np.ndarray, rows: np.ndarray | None = None) -> None:
        """``a`` was handed out; reuse it once the caller lets go (``rows``: row numbers where it is non-zero)."""
        self.spares.append((a, rows))
        if len(self.spares) > self.depth:
            del self.spares[0]


class _PathChooser:
    """Keeps the faster of the kernel's serial and parallel paths, from measured step times.

    Both paths give the same numbers, so switching only changes speed. Parallel wins on idle
    cores; on cores shared with other busy processes it can wait milliseconds for a descheduled
    worker thread (20 ms a step at N = 8192 with one core busy, against 0.4 ms serial), and
    serial wins. Each path's cost is the median of its last ``window`` timings (one stall does
    not move it). The other path is re-measured now and then by a probe: a burst of ``burst``
    steps, whose first step is not timed (after a stretch of serial steps the idle worker threads
    need a wake-up that a single probe would count against the parallel path). A probe is paid
    for by the time the best path runs until the next one: the next probe comes after
    ``probe time / (budget * best cost)`` steps (at least ``probe_every``), so probing costs at
    most ``budget`` of the time however slow the other path is, and probes stay frequent when
    the two paths are close or the best one is the slow one (then a probe costs little and the
    best one may change). A probe replaces the probed path's earlier timings (they are seconds
    old), so one probe suffices to follow a change of load; the path in use keeps its window.
    """

    def __init__(self, probe_every: int = 16, window: int = 9, burst: int = 3, budget: float = 0.01):
        self.samples: tuple[collections.deque, collections.deque] = (
            collections.deque(maxlen=window),
            collections.deque(maxlen=window),
        )
        self.cost: list[float | None] = [None, None]  # seconds per step: serial, parallel (median)
        self.probe_every, self.burst, self.budget = probe_every, burst, budget
        self.calls = 0
        self.path = 0  # the path of the current burst (or the best one)
        self.left = burst  # steps left in the current burst; starts by timing serial
        self.skip = True  # do not time the first step of a burst
        self.probing = False  # the current burst re-measures the path that is not the best
        self.probe_time = 0.0  # seconds spent in the current probe, first step included
        self.next_probe = probe_every  # call count of the next probe

    def choose(self) -> int:
        """0: serial, 1: parallel."""
        self.calls += 1
        if self.left > 0:
            self.left -= 1
            return self.path
        serial, parallel = self.cost
        if parallel is None:
            self._burst(1, probe=False)
            return 1
        best = 0 if serial <= parallel else 1
        if self.calls >= self.next_probe:
            self._burst(1 - best, probe=True)
            self.samples[self.path].clear()  # this probe's timings replace the stale ones
            return self.path
        self.path = best
        return best

    def _burst(self, path: int, probe: bool) -> None:
        self.path, self.left, self.skip, self.probing, self.probe_time = path, self.burst - 1, True, probe, 0.0

    def record(self, path: int, seconds: float) -> None:
        if self.skip:
            self.skip = False
        else:
            d = self.samples[path]
            d.append(seconds)
            self.cost[path] = sorted(d)[len(d) // 2]
        if self.probing:
            self.probe_time += seconds
            if self.left == 0:  # the probe's last step: schedule the next one within the budget
                self.probing = False
                best = min(c for c in self.cost if c is not None)
                wait = self.probe_time / (self.budget * max(best, 1e-9))
                self.next_probe = self.calls + max(self.probe_every, min(int(wait), 1 << 30))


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
    Default :attr:`AutoresetMode.NEXT_STEP <gymnasium.vector.AutoresetMode>`, Gymnasium's default
    and what its vector wrappers (``NormalizeObservation``, ``FlattenObservation``, ...), RLlib,
    TorchRL and CleanRL-style loops assume: a sub-env whose episode ends returns that step's
    observation, reward and ``terminated``/``truncated``; on the following ``step`` its action is
    ignored and it returns its reset observation and info with reward 0, not done.
    ``autoreset_mode="SameStep"`` (what SB3 expects; :mod:`sc_attitude_env.sb3` selects it) resets
    within the same ``step``: the returned observation and ``info`` are the ones of the new
    episode's reset, and ``info["final_obs"]`` (N, obs_dim) float32 / ``info["final_info"]``
    (batched dict) hold the last observation and info of the ended episode, valid where
    ``info["_final_obs"]`` / ``info["_final_info"]`` is True (zeros elsewhere, as in Gymnasium's
    batched infos); ``reward``, ``terminated``, ``truncated`` are those of the ending step; no
    step is spent on resets. ``"Disabled"`` never resets (use ``reset(options={"reset_mask": done})``).
    Every mode gives, number for number, the trajectories of N single envs.

    ## Truncation
    After ``max_episode_steps`` control steps (default 500, as registered; ``None``: never), like
    ``TimeLimit`` in ``gym.make``: ``truncated`` is set on that step even if it also terminates.

    ## Info
    Dict of arrays over the sub-envs, each key ``k`` with a boolean mask ``_k`` (Gymnasium's
    convention; one read-only mask array shared by the keys of a dict). ``info_mode="minimal"``
    (default): ``is_success`` and ``is_failure``; ``"full"``: the single env's keys, as views of
    the step's state array (what :class:`~sc_attitude_env.sb3.Sb3VecEnv` uses), see
    :class:`InfoMode`. Arrays returned are never written again by the env; once the caller drops
    them, their memory is reused.

    ## Seeding
    ``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (a list gives one seed, or None, per sub-env),
    exactly as ``gym.make(id).reset(seed=s + i)``; ``reset()`` and automatic resets continue each
    sub-env's own generator. The generators are NumPy ``PCG64`` streams kept as one (N, 4) uint64
    array and drawn from inside the compiled autoreset (:mod:`sc_attitude_env.envs.rng`, bitwise
    NumPy's); ``np_random`` gives copies of them as ``Generator`` objects. ``options`` apply to
    every sub-env reset, or only where ``options["reset_mask"]`` (bool array (N,)) is True.

    ## Errors
    ``actions`` of a shape other than ``(N, 3)``, ragged lists, strings, booleans, complex or
    non-finite actions raise ``ValueError`` (naming the sub-env for non-finite ones); nothing is
    stepped then. Seeds must be None or integers >= 0 (``ValueError`` naming ``seed`` or
    ``seed[i]``; floats, strings and booleans are not truncated or parsed). ``step`` or ``render``
    before ``reset`` raises ``ResetNeeded``, and so does ``step`` with ``autoreset_mode="Disabled"``
    while a sub-env that ended has not been reset.

    ## Non-finite states
    A sub-env whose integration overflows ends its episode as a failure, as in the single env:
    ``terminated``, ``is_failure``, and a key ``non_finite_state`` (bool, with its mask) in the
    ``info`` (``final_info`` with same-step autoreset) present only when some sub-env's did;
    reward ``-(a + b + c) - reward_failure``, observation and state of the last finite step.

    ## Arguments
    ``num_envs``; ``render_mode`` (None or ``"rgb_array"``: ``render()`` returns one image per
    sub-env); ``config`` (:class:`~sc_attitude_env.envs.config.AttitudeConfig` or dict) and any
    config field as keyword; ``max_episode_steps``; ``autoreset_mode``; ``info_mode``; ``copy``
    (default True: returned arrays are fresh; False: ``obs``, ``reward``, ``terminated``,
    ``truncated`` and the ``info`` arrays are the env's buffers, overwritten by the next call);
    ``parallel``: None (default: serial below ``kernel.PARALLEL_MIN_ROWS`` sub-envs, above it
    whichever of the serial and the multi-threaded kernel path measures faster on this machine,
    from the median of recent timings of each), True or False to force one. The numbers never depend on ``parallel``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5, "autoreset_mode": AutoresetMode.NEXT_STEP}
    default_config = AttitudeConfig()

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        config: AttitudeConfig | dict | None = None,
        *,
        max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        info_mode: InfoMode | str = InfoMode.MINIMAL,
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

        if not isinstance(copy, (bool, np.bool_)):
            raise ValueError(f"copy must be True or False, got {copy!r}")
        n = int(num_envs)
        self.num_envs = n
        self.render_mode = render_mode
        self.copy = bool(copy)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.config = build_config(self.default_config, config, overrides)
        self.metadata = {
            **type(self).metadata,
            "autoreset_mode": self.autoreset_mode,
            "render_fps": render_fps(self.config),
        }
        self.single_observation_space = observation_space(self.config)
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)

        self.obs_layout = observation_layout(self.config)
        """Named slices of one sub-env's observation (see :mod:`~sc_attitude_env.envs.layout`)."""
        self._params = K.pack_params(self.config, self.max_episode_steps)
        self._info_fields = info_fields(self.config)
        self._spec = K.physics_spec(self.config)
        self._step_draws = K.needs_generators(self._spec)
        self._state, self._episode = K.new_rows(self.config, n)
        self._no_rows = np.zeros((self._state.shape[1], 0)).T
        self._obs = np.zeros((n, self.config.obs_dim), dtype=np.float32)
        self._reward = np.zeros(n)
        self._term = np.zeros(n, dtype=np.bool_)
        self._trunc = np.zeros(n, dtype=np.bool_)
        self._status = np.zeros(n, dtype=np.int8)
        self._action = np.zeros((n, 3))
        self._autoreset = np.zeros(n, dtype=np.bool_)  # NEXT_STEP: reset on the coming step
        self._was_reset = np.zeros(n, dtype=np.bool_)  # every sub-env must be reset before stepping
        self._pcg = np.zeros((n, PCG_DIM), dtype=np.uint64)  # each sub-env's PCG64 generator state
        self._has_rng = np.zeros(n, dtype=np.bool_)
        self._seeds: list[int | None] = [None] * n
        self._ready = False  # all sub-envs reset at least once
        # FULL info with copy: info holds views of the state array, so each step writes a fresh one
        self._fresh_state = self.info_mode is InfoMode.FULL and self.copy
        # FULL info of a config with per-episode parameters: info["episode_params"] where sub-envs reset
        self._reports_episode = self.info_mode is InfoMode.FULL and reports_episode(self.config)
        self._all_true = _read_only(np.ones(n, dtype=np.bool_))  # the masks of every step's info
        self._pool_state = _Recycled(self._state)
        self._pool_obs = _Recycled(self._obs)
        self._pool_final_obs = _Recycled(self._obs, zero=True)
        self._pool_final_state = _Recycled(self._state, zero=True)
        if parallel not in (None, True, False):
            raise ValueError(f"parallel must be None, True or False, got {parallel!r}")
        self.parallel = parallel
        self._chooser = _PathChooser() if parallel is None and n >= K.PARALLEL_MIN_ROWS else None
        self._parallel = bool(parallel) if parallel is not None else n >= K.PARALLEL_MIN_ROWS

    # -- randomness ------------------------------------------------------------------------------
    def _new_generators(self, rows: np.ndarray, seeds: Sequence[int | None]) -> None:
        """Seed the generators of ``rows`` as ``gym.Env.reset(seed=...)`` does (None: fresh entropy)."""
        for i, seed in zip(rows.tolist(), seeds):
            rng, self._seeds[i] = seeding.np_random(None if seed is None else int(seed))
            self._pcg[i] = pcg_state(rng)
            self._has_rng[i] = True

    def _ensure_generators(self, rows: np.ndarray) -> None:
        missing = rows[~self._has_rng[rows]]
        if missing.size:
            self._new_generators(missing, [None] * missing.size)

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """Each sub-env's generator, as a ``Generator(PCG64)`` *copy* of its current state.

        Drawing from them shows what the sub-envs would draw next, without advancing them: the
        sub-envs' generator states live in one compiled array (32 bytes each). Missing generators
        are created unseeded, as ``gym.Env.np_random`` does.
        """
        self._ensure_generators(np.arange(self.num_envs))
        out = []
        for row in self._pcg:
            rng = np.random.Generator(np.random.PCG64(0))  # its state is overwritten next
            set_pcg_state(rng, row)
            out.append(rng)
        return tuple(out)

    @property
    def np_random_seed(self) -> tuple[int | None, ...]:
        """The seed of each sub-env's generator (from ``reset(seed=...)`` or drawn)."""
        self._ensure_generators(np.arange(self.num_envs))
        return tuple(self._seeds)

    # -- reset -----------------------------------------------------------------------------------
    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, np.ndarray):
            seed = seed.tolist()
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
            s0 = seed_value(seed)
            return [s0 + i for i in range(n)]
        if isinstance(seed, Sequence) and not isinstance(seed, (str, bytes)) and len(seed) == n:
            return [seed_value(s, f"seed[{i}]") for i, s in enumerate(seed)]
        raise ValueError(
            f"seed must be None, an integer >= 0, or a list of {n} such integers or None (one per sub-env), "
            f"got {seed!r}"
        )

    def _reset_mask(self, mask: Any) -> np.ndarray:
        n = self.num_envs
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
            got = f"{type(mask).__name__} {getattr(mask, 'dtype', '')} {np.shape(mask)}"
            raise ValueError(f"options['reset_mask'] must be a bool numpy array of shape ({n},), got {got}")
        if not mask.any():
            raise ValueError("options['reset_mask'] must select at least one sub-env")
        return mask.copy()

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all sub-envs (or those of ``options["reset_mask"]``); returns ``(obs, info)``,
        ``obs`` (N, obs_dim) float32 (every sub-env's current observation), ``info`` batched.

        ``seed``: None (continue each generator), an int (sub-env ``i`` gets ``seed + i``) or one
        seed (or None) per sub-env. Other ``options`` (``attitude``, ``target``, ``rate``,
        ``relative_rate``) apply to every sub-env reset.
        """
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict or None, got {options!r}")
        options = dict(options) if options else {}
        mask = self._reset_mask(options.pop("reset_mask")) if "reset_mask" in options else None
        ov = options_vector(options) if options else NO_OPTIONS
        seeds = self._seed_list(seed)
        rows = np.arange(self.num_envs) if mask is None else np.flatnonzero(mask)
        seeded = [i for i in rows.tolist() if seeds[i] is not None]
        if seeded:
            self._new_generators(np.array(seeded), [seeds[i] for i in seeded])
        self._ensure_generators(rows)
        if self.copy:  # arrays returned earlier (obs, flags, info views of the state) must not change
            self._state, self._obs = self._state.copy(order="K"), self._obs.copy()  # (K: column-major kept)
            self._term, self._trunc = self._term.copy(), self._trunc.copy()  # the last step's, cleared below
        K.reset_rows(self._state, self._episode, rows, self._pcg, self._params, ov, self._obs, self._status, self._spec)
        self._term[rows] = False
        self._trunc[rows] = False
        self._autoreset[rows] = False
        self._was_reset[rows] = True
        self._ready = bool(self._was_reset.all())
        mask = _read_only(np.ones(self.num_envs, dtype=np.bool_) if mask is None else mask)
        info = _batched_info(self._state, self._status, self.info_mode, mask, self._info_fields)
        if self._reports_episode:
            self._add_episode_params(info, None, mask)
        return (self._obs.copy() if self.copy else self._obs), info

    def _add_episode_params(self, info: dict[str, Any], rows: np.ndarray | None, mask: np.ndarray) -> None:
        """``info["episode_params"]``: the per-episode parameters of the sub-envs just reset (``mask``;
        ``rows`` their numbers, None for all rows' current values), a nested dict with a mask per key,
        as Gymnasium's vector envs batch the single env's reset info."""
        if rows is None:
            params = episode_info(self.config, self._episode)
        else:  # zeros in the rows not reset, as in Gymnasium's batched infos
            params = {}
            for key, value in episode_info(self.config, self._episode[rows]).items():
                params[key] = np.zeros((self.num_envs,) + value.shape[1:], dtype=value.dtype)
                params[key][rows] = value
        for key in list(params):
            params["_" + key] = mask
        info[EPISODE_PARAMS_KEY], info["_" + EPISODE_PARAMS_KEY] = params, mask

    def episode_params(self) -> dict[str, np.ndarray]:
        """The per-episode parameters each sub-env currently runs with, batched (copies; see
        :func:`sc_attitude_env.envs.attitude.episode_info`): what the single env reports in
        ``info["episode_params"]`` at its reset, also after autoresets."""
        return episode_info(self.config, self._episode)

    # -- step ------------------------------------------------------------------------------------
    def _actions(self, actions: Any) -> np.ndarray:
        """``actions`` as a C-contiguous (N, 3) float64 array: as given if it is one, else a copy.

        The kernel always gets float64 actions, as from the single env (whose buffer is float64):
        one compiled kernel per physics spec instead of one per action dtype. A float32 array (the
        action space's dtype) is widened exactly, so its numbers are those it had before."""
        n = self.num_envs
        if type(actions) is np.ndarray and actions.shape == (n, 3):
            if actions.dtype == np.float64 and actions.flags.c_contiguous and actions.flags.aligned:
                return actions
            if actions.dtype == np.float32:
                np.copyto(self._action, actions)  # exact; the kernel checks finiteness
                return self._action
        np.copyto(self._action, real_rows(actions, (n, 3), "actions", f"(num_envs, 3) = ({n}, 3)"))
        return self._action

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-env with ``actions`` (N, 3) in [-1, 1] (clipped): ``(obs, reward,
        terminated, truncated, info)``, ``obs`` (N, obs_dim) float32, ``reward`` (N,) float64,
        ``terminated``/``truncated`` (N,) bool, ``info`` batched; see the class docstring."""
        if not self._ready:
            raise gym.error.ResetNeeded(
                f"call reset() before step(): sub-env(s) {np.flatnonzero(~self._was_reset)[:10].tolist()} never reset"
            )
        if self.autoreset_mode is AutoresetMode.DISABLED and self._autoreset.any():
            raise gym.error.ResetNeeded(
                f"sub-env(s) {np.flatnonzero(self._autoreset)[:10].tolist()} ended (terminated or truncated) and "
                "autoreset is disabled: reset them with reset(options={'reset_mask': mask}) before step()"
            )
        act = self._actions(actions)
        pending = None
        if self.autoreset_mode is AutoresetMode.NEXT_STEP and self._autoreset.any():
            pending = np.flatnonzero(self._autoreset)
            if act is not self._action:
                np.copyto(self._action, act)
                act = self._action
            act[pending] = 0.0  # ignored: these sub-envs are reset instead of stepped
            if self._step_draws:  # nor do their generators advance (sensor noise) before the reset
                pending_pcg = self._pcg[pending]

        n = self.num_envs
        if self.copy:  # fresh outputs: the kernel writes them directly, nothing is copied afterwards
            obs, reward = self._pool_obs.take(), np.empty(n)
            term, trunc = np.empty(n, np.bool_), np.empty(n, np.bool_)
        else:
            obs, reward, term, trunc = self._obs, self._reward, self._term, self._trunc
        state = self._state
        out = self._pool_state.take() if self._fresh_state else state
        buffers = (state, self._episode, act, self._params, obs, reward, term, trunc, self._status, self._spec)
        if self._chooser is None:
            bad = K.step(*buffers, out=out, parallel=self._parallel, pcg=self._pcg)
        else:
            path = self._chooser.choose()
            t0 = time.perf_counter()
            bad = K.step(*buffers, out=out, parallel=bool(path), pcg=self._pcg)
            self._chooser.record(path, time.perf_counter() - t0)
        if bad >= 0:
            raise ValueError(f"actions[{bad}] (sub-env {bad}) must be finite, got {np.asarray(act[bad]).tolist()}")
        if self._fresh_state:
            self._pool_state.give(state)  # the previous step's state: its info may still be held
        if self.copy:
            self._pool_obs.give(self._obs)
        self._state = state = out
        self._obs, self._reward, self._term, self._trunc = obs, reward, term, trunc
        status = self._status

        final_obs = final_info = done = None
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            if pending is not None:
                if self._step_draws:
                    self._pcg[pending] = pending_pcg
                K.reset_rows(
                    state, self._episode, pending, self._pcg, self._params, NO_OPTIONS, obs, status, self._spec
                )
                self._reward[pending] = 0.0
                self._term[pending] = False
                self._trunc[pending] = False
            np.logical_or(self._term, self._trunc, out=self._autoreset)
        elif self.autoreset_mode is AutoresetMode.DISABLED:
            np.logical_or(self._term, self._trunc, out=self._autoreset)  # to be reset before the next step
        elif self.autoreset_mode is AutoresetMode.SAME_STEP:
            done = self._term | self._trunc
            if done.any():
                # rows of sub-envs that did not end hold zeros, as in Gymnasium's batched infos
                final_obs = self._pool_final_obs.take()
                final_state = self._pool_final_state.take() if self.info_mode is InfoMode.FULL else self._no_rows
                final_status = np.zeros(n, dtype=np.int8)
                K.autoreset(
                    state,
                    self._episode,
                    self._pcg,
                    self._params,
                    NO_OPTIONS,
                    obs,
                    status,
                    done,
                    final_obs,
                    final_state,
                    final_status,
                    self._spec,
                )
                ended = _read_only(done.copy())
                final_info = _batched_info(final_state, final_status, self.info_mode, ended, self._info_fields)
                rows = np.flatnonzero(done)
                self._pool_final_obs.give(final_obs, rows)
                if self.info_mode is InfoMode.FULL:
                    self._pool_final_state.give(final_state, rows)

        info = _batched_info(state, status, self.info_mode, self._all_true, self._info_fields)
        if final_obs is not None:
            info["final_obs"], info["_final_obs"] = final_obs, _read_only(done)
            info["final_info"], info["_final_info"] = final_info, ended
            if self._reports_episode:  # the new episodes' parameters, as the single env's reset info
                self._add_episode_params(info, rows, ended)
        elif pending is not None and self._reports_episode:
            reset = np.zeros(n, dtype=np.bool_)
            reset[pending] = True
            self._add_episode_params(info, pending, _read_only(reset))
        return obs, self._reward, self._term, self._trunc, info

    # -- rendering -------------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, ...] | None:
        """One ``rgb_array`` image (H, W, 3) uint8 per sub-env, or None without a render mode."""
        if self.render_mode != "rgb_array":
            return None
        if not self._ready:
            raise gym.error.ResetNeeded("call reset() before render(): there is no state to draw yet")
        return tuple(render_axes(row[K.Q], row[K.TGT]) for row in self._state)

    # -- SyncVectorEnv's attribute access ------------------------------------------------------
    def get_attr(self, name: str) -> tuple[Any, ...]:
        """The attribute ``name`` of each sub-env, as Gymnasium's ``SyncVectorEnv.get_attr``: a tuple
        of ``num_envs`` values. ``observation_space`` / ``action_space`` are the single spaces,
        ``np_random`` / ``np_random_seed`` each sub-env's own; every other attribute is the vector
        env's, shared by all sub-envs (``config``, ``render_mode``, ``max_episode_steps``, ...).
        Methods are returned, not called (:meth:`call` calls them)."""
        if name in ("np_random", "np_random_seed"):
            return tuple(getattr(self, name))
        if name in ("observation_space", "action_space"):
            return (getattr(self, "single_" + name),) * self.num_envs
        return (getattr(self, name),) * self.num_envs

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call the method ``name`` "of each sub-env", as ``SyncVectorEnv.call`` (a tuple of
        ``num_envs`` results; an attribute that is not callable is returned as by :meth:`get_attr`).
        The sub-envs are rows of one batch: ``"render"`` gives each sub-env's image, any other method
        is called once on the whole vector env and its result repeated for every sub-env."""
        if name == "render":
            frames = self.render()
            return (None,) * self.num_envs if frames is None else frames
        values = self.get_attr(name)
        if not callable(values[0]):
            return values
        return (values[0](*args, **kwargs),) * self.num_envs

    def set_attr(self, name: str, values: Any) -> None:
        """Set the attribute ``name``, as ``SyncVectorEnv.set_attr``: ``values`` is one value for all
        sub-envs, or a list or tuple of ``num_envs`` values, which must then all be equal (the
        attribute is the vector env's, shared by the sub-envs); else ``ValueError``."""
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(
                f"values must be one value or a list or tuple of num_envs = {self.num_envs} values, got {len(values)}"
            )
        first = values[0]
        for i, v in enumerate(values):
            same = v is first
            if not same:
                try:
                    same = bool(np.all(v == first))
                except Exception:
                    same = False
            if not same:
                raise ValueError(
                    f"set_attr({name!r}): the sub-envs share one value (rows of one batch), got {first!r} for "
                    f"sub-env 0 and {v!r} for sub-env {i}"
                )
        setattr(self, name, first)

    def array_nbytes(self) -> int:
        """Bytes of the env's per-sub-env arrays (state, buffers, actions, generator states)."""
        arrays = (
            self._state,
            self._episode,
            self._obs,
            self._reward,
            self._term,
            self._trunc,
            self._status,
            self._action,
            self._autoreset,
            self._was_reset,
            self._pcg,
            self._has_rng,
        )
        return int(sum(a.nbytes for a in arrays))


class ReorientVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/Reorient-v0`` (inertial frame)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.INERTIAL)


class ReorientWheelsVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/ReorientWheels-v0`` (inertial frame, three reaction wheels)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = REORIENT_WHEELS_CONFIG


class OrbitalVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/Orbital-v0`` (orbital frame, gravity gradient)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.ORBITAL)


class RobustVectorEnv(AttitudeVectorEnv):
    """Vector env of ``ScAttitude/Robust-v0`` (see :class:`~sc_attitude_env.envs.attitude.RobustEnv`)."""

    __doc__ = AttitudeVectorEnv.__doc__
    default_config = ROBUST_CONFIG
