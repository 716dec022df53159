"""The env step as one compiled batch kernel: scale action, integrate, observe, reward, terminate.

The single env is a batch of one; the vector env is a batch of N. Both call :func:`step` (the
single env its compiled body :func:`step_serial`), :func:`reset_rows` / :func:`autoreset` and
:func:`observe_batch`, so their numbers are identical by construction. The physics itself is
the RK4 step :func:`~sc_attitude_env.core.dynamics.rk4` of the right-hand side
:func:`~sc_attitude_env.core.dynamics.rhs`, a sum of small terms (rigid body, gravity gradient,
the effects'); this module adds the task and the per-row parameters.

Each env has a state row (``state[i]``, changes every step) and an episode row (``episode[i]``,
its per-episode parameters: inertia, inverse, torque authority and the effects' parameters,
written at reset from its own generator), the config constants one float64 vector (``params``,
:func:`pack_params`) and one typed tuple (:func:`physics_spec`) that selects what is compiled.
All layouts are declared in :mod:`sc_attitude_env.envs.layout`; the constants below are
generated from it. ``DEVELOPERS.md`` ("How to add an effect") describes how an effect plugs in.

Memory order. The Python-facing ``state`` and ``episode`` arrays are (N, dim) and column-major
(Fortran order, :func:`new_rows`): each field of all the rows is one contiguous run (structure of
arrays). The compiled functions take them transposed, ``state.T`` (dim, N), C-contiguous, and
index ``state[field, row]``; the public Python entry points (:func:`step`, :func:`reset_rows`,
:func:`autoreset`, :func:`observe_batch`, :func:`nominal_episode_rows`) do the transposition, a
view. For one row, row-major and column-major are the same memory: the single env's (1, dim)
arrays, transposed, have the vector env's compiled type, so both run one compiled kernel per
config. A C-ordered (N, dim) array with N > 1 also works (same numbers) but compiles a second,
slower specialisation.

Speed (see ``benchmarks/``). There is one implementation of the per-env step,
:func:`_step_block`, which steps up to ``LANES`` consecutive rows; :func:`step` runs it over
the batch serially, or in parallel over the threads of numba's pool (``prange``) from
``PARALLEL_MIN_ROWS`` rows on. Inside a block the fields the step reads are copied to a small
scratch of ``LANES`` lanes per field (contiguous runs in and out, :func:`_lanes_in` /
:func:`_lanes_out`) so that LLVM vectorises the integration across rows (SIMD); the RK4 arithmetic per row is
unchanged (no fast-math, no reassociation), so the numbers are bit-for-bit those of a row-by-row
loop, for every batch size and thread count. Arrays are handed to the inner loops as
*unmanaged* views (:func:`_unmanaged`): that removes the atomic reference counting numba would
otherwise do on every row view and every inlined call taking an array, which cost more than the
physics.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.extending import intrinsic, overload

from sc_attitude_env.core.disturbance import advance_phase, disturbance_torque
from sc_attitude_env.core.dynamics import _mat3, rk4
from sc_attitude_env.core.wheels import allocation_matrix
from sc_attitude_env.envs import episode as EP
from sc_attitude_env.envs import gnc as G
from sc_attitude_env.envs import layout as LY
from sc_attitude_env.envs import rng as R
from sc_attitude_env.envs.config import DISTURBANCE_FIELDS, AttitudeConfig, ObsMode

# --- layouts (declared in sc_attitude_env.envs.layout; every offset below is generated from there) --
STATE, EPISODE, PARAMS, SCRATCH = LY.CORE_STATE, LY.CORE_EPISODE, LY.PARAMS, LY.SCRATCH
Q, W, TGT, TORQUE = STATE.attitude, STATE.rate, STATE.target, STATE.torque  # slices
_Q, _W, _TGT, _TORQUE = (STATE.offset(k) for k in ("attitude", "rate", "target", "torque"))
TIME, FUEL, HOLD = STATE.index("time"), STATE.index("fuel"), STATE.index("hold")
ANGLE, RATE, STEPS = STATE.index("error_angle"), STATE.index("relative_rate_norm"), STATE.index("steps")
STATE_DIM = STATE.dim
"""Length of the core state row (a config's row is ``layout.state_layout(cfg).dim`` long)."""
assert _Q == 0 and _W == 4  # the integrated state (attitude, rate) is the row's first 7 entries

E_J, E_JINV, E_AUTH = EPISODE.offset("inertia"), EPISODE.offset("inertia_inv"), EPISODE.offset("authority")

P_MT = PARAMS.offset("max_torque")
P_WSTAR, P_H, P_NSUB, P_DT = (PARAMS.index(k) for k in ("wstar3", "h", "n_substeps", "control_dt"))
P_MAXRATE, P_SANG, P_SRATE, P_HOLD = (
    PARAMS.index(k) for k in ("max_rate", "success_angle", "success_rate", "hold_time")
)
P_MAXSTEPS = PARAMS.index("max_steps")
P_RANG, P_RRATE, P_RTORQUE, P_RSUCC, P_RFAIL = (
    PARAMS.index(k) for k in ("reward_angle", "reward_rate", "reward_torque", "reward_success", "reward_failure")
)
P_SIGNED, P_ORBITAL = PARAMS.index("signed"), PARAMS.index("orbital")
P_TFIX, P_AFIX, P_ANGMODE = (PARAMS.index(k) for k in ("target_fixed", "attitude_fixed", "angle_mode"))
P_ANGLO, P_ANGHI, P_IRATE = (PARAMS.index(k) for k in ("angle_lo", "angle_hi", "initial_rate"))
P_TGT, P_ATT, P_J, P_JINV = (PARAMS.offset(k) for k in ("target", "attitude", "inertia", "inertia_inv"))
PARAMS_DIM = PARAMS.dim
"""Length of the core params vector (a config's is ``kernel.params_layout(cfg).dim`` long)."""

# scratch rows of a block (x[k * LANES + lane]), from layout.SCRATCH
_XQ, _XM, _XU, _XMS, _XT, _XO = (SCRATCH.offset(k) for k in ("x", "m", "usum", "msum", "target", "obs"))
_XVN, _XRATE, _XANG = (SCRATCH.index(k) for k in ("vn", "rate", "angle"))
_XTIME, _XFUEL, _XHOLD, _XSTEPS, _XREW, _XST = (
    SCRATCH.index(k) for k in ("time", "fuel", "hold", "steps", "reward", "status")
)
_XWH, _XWU, _XPH, _XWA, _XCF, _XJ, _XJINV = (
    SCRATCH.offset(k) for k in ("wheel_h", "wheel_u", "phase", "wheel_axes", "dist_cf", "inertia", "inertia_inv")
)
_XWAU, _XWOM = SCRATCH.offset("wheel_authority"), SCRATCH.index("wheel_speed_max")
_XWSP, _XWOB, _XHT, _XDT = (SCRATCH.offset(k) for k in ("wheel_speed", "wheel_obs", "momentum", "dist_torque"))
_XTD0 = SCRATCH.index("truth_d0")
_XWJA, _XWDEN = SCRATCH.offset("wheel_jinv_axes"), SCRATCH.offset("wheel_clamp_den")
_NX = SCRATCH.dim
assert (FUEL, HOLD) == (TIME + 1, TIME + 2) and (_XFUEL, _XHOLD) == (_XTIME + 1, _XTIME + 2)  # copied as one run

# --- reset options vector (reset(options=...) resolved by sc_attitude_env.envs.reset) ------------
OV_T, OV_A, OV_R = 0, 5, 10  # flag + target (4); flag + attitude (4); rate mode + rate (3)
RATE_DRAWN, RATE_INERTIAL, RATE_RELATIVE = 0, 1, 2  # OV_R modes
OV_DIM = 14

# --- status codes returned per env --------------------------------------------------------------
RUNNING, SUCCESS, FAILURE, NONFINITE = 0, 1, 2, 3
"""``FAILURE``: ``|w_rel| > max_rate``. ``NONFINITE``: also a failure, the integration produced a
non-finite state (an extreme config or initial rate); the state row keeps the last finite state."""

# --- batch execution ----------------------------------------------------------------------------
LANES = 16
"""Rows stepped together by :func:`_step_block` (the SIMD width of the integration, with room)."""
PARALLEL_MIN_ROWS = 1024
"""From this batch size on, :func:`step` spreads the blocks over numba's thread pool.

Below it the parallel gain is a few microseconds per step at most on 2 cores. On cores busy with other
processes a parallel step can instead wait for a descheduled worker thread (several ms); the
vector env therefore measures both paths and keeps the faster (``parallel=None``)."""
_CHUNK_BLOCKS = 16  # blocks per parallel work item (256 rows)

# error_model="numpy": no ZeroDivisionError branches (every divisor is validated > 0 by the config),
# which lets LLVM vectorise the loops. Same IEEE results.
_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_parallel = nb.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
_u = np.uint64
"""``_u(i)``: an index that is >= 0, as unsigned. Numba wraps negative (signed) indices around, a
compare and a select per access unless LLVM can prove the index non-negative; the row numbers and
the offsets of the effects' fields are run-time values, and in the step's per-row copies that
check cost about half the time of the copy itself (measured)."""


@intrinsic
def _unmanaged(typingctx, arr):
    """The same array (data, shape, strides) without its reference-counted owner (meminfo = NULL).

    Numba increments and decrements the owner's count, atomically, for every view (``state[i]``)
    and every array passed to an inlined function; with a NULL owner those calls fold away. Only
    valid while the original array is alive, i.e. within the call of the kernel that makes it.
    """

    def codegen(context, builder, sig, args):
        src = context.make_array(sig.args[0])(context, builder, args[0])
        out = context.make_array(sig.return_type)(context, builder)
        context.populate_array(
            out, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize, meminfo=None
        )
        return out._getvalue()

    return arr(arr), codegen


def _unmanaged_or_none(arr):
    """:func:`_unmanaged` of an array, None as it is; compiled only."""
    raise NotImplementedError("compiled-only helper")


@overload(_unmanaged_or_none, inline="always", jit_options={"cache": True})
def _unmanaged_or_none_impl(arr):
    if isinstance(arr, types.NoneType):
        return lambda arr: None
    return lambda arr: _unmanaged(arr)


def _unmanaged_any(v):
    """:func:`_unmanaged` of an array; anything else (None, a float) as it is; compiled only."""
    raise NotImplementedError("compiled-only helper")


@overload(_unmanaged_any, inline="always", jit_options={"cache": True})
def _unmanaged_any_impl(v):
    if isinstance(v, types.Array):
        return lambda v: _unmanaged(v)
    return lambda v: v


@_jit_inline
def _unmanaged_spec(spec):
    """The physics spec with every array slot :func:`_unmanaged`: the effects' offset arrays are
    read in every row, and a managed array passed to an inlined helper costs an atomic
    reference-count update per call."""
    return (
        _unmanaged_any(spec[0]),
        _unmanaged_any(spec[1]),
        spec[2],
        spec[3],
        spec[4],
        _unmanaged_any(spec[5]),
        _unmanaged_any(spec[6]),
        _unmanaged_any(spec[7]),
        _unmanaged_any(spec[8]),
        _unmanaged_any(spec[9]),
        _unmanaged_any(spec[10]),
        _unmanaged_any(spec[11]),
        _unmanaged_any(spec[12]),
        _unmanaged_any(spec[13]),
        _unmanaged_any(spec[14]),
    )


def pack_params(cfg: AttitudeConfig, max_episode_steps: int | None = None) -> np.ndarray:
    """The config as the flat float64 vector the kernels read (:func:`~.layout.params_layout`).

    ``max_episode_steps``: truncate after that many control steps (the vector env); ``None``: never
    (the single env, which ``gym.make`` wraps in ``TimeLimit``).
    """
    lay = LY.params_layout(cfg)
    p = np.zeros(lay.dim)
    p[P_MT : P_MT + 3] = cfg.max_torque_array
    p[P_WSTAR] = cfg.wstar3  # also in physics_spec; the observation reads it here
    p[P_H] = cfg.control_dt / cfg.n_substeps
    p[P_NSUB] = cfg.n_substeps
    p[P_DT] = cfg.control_dt
    p[P_MAXRATE] = cfg.max_rate
    p[P_SANG] = cfg.success_angle
    p[P_SRATE] = cfg.success_rate
    p[P_HOLD] = cfg.hold_time
    p[P_MAXSTEPS] = np.inf if max_episode_steps is None else max_episode_steps
    p[P_RANG] = cfg.reward_angle
    p[P_RRATE] = cfg.reward_rate
    p[P_RTORQUE] = cfg.reward_torque
    p[P_RSUCC] = cfg.reward_success
    p[P_RFAIL] = cfg.reward_failure
    p[P_SIGNED] = 1.0 if cfg.obs_mode is ObsMode.SIGNED else 0.0
    p[P_ORBITAL] = 1.0 if cfg.orbital else 0.0
    if cfg.target is not None:
        p[P_TFIX] = 1.0
        p[P_TGT : P_TGT + 4] = cfg.target
    if cfg.initial_attitude is not None:
        p[P_AFIX] = 1.0
        p[P_ATT : P_ATT + 4] = cfg.initial_attitude
    elif cfg.initial_angle is not None:
        p[P_ANGMODE] = 1.0
        p[P_ANGLO], p[P_ANGHI] = cfg.initial_angle
    p[P_IRATE] = cfg.initial_rate
    J = cfg.inertia_matrix
    p[P_J : P_J + 9] = J.ravel()
    p[P_JINV : P_JINV + 9] = np.linalg.inv(J).ravel()
    # effects' constants, one line each (their fields: layout.params_layout)
    if "body_bias" in lay:
        p[lay.body_bias] = cfg.disturbance_body_bias
    if "wheel_axes" in lay:  # reaction wheels
        A = cfg.wheel_axes_matrix
        p[lay.wheel_allocation] = allocation_matrix(A).ravel()
        p[lay.wheel_axes] = A.T.ravel()
        p[lay.wheel_inertia], p[lay.wheel_max_torque] = cfg.wheel_inertia, cfg.wheel_max_torque
        p[lay.wheel_max_speed] = cfg.wheel_max_speed
        p[lay.wheel_friction] = (cfg.wheel_friction_viscous, cfg.wheel_friction_coulomb, cfg.wheel_friction_speed)
        p[lay.wheel_initial_momentum] = cfg.wheel_initial_momentum
        p[lay.wheel_momentum_spread] = cfg.wheel_initial_momentum_spread
    if "disturbance_ranges" in lay:  # drawn disturbance torques
        p[lay.disturbance_ranges] = np.array([getattr(cfg, f) for f in DISTURBANCE_FIELDS]).ravel()
        n = cfg.orbit_rate
        p[lay.orbit_rate] = n
        p[lay.orbit_phase_step] = (math.sin(n * cfg.control_dt), math.cos(n * cfg.control_dt))
    if "inertia_axes" in lay:  # per-episode uncertainty
        lam, V = np.linalg.eigh(cfg.inertia_matrix)
        p[lay.inertia_axes], p[lay.inertia_moments] = V.ravel(), lam
        p[lay.inertia_uncertainty] = cfg.inertia_uncertainty
        p[lay.inertia_product_uncertainty] = cfg.inertia_product_uncertainty
        p[lay.torque_authority_min] = cfg.torque_authority_min
        p[lay.wheel_capacity_min] = cfg.wheel_capacity_min if cfg.n_wheels else 1.0
        p[lay.misalignment_max] = cfg.misalignment_max
    G.pack(cfg, p, lay)  # actuator dynamics, faults, sensors
    return p


def _diagonal(J: np.ndarray) -> bool:
    return np.count_nonzero(J - np.diag(np.diag(J))) == 0


def physics_spec(cfg: AttitudeConfig, per_row: bool | None = None) -> tuple:
    """What the compiled step and reset need besides the rows and ``params``, as one flat tuple
    *typed* so that numba compiles only what the config has (``None`` = absent):

    * ``spec[S_J]``, ``spec[S_JINV]``: ``J``/``Jinv``, the config's inertia as the (3,) array of its
      diagonal if it is diagonal, else (3, 3); ``None``: each row's own, from its episode row;
    * ``spec[S_AUTHORITY]``: authority: ``None`` (the torque bound is the config's) or ``1.0`` (each row's
      bound is ``max_torque * authority`` of its episode row);
    * ``spec[S_WSTAR3:]``: one slot per term of :func:`sc_attitude_env.core.dynamics.rhs` after the
      rigid body: ``wstar3`` (None in the inertial frame), ``ggc`` (None without gravity
      gradient), then one slot per effect: ``None`` when off, else an int64 array of the
      effect's offsets (into ``params``, the episode row, the state row, the observation: each
      effect documents its own).

    Flat because numba's parallel loop takes tuples of arrays and scalars, not nested tuples.
    ``per_row`` forces (True) or forbids (False) the per-episode inertia and authority; ``None``:
    per row exactly when an effect of the config draws them at reset. Every env of a config gets
    the same spec, so single and vector envs run the same compiled code.
    """
    if per_row is None:  # drawn per episode: the inertia, or the torquers' authority
        per_row = cfg.inertia_uncertainty > 0.0 or cfg.inertia_product_uncertainty > 0.0
        per_row = per_row or (cfg.torque_authority_min < 1.0 and not cfg.n_wheels)
    if per_row:
        Jarg = Jinvarg = None
    else:
        J = cfg.inertia_matrix
        Jinv = np.linalg.inv(J)
        if _diagonal(J):
            Jarg, Jinvarg = np.diag(J).copy(), np.diag(Jinv).copy()
        else:
            Jarg, Jinvarg = J.copy(), Jinv.copy()
    ws = float(cfg.wstar3) if cfg.wstar3 != 0.0 else None
    ggc = float(cfg.gg_coefficient) if cfg.gg_coefficient != 0.0 else None
    plan, elan = LY.params_layout(cfg), LY.episode_layout(cfg)
    # effects, one slot each, in the order of core.dynamics.rhs's ``terms``
    body_bias = np.array([plan.offset("body_bias"), elan.offset("body_bias")]) if "body_bias" in elan else None
    slan, olan = LY.state_layout(cfg), LY.observation_layout(cfg)
    dist = wheels = wheels4 = friction = uncertain = misalign = None
    if "disturbance" in elan:
        dist = np.array(
            [
                plan.offset("disturbance_ranges"),
                plan.offset("orbit_rate"),
                plan.offset("orbit_phase_step"),
                elan.offset("disturbance"),
                slan.offset("orbit_phase"),
                slan.offset("disturbance_torque"),
            ]
        )
    if "wheel_axes" in elan:
        wheels = np.array(
            [cfg.n_wheels]
            + [plan.offset(k) for k in _WHEEL_PARAMS]
            + [elan.offset(k) for k in ("wheel_axes", "wheel_speed_max", "wheel_authority")]
            + [slan.offset(k) for k in ("wheel_momentum", "wheel_speed", "angular_momentum")]
            + [olan.offset("wheel_momentum")]
        )
        wheels4 = np.zeros(1) if cfg.n_wheels == 4 else None
        if cfg.wheel_friction_viscous != 0.0 or cfg.wheel_friction_coulomb != 0.0:
            friction = np.array([plan.offset("wheel_friction")])
    if "inertia_axes" in plan:
        uncertain = np.array(
            [plan.offset(k) for k in _UNCERTAIN_PARAMS]
            + [elan.offset("misalignment") if "misalignment" in elan else -1]
        )
    if "misalignment" in elan and not cfg.n_wheels:
        misalign = np.array([elan.offset("misalignment")])
    return (
        Jarg,
        Jinvarg,
        1.0 if per_row else None,
        ws,
        ggc,
        body_bias,
        dist,
        wheels,
        wheels4,
        friction,
        uncertain,
        misalign,
        *G.slots(cfg, slan, plan, olan),  # actuation, sensors, history
    )


# positions in the spec (literal indices: numba indexes heterogeneous tuples statically)
S_J, S_JINV, S_AUTHORITY, S_WSTAR3, S_GGC, S_BODY_BIAS = 0, 1, 2, 3, 4, 5
S_DIST, S_WHEELS, S_WHEELS4, S_FRICTION, S_UNCERTAIN, S_MISALIGN = 6, 7, 8, 9, 10, 11
# the offsets in the effects' slots (index into the int64 slot array)
_WHEEL_PARAMS = (
    "wheel_allocation",
    "wheel_axes",
    "wheel_inertia",
    "wheel_max_torque",
    "wheel_max_speed",
    "wheel_initial_momentum",
    "wheel_momentum_spread",
)
(WL_N, WL_P_ALLOC, WL_P_AXES, WL_P_IW, WL_P_UMAX, WL_P_OMAX, WL_P_H0, WL_P_SPREAD) = range(8)
(WL_E_AXES, WL_E_OMAX, WL_E_AUTH, WL_S_H, WL_S_SPEED, WL_S_HTOT, WL_O_OBS) = range(8, 15)
DL_P_RANGES, DL_P_N, DL_P_STEP, DL_E_CF, DL_S_PHASE, DL_S_TORQUE = range(6)
_UNCERTAIN_PARAMS = (
    "inertia_axes",
    "inertia_moments",
    "inertia_uncertainty",
    "inertia_product_uncertainty",
    "torque_authority_min",
    "wheel_capacity_min",
    "misalignment_max",
)
UL_P_V, UL_P_LAM, UL_P_EPS, UL_P_P, UL_P_AUTH, UL_P_CAP, UL_P_MIS, UL_E_MIS = range(8)
S_ACTUATION, S_SENSORS, S_HISTORY = 12, 13, 14  # sc_attitude_env.envs.gnc


# --- effect hooks: each compiles to nothing when the effect's slot is None --------------------------
def _lane_matrix(M, x, b, off):
    """The inertia (or its inverse) of lane ``b``: ``M`` itself (the config's), or the row's own,
    row-major from the block scratch ``x[(off + k) * LANES + b]`` (copied there by :func:`_load_inertia`)."""
    raise NotImplementedError("compiled-only helper")


@overload(_lane_matrix, inline="always", jit_options={"cache": True})
def _lane_matrix_impl(M, x, b, off):
    if isinstance(M, types.NoneType):

        def per_row(M, x, b, off):
            L = LANES
            return (
                x[off * L + b],
                x[(off + 1) * L + b],
                x[(off + 2) * L + b],
                x[(off + 3) * L + b],
                x[(off + 4) * L + b],
                x[(off + 5) * L + b],
                x[(off + 6) * L + b],
                x[(off + 7) * L + b],
                x[(off + 8) * L + b],
            )

        return per_row
    return lambda M, x, b, off: M


_lanes_in, _lanes_out = G.lanes_in, G.lanes_out  # the block's copies between rows and lanes
assert G.LANES == LANES


def _load_inertia(M, ep, i0, x, nrows):
    """Copy the block's own inertias and inverses into the scratch (per-episode inertia only)."""
    raise NotImplementedError("compiled-only helper")


@overload(_load_inertia, inline="always", jit_options={"cache": True})
def _load_inertia_impl(M, ep, i0, x, nrows):
    if not isinstance(M, types.NoneType):
        return lambda M, ep, i0, x, nrows: None

    def load(M, ep, i0, x, nrows):
        _lanes_in(x, _XJ, ep, E_J, 9, i0, nrows)
        _lanes_in(x, _XJINV, ep, E_JINV, 9, i0, nrows)

    return load


def _torque_bound(authority, params, ep, i, j):
    """Torque bound [N m] of axis ``j`` of row ``i``."""
    raise NotImplementedError("compiled-only helper")


@overload(_torque_bound, inline="always", jit_options={"cache": True})
def _torque_bound_impl(authority, params, ep, i, j):
    if isinstance(authority, types.NoneType):
        return lambda authority, params, ep, i, j: params[P_MT + j]
    return lambda authority, params, ep, i, j: params[P_MT + j] * ep[E_AUTH + j, _u(i)]


def _lane_vec3(slot, ep, i):
    """An effect's 3 per-episode values of row ``i`` (``ep[slot[1]:slot[1]+3, i]``), or None when off."""
    raise NotImplementedError("compiled-only helper")


@overload(_lane_vec3, inline="always", jit_options={"cache": True})
def _lane_vec3_impl(slot, ep, i):
    if isinstance(slot, types.NoneType):
        return lambda slot, ep, i: None

    def values(slot, ep, i):
        o, iu = slot[1], _u(i)
        return ep[_u(o), iu], ep[_u(o + 1), iu], ep[_u(o + 2), iu]

    return values


# --- the drawn disturbance torques (SPEC 8.3): lane term, phase, info ---------------------------------
def _lane_dist(slot, n, x, b):
    """``dist`` of :func:`~sc_attitude_env.core.disturbance.add_disturbance` for lane ``b``, with the
    reference time 0: the step passes RK4 the stage times relative to the control step's start
    (the phase ``sin, cos(n t)`` at that start is the row's), so that the stage basis ``sin, cos``
    of ``n (t - t_ref)`` is the same in every lane and computed once per block, not per row."""
    raise NotImplementedError("compiled-only helper")


@overload(_lane_dist, inline="always", jit_options={"cache": True})
def _lane_dist_impl(slot, n, x, b):
    if isinstance(slot, types.NoneType):
        return lambda slot, n, x, b: None

    def lane(slot, n, x, b):
        L, c = LANES, _XCF * LANES + b
        cf = (
            x[c], x[c + L], x[c + 2 * L], x[c + 3 * L], x[c + 4 * L], x[c + 5 * L],
            x[c + 6 * L], x[c + 7 * L], x[c + 8 * L], x[c + 9 * L], x[c + 10 * L], x[c + 11 * L],
            x[c + 12 * L], x[c + 13 * L], x[c + 14 * L], x[c + 15 * L], x[c + 16 * L], x[c + 17 * L],
        )  # fmt: skip
        return cf, n, x[_XPH * L + b], x[(_XPH + 1) * L + b], 0.0

    return lane


# --- reaction wheels (SPEC 8.1): lane term, integrated state, command, clamp ---------------------------
def _lane_wheels(slot, four, consts, x, b):
    """``wheels`` of :func:`~sc_attitude_env.core.wheels.add_wheels` for row ``i`` (lane ``b``)."""
    raise NotImplementedError("compiled-only helper")


@overload(_lane_wheels, inline="always", jit_options={"cache": True})
def _lane_wheels_impl(slot, four, consts, x, b):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, consts, x, b: None
    if isinstance(four, types.NoneType):

        def three(slot, four, consts, x, b):
            L, c = LANES, _XWA * LANES + b
            A = (
                x[c], x[c + L], x[c + 2 * L], x[c + 3 * L], x[c + 4 * L], x[c + 5 * L],
                x[c + 6 * L], x[c + 7 * L], x[c + 8 * L],
            )  # fmt: skip
            u = (x[_XWU * L + b], x[(_XWU + 1) * L + b], x[(_XWU + 2) * L + b])
            return A, u, consts[0], consts[1]

        return three

    def four_wheels(slot, four, consts, x, b):
        L, c = LANES, _XWA * LANES + b
        A = (
            x[c], x[c + L], x[c + 2 * L], x[c + 3 * L], x[c + 4 * L], x[c + 5 * L],
            x[c + 6 * L], x[c + 7 * L], x[c + 8 * L], x[c + 9 * L], x[c + 10 * L], x[c + 11 * L],
        )  # fmt: skip
        u = (x[_XWU * L + b], x[(_XWU + 1) * L + b], x[(_XWU + 2) * L + b], x[(_XWU + 3) * L + b])
        return A, u, consts[0], consts[1]

    return four_wheels


def _friction_lane(friction, p):
    """``(c_v, c_c, Omega_c)`` of the wheels' friction, or None (off)."""
    raise NotImplementedError("compiled-only helper")


@overload(_friction_lane, inline="always", jit_options={"cache": True})
def _friction_lane_impl(friction, p):
    if isinstance(friction, types.NoneType):
        return lambda friction, p: None

    def values(friction, p):
        o = friction[0]
        return p[o], p[o + 1], p[o + 2]

    return values


def _lane_state(slot, four, x, b):
    """RK4's tuple state of lane ``b``: attitude and rate (7), then the wheel momenta (3 or 4)."""
    raise NotImplementedError("compiled-only helper")


@_jit_inline
def _core_lane(x, b):
    L = LANES
    return (x[b], x[L + b], x[2 * L + b], x[3 * L + b], x[4 * L + b], x[5 * L + b], x[6 * L + b])


@overload(_lane_state, inline="always", jit_options={"cache": True})
def _lane_state_impl(slot, four, x, b):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, x, b: _core_lane(x, b)
    if isinstance(four, types.NoneType):
        return lambda slot, four, x, b: (
            _core_lane(x, b)
            + (
                x[_XWH * LANES + b],
                x[(_XWH + 1) * LANES + b],
                x[(_XWH + 2) * LANES + b],
            )
        )
    return lambda slot, four, x, b: (
        _core_lane(x, b)
        + (
            x[_XWH * LANES + b],
            x[(_XWH + 1) * LANES + b],
            x[(_XWH + 2) * LANES + b],
            x[(_XWH + 3) * LANES + b],
        )
    )


def _store_lane_state(y, x, b):
    """Write RK4's tuple state ``y`` back to lane ``b`` of the scratch (entries 7.. are wheel momenta)."""
    raise NotImplementedError("compiled-only helper")


@_jit_inline
def _store_core(y, x, b):
    L = LANES
    x[b], x[L + b], x[2 * L + b], x[3 * L + b], x[4 * L + b], x[5 * L + b], x[6 * L + b] = (
        y[0],
        y[1],
        y[2],
        y[3],
        y[4],
        y[5],
        y[6],
    )


@_jit_inline
def _store_three(y, x, b):
    _store_core(y, x, b)
    x[_XWH * LANES + b] = y[7]
    x[(_XWH + 1) * LANES + b] = y[8]
    x[(_XWH + 2) * LANES + b] = y[9]


@_jit_inline
def _store_four(y, x, b):
    _store_three(y, x, b)
    x[(_XWH + 3) * LANES + b] = y[10]


@overload(_store_lane_state, inline="always", jit_options={"cache": True})
def _store_lane_state_impl(y, x, b):
    n = y.count - 7  # unrolled: a loop here keeps LLVM from vectorising the lane loop
    if n == 0:
        return lambda y, x, b: _store_core(y, x, b)
    if n == 3:
        return lambda y, x, b: _store_three(y, x, b)
    return lambda y, x, b: _store_four(y, x, b)


def _control(slot, m):
    """The torque applied to the body directly: ``m``, or zero when wheels actuate (their term acts)."""
    raise NotImplementedError("compiled-only helper")


@overload(_control, inline="always", jit_options={"cache": True})
def _control_impl(slot, m):
    if isinstance(slot, types.NoneType):
        return lambda slot, m: m
    return lambda slot, m: (0.0, 0.0, 0.0)


def _wheel_count(four):
    """The number of wheels as a compile-time constant: 4 with ``spec[S_WHEELS4]``, else 3 (the copy
    loops over the wheels' fields then have literal trip counts and vectorise)."""
    raise NotImplementedError("compiled-only helper")


@overload(_wheel_count, inline="always", jit_options={"cache": True})
def _wheel_count_impl(four):
    if isinstance(four, types.NoneType):
        return lambda four: 3
    return lambda four: 4


def _load_effects(spec, src, ep, i0, p, x, nrows):
    """Step phase 1 for the effects of the block's rows: after the torque commands ``x[_XM]``."""
    raise NotImplementedError("compiled-only helper")


@overload(_load_effects, inline="always", jit_options={"cache": True})
def _load_effects_impl(spec, src, ep, i0, p, x, nrows):
    dist, wheels, misalign = spec[S_DIST], spec[S_WHEELS], spec[S_MISALIGN]
    if all(isinstance(t, types.NoneType) for t in (dist, wheels, misalign)):
        return lambda spec, src, ep, i0, p, x, nrows: None

    def load(spec, src, ep, i0, p, x, nrows):
        _load_phase(spec[S_DIST], src, ep, i0, x, nrows)
        _misalign_torque(spec[S_MISALIGN], ep, i0, x, nrows)
        _command_wheels(spec[S_WHEELS], spec[S_WHEELS4], spec[S_ACTUATION], src, ep, i0, p, x, nrows)

    return load


def _load_phase(slot, src, ep, i0, x, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_load_phase, inline="always", jit_options={"cache": True})
def _load_phase_impl(slot, src, ep, i0, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, src, ep, i0, x, nrows: None

    def load(slot, src, ep, i0, x, nrows):
        _lanes_in(x, _XPH, src, slot[DL_S_PHASE], 2, i0, nrows)
        _lanes_in(x, _XCF, ep, slot[DL_E_CF], 18, i0, nrows)

    return load


def _misalign_torque(slot, ep, i0, x, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_misalign_torque, inline="always", jit_options={"cache": True})
def _misalign_torque_impl(slot, ep, i0, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, ep, i0, x, nrows: None

    def rotate(slot, ep, i0, x, nrows):  # torquers turned by dR: M = dR M_c (SPEC 8.5)
        o, L = slot[0], LANES
        for b in range(nrows):
            i = _u(i0 + b)
            e0, e1, e2 = ep[_u(o), i], ep[_u(o + 1), i], ep[_u(o + 2), i]
            e3, e4, e5 = ep[_u(o + 3), i], ep[_u(o + 4), i], ep[_u(o + 5), i]
            e6, e7, e8 = ep[_u(o + 6), i], ep[_u(o + 7), i], ep[_u(o + 8), i]
            m0, m1, m2 = x[_XM * L + b], x[(_XM + 1) * L + b], x[(_XM + 2) * L + b]
            r0 = e0 * m0 + e1 * m1 + e2 * m2
            r1 = e3 * m0 + e4 * m1 + e5 * m2
            r2 = e6 * m0 + e7 * m1 + e8 * m2
            x[_XM * L + b], x[(_XM + 1) * L + b], x[(_XM + 2) * L + b] = r0, r1, r2
            x[_XMS * L + b] = abs(r0) + abs(r1) + abs(r2)

    return rotate


def _command_wheels(slot, four, act, src, ep, i0, p, x, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_command_wheels, inline="always", jit_options={"cache": True})
def _command_wheels_impl(slot, four, act, src, ep, i0, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, act, src, ep, i0, p, x, nrows: None

    def load(slot, four, act, src, ep, i0, p, x, nrows):
        """The block's wheel parameters and states into the scratch, for :func:`_command_lanes`
        and the integration: spin axes, motor authorities, speed limit, momenta, and the motors'
        fault and lag states."""
        n = _wheel_count(four)
        _lanes_in(x, _XWOM, ep, slot[WL_E_OMAX], 1, i0, nrows)
        _lanes_in(x, _XWA, ep, slot[WL_E_AXES], 3 * n, i0, nrows)
        _lanes_in(x, _XWAU, ep, slot[WL_E_AUTH], n, i0, nrows)
        _lanes_in(x, _XWH, src, slot[WL_S_H], n, i0, nrows)
        G.wheel_load(act, src, x, LANES, i0, nrows, n)

    return load


@_jit_inline
def _wheel_command(ac, p, x, b, k, pa, umax, g, inv_iw, omax, m0, m1, m2, w0, w1, w2):
    """Motor torque of wheel ``k`` of lane ``b`` held over the step (SPEC 8.1): ``u_k = -(A+ M_c)_k``
    clipped to the motor limit, scaled by the episode's authority, through the motor's fault
    and lag, then cut by the speed limit over the control step (only in the direction that would
    drive the wheel past it). Selects only (vectorised across lanes); ``ac``: the motors' fault
    and lag constants (:func:`~sc_attitude_env.envs.gnc.wheel_lane_constants`)."""
    L = LANES
    u = -(p[_u(pa + 3 * k)] * m0 + p[_u(pa + 3 * k + 1)] * m1 + p[_u(pa + 3 * k + 2)] * m2)
    auth = x[(_XWAU + k) * L + b]
    u = min(umax, max(-umax, u)) * auth
    u = G.wheel_actuate_lane(ac, x, L, b, k, u, umax * auth)  # fault, motor lag
    c = (_XWA + 3 * k) * L + b
    om = x[(_XWH + k) * L + b] * inv_iw - (x[c] * w0 + x[c + L] * w1 + x[c + 2 * L] * w2)
    up = min(u, max(0.0, (omax - om) * g))
    down = max(u, min(0.0, (-omax - om) * g))
    u = G.select(u > 0.0, up, G.select(u < 0.0, down, u))
    x[(_XWU + k) * L + b] = u
    return u


@_jit_inline
def _wheel_reaction(ac, p, x, b, k, pa, umax, g, inv_iw, omax, m, w, r):
    """``r - a_k u_k``: the reaction ``r`` (3-tuple) after wheel ``k``'s held torque ``u_k``
    (:func:`_wheel_command`; ``m`` the body-torque command, ``w`` the rate)."""
    u = _wheel_command(ac, p, x, b, k, pa, umax, g, inv_iw, omax, m[0], m[1], m[2], w[0], w[1], w[2])
    c = (_XWA + 3 * k) * LANES + b
    return r[0] - x[c] * u, r[1] - x[c + LANES] * u, r[2] - x[c + 2 * LANES] * u


def _command_row(four, ac, p, x, b, pa, umax, g, inv_iw, omax, m, w):
    """The reaction ``-A u`` of lane ``b``'s 3 or 4 wheels (:func:`_wheel_reaction` per wheel)."""
    raise NotImplementedError("compiled-only helper")


# The per-wheel calls below are written out, with the wheel index a literal: a ``for k in range(n)``
# loop leaves index arithmetic that LLVM cannot prove non-negative when it vectorises the lane loop
# (numba's wraparound of negative indices then stays in), and the lane loop is not vectorised.
@overload(_command_row, inline="always", jit_options={"cache": True})
def _command_row_impl(four, ac, p, x, b, pa, umax, g, inv_iw, omax, m, w):
    if isinstance(four, types.NoneType):

        def three(four, ac, p, x, b, pa, umax, g, inv_iw, omax, m, w):
            r = _wheel_reaction(ac, p, x, b, 0, pa, umax, g, inv_iw, omax, m, w, (0.0, 0.0, 0.0))
            r = _wheel_reaction(ac, p, x, b, 1, pa, umax, g, inv_iw, omax, m, w, r)
            return _wheel_reaction(ac, p, x, b, 2, pa, umax, g, inv_iw, omax, m, w, r)

        return three

    def four_wheels(four, ac, p, x, b, pa, umax, g, inv_iw, omax, m, w):
        r = _wheel_reaction(ac, p, x, b, 0, pa, umax, g, inv_iw, omax, m, w, (0.0, 0.0, 0.0))
        r = _wheel_reaction(ac, p, x, b, 1, pa, umax, g, inv_iw, omax, m, w, r)
        r = _wheel_reaction(ac, p, x, b, 2, pa, umax, g, inv_iw, omax, m, w, r)
        return _wheel_reaction(ac, p, x, b, 3, pa, umax, g, inv_iw, omax, m, w, r)

    return four_wheels


def _command_lanes(slot, four, act, p, x, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_command_lanes, inline="always", jit_options={"cache": True})
def _command_lanes_impl(slot, four, act, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, act, p, x, nrows: None

    def command(slot, four, act, p, x, nrows):
        """The held motor torques of the block's rows (:func:`_wheel_command`, one wheel after
        the other); the body-torque record ``x[_XM]`` becomes their reaction ``-A u`` (true axes)."""
        L = LANES
        pa = slot[WL_P_ALLOC]
        iw, umax = p[slot[WL_P_IW]], p[slot[WL_P_UMAX]]
        g = iw / p[P_DT]
        inv_iw = 1.0 / iw
        ac = G.wheel_lane_constants(act, p)
        for b in range(nrows):
            m = (x[_XM * L + b], x[(_XM + 1) * L + b], x[(_XM + 2) * L + b])
            w = (x[(_XQ + 4) * L + b], x[(_XQ + 5) * L + b], x[(_XQ + 6) * L + b])
            r0, r1, r2 = _command_row(four, ac, p, x, b, pa, umax, g, inv_iw, x[_XWOM * L + b], m, w)
            x[_XM * L + b], x[(_XM + 1) * L + b], x[(_XM + 2) * L + b] = r0, r1, r2
            x[_XMS * L + b] = abs(r0) + abs(r1) + abs(r2)

    return command


@_jit_inline
def _past_limit(x, b, k, inv_iw, omax, w0, w1, w2):
    """Whether wheel ``k`` of lane ``b`` spins past its limit ``omax``."""
    c = (_XWA + 3 * k) * LANES + b
    om = x[(_XWH + k) * LANES + b] * inv_iw - (x[c] * w0 + x[c + LANES] * w1 + x[c + 2 * LANES] * w2)
    return (om > omax) | (om < -omax)


def _over_speed_row(four, x, b, inv_iw, omax, w0, w1, w2):
    raise NotImplementedError("compiled-only helper")


@overload(_over_speed_row, inline="always", jit_options={"cache": True})
def _over_speed_row_impl(four, x, b, inv_iw, omax, w0, w1, w2):
    if isinstance(four, types.NoneType):
        return lambda four, x, b, inv_iw, omax, w0, w1, w2: (
            _past_limit(x, b, 0, inv_iw, omax, w0, w1, w2)
            | _past_limit(x, b, 1, inv_iw, omax, w0, w1, w2)
            | _past_limit(x, b, 2, inv_iw, omax, w0, w1, w2)
        )
    return lambda four, x, b, inv_iw, omax, w0, w1, w2: (
        _past_limit(x, b, 0, inv_iw, omax, w0, w1, w2)
        | _past_limit(x, b, 1, inv_iw, omax, w0, w1, w2)
        | _past_limit(x, b, 2, inv_iw, omax, w0, w1, w2)
        | _past_limit(x, b, 3, inv_iw, omax, w0, w1, w2)
    )


def _over_speed(slot, four, p, x, nrows):
    """Whether a wheel of the block is past its speed limit (then :func:`_clamp_pass` clamps)."""
    raise NotImplementedError("compiled-only helper")


@overload(_over_speed, inline="always", jit_options={"cache": True})
def _over_speed_impl(slot, four, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, p, x, nrows: False

    def check(slot, four, p, x, nrows):  # an or-reduction over the lanes (vectorised)
        L = LANES
        inv_iw = 1.0 / p[slot[WL_P_IW]]
        out = False
        for b in range(nrows):
            out |= _over_speed_row(four, x, b, inv_iw, x[_XWOM * L + b], x[4 * L + b], x[5 * L + b], x[6 * L + b])
        return out

    return check


def _clamp_constant(x, b, k, inv_iw, Jinv):
    """Wheel ``k``'s constants of the speed clamp for lane ``b`` (they depend on the episode only):
    ``J^-1 a_k`` into ``x[_XWJA + 3 k ..]`` and the denominator ``1/I_w + a_k . J^-1 a_k`` into
    ``x[_XWDEN + k]``, the same operations in the same order as ``core.wheels.clamp_speeds``'."""
    raise NotImplementedError("compiled-only helper")


@overload(_clamp_constant, inline="always", jit_options={"cache": True})
def _clamp_constant_impl(x, b, k, inv_iw, Jinv):
    def constant(x, b, k, inv_iw, Jinv):
        L = LANES
        c = (_XWA + 3 * k) * L + b
        a0, a1, a2 = x[c], x[c + L], x[c + 2 * L]
        j0, j1, j2 = _mat3(Jinv, a0, a1, a2)
        c = (_XWJA + 3 * k) * L + b
        x[c], x[c + L], x[c + 2 * L] = j0, j1, j2
        x[(_XWDEN + k) * L + b] = inv_iw + a0 * j0 + a1 * j1 + a2 * j2

    return constant


def _clamp_constants(slot, four, p, x, nrows, Jinv):
    """The speed clamp's per-episode constants of the block's lanes (:func:`_clamp_constant`),
    computed once per step, before the step's first clamp."""
    raise NotImplementedError("compiled-only helper")


@overload(_clamp_constants, inline="always", jit_options={"cache": True})
def _clamp_constants_impl(slot, four, p, x, nrows, Jinv):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, p, x, nrows, Jinv: None

    def three(slot, four, p, x, nrows, Jinv):
        inv_iw = 1.0 / p[slot[WL_P_IW]]
        for b in range(nrows):
            J = _lane_matrix(Jinv, x, b, _XJINV)
            _clamp_constant(x, b, 0, inv_iw, J)
            _clamp_constant(x, b, 1, inv_iw, J)
            _clamp_constant(x, b, 2, inv_iw, J)

    def four_wheels(slot, four, p, x, nrows, Jinv):
        inv_iw = 1.0 / p[slot[WL_P_IW]]
        for b in range(nrows):
            J = _lane_matrix(Jinv, x, b, _XJINV)
            _clamp_constant(x, b, 0, inv_iw, J)
            _clamp_constant(x, b, 1, inv_iw, J)
            _clamp_constant(x, b, 2, inv_iw, J)
            _clamp_constant(x, b, 3, inv_iw, J)

    return three if isinstance(four, types.NoneType) else four_wheels


@_jit_inline
def _clamp_wheel(x, b, k, inv_iw, omax, w0, w1, w2):
    """One correction of the wheels' speed clamp (``core.wheels.clamp_speeds``) for wheel ``k`` of
    lane ``b`` as selects (no branch): the correction where the wheel is past its limit, nothing
    changed elsewhere; returns ``w``. ``J^-1 a_k`` and the denominator come from
    :func:`_clamp_constants`."""
    L = LANES
    c = (_XWA + 3 * k) * L + b
    a0, a1, a2 = x[c], x[c + L], x[c + 2 * L]
    hk = x[(_XWH + k) * L + b]
    om = hk * inv_iw - (a0 * w0 + a1 * w1 + a2 * w2)
    up, down = om > omax, om < -omax
    over = up | down
    c = (_XWJA + 3 * k) * L + b
    j0, j1, j2 = x[c], x[c + L], x[c + 2 * L]
    dh = (G.select(up, omax, -omax) - om) / x[(_XWDEN + k) * L + b]
    x[(_XWH + k) * L + b] = G.select(over, hk + dh, hk)
    return G.select(over, w0 - j0 * dh, w0), G.select(over, w1 - j1 * dh, w1), G.select(over, w2 - j2 * dh, w2)


def _clamp_pass(slot, four, p, x, nrows):
    """One pass of the wheels' speed clamp (``core.wheels.clamp_speeds``) over the wheels of every
    lane of the block, as a lane loop that vectorises, each correction a select. Needs the step's
    :func:`_clamp_constants`."""
    raise NotImplementedError("compiled-only helper")


@overload(_clamp_pass, inline="always", jit_options={"cache": True})
def _clamp_pass_impl(slot, four, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, p, x, nrows: None

    def three(slot, four, p, x, nrows):
        L = LANES
        inv_iw = 1.0 / p[slot[WL_P_IW]]
        for b in range(nrows):
            omax = x[_XWOM * L + b]
            w0, w1, w2 = x[4 * L + b], x[5 * L + b], x[6 * L + b]
            w0, w1, w2 = _clamp_wheel(x, b, 0, inv_iw, omax, w0, w1, w2)
            w0, w1, w2 = _clamp_wheel(x, b, 1, inv_iw, omax, w0, w1, w2)
            w0, w1, w2 = _clamp_wheel(x, b, 2, inv_iw, omax, w0, w1, w2)
            x[4 * L + b], x[5 * L + b], x[6 * L + b] = w0, w1, w2

    def four_wheels(slot, four, p, x, nrows):
        L = LANES
        inv_iw = 1.0 / p[slot[WL_P_IW]]
        for b in range(nrows):
            omax = x[_XWOM * L + b]
            w0, w1, w2 = x[4 * L + b], x[5 * L + b], x[6 * L + b]
            w0, w1, w2 = _clamp_wheel(x, b, 0, inv_iw, omax, w0, w1, w2)
            w0, w1, w2 = _clamp_wheel(x, b, 1, inv_iw, omax, w0, w1, w2)
            w0, w1, w2 = _clamp_wheel(x, b, 2, inv_iw, omax, w0, w1, w2)
            w0, w1, w2 = _clamp_wheel(x, b, 3, inv_iw, omax, w0, w1, w2)
            x[4 * L + b], x[5 * L + b], x[6 * L + b] = w0, w1, w2

    return three if isinstance(four, types.NoneType) else four_wheels


def _store_effects(spec, dst, p, x, i0, nrows):
    """Step phase 4 for the effects: the block's integrated states and phases into the new state
    columns ``dst``."""
    raise NotImplementedError("compiled-only helper")


@overload(_store_effects, inline="always", jit_options={"cache": True})
def _store_effects_impl(spec, dst, p, x, i0, nrows):
    dist, wheels = spec[S_DIST], spec[S_WHEELS]

    def store(spec, dst, p, x, i0, nrows):
        _store_wheels(spec[S_WHEELS], spec[S_WHEELS4], dst, x, i0, nrows)
        _store_phase(spec[S_DIST], dst, p, x, i0, nrows)

    if isinstance(dist, types.NoneType) and isinstance(wheels, types.NoneType):
        return lambda spec, dst, p, x, i0, nrows: None
    return store


def _store_wheel_lag(slot, four, act, dst, x, i0, nrows):
    """The wheel motors' new lag states of the block into ``dst`` (with wheels and a lag)."""
    raise NotImplementedError("compiled-only helper")


@overload(_store_wheel_lag, inline="always", jit_options={"cache": True})
def _store_wheel_lag_impl(slot, four, act, dst, x, i0, nrows):
    if isinstance(slot, types.NoneType) or isinstance(act, types.NoneType):
        return lambda slot, four, act, dst, x, i0, nrows: None
    return lambda slot, four, act, dst, x, i0, nrows: G.wheel_store(act, dst, x, LANES, i0, nrows, _wheel_count(four))


def _store_wheels(slot, four, dst, x, i0, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_store_wheels, inline="always", jit_options={"cache": True})
def _store_wheels_impl(slot, four, dst, x, i0, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, dst, x, i0, nrows: None
    return lambda slot, four, dst, x, i0, nrows: _lanes_out(dst, slot[WL_S_H], x, _XWH, _wheel_count(four), i0, nrows)


def _store_phase(slot, dst, p, x, i0, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_store_phase, inline="always", jit_options={"cache": True})
def _store_phase_impl(slot, dst, p, x, i0, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, dst, p, x, i0, nrows: None

    def store(slot, dst, p, x, i0, nrows):
        st = slot[DL_P_STEP]
        ss, cs = p[st], p[st + 1]
        o0, o1 = _u(slot[DL_S_PHASE]), _u(slot[DL_S_PHASE] + 1)
        for b in range(nrows):
            sn, cn = advance_phase(x[_XPH * LANES + b], x[(_XPH + 1) * LANES + b], ss, cs)
            iu = _u(i0 + b)
            dst[o0, iu], dst[o1, iu] = sn, cn

    return store


def _effect_constants(spec, p):
    """The effects' config constants the integration reads, fetched once per block (loads from
    ``params`` inside the SIMD loop would defeat its vectorisation): ``(n, wheels)``, ``n`` the
    orbital rate of the disturbances or None, ``wheels`` ``(1/I_w, friction or None)`` or None."""
    raise NotImplementedError("compiled-only helper")


@overload(_effect_constants, inline="always", jit_options={"cache": True})
def _effect_constants_impl(spec, p):
    dist, wheels, _friction = spec[S_DIST], spec[S_WHEELS], spec[S_FRICTION]
    no_dist, no_wheels = isinstance(dist, types.NoneType), isinstance(wheels, types.NoneType)

    def consts(spec, p):
        n = None if no_dist else p[spec[S_DIST][DL_P_N]]
        w = None if no_wheels else (1.0 / p[spec[S_WHEELS][WL_P_IW]], _friction_lane(spec[S_FRICTION], p))
        return n, w

    if no_dist and no_wheels:
        return lambda spec, p: (None, None)
    if no_dist:
        return lambda spec, p: (None, (1.0 / p[spec[S_WHEELS][WL_P_IW]], _friction_lane(spec[S_FRICTION], p)))
    if no_wheels:
        return lambda spec, p: (p[spec[S_DIST][DL_P_N]], None)
    return consts


@_jit_inline
def _lane_terms(spec, ep, i, consts, x, b):
    """The ``terms`` argument of :func:`~sc_attitude_env.core.dynamics.rhs` for row ``i`` (lane ``b``
    of the scratch ``x``): the config-wide coefficients as they are, the effects' per-episode
    values and the wheels' held motor torques from the scratch, ``consts`` from
    :func:`_effect_constants`."""
    return (
        spec[S_WSTAR3],
        spec[S_GGC],
        _lane_vec3(spec[S_BODY_BIAS], ep, i),
        _lane_dist(spec[S_DIST], consts[0], x, b),
        _lane_wheels(spec[S_WHEELS], spec[S_WHEELS4], consts[1], x, b),
    )


def _reset_vec3(slot, e, p):
    """Episode values of a per-episode 3-vector: the config's (``p[slot[0]:+3]``); no draw."""
    raise NotImplementedError("compiled-only helper")


@overload(_reset_vec3, inline="always", jit_options={"cache": True})
def _reset_vec3_impl(slot, e, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, e, p: None

    def copy(slot, e, p):
        for k in range(3):
            e[slot[1] + k] = p[slot[0] + k]

    return copy


@_jit_inline
def _nominal_episode(e, p, spec):
    """Episode row ``e`` with the config's (nominal) values of every per-episode parameter."""
    for k in range(9):
        e[E_J + k] = p[P_J + k]
        e[E_JINV + k] = p[P_JINV + k]
    for k in range(3):
        e[E_AUTH + k] = 1.0
    # effects, in episode-layout order: one line each
    _reset_vec3(spec[S_BODY_BIAS], e, p)  # body_bias: the config's constant
    _nominal_wheels(spec[S_WHEELS], e, p)  # nominal axes, speed limit, authority 1
    _nominal_misalignment(spec[S_UNCERTAIN], e)  # identity
    # the disturbance coefficients are zero (the row is zeroed) until drawn


def _nominal_wheels(slot, e, p):
    raise NotImplementedError("compiled-only helper")


@overload(_nominal_wheels, inline="always", jit_options={"cache": True})
def _nominal_wheels_impl(slot, e, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, e, p: None

    def nominal(slot, e, p):
        n = slot[WL_N]
        for k in range(3 * n):
            e[slot[WL_E_AXES] + k] = p[slot[WL_P_AXES] + k]
        e[slot[WL_E_OMAX]] = p[slot[WL_P_OMAX]]
        for k in range(n):
            e[slot[WL_E_AUTH] + k] = 1.0

    return nominal


def _nominal_misalignment(slot, e):
    raise NotImplementedError("compiled-only helper")


@overload(_nominal_misalignment, inline="always", jit_options={"cache": True})
def _nominal_misalignment_impl(slot, e):
    if isinstance(slot, types.NoneType):
        return lambda slot, e: None

    def identity(slot, e):
        o = slot[UL_E_MIS]
        if o >= 0:
            for k in range(9):
                e[o + k] = 1.0 if k % 4 == 0 else 0.0

    return identity


def _draw_uncertainty(slot, wheels, e, pcg, j, p):
    """Per-episode model uncertainty (SPEC 8.5), in this order: inertia (redrawn until physical),
    torque authority (per torque axis, or per wheel), wheel capacity, misalignment."""
    raise NotImplementedError("compiled-only helper")


@overload(_draw_uncertainty, inline="always", jit_options={"cache": True})
def _draw_uncertainty_impl(slot, wheels, e, pcg, j, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, wheels, e, pcg, j, p: None
    has_wheels = not isinstance(wheels, types.NoneType)

    def draw(slot, wheels, e, pcg, j, p):
        eps, pp = p[slot[UL_P_EPS]], p[slot[UL_P_P]]
        if eps > 0.0 or pp > 0.0:
            V, lam = np.empty((3, 3)), np.empty(3)
            Jm, Jinv = np.empty((3, 3)), np.empty((3, 3))
            for k in range(9):
                V[k // 3, k % 3] = p[slot[UL_P_V] + k]
            for k in range(3):
                lam[k] = p[slot[UL_P_LAM] + k]
            EP.draw_inertia(pcg, j, V, lam, eps, pp, Jm, Jinv)
            for k in range(9):
                e[E_J + k] = Jm[k // 3, k % 3]
                e[E_JINV + k] = Jinv[k // 3, k % 3]
        alo = p[slot[UL_P_AUTH]]
        if alo < 1.0:
            if has_wheels:
                for k in range(wheels[WL_N]):
                    e[wheels[WL_E_AUTH] + k] = R.uniform(pcg, j, alo, 1.0)
            else:
                for k in range(3):
                    e[E_AUTH + k] = R.uniform(pcg, j, alo, 1.0)
        if has_wheels:
            clo = p[slot[UL_P_CAP]]
            if clo < 1.0:
                e[wheels[WL_E_OMAX]] = p[wheels[WL_P_OMAX]] * R.uniform(pcg, j, clo, 1.0)
        dmax = p[slot[UL_P_MIS]]
        if dmax > 0.0:
            dR = np.empty((3, 3))
            EP.draw_misalignment(pcg, j, dmax, dR)
            o = slot[UL_E_MIS]
            for k in range(9):
                e[o + k] = dR[k // 3, k % 3]
            if has_wheels:  # the wheels spin about dR a_k
                ea, pa = wheels[WL_E_AXES], wheels[WL_P_AXES]
                for k in range(wheels[WL_N]):
                    a0, a1, a2 = p[pa + 3 * k], p[pa + 3 * k + 1], p[pa + 3 * k + 2]
                    for r in range(3):
                        e[ea + 3 * k + r] = dR[r, 0] * a0 + dR[r, 1] * a1 + dR[r, 2] * a2

    return draw


def _draw_disturbance(slot, s, e, pcg, j, p):
    raise NotImplementedError("compiled-only helper")


@overload(_draw_disturbance, inline="always", jit_options={"cache": True})
def _draw_disturbance_impl(slot, s, e, pcg, j, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, e, pcg, j, p: None

    def draw(slot, s, e, pcg, j, p):
        ranges, cf = np.empty((4, 2)), np.empty(18)
        for k in range(8):
            ranges[k // 2, k % 2] = p[slot[DL_P_RANGES] + k]
        EP.draw_disturbance(pcg, j, ranges, cf)
        for k in range(18):
            e[slot[DL_E_CF] + k] = cf[k]
        s[slot[DL_S_PHASE]], s[slot[DL_S_PHASE] + 1] = 0.0, 1.0  # sin, cos of n t at t = 0

    return draw


def _initial_wheels(slot, s, e, pcg, j, p):
    raise NotImplementedError("compiled-only helper")


@overload(_initial_wheels, inline="always", jit_options={"cache": True})
def _initial_wheels_impl(slot, s, e, pcg, j, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, e, pcg, j, p: None

    def initial(slot, s, e, pcg, j, p):
        """``h_k = I_w Omega_k + I_w a_k^T w``, ``I_w Omega_k`` the config's value (+ a uniform draw)."""
        iw, spread = p[slot[WL_P_IW]], p[slot[WL_P_SPREAD]]
        ea = slot[WL_E_AXES]
        for k in range(slot[WL_N]):
            rel = p[slot[WL_P_H0] + k]
            if spread > 0.0:
                rel += R.uniform(pcg, j, -spread, spread)
            a_w = e[ea + 3 * k] * s[_W] + e[ea + 3 * k + 1] * s[_W + 1] + e[ea + 3 * k + 2] * s[_W + 2]
            s[slot[WL_S_H] + k] = rel + iw * a_w

    return initial


@_jit_inline
def _reset_effects(s, e, pcg, j, p, spec):
    """The per-episode parameters of a fresh episode in episode row ``e`` (generator row ``j``),
    and the effects' initial states in state row ``s`` (zeroed before).

    The row first gets the config's values (:func:`_nominal_episode`); then each effect that
    randomises its parameters draws them, after the initial attitude, rate and target and in the
    order of the episode layout (fixed, so that seeds reproduce), one line each. Without any,
    nothing is drawn.
    """
    _nominal_episode(e, p, spec)
    _draw_uncertainty(spec[S_UNCERTAIN], spec[S_WHEELS], e, pcg, j, p)  # SPEC 8.5
    _draw_disturbance(spec[S_DIST], s, e, pcg, j, p)  # SPEC 8.3
    _initial_wheels(spec[S_WHEELS], s, e, pcg, j, p)  # SPEC 8.1
    G.reset_actuation(spec[S_ACTUATION], s, pcg, j, p, p[P_DT])  # the fault (3 uniforms)
    G.reset_sensors(spec[S_SENSORS], s, pcg, j, p)  # gyro bias (3 normals), first measurement


@_jit
def _nominal_episode_columns(episode, params, spec):
    for i in range(episode.shape[1]):
        _nominal_episode(episode[:, i], params, spec)


def nominal_episode_rows(episode, params, spec):
    """Every row of ``episode`` (N, episode dim) with the config's values (no draws): for observing
    or stepping states built outside a reset."""
    _nominal_episode_columns(episode.T, params, spec)


@_jit_inline
def _obs_values(q0, q1, q2, q3, w0, w1, w2, t0, t1, t2, t3, ws, inv_max_rate, signed):
    """Observation of one state from scalars: pure arithmetic, no branches (vectorisable).

    Returns ``(d0, d1, d2, d3, o4, o5, o6, s2x, s2y, s2z, s3x, s3y, s3z, vn, rate)``: the error
    quaternion, the clipped scaled relative rate, columns 2 and 3 of ``S(L)``, ``|vec d|`` and
    ``|w_rel|`` [rad/s].
    """
    # d = conj(L_S) (x) L  (SPEC section 4: d0 = L_S.L, vec d = -B(L)^T L_S)
    d0 = t0 * q0 + t1 * q1 + t2 * q2 + t3 * q3
    d1 = t0 * q1 - q0 * t1 - (t2 * q3 - t3 * q2)
    d2 = t0 * q2 - q0 * t2 - (t3 * q1 - t1 * q3)
    d3 = t0 * q3 - q0 * t3 - (t1 * q2 - t2 * q1)
    if not signed and d0 < 0.0:  # canonical representative, sign(0) = +1
        d0, d1, d2, d3 = -d0, -d1, -d2, -d3
    # columns 2 and 3 of S(L): local vertical and orbit normal in body axes
    s2x = 2.0 * (q1 * q2 + q0 * q3)
    s2y = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    s2z = 2.0 * (q2 * q3 - q0 * q1)
    s3x = 2.0 * (q1 * q3 - q0 * q2)
    s3y = 2.0 * (q2 * q3 + q0 * q1)
    s3z = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    r0, r1, r2 = w0 - ws * s3x, w1 - ws * s3y, w2 - ws * s3z
    # rates scaled by max_rate; clipped only on a failing (terminal) step where |w_rel| > max_rate
    o4 = min(1.0, max(-1.0, r0 * inv_max_rate))
    o5 = min(1.0, max(-1.0, r1 * inv_max_rate))
    o6 = min(1.0, max(-1.0, r2 * inv_max_rate))
    vn = math.sqrt(d1 * d1 + d2 * d2 + d3 * d3)
    rate = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    return d0, d1, d2, d3, o4, o5, o6, s2x, s2y, s2z, s3x, s3y, s3z, vn, rate


# Cephes atan: rational approximation on |x| <= 0.66, after reduction (accurate to ~2 ulp)
_AT_P0, _AT_P1, _AT_P2, _AT_P3, _AT_P4 = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_AT_Q0, _AT_Q1, _AT_Q2, _AT_Q3, _AT_Q4 = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
_PIO2_HI, _PIO2_LO = 1.5707963267948966, 6.123233995736765886130e-17  # pi/2 = HI + LO
_PIO4_HI, _PIO4_LO = 0.7853981633974483, 3.061616997868382943065e-17


@_jit_inline
def _atan2_pos(y, x):
    """``atan2(y, x)`` for ``y, x >= 0`` (not both 0) in [0, pi/2], branch-free so that it vectorises.

    libm's ``atan2`` is a scalar call that cost a third of the whole step; this is Cephes' ``atan``
    with its argument reduction written as selects. Agrees with ``math.atan2`` to a few ulp
    (tests/test_kernel.py)."""
    swap = y > x
    num = min(y, x)
    den = max(y, x)
    big = num > 0.66 * den  # t = num/den in (0.66, 1]: atan(t) = pi/4 + atan((t - 1)/(t + 1))
    t = (num - den) / (num + den) if big else num / den
    z = t * t
    pz = (((_AT_P0 * z + _AT_P1) * z + _AT_P2) * z + _AT_P3) * z + _AT_P4
    qz = ((((z + _AT_Q0) * z + _AT_Q1) * z + _AT_Q2) * z + _AT_Q3) * z + _AT_Q4
    r = t + t * (z * pz / qz)
    r = (_PIO4_HI + (r + _PIO4_LO)) if big else r
    return (_PIO2_HI - r) + _PIO2_LO if swap else r


@_jit_inline
def _error_angle(vn, d0):
    """Rotation angle [rad] of the error quaternion ``d`` from ``|vec d|`` and ``d0`` (in [0, pi])."""
    a = abs(d0)
    return 0.0 if vn == 0.0 and a == 0.0 else 2.0 * _atan2_pos(vn, a)


@_jit
def _error_angles(vn, d0):
    """:func:`_error_angle` over arrays (tests)."""
    out = np.empty(vn.shape[0])
    for i in range(vn.shape[0]):
        out[i] = _error_angle(vn[i], d0[i])
    return out


@_jit_inline
def _reward_status(angle, rate, usum, hold, finite, p):
    """Reward, status and new hold time [s] of one env after a step (scalars in, scalars out).

    ``angle`` error angle [rad], ``rate`` ``|w_rel|`` [rad/s], ``usum = sum|u_i|``, ``hold`` the
    time already spent inside the tolerances [s], ``finite`` whether the new state is finite.
    Written as selects (vectorised across rows). Success needs the tolerances met on this step
    (with ``hold_time = 0`` too). A non-finite state is a failure (``NONFINITE``) with the
    per-step lower bound ``-(a + b + c) - reward_failure`` as reward, never NaN.
    """
    dt = p[P_DT]
    inside = angle <= p[P_SANG] and rate <= p[P_SRATE]
    hold = hold + dt if inside else 0.0
    r = -(p[P_RANG] * angle / math.pi + p[P_RRATE] * min(rate / p[P_MAXRATE], 1.0) + p[P_RTORQUE] * usum / 3.0)
    fail = rate > p[P_MAXRATE]
    succ = inside and (not fail) and hold >= p[P_HOLD] - 1e-9 * dt
    r = r - p[P_RFAIL] if fail else (r + p[P_RSUCC] if succ else r)
    st = FAILURE if fail else (SUCCESS if succ else RUNNING)
    worst = -(p[P_RANG] + p[P_RRATE] + p[P_RTORQUE]) - p[P_RFAIL]
    r = r if finite else worst
    st = st if finite else NONFINITE
    return r, st, hold


def _observe_effects(spec, s, e, p, obs):
    """The effects' entries of the observation of one row (after the core ones) and their derived
    state fields (info): one line per effect."""
    raise NotImplementedError("compiled-only helper")


@overload(_observe_effects, inline="always", jit_options={"cache": True})
def _observe_effects_impl(spec, s, e, p, obs):
    if isinstance(spec[S_WHEELS], types.NoneType) and isinstance(spec[S_DIST], types.NoneType):
        return lambda spec, s, e, p, obs: None

    def observe(spec, s, e, p, obs):
        _observe_wheels(spec[S_WHEELS], s, e, p, obs)
        _observe_disturbance(spec[S_DIST], s, e, p)

    return observe


def _observe_lanes(spec, p, x, nrows):
    """The effects' observation entries and derived state fields of the block's new states, in
    the scratch (vectorised across lanes; the same operations as :func:`_observe_effects`)."""
    raise NotImplementedError("compiled-only helper")


@overload(_observe_lanes, inline="always", jit_options={"cache": True})
def _observe_lanes_impl(spec, p, x, nrows):
    if isinstance(spec[S_WHEELS], types.NoneType) and isinstance(spec[S_DIST], types.NoneType):
        return lambda spec, p, x, nrows: None

    def observe(spec, p, x, nrows):
        _observe_wheel_lanes(spec[S_WHEELS], spec[S_WHEELS4], spec[S_J], p, x, nrows)
        _observe_dist_lanes(spec[S_DIST], p, x, nrows)

    return observe


def _store_observed(spec, dst, x, i0, nrows):
    """:func:`_observe_lanes`' state fields of the block into the state columns ``dst``."""
    raise NotImplementedError("compiled-only helper")


@overload(_store_observed, inline="always", jit_options={"cache": True})
def _store_observed_impl(spec, dst, x, i0, nrows):
    if isinstance(spec[S_WHEELS], types.NoneType) and isinstance(spec[S_DIST], types.NoneType):
        return lambda spec, dst, x, i0, nrows: None

    def store(spec, dst, x, i0, nrows):
        _store_observed_wheels(spec[S_WHEELS], spec[S_WHEELS4], dst, x, i0, nrows)
        _store_observed_dist(spec[S_DIST], dst, x, i0, nrows)

    return store


def _store_observed_wheels(slot, four, dst, x, i0, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_store_observed_wheels, inline="always", jit_options={"cache": True})
def _store_observed_wheels_impl(slot, four, dst, x, i0, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, dst, x, i0, nrows: None

    def store(slot, four, dst, x, i0, nrows):
        _lanes_out(dst, slot[WL_S_SPEED], x, _XWSP, _wheel_count(four), i0, nrows)
        _lanes_out(dst, slot[WL_S_HTOT], x, _XHT, 3, i0, nrows)

    return store


def _store_observed_dist(slot, dst, x, i0, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_store_observed_dist, inline="always", jit_options={"cache": True})
def _store_observed_dist_impl(slot, dst, x, i0, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, dst, x, i0, nrows: None
    return lambda slot, dst, x, i0, nrows: _lanes_out(dst, slot[DL_S_TORQUE], x, _XDT, 3, i0, nrows)


def _store_observed_obs(slot, four, ob, x, b):
    """The wheels' observation entries of lane ``b`` into its observation row ``ob``."""
    raise NotImplementedError("compiled-only helper")


@overload(_store_observed_obs, inline="always", jit_options={"cache": True})
def _store_observed_obs_impl(slot, four, ob, x, b):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, ob, x, b: None

    def store(slot, four, ob, x, b):
        oo = slot[WL_O_OBS]
        for k in range(_wheel_count(four)):
            ob[_u(oo + k)] = x[(_XWOB + k) * LANES + b]

    return store


@_jit_inline
def _observe_wheel(x, b, k, inv_iw, inv_omax, w, H):
    """Wheel ``k`` of lane ``b``: its speed and observation entry into the scratch; ``H + a_k h_k``."""
    L = LANES
    c = (_XWA + 3 * k) * L + b
    a0, a1, a2 = x[c], x[c + L], x[c + 2 * L]
    hk = x[(_XWH + k) * L + b]
    om = hk * inv_iw - (a0 * w[0] + a1 * w[1] + a2 * w[2])
    x[(_XWSP + k) * L + b] = om
    x[(_XWOB + k) * L + b] = min(1.0, max(-1.0, om * inv_omax))
    return H[0] + a0 * hk, H[1] + a1 * hk, H[2] + a2 * hk


def _observe_wheel_row(four, x, b, inv_iw, inv_omax, w, H):
    raise NotImplementedError("compiled-only helper")


@overload(_observe_wheel_row, inline="always", jit_options={"cache": True})
def _observe_wheel_row_impl(four, x, b, inv_iw, inv_omax, w, H):  # written out: see _command_row
    if isinstance(four, types.NoneType):

        def three(four, x, b, inv_iw, inv_omax, w, H):
            H = _observe_wheel(x, b, 0, inv_iw, inv_omax, w, H)
            H = _observe_wheel(x, b, 1, inv_iw, inv_omax, w, H)
            return _observe_wheel(x, b, 2, inv_iw, inv_omax, w, H)

        return three

    def four_wheels(four, x, b, inv_iw, inv_omax, w, H):
        H = _observe_wheel(x, b, 0, inv_iw, inv_omax, w, H)
        H = _observe_wheel(x, b, 1, inv_iw, inv_omax, w, H)
        H = _observe_wheel(x, b, 2, inv_iw, inv_omax, w, H)
        return _observe_wheel(x, b, 3, inv_iw, inv_omax, w, H)

    return four_wheels


def _observe_wheel_lanes(slot, four, J, p, x, nrows):
    """Wheel speeds, their observation entries and the total angular momentum of the block's new
    states (as :func:`_observe_wheels`; ``J`` the config's inertia, or None: the rows' own)."""
    raise NotImplementedError("compiled-only helper")


@overload(_observe_wheel_lanes, inline="always", jit_options={"cache": True})
def _observe_wheel_lanes_impl(slot, four, J, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, four, J, p, x, nrows: None

    def observe(slot, four, J, p, x, nrows):  # as _observe_wheels, from the scratch
        L = LANES
        inv_iw, inv_omax = 1.0 / p[slot[WL_P_IW]], 1.0 / p[slot[WL_P_OMAX]]
        for b in range(nrows):
            w0, w1, w2 = x[4 * L + b], x[5 * L + b], x[6 * L + b]
            H0, H1, H2 = _mat3(_lane_matrix(J, x, b, _XJ), w0, w1, w2)
            H0, H1, H2 = _observe_wheel_row(four, x, b, inv_iw, inv_omax, (w0, w1, w2), (H0, H1, H2))
            l0, l1, l2, l3 = x[b], x[L + b], x[2 * L + b], x[3 * L + b]
            t0 = 2.0 * (l2 * H2 - l3 * H1)
            t1 = 2.0 * (l3 * H0 - l1 * H2)
            t2 = 2.0 * (l1 * H1 - l2 * H0)
            x[_XHT * L + b] = H0 + l0 * t0 + (l2 * t2 - l3 * t1)
            x[(_XHT + 1) * L + b] = H1 + l0 * t1 + (l3 * t0 - l1 * t2)
            x[(_XHT + 2) * L + b] = H2 + l0 * t2 + (l1 * t1 - l2 * t0)

    return observe


def _observe_dist_lanes(slot, p, x, nrows):
    raise NotImplementedError("compiled-only helper")


@overload(_observe_dist_lanes, inline="always", jit_options={"cache": True})
def _observe_dist_lanes_impl(slot, p, x, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, p, x, nrows: None

    def observe(slot, p, x, nrows):  # as _observe_disturbance, from the scratch
        L = LANES
        st = slot[DL_P_STEP]
        ss, cs = p[st], p[st + 1]
        for b in range(nrows):
            sn, cn = advance_phase(x[_XPH * L + b], x[(_XPH + 1) * L + b], ss, cs)
            cf, _, _, _, _ = _lane_dist(slot, 0.0, x, b)
            d0, d1, d2 = disturbance_torque(
                cf, x[b], x[L + b], x[2 * L + b], x[3 * L + b], sn, cn, 2.0 * sn * cn, (cn - sn) * (cn + sn)
            )
            x[_XDT * L + b], x[(_XDT + 1) * L + b], x[(_XDT + 2) * L + b] = d0, d1, d2

    return observe


def _observe_wheels(slot, s, e, p, obs):
    raise NotImplementedError("compiled-only helper")


@overload(_observe_wheels, inline="always", jit_options={"cache": True})
def _observe_wheels_impl(slot, s, e, p, obs):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, e, p, obs: None

    def observe(slot, s, e, p, obs):
        """Wheel speeds, ``Omega_k / Omega_max`` (nominal) in the observation, and the total
        angular momentum ``S(L)^T (J w + A h)`` in reference components (SPEC 8.1)."""
        inv_iw, inv_omax = 1.0 / p[slot[WL_P_IW]], 1.0 / p[slot[WL_P_OMAX]]
        ea, oh, osp, oo = slot[WL_E_AXES], slot[WL_S_H], slot[WL_S_SPEED], slot[WL_O_OBS]
        w0, w1, w2 = s[_W], s[_W + 1], s[_W + 2]
        H0 = e[E_J] * w0 + e[E_J + 1] * w1 + e[E_J + 2] * w2
        H1 = e[E_J + 3] * w0 + e[E_J + 4] * w1 + e[E_J + 5] * w2
        H2 = e[E_J + 6] * w0 + e[E_J + 7] * w1 + e[E_J + 8] * w2
        for k in range(slot[WL_N]):
            a0, a1, a2 = e[ea + 3 * k], e[ea + 3 * k + 1], e[ea + 3 * k + 2]
            hk = s[oh + k]
            om = hk * inv_iw - (a0 * w0 + a1 * w1 + a2 * w2)
            s[osp + k] = om
            obs[oo + k] = min(1.0, max(-1.0, om * inv_omax))
            H0 += a0 * hk
            H1 += a1 * hk
            H2 += a2 * hk
        # S(L)^T H: rotate by L (t = 2 l x H, H + l0 t + l x t)
        l0, l1, l2, l3 = s[_Q], s[_Q + 1], s[_Q + 2], s[_Q + 3]
        t0 = 2.0 * (l2 * H2 - l3 * H1)
        t1 = 2.0 * (l3 * H0 - l1 * H2)
        t2 = 2.0 * (l1 * H1 - l2 * H0)
        o = slot[WL_S_HTOT]
        s[o] = H0 + l0 * t0 + (l2 * t2 - l3 * t1)
        s[o + 1] = H1 + l0 * t1 + (l3 * t0 - l1 * t2)
        s[o + 2] = H2 + l0 * t2 + (l1 * t1 - l2 * t0)

    return observe


def _observe_disturbance(slot, s, e, p):
    raise NotImplementedError("compiled-only helper")


@overload(_observe_disturbance, inline="always", jit_options={"cache": True})
def _observe_disturbance_impl(slot, s, e, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, e, p: None

    def observe(slot, s, e, p):
        """``M_d`` at the row's attitude and time (SPEC 8.3), for ``info["disturbance_torque"]``."""
        o = slot[DL_S_PHASE]
        sn, cn = s[o], s[o + 1]
        d0, d1, d2 = disturbance_torque(
            e[slot[DL_E_CF] :], s[_Q], s[_Q + 1], s[_Q + 2], s[_Q + 3], sn, cn, 2.0 * sn * cn, (cn - sn) * (cn + sn)
        )
        t = slot[DL_S_TORQUE]
        s[t], s[t + 1], s[t + 2] = d0, d1, d2

    return observe


@_jit
def _observe(s, e, p, obs, spec):
    """Fill ``obs`` for one state row ``s`` (episode row ``e``); store error angle and |w_rel| in
    the row; return them. With sensors the observation is computed from the row's measurements,
    the error angle and rate (reward, success) from the true state."""
    q0, q1, q2, q3, w0, w1, w2 = G.row_obs_input(spec[S_SENSORS], s)
    d0, d1, d2, d3, o4, o5, o6, s2x, s2y, s2z, s3x, s3y, s3z, vn, rate = _obs_values(
        q0,
        q1,
        q2,
        q3,
        w0,
        w1,
        w2,
        s[_TGT],
        s[_TGT + 1],
        s[_TGT + 2],
        s[_TGT + 3],
        p[P_WSTAR],
        1.0 / p[P_MAXRATE],
        p[P_SIGNED] != 0.0,
    )
    obs[0], obs[1], obs[2], obs[3], obs[4], obs[5], obs[6] = d0, d1, d2, d3, o4, o5, o6
    if p[P_ORBITAL] != 0.0:
        obs[7], obs[8], obs[9], obs[10], obs[11], obs[12] = s2x, s2y, s2z, s3x, s3y, s3z
    _observe_effects(spec, s, e, p, obs)
    G.history_reset(spec[S_HISTORY], s, obs)
    if G.has_sensors(spec[S_SENSORS]):  # the truth, for the error angle and the rate
        d0, _, _, _, _, _, _, _, _, _, _, _, _, vn, rate = _obs_values(
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            s[6],
            s[_TGT],
            s[_TGT + 1],
            s[_TGT + 2],
            s[_TGT + 3],
            p[P_WSTAR],
            1.0 / p[P_MAXRATE],
            p[P_SIGNED] != 0.0,
        )
    angle = _error_angle(vn, d0)
    s[ANGLE] = angle
    s[RATE] = rate
    return angle, rate


@_jit
def _observe_columns(state, episode, params, obs, spec):
    state, episode, params, obs = _unmanaged(state), _unmanaged(episode), _unmanaged(params), _unmanaged(obs)
    for i in range(state.shape[1]):
        _observe(state[:, i], episode[:, i], params, obs[i], spec)


def observe_batch(state, episode, params, obs, spec):
    """Observation ``obs`` (N, obs dim) of every row of ``state`` (N, state dim)."""
    _observe_columns(state.T, episode.T, params, obs, spec)


# --- initial states -----------------------------------------------------------------------------
@_jit_inline
def _random_attitude(pcg, j):
    """Uniform on SO(3): a normalised 4-D Gaussian, canonical q0 >= 0 (4 normal draws)."""
    q0 = R.standard_normal(pcg, j)
    q1 = R.standard_normal(pcg, j)
    q2 = R.standard_normal(pcg, j)
    q3 = R.standard_normal(pcg, j)
    f = (1.0 if q0 >= 0.0 else -1.0) / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return q0 * f, q1 * f, q2 * f, q3 * f


@_jit_inline
def _around(t0, t1, t2, t3, lo, hi, pcg, j):
    """``L = L_S (x) d``, ``d`` a rotation about a random axis (3 normals) by an angle uniform in [lo, hi]."""
    v0 = R.standard_normal(pcg, j)
    v1 = R.standard_normal(pcg, j)
    v2 = R.standard_normal(pcg, j)
    nv = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    half = 0.5 * R.uniform(pcg, j, lo, hi)
    c, s = math.cos(half), math.sin(half)
    d1, d2, d3 = s * (v0 / nv), s * (v1 / nv), s * (v2 / nv)
    return (
        t0 * c - (t1 * d1 + t2 * d2 + t3 * d3),
        t0 * d1 + c * t1 + (t2 * d3 - t3 * d2),
        t0 * d2 + c * t2 + (t3 * d1 - t1 * d3),
        t0 * d3 + c * t3 + (t1 * d2 - t2 * d1),
    )


@_jit
def _sample(s, e, pcg, j, p, ov, spec):
    """A fresh episode in state row ``s`` and episode row ``e`` from generator row ``j`` of ``pcg``:
    time 0, nothing accumulated.

    Draw order (fixed, so that seeds reproduce): target (4 normals), attitude (4 normals, or 3
    normals and 1 uniform about the target), rate (3 uniforms), then the per-episode parameters
    (:func:`_reset_effects`); what the config fixes or the options vector ``ov`` gives explicitly
    is not drawn.
    """
    if ov[OV_T] != 0.0:
        t0, t1, t2, t3 = ov[OV_T + 1], ov[OV_T + 2], ov[OV_T + 3], ov[OV_T + 4]
    elif p[P_TFIX] != 0.0:
        t0, t1, t2, t3 = p[P_TGT], p[P_TGT + 1], p[P_TGT + 2], p[P_TGT + 3]
    else:
        t0, t1, t2, t3 = _random_attitude(pcg, j)
    if ov[OV_A] != 0.0:
        q0, q1, q2, q3 = ov[OV_A + 1], ov[OV_A + 2], ov[OV_A + 3], ov[OV_A + 4]
    elif p[P_AFIX] != 0.0:
        q0, q1, q2, q3 = p[P_ATT], p[P_ATT + 1], p[P_ATT + 2], p[P_ATT + 3]
    elif p[P_ANGMODE] != 0.0:
        q0, q1, q2, q3 = _around(t0, t1, t2, t3, p[P_ANGLO], p[P_ANGHI], pcg, j)
    else:
        q0, q1, q2, q3 = _random_attitude(pcg, j)
    ws = p[P_WSTAR]  # the reference frame's rate in body axes: S(L) w* = w*3 s3
    f0 = ws * (2.0 * (q1 * q3 - q0 * q2)) if ws != 0.0 else 0.0
    f1 = ws * (2.0 * (q2 * q3 + q0 * q1)) if ws != 0.0 else 0.0
    f2 = ws * (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) if ws != 0.0 else 0.0
    mode = ov[OV_R]
    if mode == RATE_INERTIAL:
        w0, w1, w2 = ov[OV_R + 1], ov[OV_R + 2], ov[OV_R + 3]
    elif mode == RATE_RELATIVE:
        w0, w1, w2 = ov[OV_R + 1] + f0, ov[OV_R + 2] + f1, ov[OV_R + 3] + f2
    elif p[P_IRATE] > 0.0:
        r = p[P_IRATE]
        w0 = R.uniform(pcg, j, -r, r) + f0
        w1 = R.uniform(pcg, j, -r, r) + f1
        w2 = R.uniform(pcg, j, -r, r) + f2
    else:
        w0, w1, w2 = f0, f1, f2
    for k in range(s.shape[0]):
        s[k] = 0.0
    s[_Q], s[_Q + 1], s[_Q + 2], s[_Q + 3] = q0, q1, q2, q3
    s[_W], s[_W + 1], s[_W + 2] = w0, w1, w2
    s[_TGT], s[_TGT + 1], s[_TGT + 2], s[_TGT + 3] = t0, t1, t2, t3
    _reset_effects(s, e, pcg, j, p, spec)


@_jit
def _reset_columns(state, episode, rows, pcg, params, ov, obs, status, spec):
    for r in rows:
        _sample(state[:, r], episode[:, r], pcg, r, params, ov, spec)
        _observe(state[:, r], episode[:, r], params, obs[r], spec)
        status[r] = RUNNING


def reset_rows(state, episode, rows, pcg, params, ov, obs, status, spec):
    """New episodes in the rows ``rows`` (int array) of ``state`` (N, state dim) and ``episode``:
    sample (generator row = state row), observe."""
    _reset_columns(state.T, episode.T, rows, pcg, params, ov, obs, status, spec)


def autoreset(state, episode, pcg, params, ov, obs, status, done, final_obs, final_state, final_status, spec):
    """Same-step autoreset of every row where ``done``: keep its last observation (``final_obs``),
    state row (``final_state``, skipped if it has no rows) and status (``final_status``), then start
    a new episode there (as :func:`reset_rows`). Other rows of the ``final_*`` arrays are left as
    they are. Returns the number of rows reset."""
    return _autoreset_columns(
        state.T, episode.T, pcg, params, ov, obs, status, done, final_obs, final_state.T, final_status, spec
    )


@_jit
def _autoreset_columns(state, episode, pcg, params, ov, obs, status, done, final_obs, final_state, final_status, spec):
    state, episode, pcg, params, ov, obs = (
        _unmanaged(state),
        _unmanaged(episode),
        _unmanaged(pcg),
        _unmanaged(params),
        _unmanaged(ov),
        _unmanaged(obs),
    )
    status, done, final_obs = _unmanaged(status), _unmanaged(done), _unmanaged(final_obs)
    final_state, final_status = _unmanaged(final_state), _unmanaged(final_status)
    keep_state = final_state.shape[1] > 0
    count = 0
    for i in range(state.shape[1]):
        if done[i]:
            for k in range(obs.shape[1]):
                final_obs[i, k] = obs[i, k]
            if keep_state:
                for k in range(state.shape[0]):
                    final_state[k, i] = state[k, i]
            final_status[i] = status[i]
            _sample(state[:, i], episode[:, i], pcg, i, params, ov, spec)
            _observe(state[:, i], episode[:, i], params, obs[i], spec)
            status[i] = RUNNING
            count += 1
    return count


# --- the step -----------------------------------------------------------------------------------
_NOBS, _NOBS_ORBITAL = LY.CORE_OBSERVATION.dim, LY.CORE_OBSERVATION.dim + LY.ORBITAL_OBSERVATION.dim


@_jit
def _step_block(src, dst, ep, action, params, obs, reward, terminated, truncated, status, i0, nrows, x, spec, pcg):
    """The per-env step of rows ``i0 .. i0 + nrows - 1`` (``nrows <= LANES``): read ``src``, write ``dst``.

    The one implementation used for every batch size, serial or parallel; ``dst`` may be ``src``
    (in place: each block reads all its rows before writing). ``ep`` holds the rows' episode
    parameters; ``x`` is a scratch of ``_NX * LANES`` floats; ``spec`` is :func:`physics_spec`
    of the config. Each phase is a loop over the rows (lanes) of the block; the arithmetic ones
    (integration, observation, reward) are vectorised by LLVM, the others move the rows' memory.
    """
    src, dst, ep, action, params, obs = (
        _unmanaged(src),
        _unmanaged(dst),
        _unmanaged(ep),
        _unmanaged(action),
        _unmanaged(params),
        _unmanaged(obs),
    )
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    x = _unmanaged(x)
    spec = _unmanaged_spec(spec)
    J, Jinv, authority = spec[S_J], spec[S_JINV], spec[S_AUTHORITY]
    L = LANES
    # (a no-op: nrows <= LANES already) tells LLVM that every lane index b < nrows is small, so
    # that the scratch indices k * LANES + b are provably non-negative: without it numba's
    # wraparound of negative indices stays in the lane loops and keeps some from vectorising
    nrows = min(nrows, LANES)
    # 1. load the rows, scale the action: M_c = clip(u, -1, 1) * max_torque (then the actuators'
    #    delay, fault and lag when the config has them: gnc.actuate)
    act, sens, hist = spec[S_ACTUATION], spec[S_SENSORS], spec[S_HISTORY]
    pcg = _unmanaged(pcg)
    dt = params[P_DT]
    for b in range(nrows):
        iu = _u(i0 + b)
        u0 = min(1.0, max(-1.0, float(action[iu, 0])))
        u1 = min(1.0, max(-1.0, float(action[iu, 1])))
        u2 = min(1.0, max(-1.0, float(action[iu, 2])))
        m0, m1, m2 = G.actuate(
            act,
            src[:, iu],
            dst[:, iu],
            params,
            dt,
            u0,
            u1,
            u2,
            _torque_bound(authority, params, ep, iu, 0),
            _torque_bound(authority, params, ep, iu, 1),
            _torque_bound(authority, params, ep, iu, 2),
        )
        x[_XM * L + b] = m0
        x[(_XM + 1) * L + b] = m1
        x[(_XM + 2) * L + b] = m2
        x[_XU * L + b] = ((0.0 + abs(u0)) + abs(u1)) + abs(u2)
        x[_XMS * L + b] = ((0.0 + abs(m0)) + abs(m1)) + abs(m2)
    # the state and episode arrays are field-major (columns = rows of the block): contiguous runs
    _lanes_in(x, _XQ, src, _Q, 7, i0, nrows)
    _lanes_in(x, _XT, src, _TGT, 4, i0, nrows)
    _lanes_in(x, _XTIME, src, TIME, 3, i0, nrows)  # time, fuel, hold
    _lanes_in(x, _XSTEPS, src, STEPS, 1, i0, nrows)
    _load_inertia(J, ep, i0, x, nrows)  # per-episode inertia: into the scratch
    _load_effects(spec, src, ep, i0, params, x, nrows)  # misalignment, wheel states, disturbance phase
    _command_lanes(spec[S_WHEELS], spec[S_WHEELS4], act, params, x, nrows)  # the wheel motors' torques
    # 2. integrate: n_substeps RK4 steps of h, torque held (= propagate_one, lane by lane)
    ws, h = params[P_WSTAR], params[P_H]
    wheels, wheels4 = spec[S_WHEELS], spec[S_WHEELS4]
    consts = _effect_constants(spec, params)
    clamp_ready = False  # the speed clamp's constants (_clamp_constants) are computed
    for sub in range(int(params[P_NSUB])):
        for b in range(nrows):
            i = i0 + b
            y = rk4(
                _lane_state(wheels, wheels4, x, b),
                sub * h,  # the time since the step's start: only the disturbance reads it (_lane_dist)
                _control(wheels, (x[_XM * L + b], x[(_XM + 1) * L + b], x[(_XM + 2) * L + b])),
                _lane_matrix(J, x, b, _XJ),
                _lane_matrix(Jinv, x, b, _XJINV),
                _lane_terms(spec, ep, i, consts, x, b),
                h,
            )
            _store_lane_state(y, x, b)
        # the wheels' speed clamp (core.wheels.clamp_speeds): up to three passes over the wheels,
        # each after a check for the block; a pass with no wheel of the block past its limit
        # changes nothing (its corrections all select the old values), nor do the passes after
        # it, so they are skipped (the check's speeds are the clamp's, bit for bit)
        for _ in range(3):
            if not _over_speed(wheels, wheels4, params, x, nrows):
                break
            if not clamp_ready:
                _clamp_constants(wheels, wheels4, params, x, nrows, Jinv)
                clamp_ready = True
            _clamp_pass(wheels, wheels4, params, x, nrows)
    # 2b. sensors: measure the new true state (per row: draws from the row's generator)
    G.measure_block(sens, src, dst, pcg, params, x, L, i0, nrows)
    # 3. observe (= _observe, lane by lane; from the measurements with sensors), error angle,
    #    reward and status
    inv = 1.0 / params[P_MAXRATE]
    signed = params[P_SIGNED] != 0.0
    dt = params[P_DT]
    nonfinite = 0
    xi = G.obs_input_offset(sens)  # _XQ (the true state) or the measured one
    for b in range(nrows):
        o = _XO * L + b
        (
            x[o],
            x[o + L],
            x[o + 2 * L],
            x[o + 3 * L],
            x[o + 4 * L],
            x[o + 5 * L],
            x[o + 6 * L],
            x[o + 7 * L],
            x[o + 8 * L],
            x[o + 9 * L],
            x[o + 10 * L],
            x[o + 11 * L],
            x[o + 12 * L],
            x[_XVN * L + b],
            x[_XRATE * L + b],
        ) = _obs_values(
            x[xi * L + b],
            x[(xi + 1) * L + b],
            x[(xi + 2) * L + b],
            x[(xi + 3) * L + b],
            x[(xi + 4) * L + b],
            x[(xi + 5) * L + b],
            x[(xi + 6) * L + b],
            x[_XT * L + b],
            x[(_XT + 1) * L + b],
            x[(_XT + 2) * L + b],
            x[(_XT + 3) * L + b],
            ws,
            inv,
            signed,
        )
    if G.has_sensors(sens):  # error angle and rate of the true state
        for b in range(nrows):
            d0, _, _, _, _, _, _, _, _, _, _, _, _, vn, rate = _obs_values(
                x[b],
                x[L + b],
                x[2 * L + b],
                x[3 * L + b],
                x[4 * L + b],
                x[5 * L + b],
                x[6 * L + b],
                x[_XT * L + b],
                x[(_XT + 1) * L + b],
                x[(_XT + 2) * L + b],
                x[(_XT + 3) * L + b],
                ws,
                inv,
                signed,
            )
            x[_XTD0 * L + b] = d0
            x[_XVN * L + b] = vn
            x[_XRATE * L + b] = rate
    xd0 = G.truth_d0_offset(sens)
    for b in range(nrows):
        angle = _error_angle(x[_XVN * L + b], x[xd0 * L + b])
        x[_XANG * L + b] = angle
        rate = x[_XRATE * L + b]
        # finite state <=> finite |w_rel| and angle: a non-finite entry of L or w makes |w_rel| inf
        # or NaN (through S(L) w*, with 0 * inf = NaN when w* = 0). x - x is 0 for finite x, else NaN.
        finite = (angle - angle) + (rate - rate) == 0.0
        nonfinite += not finite
        r, st, x[_XHOLD * L + b] = _reward_status(angle, rate, x[_XU * L + b], x[_XHOLD * L + b], finite, params)
        x[_XREW * L + b] = r
        x[_XST * L + b] = st
        x[_XTIME * L + b] += dt
        x[_XFUEL * L + b] += x[_XMS * L + b] * dt  # Petrov, Bodner & Alekseev 1970, eq. (13); torque held
        x[_XSTEPS * L + b] += 1.0
    # (rare) a non-finite state: keep the last finite attitude and rate (src is unwritten until 4.)
    if nonfinite:
        for b in range(nrows):
            if x[_XST * L + b] == NONFINITE:
                for k in range(7):
                    x[(_XQ + k) * L + b] = src[_Q + k, i0 + b]
    _observe_lanes(spec, params, x, nrows)  # the effects' observation entries and info fields
    # 4. store: every column of the state row, observation, reward, episode end
    nobs = _NOBS_ORBITAL if params[P_ORBITAL] != 0.0 else _NOBS  # the core entries; the effects' follow
    maxsteps = params[P_MAXSTEPS]
    _lanes_out(dst, _Q, x, _XQ, 7, i0, nrows)
    _lanes_out(dst, _TGT, x, _XT, 4, i0, nrows)
    _lanes_out(dst, TIME, x, _XTIME, 3, i0, nrows)  # time, fuel, hold
    _lanes_out(dst, _TORQUE, x, _XM, 3, i0, nrows)
    _lanes_out(dst, ANGLE, x, _XANG, 1, i0, nrows)
    _lanes_out(dst, RATE, x, _XRATE, 1, i0, nrows)
    _lanes_out(dst, STEPS, x, _XSTEPS, 1, i0, nrows)
    _store_effects(spec, dst, params, x, i0, nrows)
    _store_wheel_lag(spec[S_WHEELS], spec[S_WHEELS4], act, dst, x, i0, nrows)
    _store_observed(spec, dst, x, i0, nrows)
    for b in range(nrows):
        i = i0 + b
        iu = _u(i)
        ob = obs[iu]
        for k in range(nobs):
            ob[k] = x[(_XO + k) * L + b]
        _store_observed_obs(spec[S_WHEELS], spec[S_WHEELS4], ob, x, b)
        G.history_step(hist, src[:, iu], dst[:, iu], ob, action, i)
        reward[iu] = x[_XREW * L + b]
        st = np.int8(x[_XST * L + b])
        status[iu] = st
        terminated[iu] = st != RUNNING
        truncated[iu] = x[_XSTEPS * L + b] >= maxsteps  # as gymnasium's TimeLimit: also on a terminal step
    if nonfinite:  # the observation, error angle and |w_rel| of the kept (finite) state
        for b in range(nrows):
            if status[i0 + b] == NONFINITE:
                _observe(dst[:, i0 + b], ep[:, i0 + b], params, obs[i0 + b], spec)


@_jit
def _first_nonfinite(action):
    """Index of the first row of ``action`` with a non-finite entry, or -1."""
    n = action.shape[0]
    flag = False
    for i in range(n):  # branch-free scan (vectorised): x - x is 0 for finite x, NaN otherwise
        t = (action[i, 0] - action[i, 0]) + (action[i, 1] - action[i, 1]) + (action[i, 2] - action[i, 2])
        flag |= t != t
    if flag:
        for i in range(n):
            for j in range(3):
                if not math.isfinite(action[i, j]):
                    return i
    return -1


_ALIGN = 8
"""float64 per 64 bytes (a cache line, and an AVX-512 vector)."""


@_jit_inline
def _align_skip(address):
    """How many float64 after ``address`` (of a float64 buffer: a multiple of 8) the first multiple
    of 64 bytes is (``< _ALIGN``); for :func:`_aligned` and :func:`_zeros_aligned`."""
    return (-(address >> 3)) & (_ALIGN - 1)


@_jit_inline
def _aligned(owner, n):
    """``owner[k : k + n]``, ``k < _ALIGN`` the first index at a multiple of 64 bytes (``owner`` has
    ``n + _ALIGN`` entries): the block scratch's lane runs of 16 floats then start on cache lines,
    so that the lane loops' vector loads and stores do not straddle two lines. NumPy aligns its
    buffers to 16 bytes only."""
    k = _align_skip(owner.ctypes.data)
    return owner[k : k + n]


@_jit
def _step_blocks(src, dst, ep, action, params, obs, reward, terminated, truncated, status, b0, b1, x, spec, pcg):
    """:func:`_step_block` over the blocks ``b0 .. b1 - 1`` (of ``LANES`` rows), with scratch ``x``."""
    n = src.shape[1]
    for blk in range(b0, b1):
        i0 = blk * LANES
        nrows = min(LANES, n - i0)
        _step_block(src, dst, ep, action, params, obs, reward, terminated, truncated, status, i0, nrows, x, spec, pcg)


@_jit
def step_serial(src, dst, ep, action, params, obs, reward, terminated, truncated, status, spec, pcg):
    """:func:`step` on the calling thread, compiled: ``-1``, or the first row with a non-finite action.

    All arguments positional, ``dst`` the output state rows (may be ``src``). What :func:`step`
    runs below :data:`PARALLEL_MIN_ROWS` rows; the single env calls it directly (no Python dispatch).
    """
    bad = _first_nonfinite(action)
    if bad >= 0:
        return bad
    owner = np.empty(_NX * LANES + _ALIGN)  # the block scratch
    x = _unmanaged(_aligned(owner, _NX * LANES))
    nblocks = (src.shape[1] + LANES - 1) // LANES
    _step_blocks(src, dst, ep, action, params, obs, reward, terminated, truncated, status, 0, nblocks, x, spec, pcg)
    owner[0] = 0.0  # keeps the owner alive until here (x is an unmanaged view of it)
    return -1


@_jit_parallel
def _step_parallel(src, dst, ep, action, params, obs, reward, terminated, truncated, status, spec, pcg):
    """:func:`step_serial` with the blocks shared among numba's threads (same numbers).

    Called from Python only: a cached compiled function calling a ``parallel=True`` one can crash
    when loaded from numba's cache (numba issue #8578), so nothing compiled calls this.
    """
    bad = _first_nonfinite(action)
    if bad >= 0:
        return bad
    nblocks = (src.shape[1] + LANES - 1) // LANES
    nchunks = (nblocks + _CHUNK_BLOCKS - 1) // _CHUNK_BLOCKS
    nx = _NX * LANES
    owner = np.empty(nchunks * nx + _ALIGN)  # one block scratch per work item
    scratch = _unmanaged(_aligned(owner, nchunks * nx))
    for c in nb.prange(nchunks):  # numba's scheduler shares the chunks evenly among its threads
        b0, b1 = c * _CHUNK_BLOCKS, min(nblocks, (c + 1) * _CHUNK_BLOCKS)
        x = scratch[c * nx : (c + 1) * nx]
        _step_blocks(src, dst, ep, action, params, obs, reward, terminated, truncated, status, b0, b1, x, spec, pcg)
    owner[0] = 0.0  # keeps the owner alive until here
    return -1


# The entry point is plain Python: it picks the compiled path (a compiled caller of the parallel
# kernel is what numba#8578 crashes on), and costs ~0.2 us.
def step(
    state,
    episode,
    action,
    params,
    obs,
    reward,
    terminated,
    truncated,
    status,
    spec,
    *,
    out=None,
    parallel=None,
    pcg=None,
) -> int:
    """Advance every env one control step: the one step entry point of the kernel.

    ``state`` (N, state dim) and ``episode`` (N, episode dim) are the rows
    (:mod:`~sc_attitude_env.envs.layout`), ``action`` (N, 3) float32 or float64 the normalised
    torque (clipped to [-1, 1]), ``params`` :func:`pack_params` and ``spec`` :func:`physics_spec`
    of the config; ``obs``, ``reward``, ``terminated``, ``truncated``, ``status`` (N, ...) are
    written. ``out``: write the new state rows there (same shape; the vector env's fresh arrays)
    instead of in place. ``parallel``: True on numba's thread pool, False on the calling thread,
    None (default) parallel from :data:`PARALLEL_MIN_ROWS` rows on; the numbers never depend on it.
    ``pcg``: the rows' generators (N, 4) uint64 (:mod:`~sc_attitude_env.envs.rng`), needed when
    the config draws noise during the step (sensors: :func:`needs_generators`).

    Returns ``-1`` on success, or the index of the first env whose action is not finite (nothing
    is stepped then).
    """
    if parallel is None:
        parallel = state.shape[0] >= PARALLEL_MIN_ROWS
    if pcg is None:
        if needs_generators(spec):
            raise ValueError("this config draws sensor noise during the step: pass pcg, the rows' generators")
        pcg = NO_GENERATORS
    elif pcg.shape[0] < state.shape[0] and needs_generators(spec):
        raise ValueError(f"pcg must have a generator per row ({state.shape[0]}), got {pcg.shape[0]}")
    fn = _step_parallel if parallel else step_serial
    return fn(
        state.T,
        (state if out is None else out).T,
        episode.T,
        action,
        params,
        obs,
        reward,
        terminated,
        truncated,
        status,
        spec,
        pcg,
    )


def step_serial_for(*args):
    """:func:`step_serial` compiled for exactly the types of ``args`` (its 12 positional
    arguments), as a callable without numba's per-call type dispatch (~0.5 us of a ~4 us single
    env step). Only for callers whose argument types never change (the single env's own buffers):
    it does not check them."""
    return step_serial.compile(tuple(nb.typeof(a) for a in args))


NO_GENERATORS = np.zeros((0, R.PCG_DIM), dtype=np.uint64)
"""The ``pcg`` of a step that draws nothing (writeable: the kernels see one array type)."""


def needs_generators(spec: tuple) -> bool:
    """Whether the step of this spec draws random numbers (sensor noise, dropouts)."""
    return spec[S_SENSORS] is not None


# --- rows of a config ---------------------------------------------------------------------------
def new_rows(cfg: AttitudeConfig, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Zeroed ``(state, episode)`` arrays of ``n`` rows for ``cfg`` (filled by :func:`reset_rows`),
    in column-major (Fortran) order: the compiled kernels' field-major arrays, transposed
    (see the module docstring). Their data start on a 64-byte boundary (a cache line; NumPy's own
    alignment is 16 bytes), so that a block's run of a field is two whole lines when ``n`` is a
    multiple of 8."""
    return _zeros_aligned(LY.state_layout(cfg).dim, n).T, _zeros_aligned(LY.episode_layout(cfg).dim, n).T


def _zeros_aligned(rows: int, cols: int) -> np.ndarray:
    """``np.zeros((rows, cols))`` (C order) with its data at a multiple of 64 bytes."""
    buf = np.zeros(rows * cols + _ALIGN)
    k = _align_skip.py_func(buf.ctypes.data)  # the formula of the compiled scratch's, run in Python
    return buf[k : k + rows * cols].reshape(rows, cols)
