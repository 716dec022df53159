"""Environment configuration: one frozen dataclass, validated once, overridable by ``gym.make`` kwargs.

Every field has its unit in its doc. ``AttitudeConfig(**kwargs)`` raises ``ValueError`` naming the
field and its accepted range for any bad value, and for unknown field names.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.dynamics import MU_EARTH, gravity_gradient_coefficient, orbital_rate
from sc_attitude_env.core.quaternion import as_quaternion
from sc_attitude_env.core.sensors import gyro_coefficients
from sc_attitude_env.core.validation import UnknownOptionError, validate_inertia
from sc_attitude_env.core.wheels import ISOTROPIC_PYRAMID_ELEVATION, orthogonal_axes, pyramid_axes, validate_axes

_float_array = V.float_array

__all__ = [
    "Frame",
    "ObsMode",
    "WheelLayout",
    "FaultKind",
    "AttitudeConfig",
    "UnknownOptionError",
    "validate_inertia",
    "make_config",
    "R_EARTH",
]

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


class WheelLayout(str, Enum):
    """How the control torque is produced."""

    NONE = "none"
    """No wheels: ideal torquers apply ``M_c`` to the body directly (the v0 envs)."""
    ORTHOGONAL = "orthogonal"
    """Three reaction wheels along the body axes."""
    PYRAMID = "pyramid"
    """Four wheels in a pyramid about body ``z`` (``wheel_pyramid_angle``), SPEC 8.1."""
    CUSTOM = "custom"
    """Wheels along the spin axes given in ``wheel_axes``."""


class FaultKind(str, Enum):
    """What a failed actuator delivers."""

    OFF = "off"
    """Exactly zero torque."""
    STUCK = "stuck"
    """Exactly ``fault_stuck_level`` times its torque bound."""


MAX_SUBSTEPS = 1_000_000
"""Largest ``n_substeps`` and ``star_tracker_period`` (counts the kernel loops over or compares)."""
MAX_BUFFER_STEPS = 1_000
"""Largest ``actuator_delay`` and ``history_length``: each adds that many steps to every state
row (and the history to every observation)."""
MAX_ORBIT_RADIUS = sys.float_info.max ** (1.0 / 3.0) / 2.0
"""Largest ``orbit_radius`` [m] (about 2.8e102): ``R^3`` in ``sqrt(mu/R^3)`` stays finite."""


def _positive(
    name: str, value: Any, *, integer: bool = False, allow_zero: bool = False, hi: int | None = None
) -> float:
    if integer:
        return V.integer(value, name, lo=0 if allow_zero else 1, hi=hi)
    return V.positive(value, name, allow_zero=allow_zero)


def _divisor(name: str, value: Any, unit: str = "") -> float:
    """A finite number > 0 the physics divides by (its reciprocal finite too)."""
    return V.divisor(value, name, unit)


def _finite_derived(what: str, value: float, fields: str) -> None:
    """A constant derived from several fields must be finite (float64), else ``ValueError`` naming them."""
    if not math.isfinite(value):
        raise ValueError(f"{fields} are too large together: {what} must be finite in float64, got {value!r}")


def _fraction(name: str, value: Any, *, closed: bool) -> float:
    """A probability in [0, 1] (``closed``) or [0, 1)."""
    v = V.finite(value, name)
    if not (0.0 <= v <= 1.0 if closed else 0.0 <= v < 1.0):
        raise ValueError(f"{name} must be in [0, 1{']' if closed else ')'}, got {value!r}")
    return v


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
    """Parameters of one attitude-control task (SI units, angles in rad; the one exception is
    ``star_tracker_sigma`` [arcsec]).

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
    """RK4 steps per control step (integer in [1, 1e6]); the integration step is ``control_dt / n_substeps``."""
    orbit_radius: float = 7_070_000.0
    """Circular-orbit radius R [m] (orbital frame only; Volosov & Shevchenko (2017) uses 7070 km);
    at most ``MAX_ORBIT_RADIUS`` (~2.8e102 m: ``R^3`` finite)."""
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

    # --- reaction wheels (docs/SPEC.md 8.1); used only when wheels != "none" -------------------
    wheels: WheelLayout = WheelLayout.NONE
    """Actuator: ``"none"`` (torquers), ``"orthogonal"``, ``"pyramid"`` or ``"custom"`` wheels."""
    wheel_axes: tuple | None = None
    """Spin axes (N, 3) in body axes, ``N = 3`` or ``4`` in the envs, spanning 3-D (``wheels="custom"``
    only; a named layout fills it in)."""
    wheel_pyramid_angle: float = ISOTROPIC_PYRAMID_ELEVATION
    """Elevation of the pyramid's spin axes above the body ``xy`` plane [rad], in (0, pi/2);
    default 35.26 deg: the isotropic pyramid (axes 54.74 deg from ``z``)."""
    wheel_inertia: float = 0.02
    """Axial inertia ``I_w`` of each wheel [kg m^2], > 0."""
    wheel_max_torque: float = 1.0
    """Motor torque bound ``u_max`` per wheel [N m], > 0."""
    wheel_max_speed: float = 400.0
    """Speed bound ``Omega_max`` relative to the body [rad/s], > 0; capacity ``I_w Omega_max``."""
    wheel_friction_viscous: float = 0.0
    """Viscous friction coefficient ``c_v`` [N m s/rad], >= 0."""
    wheel_friction_coulomb: float = 0.0
    """Coulomb friction torque ``c_c`` [N m], >= 0 (smoothed as ``c_c tanh(Omega/Omega_c)``)."""
    wheel_friction_speed: float = 1.0
    """Width ``Omega_c`` of the Coulomb friction's ``tanh`` [rad/s], > 0."""
    wheel_initial_momentum: Any = 0.0
    """Wheel momentum relative to the body ``I_w Omega_k`` at reset [N m s]: one value for all
    wheels or one per wheel (N,) (the centre of the draw below)."""
    wheel_initial_momentum_spread: float = 0.0
    """Half-width of a uniform draw per wheel and episode around ``wheel_initial_momentum``
    [N m s], >= 0 (0: fixed)."""

    # --- disturbance torques (docs/SPEC.md 8.3), drawn per episode ------------------------------
    disturbance_body: Any = (0.0, 0.0)
    """Magnitude range ``(lo, hi)`` [N m] of the body-fixed bias (random direction); one number
    ``x`` means ``(x, x)``; ``(0, 0)`` off."""
    disturbance_reference: Any = (0.0, 0.0)
    """Magnitude range [N m] of the bias fixed in the reference frame (random direction)."""
    disturbance_periodic_1: Any = (0.0, 0.0)
    """Magnitude range [N m] of ``c_1`` in ``c_1 sin(n t + phi_1)``, ``n = sqrt(mu/R^3)``
    (random direction, a random phase per axis)."""
    disturbance_periodic_2: Any = (0.0, 0.0)
    """Magnitude range [N m] of ``c_2`` in ``c_2 sin(2 n t + phi_2)``."""

    # --- model uncertainty (docs/SPEC.md 8.5), drawn per episode --------------------------------
    inertia_uncertainty: float = 0.0
    """``eps`` in [0, 1): principal moments scaled by ``U(1 - eps, 1 + eps)`` each."""
    inertia_product_uncertainty: float = 0.0
    """``p`` in [0, 1]: products of inertia ``U(-p, p)`` times the mean moment (redrawn until physical)."""
    torque_authority_min: float = 1.0
    """``a_lo`` in (0, 1]: delivered torque scaled by ``U(a_lo, 1)`` (torquers or wheel motors)."""
    wheel_capacity_min: float = 1.0
    """In (0, 1]: each episode's wheel speed limit scaled by ``U(x, 1)`` (capacity likewise)."""
    misalignment_max: float = 0.0
    """``delta_max`` [rad] in [0, pi/2]: actuator axes turned by a fixed rotation of angle
    ``U(0, delta_max)`` about a random axis."""
    # -- sensors (SPEC 8.4; all zero: the observation is computed from the true state) ------------
    star_tracker_sigma: tuple = (0.0, 0.0, 0.0)
    """Star-tracker noise, per body axis [arcsec] (>= 0; one number: all axes): the measured
    attitude is ``L (x) dq(eta)``, ``eta ~ N(0, diag(sigma^2))``. All 0: the true attitude."""
    star_tracker_period: int = 1
    """Control steps between star-tracker updates (integer in [1, 1e6]); the last measurement is held between."""
    star_tracker_dropout: float = 0.0
    """Probability in [0, 1) that an update is lost (the last measurement is held)."""
    gyro_arw: float = 0.0
    """Gyro angle random walk ``sigma_v`` [rad/s^(1/2)] (>= 0)."""
    gyro_rrw: float = 0.0
    """Gyro rate random walk ``sigma_u`` of the bias [rad/s^(3/2)] (>= 0)."""
    gyro_bias_sigma: float = 0.0
    """Standard deviation of the initial gyro bias per axis, drawn per episode [rad/s] (>= 0)."""

    # -- actuator dynamics and faults (SPEC 8.2; all off by default) ----------------------------------
    actuator_lag: float = 0.0
    """First-order lag time constant ``tau`` of each actuator [s] (>= 0; 0: none)."""
    actuator_delay: int = 0
    """Pure delay of the command [control steps] (integer in [0, 1000])."""
    fault_probability: float = 0.0
    """Probability in [0, 1] that an episode has an actuator fault."""
    fault_actuator: int | None = None
    """Index of the failed actuator (torque axis 0-2, or wheel), or None: drawn uniformly."""
    fault_time: tuple = (0.0, 50.0)
    """Fault time ``t_f`` [s]: one number (fixed) or ``(min, max)`` (uniform per episode), >= 0;
    rounded up to a control step boundary."""
    fault_mode: FaultKind = FaultKind.OFF
    """``"off"`` (the failed actuator delivers zero) or ``"stuck"`` (a fixed torque)."""
    fault_stuck_level: float = 0.5
    """Torque of a stuck actuator as a fraction of its bound, in [-1, 1] (``fault_mode="stuck"``)."""

    # -- observation --------------------------------------------------------------------------------
    history_length: int = 0
    """Past steps appended to the observation (integer in [0, 1000]): the ``k`` previous observations and
    the ``k`` previous actions (newest first), after the current observation. 0: none."""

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
        put("control_dt", _divisor("control_dt", self.control_dt, "[s]"))
        put("n_substeps", _positive("n_substeps", self.n_substeps, integer=True, hi=MAX_SUBSTEPS))
        radius = V.in_range(self.orbit_radius, "orbit_radius", 0.0, MAX_ORBIT_RADIUS, lo_open=True, unit="[m]")
        put("orbit_radius", radius)
        put("mu", _positive("mu", self.mu))
        with np.errstate(over="ignore"):
            fuel_step = float(np.sum(mt)) * self.control_dt
        _finite_derived("the fuel of one step, sum(max_torque) * control_dt", fuel_step, "max_torque and control_dt")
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
        put("max_rate", _divisor("max_rate", self.max_rate, "[rad/s]"))
        for name in ("success_angle", "success_rate"):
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
        # the per-step terms (a theta/pi <= a pi/pi, c sum|u|/3 <= 3 c/3) and the bounds stay finite
        a, b, c = self.reward_angle, self.reward_rate, self.reward_torque
        bound = math.pi * a + b + 3.0 * c + self.reward_failure + self.reward_success
        _finite_derived(
            "the reward's bounds, pi * reward_angle + reward_rate + 3 * reward_torque + reward_failure "
            "+ reward_success",
            bound,
            "reward_angle, reward_rate, reward_torque, reward_failure and reward_success",
        )
        _validate_wheels(self, put)
        _validate_disturbance(self, put)
        _validate_uncertainty(self, put)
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
        self._validate_sensors_actuators(put)
        if self.initial_rate * math.sqrt(3.0) >= self.max_rate:
            raise ValueError(
                f"initial_rate must be < max_rate/sqrt(3) = {self.max_rate / math.sqrt(3.0):.4g} rad/s "
                f"so that no episode starts failed, got {self.initial_rate!r}"
            )

    def _validate_sensors_actuators(self, put) -> None:
        st = _float_array(self.star_tracker_sigma, "star_tracker_sigma", "3 finite values >= 0 [arcsec]")
        if st.shape == ():
            st = np.full(3, float(st))
        if st.shape != (3,) or not np.all(np.isfinite(st)) or np.any(st < 0.0):
            raise ValueError(
                f"star_tracker_sigma must be 3 finite values >= 0 [arcsec], got {self.star_tracker_sigma!r}"
            )
        put("star_tracker_sigma", _tuple(st))
        put(
            "star_tracker_period",
            _positive("star_tracker_period", self.star_tracker_period, integer=True, hi=MAX_SUBSTEPS),
        )
        put("star_tracker_dropout", _fraction("star_tracker_dropout", self.star_tracker_dropout, closed=False))
        for name in ("gyro_arw", "gyro_rrw", "gyro_bias_sigma", "actuator_lag"):
            put(name, _positive(name, getattr(self, name), allow_zero=True))
        with np.errstate(over="ignore"):
            try:
                c_u, c_v = gyro_coefficients(self.gyro_arw, self.gyro_rrw, self.control_dt)
            except OverflowError:
                c_u = c_v = math.inf
        _finite_derived(
            "the gyro's noise per sample, sqrt(gyro_arw^2 / control_dt + gyro_rrw^2 control_dt / 12)",
            c_u + c_v,
            "gyro_arw, gyro_rrw and control_dt",
        )
        put(
            "actuator_delay",
            _positive("actuator_delay", self.actuator_delay, integer=True, allow_zero=True, hi=MAX_BUFFER_STEPS),
        )
        put("fault_probability", _fraction("fault_probability", self.fault_probability, closed=True))
        if self.fault_actuator is not None:
            a = _positive("fault_actuator", self.fault_actuator, integer=True, allow_zero=True)
            if a >= self.n_actuators:
                raise ValueError(
                    f"fault_actuator must be an actuator index in [0, {self.n_actuators - 1}], "
                    f"got {self.fault_actuator!r}"
                )
            put("fault_actuator", a)
        ft = _float_array(self.fault_time, "fault_time", "a time >= 0 or (min, max) with 0 <= min <= max [s]")
        if ft.shape == ():
            ft = np.full(2, float(ft))
        if ft.shape != (2,) or not np.all(np.isfinite(ft)) or not (0.0 <= ft[0] <= ft[1]):
            raise ValueError(
                f"fault_time must be a time >= 0 or (min, max) with 0 <= min <= max [s], got {self.fault_time!r}"
            )
        put("fault_time", _tuple(ft))
        put("fault_mode", _enum(FaultKind, "fault_mode", self.fault_mode))
        put("fault_stuck_level", V.in_range(self.fault_stuck_level, "fault_stuck_level", -1.0, 1.0))
        put(
            "history_length",
            _positive("history_length", self.history_length, integer=True, allow_zero=True, hi=MAX_BUFFER_STEPS),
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
        """The reference frame is the orbital (LVLH) frame."""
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

    @property
    def n_wheels(self) -> int:
        """Number of reaction wheels (0 without wheels)."""
        return len(self.wheel_axes) if self.wheel_axes is not None else 0

    @property
    def wheel_axes_matrix(self) -> np.ndarray:
        """Spin-axis matrix ``A`` (3, N), unit columns ((3, 0) without wheels)."""
        if self.wheel_axes is None:
            return np.zeros((3, 0))
        return np.ascontiguousarray(np.array(self.wheel_axes, dtype=np.float64).T)

    @property
    def wheel_capacity(self) -> float:
        """Nominal momentum capacity of one wheel ``I_w Omega_max`` [N m s] (0 without wheels)."""
        return self.wheel_inertia * self.wheel_max_speed if self.n_wheels else 0.0

    @property
    def orbit_rate(self) -> float:
        """``n = sqrt(mu / R^3)`` [rad/s] of the periodic disturbances (either frame)."""
        return -orbital_rate(self.orbit_radius, self.mu)

    @property
    def has_disturbance(self) -> bool:
        """Any disturbance torque drawn per episode (a magnitude range with ``hi > 0``)."""
        return any(getattr(self, f)[1] > 0.0 for f in DISTURBANCE_FIELDS)

    @property
    def has_uncertainty(self) -> bool:
        """Any parameter drawn per episode (inertia, authority, wheel capacity, misalignment)."""
        return (
            self.inertia_uncertainty > 0.0
            or self.inertia_product_uncertainty > 0.0
            or self.torque_authority_min < 1.0
            or (self.n_wheels > 0 and self.wheel_capacity_min < 1.0)
            or self.misalignment_max > 0.0
        )

    @property
    def n_actuators(self) -> int:
        """Number of actuators a fault can hit: the wheels, or the 3 torque axes without wheels."""
        return self.n_wheels or 3

    @property
    def star_tracker_sigma_rad(self) -> np.ndarray:
        """(3,) star-tracker noise per body axis [rad]."""
        return np.array(self.star_tracker_sigma) * (math.pi / 648_000.0)

    @property
    def has_star_tracker(self) -> bool:
        """Star-tracker noise, held updates or dropouts modelled (else the observation uses the true
        attitude)."""
        return (
            any(s > 0.0 for s in self.star_tracker_sigma)
            or self.star_tracker_period > 1
            or self.star_tracker_dropout > 0.0
        )

    @property
    def has_gyro(self) -> bool:
        """Gyro noise or bias modelled (else the observation uses the true rate)."""
        return self.gyro_arw > 0.0 or self.gyro_rrw > 0.0 or self.gyro_bias_sigma > 0.0

    def replace(self, **changes: Any) -> AttitudeConfig:
        """A validated copy with some fields changed (unknown names raise :class:`UnknownOptionError`)."""
        return make_config(self, **changes)


DISTURBANCE_FIELDS = ("disturbance_body", "disturbance_reference", "disturbance_periodic_1", "disturbance_periodic_2")
"""The disturbance terms' magnitude-range fields, in the order of the sampler (SPEC 8.3)."""


def _unit_interval(name: str, value: Any, *, lo_open: bool, hi_open: bool, lo: float = 0.0, hi: float = 1.0) -> float:
    v = _positive(name, value, allow_zero=True) if lo == 0.0 else float(value)
    ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        raise ValueError(f"{name} must be in {interval}, got {value!r}")
    return v


def _validate_wheels(cfg: AttitudeConfig, put) -> None:
    put("wheels", _enum(WheelLayout, "wheels", cfg.wheels))
    put("wheel_max_torque", _positive("wheel_max_torque", cfg.wheel_max_torque))
    divisors = (("wheel_inertia", "[kg m^2]"), ("wheel_max_speed", "[rad/s]"), ("wheel_friction_speed", "[rad/s]"))
    for name, unit in divisors:
        put(name, _divisor(name, getattr(cfg, name), unit))
    capacity = cfg.wheel_inertia * cfg.wheel_max_speed
    if not (math.isfinite(capacity) and capacity >= V.INVERTIBLE_MIN):
        raise ValueError(
            f"wheel_inertia * wheel_max_speed (a wheel's momentum capacity) must be a finite number >= "
            f"{V.INVERTIBLE_MIN:g} [N m s], got {cfg.wheel_inertia!r} * {cfg.wheel_max_speed!r} = {capacity!r}"
        )
    for name in ("wheel_friction_viscous", "wheel_friction_coulomb", "wheel_initial_momentum_spread"):
        put(name, _positive(name, getattr(cfg, name), allow_zero=True))
    beta = _positive("wheel_pyramid_angle", cfg.wheel_pyramid_angle)
    if not beta < math.pi / 2:
        raise ValueError(f"wheel_pyramid_angle must be in (0, pi/2) [rad], got {cfg.wheel_pyramid_angle!r}")
    put("wheel_pyramid_angle", beta)
    layout = cfg.wheels
    if layout is WheelLayout.CUSTOM:
        if cfg.wheel_axes is None:
            raise ValueError('wheels="custom" needs wheel_axes: the (N, 3) spin axes')
        A = validate_axes(cfg.wheel_axes, "wheel_axes")
        if A.shape[1] not in (3, 4):  # the compiled wheel term is unrolled for 3 and 4 wheels
            raise ValueError(f"wheel_axes must give 3 or 4 wheels in the envs, got {A.shape[1]}")
    elif cfg.wheel_axes is not None and not _same_axes(cfg, layout):
        raise ValueError(f'wheel_axes is only used with wheels="custom", got wheels={layout.value!r}')
    elif layout is WheelLayout.ORTHOGONAL:
        A = orthogonal_axes()
    elif layout is WheelLayout.PYRAMID:
        A = pyramid_axes(beta)
    else:
        A = None
    put("wheel_axes", None if A is None else tuple(tuple(r) for r in A.T.tolist()))
    n = 0 if A is None else A.shape[1]
    h0 = _float_array(cfg.wheel_initial_momentum, "wheel_initial_momentum", "finite momenta [N m s]")
    if h0.ndim == 0:
        h0 = np.full(max(n, 1), float(h0)) if n else h0
    elif h0.shape != (n,):
        raise ValueError(f"wheel_initial_momentum must be one value or {n} (one per wheel) [N m s], got {h0.tolist()}")
    if not np.all(np.isfinite(h0)):
        raise ValueError(f"wheel_initial_momentum must be finite [N m s], got {cfg.wheel_initial_momentum!r}")
    if n:
        put("wheel_initial_momentum", _tuple(h0))
        limit = (
            cfg.wheel_inertia
            * cfg.wheel_max_speed
            * _unit_interval("wheel_capacity_min", cfg.wheel_capacity_min, lo_open=True, hi_open=False)
        )
        reach = float(np.max(np.abs(h0))) + cfg.wheel_initial_momentum_spread
        if reach > limit * (1 + 1e-12):
            raise ValueError(
                f"wheel_initial_momentum (max |.| {np.max(np.abs(h0)):.4g}) + wheel_initial_momentum_spread "
                f"({cfg.wheel_initial_momentum_spread:.4g}) must not exceed the smallest drawn capacity "
                f"wheel_inertia * wheel_max_speed * wheel_capacity_min = {limit:.4g} N m s"
            )
        # RK4 stability of the friction terms (stiffness c / I_w per integration step)
        h = cfg.control_dt / cfg.n_substeps
        stiffness = cfg.wheel_friction_viscous + cfg.wheel_friction_coulomb / cfg.wheel_friction_speed
        stiff = stiffness * h / cfg.wheel_inertia
        if stiff > 1.0:
            raise ValueError(
                "wheel friction too stiff for the integration step: (wheel_friction_viscous + "
                "wheel_friction_coulomb / wheel_friction_speed) * control_dt / n_substeps / wheel_inertia "
                f"must be <= 1, got {stiff:.3g}: raise n_substeps or wheel_friction_speed"
            )
    else:
        put("wheel_initial_momentum", float(h0) if h0.ndim == 0 else _tuple(h0))


def _same_axes(cfg: AttitudeConfig, layout: WheelLayout) -> bool:
    """``wheel_axes`` equal to the layout's own (a validated config fed back through ``replace``)."""
    if layout is WheelLayout.ORTHOGONAL:
        A = orthogonal_axes()
    elif layout is WheelLayout.PYRAMID:
        A = pyramid_axes(float(cfg.wheel_pyramid_angle))
    else:
        return False
    try:
        return np.array_equal(np.asarray(cfg.wheel_axes, dtype=np.float64), A.T)
    except (TypeError, ValueError):
        return False


def _magnitude_range(name: str, value: Any) -> tuple[float, float]:
    arr = _float_array(value, name, "a magnitude range (lo, hi) [N m] or one magnitude")
    if arr.shape == ():
        arr = np.array([float(arr), float(arr)])
    if arr.shape != (2,) or not np.all(np.isfinite(arr)) or not (0.0 <= arr[0] <= arr[1]):
        raise ValueError(f"{name} must be a magnitude range (lo, hi) with 0 <= lo <= hi [N m], got {value!r}")
    return float(arr[0]), float(arr[1])


def _validate_disturbance(cfg: AttitudeConfig, put) -> None:
    for name in DISTURBANCE_FIELDS:
        put(name, _magnitude_range(name, getattr(cfg, name)))


def _validate_uncertainty(cfg: AttitudeConfig, put) -> None:
    eps = _unit_interval("inertia_uncertainty", cfg.inertia_uncertainty, lo_open=False, hi_open=True)
    p = _unit_interval("inertia_product_uncertainty", cfg.inertia_product_uncertainty, lo_open=False, hi_open=False)
    put("inertia_uncertainty", eps)
    put("inertia_product_uncertainty", p)
    for name in ("torque_authority_min", "wheel_capacity_min"):
        put(name, _unit_interval(name, getattr(cfg, name), lo_open=True, hi_open=False))
    put(
        "misalignment_max",
        _unit_interval("misalignment_max", cfg.misalignment_max, lo_open=False, hi_open=False, hi=math.pi / 2),
    )
    if eps > 0.0 or p > 0.0:
        top = float(np.max(np.linalg.eigvalsh(cfg._inertia)))
        with np.errstate(over="ignore"):
            largest = (1.0 + eps + 2.0 * p) * top  # a bound of every drawn moment (products <= p * mean)
        _finite_derived(
            "the largest drawn principal moment, (1 + inertia_uncertainty + 2 inertia_product_uncertainty) * J3",
            largest,
            "inertia, inertia_uncertainty and inertia_product_uncertainty",
        )
        rate = physical_fraction(cfg._inertia, eps, p)
        if rate < 0.01:
            raise ValueError(
                f"inertia_uncertainty = {eps:g} and inertia_product_uncertainty = {p:g} are too wide for "
                f"the inertia {cfg.inertia}: only {100 * rate:.2g} % of the draws are physical (need >= 1 %)"
            )


def physical_fraction(inertia: np.ndarray, eps: float, p: float, n: int = 4000) -> float:
    """Fraction of inertia draws (SPEC 8.5) around ``inertia`` that are physical (Monte Carlo, fixed seed).

    Computed on ``inertia`` scaled by a power of two (the fraction does not depend on the scale), so
    that moments near the float64 limits do not overflow."""
    scale = float(np.max(np.abs(inertia)))
    inertia = inertia / math.ldexp(1.0, math.frexp(scale)[1] - 1) if scale > 0.0 else inertia
    lam, V = np.linalg.eigh(inertia)
    g = np.random.default_rng(0)
    s = g.uniform(1.0 - eps, 1.0 + eps, (n, 3))
    P = np.zeros((n, 3, 3))
    iu = np.triu_indices(3, 1)
    P[:, iu[0], iu[1]] = g.uniform(-p, p, (n, 3)) * lam.mean()
    J = np.einsum("ij,nj,kj->nik", V, lam * s, V) + P + np.swapaxes(P, 1, 2)
    m = np.linalg.eigvalsh(J)
    return float(np.mean((m[:, 0] > 0.0) & (m[:, 0] + m[:, 1] >= m[:, 2])))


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
    if base is not None:
        _underive_wheels(base, values, overrides)
    values.update(overrides)
    return AttitudeConfig(**values)


def _underive_wheels(base: AttitudeConfig, values: dict, overrides: dict) -> None:
    """Undo, in ``values``, what validation derived from ``base``'s wheel layout, so that overrides
    of the layout apply (``gym.make("ScAttitude/ReorientWheels-v0", wheels="pyramid")``,
    ``gym.make("ScAttitude/Robust-v0", wheel_pyramid_angle=0.5)``).

    * ``wheel_axes``: a named layout's axes are regenerated from ``wheels`` and
      ``wheel_pyramid_angle``; only custom axes carry over (to a config that is still custom).
    * ``wheel_initial_momentum``: validation expands one value to one per wheel; equal values go
      back to one, so that the number of wheels may change. Distinct values carry over (and are
      refused for another number of wheels).
    """
    layout = overrides.get("wheels", base.wheels)
    try:
        custom = WheelLayout(layout) is WheelLayout.CUSTOM
    except ValueError:
        custom = False  # validation names the bad value
    if "wheel_axes" not in overrides and not (custom and base.wheels is WheelLayout.CUSTOM):
        values["wheel_axes"] = None
    h0 = base.wheel_initial_momentum
    if "wheel_initial_momentum" not in overrides and isinstance(h0, tuple) and len(set(h0)) == 1:
        values["wheel_initial_momentum"] = h0[0]
