"""Environment configuration: one frozen dataclass, validated once, overridable by ``gym.make`` kwargs.

Every field has its unit in its doc. ``AttitudeConfig(**kwargs)`` raises ``ValueError`` naming the
field and its accepted range for any bad value, and for unknown field names.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.dynamics import MU_EARTH, gravity_gradient_coefficient, orbital_rate
from sc_attitude_env.core.quaternion import as_quaternion
from sc_attitude_env.core.validation import UnknownOptionError, validate_inertia

_float_array = V.float_array

__all__ = ["Frame", "ObsMode", "AttitudeConfig", "UnknownOptionError", "validate_inertia", "make_config", "R_EARTH"]

R_EARTH = 6_378_137.0
"""Earth's equatorial radius [m] (WGS 84): the smallest ``orbit_radius`` accepted with Earth's ``mu``."""


class Frame(str, Enum):
    """Reference frame of the attitude ``L`` and of the target."""

    INERTIAL = "inertial"
    """Inertial frame: ``w* = 0``, no gravity gradient."""
    ORBITAL = "orbital"
    """Orbital (LVLH) frame of a circular orbit, rotating at ``w*3 = -sqrt(mu/R^3)``."""


class ObsMode(str, Enum):
    """How the error quaternion enters the observation."""

    INVARIANT = "invariant"
    """``d = conj(L_S) (x) L`` canonicalised to ``d0 >= 0``: ``L`` and ``-L`` observe the same."""
    SIGNED = "signed"
    """``d`` with the sign of the propagated quaternion (not invariant). Only a controller that is
    defined on quaternions rather than attitudes needs it: the unwinding law (14)."""


def _positive(name: str, value: Any, *, integer: bool = False, allow_zero: bool = False) -> float:
    if integer:
        return V.integer(value, name, lo=0 if allow_zero else 1)
    return V.positive(value, name, allow_zero=allow_zero)


def _enum(cls: type[Enum], name: str, value: Any) -> Enum:
    try:
        return cls(value)
    except ValueError:
        choices = ", ".join(repr(m.value) for m in cls)
        raise ValueError(f"{name} must be one of {choices}, got {value!r}") from None


def _tuple(value: Any) -> Any:
    """Arrays and lists -> nested tuples, so the frozen config stays hashable and comparable."""
    if value is None:
        return None
    arr = np.asarray(value, dtype=np.float64)
    return tuple(map(tuple, arr)) if arr.ndim == 2 else tuple(arr.tolist())


@dataclass(frozen=True)
class AttitudeConfig:
    """Parameters of one attitude-control task (all SI units; angles in rad).

    Vectors are stored as tuples; use the ``*_array`` properties for NumPy arrays.
    """

    frame: Frame = Frame.INERTIAL
    """Reference frame: ``"inertial"`` or ``"orbital"`` (LVLH, circular orbit)."""
    inertia: tuple = (40.0, 20.0, 30.0)
    """Inertia [kg m^2]: 3 principal moments (body axes are principal) or a full 3x3 matrix."""
    max_torque: tuple = (1.0, 1.0, 1.0)
    """Per-axis control torque bounds ``M_max,i`` [N m], > 0; the action is scaled by them."""
    control_dt: float = 0.2
    """Control step [s]: the torque is held constant over it (zero-order hold)."""
    n_substeps: int = 2
    """RK4 steps per control step; the integration step is ``control_dt / n_substeps``."""
    orbit_radius: float = 7_070_000.0
    """Circular-orbit radius R [m] (orbital frame only; Volosov & Shevchenko (2017) uses 7070 km)."""
    gravity_gradient: bool = True
    """Apply the gravity-gradient torque (orbital frame only; ignored in the inertial frame)."""
    mu: float = MU_EARTH
    """Gravitational parameter [m^3/s^2]."""
    target: tuple | None = None
    """Fixed target quaternion ``L_S`` (relative to the reference frame), or None: uniform on SO(3)."""
    initial_attitude: tuple | None = None
    """Fixed initial quaternion, or None: random (see ``initial_angle``)."""
    initial_angle: tuple | None = None
    """``(min, max)`` [rad] of the initial error angle (random axis), or None: uniform on SO(3)."""
    initial_rate: float = 0.0
    """Initial rate relative to the reference frame, uniform per axis in ``[-x, x]`` [rad/s]."""
    max_rate: float = 1.0
    """Rate bound [rad/s]: ``|w_rel|`` above it terminates (failure); also the observation scale."""
    success_angle: float = math.radians(1.0)
    """Success tolerance on the error angle [rad]."""
    success_rate: float = math.radians(0.5)
    """Success tolerance on ``|w_rel|`` [rad/s]."""
    hold_time: float = 2.0
    """Both tolerances must hold this long [s] for success (terminates the episode)."""
    reward_angle: float = 1.0
    """Weight of ``-theta/pi`` per step."""
    reward_rate: float = 0.1
    """Weight of ``-min(|w_rel|/max_rate, 1)`` per step."""
    reward_torque: float = 0.05
    """Weight of ``-sum|u_i|/3`` per step (``u`` the normalised torque, a fuel proxy)."""
    reward_success: float = 10.0
    """Bonus on the step that completes the hold (success)."""
    reward_failure: float = 10.0
    """Penalty on the step that exceeds ``max_rate`` (failure)."""
    obs_mode: ObsMode = ObsMode.INVARIANT
    """``"invariant"`` (default) or ``"signed"`` error quaternion, see :class:`ObsMode`."""
    disturbance_body_bias: tuple = (0.0, 0.0, 0.0)
    """Constant body-fixed disturbance torque ``b_body`` [N m], body axes (SPEC 8.3: a residual
    dipole or a thruster leak); added to the control torque. Default 0: off (compiled out)."""

    _inertia: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731  (frozen dataclass)
        put("frame", _enum(Frame, "frame", self.frame))
        put("obs_mode", _enum(ObsMode, "obs_mode", self.obs_mode))
        J = validate_inertia(self.inertia)
        put("_inertia", J)
        put("inertia", _tuple(np.diag(J) if np.count_nonzero(J - np.diag(np.diag(J))) == 0 else J))
        mt = _float_array(self.max_torque, "max_torque", "3 finite bounds > 0 [N m]")
        if mt.shape == ():
            mt = np.full(3, float(mt))
        if mt.shape != (3,) or not np.all(np.isfinite(mt)) or np.any(mt <= 0.0):
            raise ValueError(f"max_torque must be 3 finite bounds > 0 [N m], got {self.max_torque!r}")
        put("max_torque", _tuple(mt))
        bb = _float_array(self.disturbance_body_bias, "disturbance_body_bias", "3 finite torques [N m]")
        if bb.shape != (3,) or not np.all(np.isfinite(bb)):
            raise ValueError(
                f"disturbance_body_bias must be 3 finite torques [N m] (body axes), got {self.disturbance_body_bias!r}"
            )
        put("disturbance_body_bias", _tuple(bb + 0.0))  # + 0.0: -0.0 -> 0.0
        put("control_dt", _positive("control_dt", self.control_dt))
        put("n_substeps", _positive("n_substeps", self.n_substeps, integer=True))
        put("orbit_radius", _positive("orbit_radius", self.orbit_radius))
        put("mu", _positive("mu", self.mu))
        if self.mu == MU_EARTH and self.orbit_radius < R_EARTH:
            raise ValueError(
                f"orbit_radius must be >= Earth's radius {R_EARTH:.0f} m (with Earth's mu), got {self.orbit_radius!r}"
            )
        if not isinstance(self.gravity_gradient, (bool, np.bool_)):
            raise ValueError(f"gravity_gradient must be True or False, got {self.gravity_gradient!r}")
        put("gravity_gradient", bool(self.gravity_gradient))
        for name in ("target", "initial_attitude"):
            value = getattr(self, name)
            if value is not None:
                q = as_quaternion(value, name)
                if q.shape != (4,):
                    raise ValueError(f"{name} must be one quaternion (4,), got shape {q.shape}")
                put(name, _tuple(q))
        if self.initial_angle is not None:
            a = _float_array(self.initial_angle, "initial_angle", "(min, max) [rad]")
            if a.shape != (2,) or not np.all(np.isfinite(a)) or not (0.0 <= a[0] <= a[1] <= math.pi):
                raise ValueError(
                    f"initial_angle must be (min, max) with 0 <= min <= max <= pi [rad], got {self.initial_angle!r}"
                )
            put("initial_angle", _tuple(a))
        put("initial_rate", _positive("initial_rate", self.initial_rate, allow_zero=True))
        for name in ("max_rate", "success_angle", "success_rate"):
            put(name, _positive(name, getattr(self, name)))
        if self.success_angle > math.pi:
            raise ValueError(
                f"success_angle must be in (0, pi] rad (an error angle is at most pi), got {self.success_angle!r}"
            )
        if self.success_rate >= self.max_rate:
            raise ValueError(
                f"success_rate must be < max_rate = {self.max_rate!r} rad/s (else success needs a failing rate), "
                f"got {self.success_rate!r}"
            )
        put("hold_time", _positive("hold_time", self.hold_time, allow_zero=True))
        for name in ("reward_angle", "reward_rate", "reward_torque", "reward_success", "reward_failure"):
            put(name, _positive(name, getattr(self, name), allow_zero=True))
        # RK4 is accurate for a rotation of well under 1 rad per integration step and diverges near
        # 2.8 rad: bound the step by the largest inertial rate an episode can reach before it fails,
        # |w| <= |w_rel| + |w*| <= max_rate + |w*3| (w*3 = 0 in the inertial frame).
        h = self.control_dt / self.n_substeps
        ws = abs(self.wstar3)
        if (self.max_rate + ws) * h > 1.0:
            orbit = f" + |w*3| {ws:.4g}" if ws else ""
            raise ValueError(
                f"(max_rate + |w*3|) * control_dt / n_substeps must be <= 1 rad per RK4 step, got "
                f"({self.max_rate}{orbit}) * {self.control_dt} / {self.n_substeps} = {(self.max_rate + ws) * h:.3g}: "
                "raise n_substeps or lower control_dt or max_rate" + (" (or raise orbit_radius)" if ws else "")
            )
        if self.initial_rate * math.sqrt(3.0) >= self.max_rate:
            raise ValueError(
                f"initial_rate must be < max_rate/sqrt(3) = {self.max_rate / math.sqrt(3.0):.4g} rad/s "
                f"so that no episode starts failed, got {self.initial_rate!r}"
            )

    # -- derived quantities (not fields) -------------------------------------------------------
    @property
    def inertia_matrix(self) -> np.ndarray:
        """(3, 3) inertia [kg m^2] (a copy)."""
        return self._inertia.copy()

    @property
    def max_torque_array(self) -> np.ndarray:
        """(3,) torque bounds [N m]."""
        return np.array(self.max_torque)

    @property
    def orbital(self) -> bool:
        return self.frame is Frame.ORBITAL

    @property
    def wstar3(self) -> float:
        """Orbital rate ``w*3`` [rad/s] (``< 0``; 0 in the inertial frame)."""
        return orbital_rate(self.orbit_radius, self.mu) if self.orbital else 0.0

    @property
    def gg_coefficient(self) -> float:
        """``3 mu/R^3`` [1/s^2] if the gravity gradient is applied, else 0."""
        if not (self.orbital and self.gravity_gradient):
            return 0.0
        return gravity_gradient_coefficient(self.orbit_radius, self.mu)

    @property
    def obs_dim(self) -> int:
        """Observation size: ``layout.observation_layout(self).dim`` (7 in the inertial frame:
        d, w_rel; 13 in the orbital frame: d, w_rel, s2, s3; plus the enabled effects' entries)."""
        from sc_attitude_env.envs.layout import observation_layout

        return observation_layout(self).dim

    def replace(self, **changes: Any) -> AttitudeConfig:
        """A validated copy with some fields changed (unknown names raise :class:`UnknownOptionError`)."""
        return make_config(self, **changes)


_FIELDS = tuple(f.name for f in dataclasses.fields(AttitudeConfig) if f.init)


def _check_fields(kwargs: dict) -> None:
    hint = (
        " (max_episode_steps is an argument of gym.make / gym.make_vec / the vector env, not a config field)"
        if "max_episode_steps" in kwargs
        else ""
    )
    V.check_options(kwargs, _FIELDS, hint)


def _wrap_init(init):
    """``AttitudeConfig(foo=1)`` raises :class:`UnknownOptionError` (the generated ``__init__``
    would raise a bare ``TypeError``); the signature stays the dataclass's (``__wrapped__``)."""

    @functools.wraps(init)
    def __init__(self, *args, **kwargs):
        _check_fields(kwargs)
        init(self, *args, **kwargs)

    return __init__


AttitudeConfig.__init__ = _wrap_init(AttitudeConfig.__init__)


def make_config(base: AttitudeConfig | None = None, **overrides: Any) -> AttitudeConfig:
    """``base`` with ``overrides`` applied; unknown names raise :class:`UnknownOptionError` (a
    ``TypeError`` and a ``ValueError``) listing the valid ones."""
    _check_fields(overrides)
    values = {} if base is None else {k: getattr(base, k) for k in _FIELDS}
    values.update(overrides)
    return AttitudeConfig(**values)
