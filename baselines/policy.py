"""Shared machinery of the scripted baselines: the SB3 ``predict`` protocol, the plant model, saturation.

Every baseline answers stable-baselines3's

    predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)

on the env's own observation, so that ``stable_baselines3.common.evaluation.evaluate_policy`` (or
any harness that drives a trained agent) runs it unchanged:

* ``observation``: ``(obs_dim,)`` for one env or ``(n_envs, obs_dim)`` for a batch, read through
  the env's exported observation layout (``env.unwrapped.obs_layout``,
  :func:`sc_attitude_env.envs.layout.observation_layout`: named slices ``error_quaternion``
  ``d = conj(L_S) (x) L``, ``rate`` ``w_rel / max_rate``, orbital frame ``local_vertical`` ``s2``
  and ``orbit_normal`` ``s3``, with wheels ``wheel_momentum``, then any observation history),
  never by literal sizes: a policy built by ``from_env`` accepts exactly that env's observation
  (``obs_dim = obs_layout.dim``) and reads the current entries by name. Non-finite entries raise
  ``ValueError`` naming ``observation``.
* ``action``: float32 normalised torque ``u = M_c / max_torque`` saturated to ``[-1, 1]``, same
  leading shape as ``observation`` (``(3,)`` or ``(n_envs, 3)``).
* ``state``: per-env memory (``None`` for memoryless laws). It is returned and must be passed
  back on the next call, exactly as for a recurrent SB3 policy; ``episode_start`` (bool per env,
  or ``None``) resets an env's memory. ``state=None`` means "every env starts an episode".
* ``deterministic`` is accepted and ignored: the laws are deterministic.

A baseline uses only what the env exposes publicly: the observation and ``env.unwrapped.config``
(an :class:`~sc_attitude_env.envs.config.AttitudeConfig`), read once by :func:`plant_from_env`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.quaternion import cross
from sc_attitude_env.core.quaternion import quat_mul as qmul
from sc_attitude_env.core.validation import validate_inertia
from sc_attitude_env.core.wheels import validate_axes
from sc_attitude_env.envs.config import AttitudeConfig, Frame, ObsMode
from sc_attitude_env.envs.layout import Layout, core_observation_layout, observation_layout

__all__ = [
    "AttitudePolicy",
    "DEFAULT_CAPACITY_MARGIN",
    "MomentumBudget",
    "PlantModel",
    "WheelArray",
    "Saturation",
    "env_config",
    "plant_from_env",
    "as_gain_matrix",
    "unit_quaternion",
    "cross",
    "qmul",
]


class Saturation(str, enum.Enum):
    """How a torque demand beyond the per-axis bounds is turned into an admissible action."""

    CLIP = "clip"
    """Clip each axis to ``[-1, 1]`` independently (what the env itself does to any action)."""
    SCALE = "scale"
    """Scale the whole normalised vector down by its largest component: keeps the direction."""


@dataclass(frozen=True)
class PlantModel:
    """What a controller may know about the plant: the env's public configuration, as arrays.

    ``inertia`` (3, 3) [kg m^2]; ``max_torque`` (3,) [N m]; ``max_rate`` [rad/s] (observation
    scale of the rates); ``control_dt`` [s]; ``frame``; ``wstar3`` [rad/s] orbital rate (0 in the
    inertial frame); ``gg_coefficient`` ``3 mu/R^3`` [1/s^2] (0 if the gravity gradient is off);
    ``obs_mode``; ``n_substeps`` RK4 steps per control step. With reaction wheels
    (``ScAttitude/ReorientWheels-v0``): ``wheel_axes`` (3, N) nominal spin axes, ``wheel_capacity``
    ``I_w Omega_max`` [N m s] per wheel, ``wheel_initial_momentum`` (N,) ``I_w Omega`` at reset
    [N m s]; ``obs_extra`` the observation entries after the core ones (the wheels' momenta),
    which the laws receive and do not read.
    """

    inertia: NDArray[np.float64]
    max_torque: NDArray[np.float64]
    max_rate: float
    control_dt: float
    frame: Frame
    wstar3: float
    gg_coefficient: float
    obs_mode: ObsMode
    n_substeps: int = 1
    obs_extra: int = 0
    wheel_axes: NDArray[np.float64] | None = None
    wheel_capacity: float = 0.0
    wheel_initial_momentum: NDArray[np.float64] | None = None
    wheel_inertia: float = 0.0
    """Axial inertia ``I_w`` of each wheel [kg m^2] (0 without wheels)."""
    obs_layout: Layout | None = None
    """The env's observation layout (:func:`~sc_attitude_env.envs.layout.observation_layout`);
    None: the core layout followed by ``obs_extra`` unread entries."""

    @property
    def obs_dim(self) -> int:
        if self.obs_layout is not None:
            return self.obs_layout.dim
        return core_observation_layout(self.frame is Frame.ORBITAL).dim + self.obs_extra

    @property
    def wheels(self) -> WheelArray | None:
        """The reaction-wheel array (None: torquers)."""
        if self.wheel_axes is None:
            return None
        return WheelArray(self.wheel_axes, self.wheel_capacity, self.wheel_inertia)

    @classmethod
    def from_config(cls, cfg: AttitudeConfig) -> PlantModel:
        return cls(
            inertia=cfg.inertia_matrix,
            max_torque=cfg.max_torque_array,
            max_rate=float(cfg.max_rate),
            control_dt=float(cfg.control_dt),
            frame=cfg.frame,
            wstar3=float(cfg.wstar3),
            gg_coefficient=float(cfg.gg_coefficient),
            obs_mode=cfg.obs_mode,
            n_substeps=int(cfg.n_substeps),
            obs_extra=cfg.obs_dim - core_observation_layout(cfg.orbital).dim,
            wheel_axes=cfg.wheel_axes_matrix if cfg.n_wheels else None,
            wheel_capacity=float(cfg.wheel_capacity),
            wheel_initial_momentum=np.array(cfg.wheel_initial_momentum, dtype=np.float64) if cfg.n_wheels else None,
            wheel_inertia=float(cfg.wheel_inertia) if cfg.n_wheels else 0.0,
            obs_layout=observation_layout(cfg),
        )


DEFAULT_CAPACITY_MARGIN = 0.9
"""Fraction of each wheel's capacity a momentum-aware law may command (docs/SPEC.md 8.6)."""


@dataclass(frozen=True)
class WheelArray:
    """The nominal reaction-wheel array a law may know: spin axes ``axes`` (3, N) (body axes,
    columns), capacity ``I_w Omega_max`` [N m s] per wheel, axial inertia ``I_w`` [kg m^2]."""

    axes: NDArray[np.float64]
    capacity: float
    inertia: float = 0.0


class MomentumBudget:
    """How much body rate the wheels can absorb (docs/SPEC.md 8.6): a commanded rate ``w_c``
    moves the wheels' momenta relative to the body by ``-G (w_c - w)``,
    ``G = A+ J + I_w A^T`` (N, 3): ``A+ J`` the reaction through the allocation (the wheels take
    ``Delta h = -A+ J Delta w``, exact for the env's pseudo-inverse allocation) and ``I_w A^T``
    the speed relative to the body (``I_w Omega = h - I_w A^T w``). From the observed relative
    momenta ``I_w Omega_now`` (the observation's ``wheel_momentum`` times the capacity) and rate
    ``w``, the momentum the wheels would hold at rest is ``h_rest = I_w Omega_now + G w``, and a
    rate ``w_c`` leaves ``p = h_rest - G w_c`` on the wheels.

    :meth:`scale` returns the largest ``s`` in ``[0, 1]`` with ``|p_k| <= B_k`` for every wheel at
    ``w_c = w_fixed + s w_cmd``, where ``B_k = max(margin * capacity, |p_k(s = 0)|)``: a wheel
    already beyond the margin may not gain momentum, only lose it (``s = 0`` is always allowed).

    Parameters: ``inertia`` (3, 3) [kg m^2] of the body (nominal), ``wheels`` :class:`WheelArray`,
    ``margin`` in (0, 1].
    """

    def __init__(self, inertia: ArrayLike, wheels: WheelArray, margin: float = DEFAULT_CAPACITY_MARGIN) -> None:
        A = validate_axes(np.asarray(wheels.axes, dtype=np.float64).T, "wheel_axes")
        self.capacity = V.positive(wheels.capacity, "wheel_capacity", unit="[N m s]")
        self.wheel_inertia = V.positive(wheels.inertia, "wheel_inertia", allow_zero=True, unit="[kg m^2]")
        self.margin = V.in_range(margin, "capacity_margin", 0.0, 1.0, lo_open=True)
        J = np.asarray(inertia, dtype=np.float64)
        self.n_wheels = A.shape[1]
        self.gain = np.linalg.pinv(A) @ J + self.wheel_inertia * A.T
        """``G`` (N, 3) [N m s per rad/s]."""

    def at_rest(self, wheel_obs: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
        """``h_rest = capacity * wheel_obs + G w`` (n, N) [N m s] from the observation's
        ``wheel_momentum`` entries (n, N) and the body rate (n, 3) [rad/s]."""
        return self.capacity * wheel_obs + w @ self.gain.T

    def scale(
        self, h_rest: NDArray[np.float64], w_fixed: NDArray[np.float64] | None, w_cmd: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Largest ``s`` in ``[0, 1]`` (n,) that keeps ``w_fixed + s w_cmd`` within the budget;
        ``h_rest`` (n, N) from :meth:`at_rest`, ``w_fixed`` (n, 3) or None (zero), ``w_cmd`` (n, 3)."""
        a = h_rest if w_fixed is None else h_rest - w_fixed @ self.gain.T
        return np.clip(self._largest(a, w_cmd @ self.gain.T), 0.0, 1.0)

    def rate_cap(self, axis: ArrayLike, h_rest: ArrayLike | None = None) -> float:
        """Largest rate [rad/s] along the unit ``axis`` within the budget, from ``h_rest`` (N,)
        (default: wheels at rest, zero total momentum)."""
        a = np.zeros((1, self.n_wheels)) if h_rest is None else np.asarray(h_rest, dtype=np.float64).reshape(1, -1)
        b = np.asarray(axis, dtype=np.float64).reshape(1, 3) @ self.gain.T
        return float(self._largest(a, b)[0])

    def _largest(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
        """min over wheels of the largest ``s >= 0`` with ``|a_k - s b_k| <= B_k`` (inf: unbounded)."""
        bound = np.maximum(self.margin * self.capacity, np.abs(a))
        mag = np.abs(b)
        safe = np.where(mag > 0.0, mag, 1.0)
        s = np.where(mag > 0.0, (bound + np.sign(b) * a) / safe, np.inf)
        return np.min(s, axis=1)


def env_config(env: Any) -> AttitudeConfig:
    """The public :class:`AttitudeConfig` of ``env``.

    Accepts an ``AttitudeConfig``, a Gymnasium env (possibly wrapped: ``env.unwrapped.config``),
    a vector env exposing ``config``, or an SB3 ``VecEnv`` (``env.get_attr("config")[0]``; all
    sub-envs are assumed to share the configuration).
    """
    if isinstance(env, AttitudeConfig):
        return env
    for getter in (
        lambda e: e.unwrapped.config,
        lambda e: e.config,
        lambda e: e.get_attr("config")[0],
    ):
        try:
            cfg = getter(env)
        except Exception:  # noqa: BLE001 -- try the next way of reaching the public config
            continue
        if isinstance(cfg, AttitudeConfig):
            return cfg
    raise ValueError(
        f"env must be an AttitudeConfig or an sc_attitude_env env (single, vector or SB3 VecEnv) "
        f"exposing a public `config`, got {type(env).__name__}"
    )


def plant_from_env(env: Any) -> PlantModel:
    """:class:`PlantModel` from an env (see :func:`env_config`)."""
    return PlantModel.from_config(env_config(env))


def _vector3(value: ArrayLike, name: str, *, positive: bool = True) -> NDArray[np.float64]:
    arr = V.float_array(value, name, f"a scalar or 3 values, finite{' and > 0' if positive else ''}")
    if arr.shape == ():
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0.0)):
        rng = "finite and > 0" if positive else "finite"
        raise ValueError(f"{name} must be a scalar or 3 values, {rng}, got {value!r}")
    return arr


def _positive(value: Any, name: str, *, allow_zero: bool = False) -> float:
    return V.positive(value, name, allow_zero=allow_zero)


def as_gain_matrix(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """A symmetric positive-definite (3, 3) gain from a scalar ``k`` (``k I``), 3 diagonal entries or a matrix."""
    arr = V.float_array(value, name, "a scalar, 3 diagonal values or a symmetric 3x3 matrix")
    if not np.all(np.isfinite(arr)):  # before expanding a scalar: inf * 0 would warn and give NaN
        raise ValueError(f"{name} must be finite: a scalar, 3 diagonal values or a symmetric 3x3 matrix, got {value!r}")
    if arr.shape == ():
        arr = float(arr) * np.eye(3)
    elif arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must be a scalar, 3 diagonal values or a symmetric 3x3 matrix, got {value!r}")
    scale = float(np.max(np.abs(arr)))
    if scale == 0.0 or not np.allclose(arr / scale, arr.T / scale, rtol=0.0, atol=1e-12):
        raise ValueError(f"{name} must be symmetric positive definite, got {arr.tolist()}")
    if not np.array_equal(arr, arr.T):  # an exactly symmetric gain is kept as given (no overflow)
        arr = 0.5 * (arr + arr.T)
    if np.linalg.eigvalsh(arr / scale)[0] <= 0.0:
        raise ValueError(f"{name} must be symmetric positive definite (eigenvalues > 0), got {arr.tolist()}")
    return arr


def unit_quaternion(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """Normalise ``(n, 4)`` quaternions; a (near-)zero row becomes the identity (no NaN from any input)."""
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    ok = norm > 1e-12
    out = np.where(ok, d / np.where(ok, norm, 1.0), 0.0)
    out[~ok[:, 0], 0] = 1.0
    return out


def per_env_state(state: Any, n: int, kind: type) -> NDArray[np.object_]:
    """A copy of the ``(n,)`` object array of per-env records (``kind`` or None) that ``predict``
    returned as its ``state``; a fresh all-None array for ``state=None``. Raises ``ValueError``
    naming ``state`` for anything else."""
    if state is None:
        return np.empty(n, dtype=object)
    records = np.array(state, dtype=object).reshape(-1)
    if records.shape != (n,) or not all(r is None or isinstance(r, kind) for r in records):
        raise ValueError(
            f"state must be None or the (n_envs,) array of {kind.__name__} returned by predict, got {state!r}"
        )
    return records.copy()


class AttitudePolicy:
    """Base class of the scripted baselines: the SB3 ``predict`` protocol around a torque law.

    Subclasses implement :meth:`torque` (the physical control law, N m, unsaturated) on a batch
    of observations; the base class validates the observation, handles single vs batched input,
    ``state``/``episode_start`` bookkeeping, and normalises and saturates the torque.

    Parameters common to all baselines: ``inertia`` (3 moments or (3, 3)) [kg m^2],
    ``max_torque`` (scalar or (3,)) [N m], ``max_rate`` [rad/s] (the env's rate scale in the
    observation), ``saturation`` (:class:`Saturation`).
    """

    #: env kwargs a baseline needs beyond the defaults (``gym.make(id, **required_env_kwargs)``).
    required_env_kwargs: dict[str, Any] = {}
    #: frames the law is defined for.
    frames: tuple[Frame, ...] = (Frame.INERTIAL,)
    #: True if the law only applies to episodes that start at rest (a planned slew).
    rest_to_rest_only: bool = False
    #: True if the law limits its commanded momentum on an env with wheels (docs/SPEC.md 8.6):
    #: :meth:`plant_arguments` then passes ``wheels`` (:class:`WheelArray`) to the constructor.
    momentum_aware: bool = False

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        *,
        frame: Frame | str = Frame.INERTIAL,
        saturation: Saturation | str = Saturation.CLIP,
    ) -> None:
        self.inertia = validate_inertia(inertia)
        self.max_torque = _vector3(max_torque, "max_torque")
        self.max_rate = _positive(max_rate, "max_rate")
        try:
            self.frame = Frame(frame)
        except ValueError:
            raise ValueError(f"frame must be one of {[f.value for f in Frame]}, got {frame!r}") from None
        if self.frame not in self.frames:
            raise ValueError(
                f"{type(self).__name__} is defined for frame(s) {[f.value for f in self.frames]}, "
                f"got {self.frame.value!r}"
            )
        try:
            self.saturation = Saturation(saturation)
        except ValueError:
            raise ValueError(f"saturation must be one of {[s.value for s in Saturation]}, got {saturation!r}") from None
        self.obs_layout = core_observation_layout(self.frame is Frame.ORBITAL)
        self.obs_dim = self.obs_layout.dim
        self.momentum: MomentumBudget | None = None

    def limit_momentum(self, wheels: WheelArray | None, margin: float = DEFAULT_CAPACITY_MARGIN) -> None:
        """Make a momentum-aware law (docs/SPEC.md 8.6) keep its commanded body momentum within
        ``margin`` of the wheels' capacity (None: no limit). Needs the observation's
        ``wheel_momentum`` entries (:meth:`use_observation_layout` of an env with wheels)."""
        margin = V.in_range(margin, "capacity_margin", 0.0, 1.0, lo_open=True)  # also without wheels
        self.momentum = None if wheels is None else MomentumBudget(self.inertia, wheels, margin)

    def use_observation_layout(self, layout: Layout) -> None:
        """Read observations through ``layout`` (the env's ``obs_layout``): the law's entries by
        name, everything else (wheel momenta a law does not use, the observation history)
        accepted and unread. ``ValueError`` if a field the law needs is missing or has another size."""
        if not isinstance(layout, Layout):
            raise ValueError(f"layout must be an observation Layout (env.unwrapped.obs_layout), got {layout!r}")
        need = core_observation_layout(self.frame is Frame.ORBITAL)
        for f in need.fields:
            if f.name not in layout or layout.size(f.name) != f.size:
                raise ValueError(
                    f"{type(self).__name__} ({self.frame.value} frame) reads the observation field {f.name!r} "
                    f"({f.size} entries); the env's observation layout is {layout!r}"
                )
        self.obs_layout = layout
        self.obs_dim = layout.dim

    # ---------------------------------------------------------------- construction from an env
    @classmethod
    def from_env(cls, env: Any, **kwargs: Any) -> Any:
        """Build from the env's public config (see :func:`env_config`); ``kwargs`` (gains, options) as the
        constructor. Raises ``ValueError`` if the env's frame or ``obs_mode`` does not suit the law."""
        plant = plant_from_env(env)
        cls._check_plant(plant)
        return cls.from_plant(plant, **kwargs)

    @classmethod
    def from_plant(cls, plant: PlantModel, **kwargs: Any) -> Any:
        """Build from a :class:`PlantModel`: the plant arguments of :meth:`plant_arguments`, then ``kwargs``."""
        args, plant_kwargs = cls.plant_arguments(plant)
        policy = cls(*args, **plant_kwargs, **kwargs)
        if plant.obs_layout is not None:
            policy.use_observation_layout(plant.obs_layout)
        else:  # a hand-made plant: the core entries, then obs_extra unread ones
            policy.obs_dim = plant.obs_dim
        return policy

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """The constructor's positional and keyword arguments that come from the plant.

        Every baseline takes ``(inertia, max_torque, max_rate)`` (and a momentum-aware one
        ``wheels`` on an env with wheels); a subclass whose constructor needs more of the plant
        (the control step, the orbit) extends this, and nothing else.
        """
        kwargs = {"wheels": plant.wheels} if cls.momentum_aware and plant.wheels is not None else {}
        return (plant.inertia, plant.max_torque, plant.max_rate), kwargs

    @classmethod
    def _check_plant(cls, plant: PlantModel) -> None:
        """Raise ``ValueError`` if the env's configuration does not suit the law."""
        if plant.frame not in cls.frames:
            raise ValueError(
                f"{cls.__name__} is defined for frame(s) {[f.value for f in cls.frames]}; the env's frame is "
                f"{plant.frame.value!r}"
            )
        want = cls.required_env_kwargs.get("obs_mode")
        if want is not None and plant.obs_mode is not ObsMode(want):
            raise ValueError(
                f"{cls.__name__} needs the env created with obs_mode={ObsMode(want).value!r} "
                f"(e.g. gym.make(id, obs_mode={ObsMode(want).value!r})); the env's obs_mode is {plant.obs_mode.value!r}"
            )

    # ---------------------------------------------------------------- the law (subclasses)
    def torque(
        self, obs: NDArray[np.float64], state: Any, episode_start: NDArray[np.bool_]
    ) -> tuple[NDArray[np.float64], Any]:
        """Control torque ``(n, 3)`` [N m] (before saturation) for observations ``(n, obs_dim)``.

        ``state`` is the previous memory (``None`` at the first call) and ``episode_start`` a
        ``(n,)`` bool array; returns the torque and the new memory.
        """
        raise NotImplementedError

    # ---------------------------------------------------------------- the SB3 protocol
    def predict(
        self,
        observation: ArrayLike,
        state: Any = None,
        episode_start: ArrayLike | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """SB3 ``predict``: normalised, saturated float32 torque for one or a batch of observations."""
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        if single:
            obs = obs[None, :]
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(
                f"observation must have shape ({self.obs_dim},) or (n_envs, {self.obs_dim}) for the "
                f"{self.frame.value} frame, got {np.shape(observation)}"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError(f"observation must be finite, got {np.asarray(observation).tolist()}")
        n = obs.shape[0]
        if state is None:
            starts = np.ones(n, dtype=np.bool_)
        elif episode_start is None:
            starts = np.zeros(n, dtype=np.bool_)
        else:
            starts = np.broadcast_to(np.asarray(episode_start, dtype=np.bool_).reshape(-1), (n,)).copy()
        torque, new_state = self.torque(obs, state, starts)
        return self.normalise(torque, single), new_state

    def normalise(self, torque: NDArray[np.float64], single: bool = False) -> NDArray[np.float32]:
        """Torque ``(n, 3)`` [N m] -> action ``u = M / max_torque`` saturated to ``[-1, 1]`` (float32)."""
        u = torque / self.max_torque
        u = np.where(np.isfinite(u), u, 0.0)  # defensive: a law never returns NaN from finite input
        if self.saturation is Saturation.SCALE:
            peak = np.max(np.abs(u), axis=-1, keepdims=True)
            u = u / np.maximum(peak, 1.0)
        u = np.clip(u, -1.0, 1.0).astype(np.float32)
        return u[0] if single else u

    # ---------------------------------------------------------------- observation helpers
    def split(self, obs: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
        """Named parts of a batch of observations, rates in rad/s and the quaternion normalised.

        ``d`` (n, 4), ``w_rel`` (n, 3) [rad/s]; orbital frame also ``s2``, ``s3`` (n, 3) (unit).
        """
        lay = self.obs_layout
        out = {"d": unit_quaternion(obs[:, lay.error_quaternion]), "w_rel": obs[:, lay.rate] * self.max_rate}
        if self.frame is Frame.ORBITAL:
            out["s2"] = obs[:, lay.local_vertical]
            out["s3"] = obs[:, lay.orbit_normal]
        if "wheel_momentum" in lay:
            out["wheel_momentum"] = obs[:, lay.wheel_momentum]
        return out

    def momentum_scale(
        self, parts: dict[str, NDArray[np.float64]], w: NDArray[np.float64], w_fixed, w_cmd: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """(n,) factor in ``[0, 1]`` on the commanded rate ``w_cmd`` (on top of ``w_fixed``) that
        keeps the wheels within the budget (:class:`MomentumBudget`); ones without a limit."""
        if self.momentum is None:
            return np.ones(w.shape[0])
        if "wheel_momentum" not in parts:
            raise ValueError(
                f"{type(self).__name__} limits the wheel momentum but the observation has no 'wheel_momentum' "
                f"field (layout {self.obs_layout!r}); build it with from_env on the wheel env"
            )
        h_rest = self.momentum.at_rest(parts["wheel_momentum"], w)
        return self.momentum.scale(h_rest, w_fixed, w_cmd)

    def gyroscopic(self, w: NDArray[np.float64]) -> NDArray[np.float64]:
        """``w x (J w)`` (n, 3) [N m]."""
        return cross(w, w @ self.inertia.T)

    def __repr__(self) -> str:
        name = type(self).__name__
        return f"{name}(inertia={np.round(self.inertia, 6).tolist()}, max_torque={self.max_torque.tolist()})"
