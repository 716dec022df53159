"""Single attitude-control environments: ``ScAttitude/Reorient-v0`` and ``ScAttitude/Orbital-v0``.

The env is a thin shell around :mod:`sc_attitude_env.envs.kernel` (the compiled batch step) and
:mod:`sc_attitude_env.envs.reset` (initial states); see :class:`AttitudeEnv` for the full
documentation page.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sc_attitude_env.core.validation import real_rows, seed_value
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.config import AttitudeConfig, Frame, make_config
from sc_attitude_env.envs.layout import observation_layout
from sc_attitude_env.envs.render import render_axes
from sc_attitude_env.envs.reset import NO_OPTIONS, options_vector, reset_from_generator


def observation_space(cfg: AttitudeConfig) -> gym.spaces.Box:
    """``Box(-1, 1, (n,), float32)``, ``n = observation_layout(cfg).dim`` (7 inertial, 13 orbital)."""
    return gym.spaces.Box(-1.0, 1.0, (cfg.obs_dim,), np.float32)


ACTION_SPACE = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)


def observe(cfg: AttitudeConfig, attitude, rate, target, dtype: type = np.float32) -> np.ndarray:
    """The env's observation of states ``attitude`` (..., 4), inertial ``rate`` (..., 3), ``target`` (..., 4).

    Exactly what the env returns (same compiled code), for controllers or references that
    propagate states themselves. Returns ``(..., obs_dim)`` of ``dtype`` (the env's is float32;
    float64 keeps full precision for reference computations).
    """
    a = np.asarray(attitude, dtype=np.float64)
    for name, value, size in (("attitude", a, 4), ("rate", rate, 3), ("target", target, 4)):
        if np.shape(value)[-1:] != (size,):
            raise ValueError(f"{name} must have shape (..., {size}), got {np.shape(value)}")
    batch = np.broadcast_shapes(a.shape[:-1], np.shape(rate)[:-1], np.shape(target)[:-1])
    n = int(np.prod(batch))
    state, episode = K.new_rows(cfg, n)
    view = state.reshape(batch + (state.shape[1],))
    view[..., K.Q] = a
    view[..., K.W] = rate
    view[..., K.TGT] = target
    params, spec = K.pack_params(cfg), K.physics_spec(cfg)
    K.nominal_episode_rows(episode, params, spec)
    obs = np.zeros((n, cfg.obs_dim), dtype=dtype)
    K.observe_batch(state, episode, params, obs, spec)
    return obs.reshape(batch + (cfg.obs_dim,))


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


def make_info(row: np.ndarray, status: int) -> dict[str, Any]:
    """The ``info`` dict of one env from its state row (arrays: views of one fresh copy of the
    row; scalars as Python floats)."""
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
    return info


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
    ``Box(-1, 1, (n,), float32)``, ``n = 7`` (Reorient) or ``13`` (Orbital):

    | index | observation | |
    |---|---|---|
    | 0-3 | error quaternion ``d = conj(L_S) (x) L``, canonical ``d0 >= 0`` | invariant under ``L -> -L`` |
    | 4-6 | ``w_rel / max_rate`` (body rate relative to the reference frame) | clipped to [-1, 1] |
    | 7-9 | ``s2``: local vertical (orbital ``y0``) in body axes (Orbital only) | for gravity-gradient compensation |
    | 10-12 | ``s3``: orbit normal (orbital ``z0``) in body axes (Orbital only) | ``S(L) w* = w*3 s3`` |

    With ``obs_mode="signed"`` entries 0-3 keep the sign of the propagated quaternion.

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
    ``attitude``, ``rate`` (inertial ``w``), ``target``, ``error_angle`` [rad],
    ``relative_rate_norm`` [rad/s], ``torque`` (applied ``M_c`` [N m]), ``time`` [s], ``fuel``
    ``Q = int sum|M_i| dt`` [N m s] (Petrov, Bodner & Alekseev 1970, eq. 13), ``is_success``, ``is_failure``.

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
        self._bind_step()
        self._needs_reset = True
        self._ever_reset = False

    def _bind_step(self) -> None:
        self._step_args = (
            self._state,
            self._state,
            self._episode,
            self._action,
            self._params,
            self._obs,
            self._reward,
            self._term,
            self._trunc,
            self._status,
            self._spec,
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
        seed = seed_value(seed)
        ov = options_vector(options) if options else NO_OPTIONS
        super().reset(seed=seed)
        reset_from_generator(
            self.np_random, self._state, self._episode, self._params, ov, self._obs, self._status, self._spec
        )
        self._needs_reset = False
        self._ever_reset = True
        return self._obs[0].copy(), make_info(self._state[0], K.RUNNING)

    def step(self, action):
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
        status = int(self._status[0])
        terminated = bool(self._term[0])
        self._needs_reset = terminated
        return (
            self._obs[0].copy(),
            float(self._reward[0]),
            terminated,
            bool(self._trunc[0]),
            make_info(self._state[0], status),
        )

    def render(self):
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
