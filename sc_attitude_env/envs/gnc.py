"""The step kernel's hooks for what lies between the controller and the body: actuator delay, lag
and faults (SPEC 8.2), star tracker and gyro (SPEC 8.4), and the observation history.

The models themselves are :mod:`sc_attitude_env.core.actuators` and
:mod:`sc_attitude_env.core.sensors`; this module places them in the rows. Each hook is an
``@overload`` on its slot of the physics spec (:func:`slots`): ``None`` compiles to the v0 code
path (nothing drawn, nothing stored), an int64 array of offsets switches the effect on.

Order of an actuator's chain, per torque axis: clipped command ``u`` -> pure delay of ``k`` steps
-> torque ``M_c = u * bound`` -> fault (off: 0, stuck: ``level * bound``, from the fault step on)
-> first-order lag ``tau``. The torque held over a control step is the lag output's exact mean
over it, ``M_c + (M_a - M_c) tau/dt (1 - e^{-dt/tau})`` (so its impulse is exact), and the lag
state is advanced exactly, ``M_a <- M_c + (M_a - M_c) e^{-dt/tau}``. A failed axis's lag state is
set to its fault value, so it delivers exactly 0 (or the stuck torque).

Random draws, in this fixed order, from the sub-env's own generator (after the v0 reset draws and
the per-episode parameters):

* reset: the fault (3 uniforms: occurs, actuator, time; if ``fault_probability > 0``), the
  initial gyro bias (3 normals, if ``gyro_bias_sigma > 0``), then the first measurement;
* every measurement (reset and each step): star tracker: a dropout uniform (if
  ``star_tracker_dropout > 0``, not at reset) on an update step, then 3 normals (if a sigma is
  non-zero) when it updates; gyro: per axis x, y, z the bias-walk normal (if ``gyro_rrw > 0``)
  and the white-noise normal (if ``gyro_arw`` or ``gyro_rrw > 0``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from sc_attitude_env.core import actuators as A
from sc_attitude_env.core import sensors as S
from sc_attitude_env.envs import layout as LY
from sc_attitude_env.envs import rng as R

_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
_u = np.uint64  # a non-negative run-time index as unsigned: no wraparound check (kernel._u)
LANES = 16
"""Rows of the step's blocks (:data:`sc_attitude_env.envs.kernel.LANES`, defined here for the copies)."""


@intrinsic
def select(typingctx, cond, a, b):
    """``a if cond else b`` for floats, as one LLVM ``select``: no branch, so that a lane loop
    using it vectorises, and nothing for numba's inliner to lose (a conditional expression in a
    body inlined several times gives ``NumbaIRAssumptionWarning``). The same value, bit for bit."""
    if not (isinstance(cond, types.Boolean) and isinstance(a, types.Float) and a == b):
        return None

    def codegen(context, builder, sig, args):
        return builder.select(args[0], args[1], args[2])

    return a(cond, a, b), codegen


@intrinsic
def _move_lanes(typingctx, dst, di, src, si):
    """``LANES`` consecutive float64 from ``src`` at index ``si`` to ``dst`` at index ``di`` (an
    integer for a 1-D array, a 2-tuple for a 2-D one; C-contiguous arrays, non-negative indices,
    no overlap), as one ``llvm.memcpy`` of constant size, which LLVM emits as a few vector loads
    and stores. The same copy as a loop over the lanes; the loop, with a run-time field offset,
    stays scalar (LLVM cannot rule out that the two arrays overlap)."""
    if not all(isinstance(a, types.Array) and a.layout == "C" and a.dtype == types.float64 for a in (dst, src)):
        return None

    def codegen(context, builder, sig, args):
        def pointer(aryty, ary, indty, ind):
            inds = cgutils.unpack_tuple(builder, ind, len(indty)) if isinstance(indty, types.BaseTuple) else [ind]
            tys = list(indty) if isinstance(indty, types.BaseTuple) else [indty]
            inds = [context.cast(builder, v, t, types.intp) for v, t in zip(inds, tys)]
            arr = context.make_array(aryty)(context, builder, ary)
            return cgutils.get_item_pointer(context, builder, aryty, arr, inds, wraparound=False)

        d = pointer(sig.args[0], args[0], sig.args[1], args[1])
        s = pointer(sig.args[2], args[2], sig.args[3], args[3])
        cgutils.raw_memcpy(builder, d, s, context.get_constant(types.intp, LANES), 8)
        return context.get_dummy_value()

    return types.none(dst, di, src, si), codegen


def _run_in(x, c, a, r, i0, nrows):
    """``x[c + b] = a[r, i0 + b]`` for the ``nrows`` lanes ``b``: one :func:`_move_lanes` for a full
    block of a C-contiguous (field-major) ``a``, else a loop; compiled only."""
    raise NotImplementedError("compiled-only helper")


@_jit_inline
def _loop_in(x, c, a, r, i0, nrows):
    for b in range(nrows):
        x[c + b] = a[r, _u(i0 + b)]


@overload(_run_in, inline="always", jit_options={"cache": True})
def _run_in_impl(x, c, a, r, i0, nrows):
    if a.layout != "C" or x.layout != "C":  # (a C-ordered (N, dim) array, transposed: strided runs)
        return lambda x, c, a, r, i0, nrows: _loop_in(x, c, a, r, i0, nrows)

    def run(x, c, a, r, i0, nrows):
        if nrows == LANES:
            _move_lanes(x, c, a, (r, _u(i0)))
        else:
            _loop_in(x, c, a, r, i0, nrows)

    return run


@_jit_inline
def lanes_in(x, xo, a, ro, n, i0, nrows):
    """Scratch fields ``xo .. xo + n - 1`` of the block's lanes (``x[k * LANES + b]``) from the
    columns ``i0 ..`` of the fields ``ro ..`` of ``a`` (the step's field-major state or episode
    array, ``a[field, row]``): ``n`` contiguous runs of ``nrows`` values."""
    for k in range(n):
        _run_in(x, (xo + k) * LANES, a, _u(ro + k), i0, nrows)


@_jit_inline
def lanes_out(a, ro, x, xo, n, i0, nrows):
    """The reverse of :func:`lanes_in`: scratch fields ``xo ..`` into the fields ``ro ..`` of ``a``.
    A loop over the lanes: a memcpy here was slower (the goal row of ``bench_terms.py``: 70 -> 81
    ns per row; its wide loads of scratch entries just stored by the lane loops presumably stall
    on store-to-load forwarding)."""
    for k in range(n):
        r = _u(ro + k)
        c = (xo + k) * LANES
        if nrows == LANES:  # a literal trip count: unrolled, no loop overhead per field
            for b in range(LANES):
                a[r, _u(i0 + b)] = x[c + b]
        else:
            for b in range(nrows):
                a[r, _u(i0 + b)] = x[c + b]


_STEPS = LY.CORE_STATE.index("steps")
_Q = LY.CORE_STATE.offset("attitude")
_W = LY.CORE_STATE.offset("rate")
_XQ = LY.SCRATCH.offset("x")
_XMEAS = LY.SCRATCH.offset("measured")  # then gyro_bias: the 10 sensor fields
assert LY.SCRATCH.offset("gyro_bias") == _XMEAS + 7
_XO = LY.SCRATCH.offset("obs")
_XTD0 = LY.SCRATCH.index("truth_d0")
_XDRAWS = LY.SCRATCH.offset("draws")
_XFAST = LY.SCRATCH.index("draws_fast")
_XPCG = LY.SCRATCH.offset("pcg")
_NDRAWS = LY.SCRATCH.size("draws")  # the update flag, then up to 9 normals
_XWF = LY.SCRATCH.index("wheel_fault")
_XWLAG = LY.SCRATCH.offset("wheel_lag")
_STUCK = int(A.FaultMode.STUCK)

# slot entries (int64 arrays; -1: that part is off)
ACT_DELAY_K, ACT_DELAY, ACT_LAG, ACT_P_LAG, ACT_FAULT, ACT_P_FAULT, ACT_WHEELS = range(7)
SEN_QM, SEN_WM, SEN_BIAS, SEN_P_ST, SEN_P_GY, SEN_ST_NOISE, SEN_ST_HOLD, SEN_WALK, SEN_WHITE, SEN_BIAS0 = range(10)
HIS_OFF, HIS_K, HIS_N = range(3)


def n_wheels(cfg) -> int:
    """Reaction wheels of ``cfg`` (0: the torque acts on the body directly)."""
    return int(getattr(cfg, "n_wheels", 0))


def slots(cfg, state_lay, params_lay, obs_lay) -> tuple:
    """``(actuation, sensors, history)`` slots of the physics spec for ``cfg`` (None when off)."""

    def off(lay, name):
        return lay.offset(name) if name in lay else -1

    act = None
    if cfg.actuator_delay > 0 or cfg.actuator_lag > 0.0 or cfg.fault_probability > 0.0:
        act = np.array(
            [
                cfg.actuator_delay,
                off(state_lay, "delay_buffer"),
                off(state_lay, "actuator_state"),
                off(params_lay, "lag"),
                off(state_lay, "fault"),
                off(params_lay, "fault"),
                n_wheels(cfg),
            ],
            dtype=np.int64,
        )
    sens = None
    if cfg.has_star_tracker or cfg.has_gyro:
        sens = np.array(
            [
                state_lay.offset("measured_attitude"),
                state_lay.offset("measured_rate"),
                state_lay.offset("gyro_bias"),
                params_lay.offset("star_tracker"),
                params_lay.offset("gyro"),
                int(any(s > 0.0 for s in cfg.star_tracker_sigma)),
                int(cfg.star_tracker_period > 1 or cfg.star_tracker_dropout > 0.0),
                int(cfg.gyro_rrw > 0.0),
                int(cfg.gyro_arw > 0.0 or cfg.gyro_rrw > 0.0),
                int(cfg.gyro_bias_sigma > 0.0),
            ],
            dtype=np.int64,
        )
    hist = None
    if cfg.history_length > 0:
        n = LY.observation_layout(cfg, history=False).dim
        hist = np.array([state_lay.offset("history"), cfg.history_length, n], dtype=np.int64)
    return act, sens, hist


def pack(cfg, p: np.ndarray, lay) -> None:
    """Write the effects' constants into the params vector ``p`` (layout ``lay``)."""
    if "lag" in lay:
        alpha, beta = A.lag_factors(cfg.control_dt, cfg.actuator_lag)
        p[lay.lag] = alpha, beta
    if "fault" in lay:
        fa = -1 if cfg.fault_actuator is None else cfg.fault_actuator
        mode = A.FaultMode.STUCK if cfg.fault_mode.value == "stuck" else A.FaultMode.OFF
        p[lay.fault] = cfg.fault_probability, fa, cfg.fault_time[0], cfg.fault_time[1], int(mode), cfg.fault_stuck_level
    if "star_tracker" in lay:
        p[lay.star_tracker] = (*cfg.star_tracker_sigma_rad, cfg.star_tracker_period, cfg.star_tracker_dropout)
        c_u, c_v = S.gyro_coefficients(cfg.gyro_arw, cfg.gyro_rrw, cfg.control_dt)
        p[lay.gyro] = c_u, c_v, cfg.gyro_bias_sigma


# --- actuation ------------------------------------------------------------------------------------
def actuate(slot, s_in, s_out, p, dt, u0, u1, u2, b0, b1, b2):
    """Torque [N m] held over this step from the clipped command ``u`` and the bounds ``b``."""
    raise NotImplementedError("compiled-only helper")


@overload(actuate, inline="always", jit_options={"cache": True})
def _actuate_impl(slot, s_in, s_out, p, dt, u0, u1, u2, b0, b1, b2):
    if isinstance(slot, types.NoneType):
        return lambda slot, s_in, s_out, p, dt, u0, u1, u2, b0, b1, b2: (u0 * b0, u1 * b1, u2 * b2)

    def on(slot, s_in, s_out, p, dt, u0, u1, u2, b0, b1, b2):
        k, od = slot[ACT_DELAY_K], slot[ACT_DELAY]
        if k > 0:  # the buffer holds the last k commands, oldest first: apply the oldest
            d0, d1, d2 = s_in[od], s_in[od + 1], s_in[od + 2]
            for j in range(3 * (k - 1)):
                s_out[od + j] = s_in[od + 3 + j]
            last = od + 3 * (k - 1)
            s_out[last], s_out[last + 1], s_out[last + 2] = u0, u1, u2
            u0, u1, u2 = d0, d1, d2
        m0, m1, m2 = u0 * b0, u1 * b1, u2 * b2
        of = slot[ACT_FAULT]
        if of >= 0:
            f0, f1, f2 = _u(of), _u(of + 1), _u(of + 2)
            s_out[f0], s_out[f1], s_out[f2] = s_in[f0], s_in[f1], s_in[f2]
        if slot[ACT_WHEELS] > 0:  # the fault and the lag act on the wheel motors (wheel_actuate_lane)
            return m0, m1, m2
        failed = -1
        if of >= 0:
            if s_in[of] >= 0.0 and s_in[_STEPS] >= s_in[of + 2]:
                failed = int(s_in[of])
                pf = slot[ACT_P_FAULT]
                stuck = int(p[pf + 4]) == _STUCK
                level = p[pf + 5]
                if failed == 0:
                    m0 = A.fault_value(m0, True, int(p[pf + 4]), level * b0 if stuck else 0.0)
                elif failed == 1:
                    m1 = A.fault_value(m1, True, int(p[pf + 4]), level * b1 if stuck else 0.0)
                else:
                    m2 = A.fault_value(m2, True, int(p[pf + 4]), level * b2 if stuck else 0.0)
        ol = slot[ACT_LAG]
        if ol >= 0:
            pl = slot[ACT_P_LAG]
            alpha, beta = p[pl], p[pl + 1]
            a0, a1, a2 = s_in[ol], s_in[ol + 1], s_in[ol + 2]
            a0 = m0 if failed == 0 else a0  # a failed actuator's output is its fault value, exactly
            a1 = m1 if failed == 1 else a1
            a2 = m2 if failed == 2 else a2
            s_out[ol] = A.lag_update(a0, m0, alpha)
            s_out[ol + 1] = A.lag_update(a1, m1, alpha)
            s_out[ol + 2] = A.lag_update(a2, m2, alpha)
            m0, m1, m2 = A.lag_mean(a0, m0, beta), A.lag_mean(a1, m1, beta), A.lag_mean(a2, m2, beta)
        return m0, m1, m2

    return on


# The wheel motors' fault and lag, in the kernel's lane loop (the motor commands of a block of rows
# computed together, SIMD): wheel_load copies the block's fault and lag states into the scratch;
# per lane, wheel_actuate_lane applies them (written as selects); wheel_store writes the new lag
# states back. ``src``/``dst`` are the kernel's field-major state arrays (``src[field, row]``).
def wheel_load(slot, src, x, lanes, i0, nrows, n):
    """Into the scratch ``x``, for the rows ``i0 .. i0 + nrows - 1`` of ``src``: the wheel that has
    failed by this step (or -1) and the ``n`` motors' lag states."""
    raise NotImplementedError("compiled-only helper")


@overload(wheel_load, inline="always", jit_options={"cache": True})
def _wheel_load_impl(slot, src, x, lanes, i0, nrows, n):
    if isinstance(slot, types.NoneType):
        return lambda slot, src, x, lanes, i0, nrows, n: None

    def on(slot, src, x, lanes, i0, nrows, n):
        of, ol = slot[ACT_FAULT], slot[ACT_LAG]
        for b in range(nrows):
            i = _u(i0 + b)
            failed = -1.0
            if of >= 0 and src[_STEPS, i] >= src[_u(of + 2), i]:
                failed = src[_u(of), i]  # -1 when the episode has no fault
            x[_XWF * lanes + b] = failed
        if ol >= 0:
            lanes_in(x, _XWLAG, src, ol, n, i0, nrows)

    return on


def wheel_lane_constants(slot, p):
    """The motors' fault and lag constants :func:`wheel_actuate_lane` reads, fetched from the params
    ``p`` once per block (loads from ``p`` inside the lane loop keep it from vectorising): None
    without actuator dynamics, else ``(stuck, stuck level, lag end factor, lag mean factor, has lag)``."""
    raise NotImplementedError("compiled-only helper")


@overload(wheel_lane_constants, inline="always", jit_options={"cache": True})
def _wheel_lane_constants_impl(slot, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, p: None

    def on(slot, p):
        of, ol = slot[ACT_FAULT], slot[ACT_LAG]
        pf = slot[ACT_P_FAULT] * int(of >= 0)  # (in range either way; unused without faults)
        pl = slot[ACT_P_LAG] * int(ol >= 0)  # (unused without a lag)
        return p[pf + 4] == float(_STUCK), p[pf + 5], p[pl], p[pl + 1], ol >= 0

    return on


def wheel_actuate_lane(consts, x, lanes, b, k, u, bound):
    """Motor torque [N m] of wheel ``k`` of lane ``b`` after its fault and lag, from the held motor
    command ``u`` (allocated and limited) and the motor's bound (for a stuck motor); before the
    speed limit. ``consts``: :func:`wheel_lane_constants`. Reads :func:`wheel_load`'s scratch
    entries and leaves the new lag state there. Branch-free, so that the lane loop vectorises."""
    raise NotImplementedError("compiled-only helper")


@overload(wheel_actuate_lane, inline="always", jit_options={"cache": True})
def _wheel_actuate_lane_impl(consts, x, lanes, b, k, u, bound):
    if isinstance(consts, types.NoneType):
        return lambda consts, x, lanes, b, k, u, bound: u

    # No conditional expressions here: this body is inlined once per wheel with a literal ``k``, and
    # numba's inliner loses the phi variables of inlined branches (``NumbaIRAssumptionWarning`` on
    # the first compile). Each choice is a :func:`select` instead (a getitem of a 2-tuple by a 0/1
    # index, the previous form, compiles to a switch that kept the lane loop scalar).
    def on(consts, x, lanes, b, k, u, bound):
        stuck, level, alpha, beta, has_lag = consts
        failed = x[_XWF * lanes + b] == k  # never when the config has no faults (-1)
        u = select(failed, select(stuck, level * bound, 0.0), u)  # = fault_value(u, True, ...)
        c = (_XWLAG + k) * lanes + b
        a = select(failed, u, x[c])  # a failed motor's output is its fault value, exactly
        x[c] = A.lag_update(a, u, alpha)  # (not stored without a lag: wheel_store)
        return select(has_lag, A.lag_mean(a, u, beta), u)

    return on


def wheel_store(slot, dst, x, lanes, i0, nrows, n):
    """The ``n`` motors' new lag states of the block into the field-major state array ``dst``."""
    raise NotImplementedError("compiled-only helper")


@overload(wheel_store, inline="always", jit_options={"cache": True})
def _wheel_store_impl(slot, dst, x, lanes, i0, nrows, n):
    if isinstance(slot, types.NoneType):
        return lambda slot, dst, x, lanes, i0, nrows, n: None

    def on(slot, dst, x, lanes, i0, nrows, n):
        ol = slot[ACT_LAG]
        if ol >= 0:
            lanes_out(dst, ol, x, _XWLAG, n, i0, nrows)

    return on


def reset_actuation(slot, s, pcg, j, p, dt):
    """Draw the episode's fault into state row ``s`` (zeroed before: empty delay buffer, lag at 0)."""
    raise NotImplementedError("compiled-only helper")


@overload(reset_actuation, inline="always", jit_options={"cache": True})
def _reset_actuation_impl(slot, s, pcg, j, p, dt):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, pcg, j, p, dt: None

    def on(slot, s, pcg, j, p, dt):
        of = slot[ACT_FAULT]
        if of >= 0:
            pf = slot[ACT_P_FAULT]
            u_occ = R.next_double(pcg, j)
            u_which = R.next_double(pcg, j)
            u_time = R.next_double(pcg, j)
            n = slot[ACT_WHEELS] if slot[ACT_WHEELS] > 0 else 3
            a, step = A.draw_fault(u_occ, u_which, u_time, p[pf], n, int(p[pf + 1]), p[pf + 2], p[pf + 3], dt)
            s[of] = float(a)
            s[of + 1] = step * dt if a >= 0 else math.inf
            s[of + 2] = step

    return on


# --- sensors --------------------------------------------------------------------------------------
@_jit_inline
def _star_tracker_updates(slot, pcg, j, p, steps):
    """Whether the star tracker updates at the measurement after ``steps`` control steps: every
    ``period`` steps unless dropped (then its dropout uniform is row ``j``'s first draw)."""
    pst = slot[SEN_P_ST]
    update = True
    if slot[SEN_ST_HOLD] != 0:
        period = p[pst + 3]
        update = steps - period * math.floor(steps / period) == 0.0
        if update and p[pst + 4] > 0.0:
            update = not (R.next_double(pcg, j) < p[pst + 4])
    return update


@_jit_inline
def _measure_draws(slot, pcg, j, p, steps, at_reset, buf):
    """The random draws of one measurement after ``steps`` control steps, from row ``j``'s
    generator in their fixed order: the star tracker's update (a dropout uniform), then its 3
    normals and the gyro's into ``buf[1:]`` (drawn together, the generator state in registers).
    ``buf[0]`` becomes 1.0 when the star tracker updates, else 0.0."""
    update = True  # always at reset
    if not at_reset:
        update = _star_tracker_updates(slot, pcg, j, p, steps)
    walk, white = slot[SEN_WALK] != 0, slot[SEN_WHITE] != 0
    n_st = 3 if (update and slot[SEN_ST_NOISE] != 0) else 0
    n_gy = (3 if walk else 0) + (3 if white else 0)
    # the normals in draw order: star tracker x, y, z; then per gyro axis the walk and white draws
    R.standard_normals(pcg, j, buf[1:], n_st + n_gy)
    buf[0] = 1.0 if update else 0.0


@_jit_inline
def _measure_apply(slot, s_in, s_out, p, q0, q1, q2, q3, w0, w1, w2, buf):
    """One measurement of the true state ``(q, w)`` from :func:`_measure_draws`' ``buf``: updates
    the row's measured attitude, measured rate and gyro bias (read ``s_in``, write ``s_out``)."""
    oq, ow, ob = slot[SEN_QM], slot[SEN_WM], slot[SEN_BIAS]
    pst, pgy = slot[SEN_P_ST], slot[SEN_P_GY]
    update = buf[0] != 0.0
    n_st = 3 if (update and slot[SEN_ST_NOISE] != 0) else 0
    if update:
        e0 = e1 = e2 = 0.0
        if n_st:
            e0, e1, e2 = p[pst] * buf[1], p[pst + 1] * buf[2], p[pst + 2] * buf[3]
        m0, m1, m2, m3 = S.star_tracker_quaternion(q0, q1, q2, q3, e0, e1, e2)
        s_out[oq], s_out[oq + 1], s_out[oq + 2], s_out[oq + 3] = m0, m1, m2, m3
    else:
        for k in range(4):
            s_out[oq + k] = s_in[oq + k]
    # gyro: one sample over the last control interval
    walk, white = slot[SEN_WALK] != 0, slot[SEN_WHITE] != 0
    c_u, c_v = p[pgy], p[pgy + 1]
    k = 1 + n_st
    for a in range(3):
        w = w0 if a == 0 else (w1 if a == 1 else w2)
        n1 = 0.0
        n2 = 0.0
        if walk:
            n1 = buf[k]
            k += 1
        if white:
            n2 = buf[k]
            k += 1
        wm, b1 = S.gyro_axis(w, s_in[ob + a], n1, n2, c_u, c_v)
        s_out[ow + a] = wm
        s_out[ob + a] = b1


@_jit_inline
def _measure_row(slot, s_in, s_out, pcg, j, p, steps, q0, q1, q2, q3, w0, w1, w2, at_reset, buf):
    """One measurement of the true state ``(q, w)`` after ``steps`` control steps: its draws
    (:func:`_measure_draws`), then :func:`_measure_apply`. ``buf``: room for 10 floats."""
    _measure_draws(slot, pcg, j, p, steps, at_reset, buf)
    _measure_apply(slot, s_in, s_out, p, q0, q1, q2, q3, w0, w1, w2, buf)


@_jit_inline
def _gyro_lane(x, L, b, a, walk, white, c_u, c_v, fin):
    """Gyro axis ``a`` of lane ``b`` (:func:`measure_block`'s scratch): its measured rate and new
    bias over the bias at the step's start; kept as they are where ``fin`` is False."""
    o = _XMEAS * L + b
    g = x[o + (7 + a) * L]
    n1 = select(walk, x[(_XDRAWS + 4 + 2 * a) * L + b], 0.0)
    n2 = select(white, x[(_XDRAWS + 5 + 2 * a) * L + b], 0.0)
    wm, b1 = S.gyro_axis(x[(_XQ + 4 + a) * L + b], g, n1, n2, c_u, c_v)
    x[o + (4 + a) * L] = select(fin, wm, x[o + (4 + a) * L])
    x[o + (7 + a) * L] = select(fin, b1, g)


def measure_block(slot, src, dst, pcg, p, x, lanes, i0, nrows):
    """The step's measurement of rows ``i0 ..``: from the integrated true state in the scratch
    ``x`` to the rows' sensor fields and the scratch's ``measured`` entries (the observation's input).
    ``src``/``dst``: the kernel's field-major state arrays (``src[field, row]``)."""
    raise NotImplementedError("compiled-only helper")


@overload(measure_block, inline="always", jit_options={"cache": True})
def _measure_block_impl(slot, src, dst, pcg, p, x, lanes, i0, nrows):
    if isinstance(slot, types.NoneType):
        return lambda slot, src, dst, pcg, p, x, lanes, i0, nrows: None

    # The rows' draws first (one dependency chain through each row's generator: without the
    # arithmetic in between, the chains of consecutive rows overlap in the CPU), into fixed entries
    # of the lane-major ``draws`` field; then the arithmetic lane by lane, as selects, on the
    # scratch alone (the sensor fields copied in and out as contiguous runs): it vectorises. The
    # same numbers, operations and draw order as _measure_row.
    def on(slot, src, dst, pcg, p, x, lanes, i0, nrows):
        L = lanes
        oq = slot[SEN_QM]
        pst, pgy = slot[SEN_P_ST], slot[SEN_P_GY]
        walk, white, noise = slot[SEN_WALK] != 0, slot[SEN_WHITE] != 0, slot[SEN_ST_NOISE] != 0
        # draws entry k of lane b: x[D + k * L + b]; the star tracker's normals in 1-3, the gyro's
        # per axis a: walk 4 + 2a, white 5 + 2a (drawn in that order; absent ones not drawn)
        D = _XDRAWS * L
        n_gy = 3 * (int(walk) + int(white))
        g_first, g_step = D + (4 + int(not walk)) * L, L * (1 + int(not (walk and white)))
        if slot[SEN_ST_HOLD] == 0:  # the star tracker updates every step: the same draws in every row,
            # all the block's rows together (SIMD; a non-finite row draws nothing)
            for b in range(nrows):
                q0, q1, q2, q3 = x[_XQ * L + b], x[(_XQ + 1) * L + b], x[(_XQ + 2) * L + b], x[(_XQ + 3) * L + b]
                w0, w1, w2 = x[(_XQ + 4) * L + b], x[(_XQ + 5) * L + b], x[(_XQ + 6) * L + b]
                fin = ((q0 - q0) + (q1 - q1) + (q2 - q2) + (q3 - q3) + (w0 - w0) + (w1 - w1) + (w2 - w2)) == 0.0
                x[D + b] = 1.0
                x[_XFAST * L + b] = select(fin, 1.0, 0.0)
            n_st = 3 * int(noise)
            R.standard_normals_lanes(pcg, i0, nrows, x, L, _XPCG * L, _XFAST * L, D + L, L, n_st, g_first, g_step, n_gy)
        else:
            for b in range(nrows):
                q0, q1, q2, q3 = x[_XQ * L + b], x[(_XQ + 1) * L + b], x[(_XQ + 2) * L + b], x[(_XQ + 3) * L + b]
                w0, w1, w2 = x[(_XQ + 4) * L + b], x[(_XQ + 5) * L + b], x[(_XQ + 6) * L + b]
                fast = True
                if ((q0 - q0) + (q1 - q1) + (q2 - q2) + (q3 - q3) + (w0 - w0) + (w1 - w1) + (w2 - w2)) == 0.0:
                    update = _star_tracker_updates(slot, pcg, i0 + b, p, src[_STEPS, _u(i0 + b)] + 1.0)
                    x[D + b] = float(int(update))
                    n_st = 3 * int(update and noise)
                    fast = R.standard_normals_try(pcg, i0 + b, x, D + L + b, L, n_st, g_first + b, g_step, n_gy)
                x[_XFAST * L + b] = float(int(fast))
            for b in range(nrows):  # the rows whose draws left the fast path (~14 % with 9 normals): exactly
                if x[_XFAST * L + b] == 0.0:
                    n_st = 3 * int((x[D + b] != 0.0) and noise)
                    R.standard_normals_at(pcg, i0 + b, x, D + L + b, L, n_st, g_first + b, g_step, n_gy)
        # the rows' measured attitude, rate and gyro bias at the step's start (one field run each)
        lanes_in(x, _XMEAS, src, oq, 10, i0, nrows)
        sx, sy, sz, c_u, c_v = p[pst], p[pst + 1], p[pst + 2], p[pgy], p[pgy + 1]
        for b in range(nrows):
            q0, q1, q2, q3 = x[_XQ * L + b], x[(_XQ + 1) * L + b], x[(_XQ + 2) * L + b], x[(_XQ + 3) * L + b]
            w0, w1, w2 = x[(_XQ + 4) * L + b], x[(_XQ + 5) * L + b], x[(_XQ + 6) * L + b]
            # a non-finite state (the step keeps the last finite one): its measurements are kept
            fin = ((q0 - q0) + (q1 - q1) + (q2 - q2) + (q3 - q3) + (w0 - w0) + (w1 - w1) + (w2 - w2)) == 0.0
            upd = fin & (x[D + b] != 0.0)
            st = upd & noise
            m0, m1, m2, m3 = S.star_tracker_quaternion(
                q0,
                q1,
                q2,
                q3,
                select(st, sx * x[D + L + b], 0.0),
                select(st, sy * x[D + 2 * L + b], 0.0),
                select(st, sz * x[D + 3 * L + b], 0.0),
            )
            o = _XMEAS * L + b
            x[o] = select(upd, m0, x[o])
            x[o + L] = select(upd, m1, x[o + L])
            x[o + 2 * L] = select(upd, m2, x[o + 2 * L])
            x[o + 3 * L] = select(upd, m3, x[o + 3 * L])
            # gyro: one sample over the last control interval
            _gyro_lane(x, L, b, 0, walk, white, c_u, c_v, fin)  # (axes written out: see kernel._command_row)
            _gyro_lane(x, L, b, 1, walk, white, c_u, c_v, fin)
            _gyro_lane(x, L, b, 2, walk, white, c_u, c_v, fin)
        lanes_out(dst, oq, x, _XMEAS, 10, i0, nrows)

    return on


def reset_sensors(slot, s, pcg, j, p):
    """Initial gyro bias (drawn) and the first measurement of the fresh state row ``s``."""
    raise NotImplementedError("compiled-only helper")


@overload(reset_sensors, inline="always", jit_options={"cache": True})
def _reset_sensors_impl(slot, s, pcg, j, p):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, pcg, j, p: None

    def on(slot, s, pcg, j, p):
        ob = slot[SEN_BIAS]
        if slot[SEN_BIAS0] != 0:
            sb = p[slot[SEN_P_GY] + 2]
            for a in range(3):
                s[ob + a] = sb * R.standard_normal(pcg, j)
        buf = np.empty(_NDRAWS)
        _measure_row(
            slot, s, s, pcg, j, p, 0.0, s[_Q], s[_Q + 1], s[_Q + 2], s[_Q + 3], s[_W], s[_W + 1], s[_W + 2], True, buf
        )

    return on


def obs_input_offset(slot):
    """Scratch offset of the state the observation is computed from: measured or true."""
    raise NotImplementedError("compiled-only helper")


@overload(obs_input_offset, inline="always", jit_options={"cache": True})
def _obs_input_offset_impl(slot):
    if isinstance(slot, types.NoneType):
        return lambda slot: _XQ
    return lambda slot: _XMEAS


def truth_d0_offset(slot):
    """Scratch offset of the true error quaternion's scalar part (for the error angle)."""
    raise NotImplementedError("compiled-only helper")


@overload(truth_d0_offset, inline="always", jit_options={"cache": True})
def _truth_d0_offset_impl(slot):
    if isinstance(slot, types.NoneType):
        return lambda slot: _XO
    return lambda slot: _XTD0


def row_obs_input(slot, s):
    """The 7 values ``(q, w)`` the observation of state row ``s`` is computed from."""
    raise NotImplementedError("compiled-only helper")


@overload(row_obs_input, inline="always", jit_options={"cache": True})
def _row_obs_input_impl(slot, s):
    if isinstance(slot, types.NoneType):
        return lambda slot, s: (s[_Q], s[_Q + 1], s[_Q + 2], s[_Q + 3], s[_W], s[_W + 1], s[_W + 2])

    def on(slot, s):
        oq, ow = slot[SEN_QM], slot[SEN_WM]
        return s[oq], s[oq + 1], s[oq + 2], s[oq + 3], s[ow], s[ow + 1], s[ow + 2]

    return on


def has_sensors(slot):
    """True (a compile-time constant) when the observation comes from measurements."""
    raise NotImplementedError("compiled-only helper")


@overload(has_sensors, inline="always", jit_options={"cache": True})
def _has_sensors_impl(slot):
    if isinstance(slot, types.NoneType):
        return lambda slot: False
    return lambda slot: True


# --- observation history --------------------------------------------------------------------------
def history_reset(slot, s, obs):
    """At reset: the past observations are copies of ``obs[:n]``, the past actions zero; writes
    them into the history fields of ``s`` and the observation."""
    raise NotImplementedError("compiled-only helper")


@overload(history_reset, inline="always", jit_options={"cache": True})
def _history_reset_impl(slot, s, obs):
    if isinstance(slot, types.NoneType):
        return lambda slot, s, obs: None

    def on(slot, s, obs):
        off, k, n = slot[HIS_OFF], slot[HIS_K], slot[HIS_N]
        for f in range(k):
            for c in range(n):
                s[off + f * n + c] = obs[c]
                obs[n + f * n + c] = obs[c]
        for c in range(3 * k):
            s[off + k * n + c] = 0.0
            obs[n + k * n + c] = 0.0

    return on


def history_step(slot, s_in, s_out, obs, action, i):
    """After a step: ``obs[:n]`` holds the new observation; append the stored past ones and the
    actions (this step's first), and shift the stored history by one step."""
    raise NotImplementedError("compiled-only helper")


@overload(history_step, inline="always", jit_options={"cache": True})
def _history_step_impl(slot, s_in, s_out, obs, action, i):
    if isinstance(slot, types.NoneType):
        return lambda slot, s_in, s_out, obs, action, i: None

    def on(slot, s_in, s_out, obs, action, i):
        off, k, n = slot[HIS_OFF], slot[HIS_K], slot[HIS_N]
        oa = off + k * n  # stored actions
        # the observation: new entries, the k stored observations, this action and k - 1 stored ones
        for c in range(k * n):
            obs[n + c] = s_in[off + c]
        for c in range(3):
            obs[n + k * n + c] = min(1.0, max(-1.0, float(action[i, c])))
        for c in range(3 * (k - 1)):
            obs[n + k * n + 3 + c] = s_in[oa + c]
        # the stored history shifts by one step (backwards: s_in may be s_out)
        for c in range(k * n - 1, n - 1, -1):
            s_out[off + c] = s_in[off + c - n]
        for c in range(n):
            s_out[off + c] = obs[c]
        for c in range(3 * k - 1, 2, -1):
            s_out[oa + c] = s_in[oa + c - 3]
        for c in range(3):
            s_out[oa + c] = obs[n + k * n + c]

    return on
