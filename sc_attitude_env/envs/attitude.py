"""Single attitude-control environments: ``ScAttitude/Reorient-v0``, ``ScAttitude/Orbital-v0``,
``ScAttitude/ReorientWheels-v0`` and ``ScAttitude/Robust-v0``.

The env is a thin shell around :mod:`sc_attitude_env.envs.kernel` (the compiled batch step) and
:mod:`sc_attitude_env.envs.reset` (initial states); see :class:`AttitudeEnv` for the full
documentation page.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from sc_attitude_env.core.quaternion import as_quaternion
from sc_attitude_env.core.validation import float_array, real_rows, seed_value
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.config import AttitudeConfig, Frame, make_config
from sc_attitude_env.envs.layout import episode_layout, observation_layout, state_layout
from sc_attitude_env.envs.render import render_axes
from sc_attitude_env.envs.reset import NO_OPTIONS, options_vector
from sc_attitude_env.envs.rng import PCG_DIM, pcg_state, set_pcg_state

__all__ = [
    "AttitudeEnv",
    "ReorientEnv",
    "OrbitalEnv",
    "ReorientWheelsEnv",
    "RobustEnv",
    "REORIENT_WHEELS_CONFIG",
    "ROBUST_CONFIG",
    "EPISODE_PARAMS_KEY",
    "ACTION_SPACE",
    "observation_space",
    "observe",
]

_ROW0 = np.zeros(1, dtype=np.intp)


def observation_space(cfg: AttitudeConfig) -> gym.spaces.Box:
    """``Box(-1, 1, (n,), float32)``, ``n = observation_layout(cfg).dim`` (7 inertial, 13 orbital,
    plus the enabled effects' entries: one per wheel, and the observation history)."""
    return gym.spaces.Box(-1.0, 1.0, (cfg.obs_dim,), np.float32)


ACTION_SPACE = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)


def observe(cfg: AttitudeConfig, attitude, rate, target, dtype: type = np.float32) -> np.ndarray:
    """The env's observation of states ``attitude`` (..., 4), inertial ``rate`` (..., 3), ``target`` (..., 4).

    Exactly what the env returns (same compiled code), for controllers or references that
    propagate states themselves. ``ValueError`` naming the argument for a wrong shape, non-finite
    entries or a zero quaternion. Returns ``(..., obs_dim)`` of ``dtype`` (the env's is float32;
    float64 keeps full precision for reference computations).
    """
    a = float_array(attitude, "attitude", "real numbers (..., 4)")
    rate = float_array(rate, "rate", "real numbers (..., 3) [rad/s]")
    target = float_array(target, "target", "real numbers (..., 4)")
    for name, value, size in (("attitude", a, 4), ("rate", rate, 3), ("target", target, 4)):
        if np.shape(value)[-1:] != (size,):
            raise ValueError(f"{name} must have shape (..., {size}), got {np.shape(value)}")
    as_quaternion(a, "attitude")  # checks only: zero or non-finite quaternions raise, the values are kept
    as_quaternion(target, "target")
    if not np.all(np.isfinite(rate)):
        raise ValueError(f"rate must be finite [rad/s], got {rate.tolist()}")
    batch = np.broadcast_shapes(a.shape[:-1], np.shape(rate)[:-1], np.shape(target)[:-1])
    n = int(np.prod(batch))
    state, episode = K.new_rows(cfg, n)

    def put(field: slice, value) -> None:
        state[:, field] = np.broadcast_to(value, batch + (field.stop - field.start,)).reshape(n, -1)

    put(K.Q, a)
    put(K.W, rate)
    put(K.TGT, target)
    lay = state_layout(cfg)
    if "measured_attitude" in lay:  # sensors: the noiseless observation (measurements = truth)
        put(lay.measured_attitude, a)
        put(lay.measured_rate, rate)
    params, spec = K.pack_params(cfg), K.physics_spec(cfg)
    K.nominal_episode_rows(episode, params, spec)
    obs = np.zeros((n, cfg.obs_dim), dtype=dtype)
    K.observe_batch(state, episode, params, obs, spec)
    return obs.reshape(batch + (cfg.obs_dim,))


def render_fps(cfg: AttitudeConfig) -> int | float:
    """``metadata["render_fps"]``: one frame per control step in real time, ``1 / control_dt`` (an
    int when whole: 5 at the default 0.2 s), as Gymnasium's MuJoCo envs set it from their ``dt``;
    video recorders (``RecordVideo``, SB3's ``VecVideoRecorder``) play the frames at that rate."""
    fps = 1.0 / cfg.control_dt
    return int(round(fps)) if abs(fps - round(fps)) < 1e-9 * fps else fps


def build_config(default: AttitudeConfig, config: AttitudeConfig | dict | None, overrides: dict) -> AttitudeConfig:
    """Resolve ``config=`` and keyword overrides against an env's default config."""
    if isinstance(config, AttitudeConfig):
        base = config
    elif config is None:
        base = default
    elif isinstance(config, dict):
        base = make_config(default, **config)
    else:
        raise ValueError(f"config must be an AttitudeConfig, a dict or None, got {type(config).__name__}")
    return make_config(base, **overrides) if overrides else base


INFO_FIELDS: tuple[tuple[str, slice | int], ...] = (
    ("attitude", K.Q),
    ("rate", K.W),
    ("target", K.TGT),
    ("error_angle", K.ANGLE),
    ("relative_rate_norm", K.RATE),
    ("torque", K.TORQUE),
    ("time", K.TIME),
    ("fuel", K.FUEL),
)
"""``info`` keys read from the state row (see the kernel's layout); the single env and the vector
env both build their ``info`` from this table, plus ``is_success`` and ``is_failure``."""


EFFECT_INFO_KEYS = ("wheel_momentum", "wheel_speed", "angular_momentum", "disturbance_torque")
"""``info`` keys of the effects, each present when its effect is on (a field of the state row):
``wheel_momentum`` ``h`` [N m s], ``wheel_speed`` ``Omega`` [rad/s], ``angular_momentum``
``S(L)^T (J w + A h)`` [N m s, reference frame], ``disturbance_torque`` ``M_d`` [N m, body axes]."""


def effect_info_fields(cfg: AttitudeConfig) -> tuple[tuple[str, slice], ...]:
    """The effects' ``info`` keys of ``cfg`` and their slices of the state row (empty for the v0 envs);
    with sensors also ``measured_attitude``, ``measured_rate`` [rad/s] and ``gyro_bias`` [rad/s],
    with faults ``fault`` = (failed actuator or -1, fault time [s] or inf)."""
    lay = state_layout(cfg)
    keys = EFFECT_INFO_KEYS + ("measured_attitude", "measured_rate", "gyro_bias")
    out = [(k, lay.slice(k)) for k in keys if k in lay]
    if "fault" in lay:
        out.append(("fault", slice(lay.offset("fault"), lay.offset("fault") + 2)))
    return tuple(out)


def info_fields(cfg: AttitudeConfig) -> tuple[tuple[str, slice | int], ...]:
    """:data:`INFO_FIELDS` followed by the effects' keys of ``cfg``."""
    return INFO_FIELDS + effect_info_fields(cfg)


def make_info(row: np.ndarray, status: int, extra: tuple[tuple[str, slice], ...] = ()) -> dict[str, Any]:
    """The ``info`` dict of one env from its state row (arrays: views of one fresh copy of the
    row; scalars as Python floats); ``extra`` the effects' fields (:func:`effect_info_fields`)."""
    # Written out (not a loop over INFO_FIELDS): this runs on every step and the literal is ~2x
    # faster; tests/test_vector.py checks both envs give the same keys and values.
    r = row.copy()
    t = r.tolist()
    info = {
        "attitude": r[K.Q],
        "rate": r[K.W],
        "target": r[K.TGT],
        "error_angle": t[K.ANGLE],
        "relative_rate_norm": t[K.RATE],
        "torque": r[K.TORQUE],
        "time": t[K.TIME],
        "fuel": t[K.FUEL],
        "is_success": status == K.SUCCESS,
        "is_failure": status >= K.FAILURE,
    }
    if status == K.NONFINITE:
        info["non_finite_state"] = True
    for key, sl in extra:
        info[key] = r[sl]
    return info


EPISODE_PARAMS_KEY = "episode_params"
"""The reset ``info`` key of the per-episode parameters (:func:`episode_info`). Not ``"episode"``:
that key is reserved for episode statistics by Gymnasium's ``RecordEpisodeStatistics`` (which
raises if a step's info already holds it, as SyncVectorEnv's does after a same-step autoreset)
and by SB3's ``Monitor`` / ``VecMonitor`` and the loops that read them."""


def reports_episode(cfg: AttitudeConfig) -> bool:
    """Whether ``cfg`` draws or adds per-episode parameters (then ``info["episode_params"]`` at reset)."""
    return cfg.n_wheels > 0 or cfg.has_disturbance or cfg.has_uncertainty


def episode_info(cfg: AttitudeConfig, episode: np.ndarray) -> dict[str, np.ndarray]:
    """The per-episode parameters of episode rows ``episode`` (..., E) as named arrays (copies):

    ``inertia`` (..., 3, 3) [kg m^2]; ``torque_authority`` (..., 3) per torque axis, or (..., N)
    per wheel motor; with wheels ``wheel_axes`` (..., N, 3) (misaligned) and ``wheel_capacity``
    (...,) ``I_w Omega_max`` [N m s]; ``misalignment`` (..., 3, 3) when drawn; with disturbances
    ``disturbance_body``, ``disturbance_reference`` (..., 3) [N m] and, for ``k = 1, 2``,
    ``disturbance_periodic_k`` (..., 3) amplitudes ``>= 0`` [N m] with phases
    ``disturbance_phase_k`` (..., 3) [rad] (``c sin(k n t + phi)`` per body axis).
    """
    e = np.asarray(episode)
    lay = episode_layout(cfg)
    lead = e.shape[:-1]
    out: dict[str, np.ndarray] = {"inertia": e[..., lay.inertia].reshape(lead + (3, 3)).copy()}
    n = cfg.n_wheels
    if n:
        out["torque_authority"] = e[..., lay.wheel_authority].copy()
        out["wheel_axes"] = e[..., lay.wheel_axes].reshape(lead + (n, 3)).copy()
        out["wheel_capacity"] = cfg.wheel_inertia * e[..., lay.index("wheel_speed_max")]
    else:
        out["torque_authority"] = e[..., lay.authority].copy()
    if "misalignment" in lay:
        out["misalignment"] = e[..., lay.misalignment].reshape(lead + (3, 3)).copy()
    if "disturbance" in lay:
        cf = e[..., lay.disturbance]
        out["disturbance_body"], out["disturbance_reference"] = cf[..., 0:3].copy(), cf[..., 3:6].copy()
        for k, base in ((1, 6), (2, 12)):
            P, Q = cf[..., base : base + 3], cf[..., base + 3 : base + 6]
            out[f"disturbance_periodic_{k}"] = np.hypot(P, Q)
            out[f"disturbance_phase_{k}"] = np.arctan2(Q, P)
    return out


class AttitudeEnv(gym.Env):
    """Rigid spacecraft attitude control with per-axis torque bounds.

    ## Description
    A rigid body with inertia ``J`` (``config.inertia``) must be turned to a target attitude
    ``L_S`` and held there. Attitude ``L`` is a unit quaternion, scalar first, Hamilton product,
    giving the body frame relative to the reference frame; ``S(L)`` maps reference components to
    body components. ``Reorient`` uses an inertial reference frame; ``Orbital`` the orbital (LVLH)
    frame of a circular orbit of radius ``R``, which rotates at ``w*3 = -sqrt(mu/R^3)`` about its
    z axis, with the gravity-gradient torque ``3 mu/R^3 s2 x (J s2)``. Dynamics:
    ``dL/dt = 1/2 L (x) w_rel``, ``J dw/dt = M_c + M_g - w x Jw`` integrated by RK4 with
    ``n_substeps`` steps per ``control_dt`` and the torque held over the step.

    ## Action space
    ``Box(-1, 1, (3,), float32)``: normalised torque ``u``; ``M_c,i = clip(u_i, -1, 1) * max_torque_i`` [N m].
    Actions that are not 3 finite real numbers (wrong shape, ragged, strings, booleans, complex,
    NaN or inf) raise ``ValueError`` naming ``action``; nothing is stepped then.

    ## Observation space
    ``Box(-1, 1, (n,), float32)``, ``n = 7`` (Reorient) or ``13`` (Orbital), then with wheels one
    entry ``Omega_k / Omega_max`` per wheel (see :class:`ReorientWheelsEnv`):

    | index | observation | |
    |---|---|---|
    | 0-3 | error quaternion ``d = conj(L_S) (x) L``, canonical ``d0 >= 0`` | invariant under ``L -> -L`` |
    | 4-6 | ``w_rel / max_rate`` (body rate relative to the reference frame) | clipped to [-1, 1] |
    | 7-9 | ``s2``: local vertical (orbital ``y0``) in body axes (Orbital only) | for gravity-gradient compensation |
    | 10-12 | ``s3``: orbit normal (orbital ``z0``) in body axes (Orbital only) | ``S(L) w* = w*3 s3`` |

    With ``obs_mode="signed"`` entries 0-3 keep the sign of the propagated quaternion. With sensors
    (below) every entry is computed from the measured attitude and rate instead of the true ones.
    The named slices are ``env.unwrapped.obs_layout`` (``obs_layout.rate`` etc.).

    **Observation history** (``history_length=k``, the recommended memory for a feedforward policy
    under noise, lag or delay): the ``n`` entries above are followed by the ``k`` previous
    observations (``k n`` entries, newest first) and the ``k`` previous actions (``3 k``, clipped,
    newest first): ``n + k (n + 3)`` in all, ``obs[:n]`` the current observation. At reset the
    past observations are copies of the first one and the past actions zero. Computed in the
    compiled step, so the vector env is as fast and bit-identical (Gymnasium's
    ``FrameStackObservation`` stacks observations only, in Python).

    ## Sensors, actuator dynamics and faults (``docs/SPEC.md`` 8.2, 8.4; all off by default)
    * Star tracker ``star_tracker_sigma`` [arcsec per body axis]: ``L_m = L (x) dq(eta)``,
      ``eta ~ N(0, sigma^2)``; updated every ``star_tracker_period`` steps, an update lost with
      probability ``star_tracker_dropout`` (the last measurement is held).
    * Gyro (Farrenkopf): ``w_m = w + b + noise``, angle random walk ``gyro_arw`` [rad/s^1/2], bias
      rate random walk ``gyro_rrw`` [rad/s^3/2], initial bias ``N(0, gyro_bias_sigma^2)`` per
      axis and episode [rad/s]; exact discrete form over each control step.
    * Actuators: command delayed ``actuator_delay`` control steps, then a first-order lag
      ``actuator_lag`` [s] (the torque held over a step is the lag's exact mean over it).
    * Faults: with probability ``fault_probability`` per episode, from ``t_f`` (``fault_time``,
      fixed or uniform in a range, rounded up to a step) the torque axis (or, with wheels, the
      wheel) ``fault_actuator`` (drawn uniformly if None) delivers exactly 0
      (``fault_mode="off"``) or ``fault_stuck_level`` times its bound (``"stuck"``).
    The noise is drawn in the compiled step from the env's own generator (``np_random``), so
    sub-env ``i`` of the vector env draws the same numbers as a single env seeded ``seed + i``.
    Success, failure and the reward are computed from the true state.

    ## Reward
    Per step ``r = -(a theta/pi + b min(|w_rel|/max_rate, 1) + c sum|u_i|/3)``, ``theta`` the error
    angle, ``(a, b, c) = (reward_angle, reward_rate, reward_torque)``; ``+reward_success`` on the step
    that completes the hold, ``-reward_failure`` on a failing step. Bounds:
    ``[-(a + b + c) - reward_failure, reward_success]``.

    ## Starting state
    Target: ``config.target`` or uniform on SO(3). Attitude: ``config.initial_attitude``, or a
    random axis with an error angle uniform in ``config.initial_angle``, or uniform on SO(3).
    Relative rate uniform per axis in ``[-initial_rate, initial_rate]``. ``reset(options=...)``
    overrides any of them: ``attitude`` and ``target`` (quaternion (4,) or Krylov angles (3,) [rad]),
    ``rate`` (inertial body rate ``w`` (3,) [rad/s]) or ``relative_rate`` (``w_rel``).

    ## Episode end
    ``terminated``: success (``theta <= success_angle`` and ``|w_rel| <= success_rate`` held for
    ``hold_time``; with ``hold_time=0`` on the first step inside both tolerances) or failure
    (``|w_rel| > max_rate``, or a non-finite state: see below). ``truncated``: after
    ``max_episode_steps`` control steps (registered: 500), by ``TimeLimit`` for
    ``gym.make(id, max_episode_steps=N)`` and by the native vector env itself for
    ``gym.make_vec(id, num_envs, max_episode_steps=N)``. After ``terminated``, ``step`` raises
    ``gymnasium.error.ResetNeeded`` until ``reset``; after a truncation by Gymnasium's
    ``TimeLimit`` the wrapper itself does not stop further steps (the episode continues, as for
    Gymnasium's own envs): call ``reset``. ``step`` and ``render`` before the first ``reset``
    raise ``ResetNeeded``.

    Non-finite states: if the integration overflows (an extreme but valid config such as
    ``max_torque=1e12`` or a huge initial rate), the step ends the episode as a failure:
    ``terminated``, ``info["is_failure"]``, and ``info["non_finite_state"] = True`` (the key is
    present only then); the reward is the lower bound ``-(a + b + c) - reward_failure``; the
    observation and ``info`` describe the last finite state (the one before that step). No NaN
    ever reaches an observation or a reward.

    ## Info
    ``attitude`` (4,) (true ``L``), ``rate`` (3,) (inertial ``w`` [rad/s], body axes), ``target``
    (4,), ``error_angle`` [rad], ``relative_rate_norm`` ``|w_rel|`` [rad/s], ``torque`` (3,)
    (applied ``M_c`` [N m], body axes), ``time`` [s], ``fuel`` ``Q = int sum|M_i| dt`` [N m s]
    (Petrov, Bodner & Alekseev 1970, eq. 13), ``is_success``, ``is_failure`` (arrays float64,
    scalars Python ``float``/``bool``). With sensors also ``measured_attitude`` (4,),
    ``measured_rate`` (3,) [rad/s] and ``gyro_bias`` (3,) [rad/s]; with faults ``fault`` (2,) =
    (failed actuator, or -1; ``t_f`` [s], or inf); with wheels ``wheel_momentum``,
    ``wheel_speed`` and ``angular_momentum`` (see :class:`ReorientWheelsEnv`); with disturbances
    ``disturbance_torque`` (3,) [N m, body axes] (:data:`EFFECT_INFO_KEYS`). With wheels,
    disturbances or drawn parameters the ``info`` of ``reset`` also holds ``episode_params``, the
    episode's parameters (:func:`episode_info`; not ``episode``, the key of Gymnasium's and SB3's
    episode statistics).

    ## Arguments
    ``gym.make(id, render_mode=None, config=None, **overrides)``: any field of
    :class:`~sc_attitude_env.envs.config.AttitudeConfig` as a keyword; unknown names raise.

    ## Version history
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}
    default_config = AttitudeConfig()

    def __init__(self, render_mode: str | None = None, config: AttitudeConfig | dict | None = None, **overrides: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.config = build_config(self.default_config, config, overrides)
        self.metadata = {**type(self).metadata, "render_fps": render_fps(self.config)}
        self.observation_space = observation_space(self.config)
        self.action_space = ACTION_SPACE
        self.obs_layout = observation_layout(self.config)
        """Named slices of the observation (``env.unwrapped.obs_layout.rate``), see
        :mod:`~sc_attitude_env.envs.layout`."""
        self._params = K.pack_params(self.config)
        self._spec = K.physics_spec(self.config)
        self._state, self._episode = K.new_rows(self.config, 1)
        self._obs = np.zeros((1, self.config.obs_dim), dtype=np.float32)
        self._reward = np.zeros(1)
        self._term = np.zeros(1, dtype=np.bool_)
        self._trunc = np.zeros(1, dtype=np.bool_)
        self._status = np.zeros(1, dtype=np.int8)
        self._action = np.zeros((1, 3))
        # The generator's state as the compiled kernels' row: reset draws from it, and so does the
        # step when the config has sensor noise. ``np_random`` is brought up to date on access.
        self._pcg = np.zeros((1, PCG_DIM), dtype=np.uint64)
        self._pcg_ahead = False  # the row has advanced past self._np_random (draws in steps)
        self._step_draws = K.needs_generators(self._spec)
        self._info_extra = effect_info_fields(self.config)
        self._reports_episode = reports_episode(self.config)
        self._bind_step()
        self._needs_reset = True
        self._ever_reset = False

    @property
    def np_random(self) -> np.random.Generator:
        """The env's generator (Gymnasium's ``np_random``), including the draws of the steps so far."""
        if self._pcg_ahead:
            set_pcg_state(self._np_random, self._pcg[0])
            self._pcg_ahead = False
        return gym.Env.np_random.fget(self)

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        """Gymnasium's ``env.np_random = rng``: the next reset and the steps' draws (sensor noise) come
        from ``rng`` (a PCG64 ``Generator``, as Gymnasium's seeding makes; ``ValueError`` otherwise)."""
        self._pcg[0] = pcg_state(value)
        gym.Env.np_random.fset(self, value)
        self._pcg_ahead = False

    def _bind_step(self) -> None:
        self._step_args = (  # the kernel's field-major arrays: the rows transposed (kernel docstring)
            self._state.T,
            self._state.T,
            self._episode.T,
            self._action,
            self._params,
            self._obs,
            self._reward,
            self._term,
            self._trunc,
            self._status,
            self._spec,
            self._pcg,
        )
        self._step_fn = K.step_serial_for(*self._step_args)  # this env's own buffers: fixed types

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        del state["_step_fn"], state["_step_args"]  # compiled code: rebound on unpickling
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_step()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """``(obs, info)``: ``obs`` (n,) float32, ``info`` as in the class docstring ("Info"), with
        ``episode_params`` when the config draws or adds per-episode parameters. ``seed``: None or an
        integer >= 0; ``options``: ``attitude``, ``target``, ``rate``, ``relative_rate`` ("Starting
        state")."""
        seed = seed_value(seed)
        ov = options_vector(options) if options else NO_OPTIONS
        super().reset(seed=seed)
        if seed is not None or not self._pcg_ahead:
            self._pcg[0] = pcg_state(gym.Env.np_random.fget(self))
        K.reset_rows(
            self._state, self._episode, _ROW0, self._pcg, self._params, ov, self._obs, self._status, self._spec
        )
        set_pcg_state(self._np_random, self._pcg[0])
        self._pcg_ahead = False
        self._needs_reset = False
        self._ever_reset = True
        info = make_info(self._state[0], K.RUNNING, self._info_extra)
        if self._reports_episode:  # the values drawn for this episode (controllers see the nominal config)
            info[EPISODE_PARAMS_KEY] = episode_info(self.config, self._episode[0])
        return self._obs[0].copy(), info

    def step(self, action):
        """``(obs, reward, terminated, truncated, info)`` after one control step of ``control_dt``
        [s] with ``action`` (3,), the normalised torque (clipped to [-1, 1]): ``obs`` (n,) float32,
        ``reward`` a float (class docstring, "Reward"), ``terminated``/``truncated`` bools."""
        if self._needs_reset:
            if self._ever_reset:
                raise gym.error.ResetNeeded("the episode has terminated: call reset() before step()")
            raise gym.error.ResetNeeded("call reset() before step()")
        a = self._action
        if type(action) is np.ndarray and action.shape == (3,) and action.dtype.kind in "fiu":
            a[0] = action  # the fast path: a float32/float64 array
        else:
            a[0] = real_rows(action, (3,), "action")
        bad = self._step_fn(*self._step_args)
        if bad >= 0:
            raise ValueError(f"action must be finite, got {a[0].tolist()}")
        self._pcg_ahead = self._step_draws
        status = int(self._status[0])
        terminated = bool(self._term[0])
        self._needs_reset = terminated
        return (
            self._obs[0].copy(),
            float(self._reward[0]),
            terminated,
            bool(self._trunc[0]),
            make_info(self._state[0], status, self._info_extra),
        )

    def render(self):
        """An RGB image (256, 256, 3) uint8 of the body axes (thick) against the target axes (thin), or
        None without ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array":
            return None
        if not self._ever_reset:
            raise gym.error.ResetNeeded("call reset() before render(): there is no state to draw yet")
        return render_axes(self._state[0, K.Q], self._state[0, K.TGT])


class ReorientEnv(AttitudeEnv):
    __doc__ = AttitudeEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.INERTIAL)


class OrbitalEnv(AttitudeEnv):
    __doc__ = AttitudeEnv.__doc__
    default_config = AttitudeConfig(frame=Frame.ORBITAL)


REORIENT_WHEELS_CONFIG = AttitudeConfig(
    frame=Frame.INERTIAL, wheels="orthogonal", wheel_inertia=0.02, wheel_max_speed=400.0, wheel_max_torque=1.0
)
"""The default config of ``ScAttitude/ReorientWheels-v0``: Reorient-v0 with three orthogonal wheels."""


class ReorientWheelsEnv(AttitudeEnv):
    """Reorientation with three reaction wheels whose capacity binds on the largest slews.

    ``ScAttitude/ReorientWheels-v0`` is ``ScAttitude/Reorient-v0`` (same spacecraft, target and
    initial-state distributions, reward, success and failure, 500 control steps of 0.2 s) with the
    torque produced by three reaction wheels along the body axes instead of ideal torquers
    (``docs/SPEC.md`` section 8.1). No disturbance, no uncertainty (both reachable through
    ``gym.make`` keywords, as everything below).

    ## The wheels
    Axial inertia ``I_w = 0.02`` kg m^2 each, motor torque ``u_max = 1`` N m (the Reorient-v0 bound),
    speed limit ``Omega_max = 400`` rad/s (3820 rpm): a capacity ``h_max = I_w Omega_max = 8`` N m s
    per wheel. No friction, wheels at rest at reset. The body carries ``J = diag(40, 20, 30)`` kg m^2.

    Why the capacity binds: a rest-to-rest 180 deg eigenaxis slew at the full torque bound
    (Petrov, Bodner & Alekseev 1970; ``baselines.eigenaxis_min_time``) peaks at a body momentum
    ``|(J e)_i| phidot_max`` on wheel ``i``: 11.21 N m s about body x (22.42 s), 9.71 about z
    (19.42 s), 7.93 about y (15.85 s); over uniformly random axes the largest per-wheel need is
    above 8 N m s for about half of the 180 deg slews (``tests/test_reorient_wheels.py`` computes
    these numbers). So the biggest slews need more momentum than one wheel holds: a controller
    must cap its rate (about x at ``8/40 = 0.2`` rad/s) or lose torque on that axis when the wheel
    saturates; slews up to about 90 deg fit (momentum grows as ``sqrt(angle)``).

    ## Action space
    ``Box(-1, 1, (3,), float32)``: the normalised body-torque command ``M_c = clip(u, -1, 1) *
    max_torque`` [N m], allocated to the wheels as ``-A+ M_c`` (here ``-M_c``), clipped per wheel
    to ``u_max``, and cut where it would drive a wheel past ``Omega_max`` (only that wheel, only
    the direction that would exceed it).

    ## Observation space
    ``Box(-1, 1, (10,), float32)``: Reorient-v0's 7 entries (error quaternion, ``w / max_rate``), then
    ``Omega_k / Omega_max`` for the three wheels (the momentum each stores relative to the body,
    over its capacity). ``env.unwrapped.obs_layout`` names the slices.

    ## Info
    Reorient-v0's keys (``torque`` is the wheels' reaction ``-A u`` on the body [N m], ``fuel`` its
    integral ``int sum|M_i| dt``), plus ``wheel_momentum`` ``h`` [N m s] (absolute axial momenta),
    ``wheel_speed`` ``Omega`` [rad/s] and ``angular_momentum`` ``S(L)^T (J w + A h)`` [N m s,
    inertial components: constant here, no external torque]. At reset ``info["episode_params"]`` holds
    the episode's parameters (inertia, motor authority, wheel axes and capacity).

    ## Reward, starting state, episode end, arguments
    As :class:`AttitudeEnv` (Reorient-v0). The wheel, disturbance and uncertainty fields of
    :class:`~sc_attitude_env.envs.config.AttitudeConfig` are ``gym.make`` keywords, e.g.
    ``gym.make("ScAttitude/ReorientWheels-v0", disturbance_body=(0.01, 0.05),
    inertia_uncertainty=0.2, torque_authority_min=0.8, misalignment_max=0.01)``.

    ## Version history
    * v0: initial version.
    """

    default_config = REORIENT_WHEELS_CONFIG


ROBUST_CONFIG = AttitudeConfig(
    frame=Frame.INERTIAL,
    wheels="pyramid",
    wheel_inertia=0.02,
    wheel_max_speed=400.0,
    wheel_max_torque=1.0,
    star_tracker_sigma=(10.0, 10.0, 50.0),
    gyro_arw=1e-4,
    gyro_rrw=1e-6,
    gyro_bias_sigma=1e-4,
    actuator_lag=0.2,
    disturbance_body=(0.0, 0.02),
    disturbance_reference=(0.0, 0.02),
    disturbance_periodic_1=(0.0, 0.005),
    disturbance_periodic_2=(0.0, 0.005),
    inertia_uncertainty=0.2,
    inertia_product_uncertainty=0.05,
    torque_authority_min=0.7,
    misalignment_max=math.radians(0.5),
    fault_probability=0.1,
    fault_mode="off",
    fault_time=(0.0, 50.0),
)
"""The default config of ``ScAttitude/Robust-v0`` (see :class:`RobustEnv`)."""


class RobustEnv(AttitudeEnv):
    """Reorientation on a realistic spacecraft: wheels, sensors, actuator lag, disturbances,
    model uncertainty and wheel failures, all at once.

    ``ScAttitude/Robust-v0`` is ``ScAttitude/ReorientWheels-v0`` (same task, reward, success and
    failure, 500 steps of 0.2 s) with every effect below switched on. Each number is a field of
    :class:`~sc_attitude_env.envs.config.AttitudeConfig` and a ``gym.make`` keyword (e.g.
    ``gym.make("ScAttitude/Robust-v0", fault_probability=0.0)``); the controller sees only the
    nominal config (``env.unwrapped.config``), the drawn values are in ``info["episode_params"]`` at reset.

    Effects (default; fields; source of the numbers):

    * 4 reaction wheels in a pyramid, elevation 35.26 deg (isotropic), ``I_w = 0.02`` kg m^2,
      ``u_max = 1`` N m, 400 rad/s (8 N m s each); ``wheels``, ``wheel_*``; ReorientWheels-v0's
      wheels, pyramid as in SPEC 8.1 (Wie 2008; Markley & Crassidis 2014).
    * Star tracker: 10 arcsec per cross-boresight axis (x, y), 50 arcsec about the boresight (z),
      every step; ``star_tracker_sigma``, ``_period``, ``_dropout``; SPEC 8.4 (1-10 arcsec
      cross-boresight, boresight ~5x worse).
    * MEMS gyro: angle random walk ``1e-4`` rad/s^1/2, rate random walk ``1e-6`` rad/s^3/2,
      initial bias ``N(0, (1e-4 rad/s)^2)`` per axis (~20 deg/h); ``gyro_arw``, ``gyro_rrw``,
      ``gyro_bias_sigma``; SPEC 8.4 (MEMS ``sigma_v ~ 1e-4``).
    * Wheel-motor lag ``tau = 0.2`` s (first order); ``actuator_lag``; issue #14.
    * Disturbances: body-fixed and reference-fixed biases each ``U(0, 0.02)`` N m, orbit-periodic
      terms at ``n`` and ``2n`` each ``U(0, 0.005)`` N m, random directions: at most 5 % of the
      1 N m torque bound in all; ``disturbance_*``; SPEC 8.3.
    * Inertia: principal moments times ``U(0.8, 1.2)``, products ``U(-0.05, 0.05)`` times the
      mean moment (redrawn until physical); ``inertia_uncertainty``,
      ``inertia_product_uncertainty``; SPEC 8.5.
    * Torque authority ``U(0.7, 1)`` per wheel motor; ``torque_authority_min``; SPEC 8.5.
    * Misalignment of the wheel axes up to 0.5 deg; ``misalignment_max``; SPEC 8.5.
    * Wheel failure in 10 % of episodes: one wheel (uniform) off from ``t_f ~ U(0, 50)`` s;
      ``fault_probability``, ``fault_mode``, ``fault_time``, ``fault_actuator``; SPEC 8.2.

    With one of the four wheels off the other three still span 3-D (each triple of pyramid axes
    is independent), so the task stays solvable; with ``wheels="orthogonal"`` one wheel off leaves
    the body underactuated about that axis (the hardest fault severity).

    ## Observation
    As ReorientWheels-v0 (error quaternion, ``w_rel / max_rate``, wheel momenta over capacity),
    computed from the star tracker and the gyro instead of the true state; ``history_length=k``
    appends the past ``k`` observations and actions (see :class:`AttitudeEnv`).

    ## Info
    ReorientWheels-v0's keys (the truth), plus ``disturbance_torque`` (3,) [N m, body axes],
    ``measured_attitude``, ``measured_rate`` [rad/s], ``gyro_bias`` [rad/s] and ``fault``
    (failed wheel or -1, ``t_f`` [s] or inf); at reset ``info["episode_params"]`` with the drawn
    parameters (:func:`episode_info`: inertia, motor authority, misaligned wheel axes and
    capacity, disturbance amplitudes and phases).

    ## Version history
    * v0: initial version.
    """

    default_config = ROBUST_CONFIG
