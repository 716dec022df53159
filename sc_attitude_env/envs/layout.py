"""The per-row layouts of the compiled envs, declared once: every offset is generated from here.

An env's numbers live in a few float64 row arrays, one row per (sub-)env, plus one vector of
config constants, each described by a :class:`Layout` (an ordered list of named fields):

* the **state** row (:func:`state_layout`): what changes every step — the physical state
  (attitude, rate, and the effects' states), the target and the episode bookkeeping;
* the **episode** row (:func:`episode_layout`): the per-episode parameters, written at reset
  only (from the sub-env's own generator when an effect randomises them, else the config's
  values) and read by the step: inertia and its inverse, torque-authority scale, and the
  effects' parameters. Kept apart from the state so that the step does not move them;
* the **observation** (:func:`observation_layout`): the named slices of the observation vector,
  exported for controllers and harnesses (``observation_layout(cfg).rate`` instead of ``obs[4:7]``);
* the config constants (:data:`PARAMS`) and the step's scratch (:data:`SCRATCH`), internal to the
  kernel.

The core fields come first and are the same for every config, so the kernel addresses them with
compile-time constants generated here (``kernel.TIME`` is ``STATE.index("time")``). Effects that a
config enables append their fields after the core ones (see ``DEVELOPERS.md``, "How to add an
effect"); their offsets are config-dependent and travel to the kernel in the effect's slot of the
physics spec. A field's ``doc`` gives its unit.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the config imports nothing from here; avoid a cycle at runtime anyway
    from sc_attitude_env.envs.config import AttitudeConfig

__all__ = [
    "Field",
    "Layout",
    "CORE_STATE",
    "CORE_EPISODE",
    "CORE_OBSERVATION",
    "ORBITAL_OBSERVATION",
    "PARAMS",
    "SCRATCH",
    "state_layout",
    "episode_layout",
    "params_layout",
    "core_observation_layout",
    "observation_layout",
]


@dataclass(frozen=True)
class Field:
    """One named run of ``size`` consecutive float64 entries of a row; ``doc`` says what and its unit."""

    name: str
    size: int
    doc: str = ""


class Layout:
    """Ordered fields laid out back to back: offsets, slices, total size.

    ``layout.rate`` (attribute access) is the field's ``slice``; :meth:`offset` its first index;
    :meth:`index` the index of a size-1 field; ``layout.dim`` the row length. Layouts compare
    equal when their fields do.
    """

    __slots__ = ("fields", "dim", "_slices")

    def __init__(self, fields: Iterable[Field]):
        fields = tuple(fields)
        slices: dict[str, slice] = {}
        off = 0
        for f in fields:
            if not f.name.isidentifier() or f.name.startswith("_") or f.name in slices or f.name in Layout.__dict__:
                raise ValueError(f"layout field names must be unique identifiers without a leading '_', got {f.name!r}")
            if f.size < 0:
                raise ValueError(f"layout field {f.name!r} must have size >= 0, got {f.size}")
            slices[f.name] = slice(off, off + f.size)
            off += f.size
        object.__setattr__(self, "fields", fields)
        object.__setattr__(self, "dim", off)
        object.__setattr__(self, "_slices", slices)

    def __getattr__(self, name: str) -> slice:
        if name.startswith("_"):  # not a field (e.g. probed by pickle and copy before __init__)
            raise AttributeError(name)
        try:
            return self._slices[name]
        except KeyError:
            raise AttributeError(f"layout has no field {name!r}; fields: {', '.join(self._slices)}") from None

    def __setattr__(self, name, value):
        raise AttributeError("Layout is immutable")

    def __reduce__(self):
        return (Layout, (self.fields,))

    def __contains__(self, name: str) -> bool:
        return name in self._slices

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Layout) and self.fields == other.fields

    def __hash__(self) -> int:
        return hash(self.fields)

    def __repr__(self) -> str:
        parts = ", ".join(f"{f.name}[{s.start}:{s.stop}]" for f, s in zip(self.fields, self._slices.values()))
        return f"Layout({parts}; dim={self.dim})"

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._slices)

    def slice(self, name: str) -> slice:
        return self.__getattr__(name)

    def offset(self, name: str) -> int:
        """First index of field ``name``."""
        return self.__getattr__(name).start

    def size(self, name: str) -> int:
        s = self.__getattr__(name)
        return s.stop - s.start

    def index(self, name: str) -> int:
        """Index of the size-1 field ``name``."""
        s = self.__getattr__(name)
        if s.stop - s.start != 1:
            raise ValueError(f"layout field {name!r} has size {s.stop - s.start}, not 1; use .slice()")
        return s.start

    def extended(self, fields: Iterable[Field]) -> Layout:
        """This layout followed by ``fields``."""
        return Layout(self.fields + tuple(fields))


# --- the state row: changes every step --------------------------------------------------------------
CORE_STATE = Layout(
    (
        Field("attitude", 4, "L (reference -> body), unit quaternion, scalar first"),
        Field("rate", 3, "inertial body rate w [rad/s], body components"),
        Field("target", 4, "target attitude L_S (reference frame), unit quaternion"),
        Field("time", 1, "time since the episode start [s]"),
        Field("fuel", 1, "Q = int sum|M_i| dt [N m s]"),
        Field("hold", 1, "time spent inside both tolerances [s]"),
        Field("torque", 3, "control torque applied over the last step, body axes [N m]"),
        Field("error_angle", 1, "error angle of the current state [rad]"),
        Field("relative_rate_norm", 1, "|w_rel| of the current state [rad/s]"),
        Field("steps", 1, "control steps taken in this episode"),
    )
)
"""The fields every config has, in this order (the v0 envs' row: 20 floats)."""

# --- the episode row: per-episode parameters, written at reset -----------------------------------------
CORE_EPISODE = Layout(
    (
        Field("inertia", 9, "this episode's inertia J, row-major 3x3 [kg m^2]"),
        Field("inertia_inv", 9, "J^-1, row-major 3x3 [1/(kg m^2)]"),
        Field("authority", 3, "torque-authority scale per body axis (1: the config's max_torque)"),
    )
)
"""Per-episode parameters every config has: the config's values unless an effect draws them."""

# --- the observation ------------------------------------------------------------------------------------
CORE_OBSERVATION = Layout(
    (
        Field("error_quaternion", 4, "d = conj(L_S) (x) L (canonical d0 >= 0 unless obs_mode='signed')"),
        Field("rate", 3, "w_rel / max_rate, clipped to [-1, 1]"),
    )
)
ORBITAL_OBSERVATION = Layout(
    (
        Field("local_vertical", 3, "s2: second column of S(L), the orbital y0 axis in body axes"),
        Field("orbit_normal", 3, "s3: third column of S(L), the orbital z0 axis in body axes"),
    )
)
"""The observation entries the orbital frame adds after the core ones."""

# --- the config constants the kernel reads (one vector per env) -------------------------------------------
PARAMS = Layout(
    (
        Field("max_torque", 3, "per-axis torque bounds [N m]"),
        Field("wstar3", 1, "orbital rate w*3 [rad/s] (0: inertial frame)"),
        Field("h", 1, "RK4 step control_dt / n_substeps [s]"),
        Field("n_substeps", 1, "RK4 steps per control step"),
        Field("control_dt", 1, "[s]"),
        Field("max_rate", 1, "[rad/s]"),
        Field("success_angle", 1, "[rad]"),
        Field("success_rate", 1, "[rad/s]"),
        Field("hold_time", 1, "[s]"),
        Field("max_steps", 1, "truncation after this many steps (inf: never)"),
        Field("reward_angle", 1, ""),
        Field("reward_rate", 1, ""),
        Field("reward_torque", 1, ""),
        Field("reward_success", 1, ""),
        Field("reward_failure", 1, ""),
        Field("signed", 1, "1: signed error quaternion"),
        Field("orbital", 1, "1: orbital frame (the observation has s2, s3)"),
        Field("target_fixed", 1, "1: config.target fixed (at target)"),
        Field("attitude_fixed", 1, "1: config.initial_attitude fixed (at attitude)"),
        Field("angle_mode", 1, "1: attitude at an angle uniform in [angle_lo, angle_hi] from the target"),
        Field("angle_lo", 1, "[rad]"),
        Field("angle_hi", 1, "[rad]"),
        Field("initial_rate", 1, "[rad/s]"),
        Field("target", 4, "config.target"),
        Field("attitude", 4, "config.initial_attitude"),
        Field("inertia", 9, "the config's (nominal) inertia, row-major [kg m^2]"),
        Field("inertia_inv", 9, "its inverse"),
    )
)
"""The config as the float64 vector the kernels read (``kernel.pack_params``)."""

# --- the step's scratch (structure of arrays over the LANES rows of a block) -------------------------------
SCRATCH = Layout(
    (
        Field("x", 7, "integrated state: attitude (4), rate (3)"),
        Field("m", 3, "control torque [N m]"),
        Field("usum", 1, "sum |u_i|"),
        Field("msum", 1, "sum |M_i| [N m]"),
        Field("target", 4, ""),
        Field("obs", 13, "observation (core: up to 13 entries)"),
        Field("vn", 1, "|vec d|"),
        Field("rate", 1, "|w_rel|"),
        Field("angle", 1, "error angle"),
        Field("time", 1, ""),
        Field("fuel", 1, ""),
        Field("hold", 1, ""),
        Field("steps", 1, ""),
        Field("reward", 1, ""),
        Field("status", 1, ""),
        Field("wheel_h", 4, "wheel momenta (up to 4 wheels) [N m s]"),
        Field("wheel_u", 4, "held motor torques [N m]"),
        Field("phase", 2, "sin(n t), cos(n t) at the step's start"),
        Field("wheel_axes", 12, "spin axes of the row's wheels, wheel-major (copied for the SIMD loop)"),
        Field("wheel_authority", 4, "the row's motor torque scale per wheel (copied for the SIMD loop)"),
        Field("wheel_speed_max", 1, "the row's speed limit Omega_max [rad/s] (copied for the SIMD loop)"),
        Field("wheel_fault", 1, "actuators: the row's failed wheel from this step on, else -1"),
        Field("wheel_lag", 4, "actuators: the wheel motors' lag states (in: at the step's start; out: at its end)"),
        Field("wheel_speed", 4, "wheel speeds Omega after the step [rad/s]"),
        Field("wheel_obs", 4, "their observation entries"),
        Field("momentum", 3, "total angular momentum after the step, reference frame [N m s]"),
        Field("dist_torque", 3, "disturbance torque after the step, body axes [N m]"),
        Field("dist_cf", 18, "the row's disturbance coefficients (copied for the SIMD loop)"),
        Field("inertia", 9, "the row's inertia, row-major (per-episode inertia only)"),
        Field("inertia_inv", 9, "its inverse"),
        Field("measured", 7, "sensors: measured attitude (4) and rate (3), the observation's input"),
        Field("gyro_bias", 3, "sensors: the gyro bias (after 'measured': the state's 10 sensor fields in order)"),
        Field("truth_d0", 1, "sensors: scalar part of the true error quaternion"),
        Field("draws", 10, "sensors: the update flag, the star tracker's 3 normals, the gyro's (gnc.measure_block)"),
        Field("draws_fast", 1, "sensors: 1.0 when the row's normals came from the fast path (or: that it draws)"),
        Field("pcg", 4, "sensors: the rows' generator words while they draw (bits; rng.standard_normals_lanes)"),
        Field("wheel_jinv_axes", 12, "wheels: J^-1 a_k per wheel, wheel-major (the speed clamp's, once per step)"),
        Field("wheel_clamp_den", 4, "wheels: the speed clamp's denominators 1/I_w + a_k . J^-1 a_k"),
    )
)


# --- per-config layouts: the core fields, then each enabled effect's ----------------------------------------
# How to add an effect (DEVELOPERS.md): append its fields in the function of each row it needs, under
# its config condition, one line each. Order = the order of the effects here.
def state_layout(cfg: AttitudeConfig) -> Layout:
    """The state row of ``cfg``: :data:`CORE_STATE`, then the enabled effects' state fields."""
    extra: list[Field] = []
    n = cfg.n_wheels
    if n:  # reaction wheels (SPEC 8.1)
        extra.append(Field("wheel_momentum", n, "wheels' absolute axial momenta h [N m s] (integrated)"))
        extra.append(Field("wheel_speed", n, "wheel speeds relative to the body Omega [rad/s]"))
        extra.append(Field("angular_momentum", 3, "total momentum S(L)^T (J w + A h), reference frame [N m s]"))
    if cfg.has_disturbance:  # drawn disturbance torques (SPEC 8.3)
        extra.append(Field("orbit_phase", 2, "sin(n t), cos(n t) of the periodic disturbances"))
        extra.append(Field("disturbance_torque", 3, "M_d of the current state, body axes [N m]"))
    if cfg.actuator_delay > 0:
        extra.append(Field("delay_buffer", 3 * cfg.actuator_delay, "the last k clipped commands, oldest first"))
    if cfg.actuator_lag > 0.0:
        n = getattr(cfg, "n_wheels", 0) or 3
        extra.append(Field("actuator_state", n, "lag state of each torque axis or wheel motor [N m]"))
    if cfg.fault_probability > 0.0:
        extra.append(Field("fault", 3, "failed actuator (-1: none), t_f [s] (inf: none), first failed step"))
    if cfg.has_star_tracker or cfg.has_gyro:
        extra.append(Field("measured_attitude", 4, "star-tracker attitude (held between updates)"))
        extra.append(Field("measured_rate", 3, "gyro rate, body axes [rad/s]"))
        extra.append(Field("gyro_bias", 3, "gyro bias at the end of the last sample [rad/s]"))
    if cfg.history_length > 0:
        n = observation_layout(cfg, history=False).dim
        extra.append(Field("history", cfg.history_length * (n + 3), "last k observations, then k actions"))
    return CORE_STATE.extended(extra) if extra else CORE_STATE


def episode_layout(cfg: AttitudeConfig) -> Layout:
    """The episode row of ``cfg``: :data:`CORE_EPISODE`, then the enabled effects' parameters."""
    extra: list[Field] = []
    if any(b != 0.0 for b in cfg.disturbance_body_bias):
        extra.append(Field("body_bias", 3, "body-fixed disturbance torque of this episode, body axes [N m]"))
    n = cfg.n_wheels
    if n:
        extra.append(Field("wheel_axes", 3 * n, "this episode's spin axes (misaligned), wheel-major, body axes"))
        extra.append(Field("wheel_speed_max", 1, "this episode's speed limit Omega_max [rad/s]"))
        extra.append(Field("wheel_authority", n, "this episode's motor torque scale per wheel"))
    if cfg.has_disturbance:
        extra.append(Field("disturbance", 18, "M_d coefficients b_body, b_ref, P_1, Q_1, P_2, Q_2 [N m]"))
    if cfg.misalignment_max > 0.0:
        extra.append(Field("misalignment", 9, "actuator misalignment rotation dR, row-major"))
    return CORE_EPISODE.extended(extra) if extra else CORE_EPISODE


def params_layout(cfg: AttitudeConfig) -> Layout:
    """The config-constants vector of ``cfg``: :data:`PARAMS`, then the enabled effects' constants."""
    extra: list[Field] = []
    if cfg.actuator_lag > 0.0:
        extra.append(Field("lag", 2, "e^(-dt/tau), tau/dt (1 - e^(-dt/tau)): end and mean factors over a step"))
    if cfg.fault_probability > 0.0:
        extra.append(Field("fault", 6, "probability, fixed actuator (-1: drawn), t_lo, t_hi [s], mode, stuck level"))
    if cfg.has_star_tracker or cfg.has_gyro:
        extra.append(Field("star_tracker", 5, "sigma per body axis [rad] (3), update period [steps], dropout"))
        extra.append(Field("gyro", 3, "c_u = s_u sqrt(dt), c_v = sqrt(s_v^2/dt + s_u^2 dt/12) [rad/s], bias sigma"))
    if any(b != 0.0 for b in cfg.disturbance_body_bias):
        extra.append(Field("body_bias", 3, "config.disturbance_body_bias, body axes [N m]"))
    n = cfg.n_wheels
    if n:
        extra += [
            Field("wheel_allocation", 3 * n, "A+ (N, 3) row-major, of the nominal axes"),
            Field("wheel_axes", 3 * n, "nominal spin axes, wheel-major"),
            Field("wheel_inertia", 1, "I_w [kg m^2]"),
            Field("wheel_max_torque", 1, "u_max [N m]"),
            Field("wheel_max_speed", 1, "nominal Omega_max [rad/s]"),
            Field("wheel_friction", 3, "c_v [N m s/rad], c_c [N m], Omega_c [rad/s]"),
            Field("wheel_initial_momentum", n, "I_w Omega at reset, centre [N m s]"),
            Field("wheel_momentum_spread", 1, "half-width of its uniform draw [N m s]"),
        ]
    if cfg.has_disturbance:
        extra += [
            Field("disturbance_ranges", 8, "(lo, hi) [N m] of body, reference, periodic n, 2n"),
            Field("orbit_rate", 1, "n = sqrt(mu/R^3) [rad/s]"),
            Field("orbit_phase_step", 2, "sin(n control_dt), cos(n control_dt)"),
        ]
    if cfg.has_uncertainty:
        extra += [
            Field("inertia_axes", 9, "principal axes V of the nominal inertia, row-major"),
            Field("inertia_moments", 3, "principal moments [kg m^2]"),
            Field("inertia_uncertainty", 1, "eps"),
            Field("inertia_product_uncertainty", 1, "p"),
            Field("torque_authority_min", 1, "a_lo"),
            Field("wheel_capacity_min", 1, ""),
            Field("misalignment_max", 1, "[rad]"),
        ]
    return PARAMS.extended(extra) if extra else PARAMS


def core_observation_layout(orbital: bool) -> Layout:
    """The observation without effects: error quaternion (4), scaled relative rate (3) and, in the
    orbital frame, ``s2`` (3) and ``s3`` (3): the v0 envs' 7 or 13 entries."""
    return CORE_OBSERVATION.extended(ORBITAL_OBSERVATION.fields) if orbital else CORE_OBSERVATION


def observation_layout(cfg: AttitudeConfig, history: bool = True) -> Layout:
    """The observation of ``cfg``: :func:`core_observation_layout`, then the enabled effects'
    entries, then (``history``) the observation history. ``observation_layout(cfg).dim`` is the
    observation size."""
    extra: list[Field] = []
    if cfg.n_wheels:
        extra.append(Field("wheel_momentum", cfg.n_wheels, "I_w Omega_k / capacity = Omega_k / Omega_max (nominal)"))
    base = core_observation_layout(cfg.orbital)
    lay = base.extended(extra) if extra else base
    k = cfg.history_length
    if history and k > 0:
        lay = lay.extended(
            (
                Field("past_observations", k * lay.dim, "the k previous observations (entries above), newest first"),
                Field("past_actions", 3 * k, "the k previous actions (clipped to [-1, 1]), newest first"),
            )
        )
    return lay
