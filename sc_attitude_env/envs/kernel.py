"""The env step as one compiled batch kernel: scale action, integrate, observe, reward, terminate.

The single env is a batch of one; the vector env is a batch of N. Both call :func:`step_batch`
and :func:`observe_batch`, so their numbers are identical by construction. The physics itself is
the RK4 step of :mod:`sc_attitude_env.core.dynamics` (the scalar ``rk4_scalar`` that
:func:`~sc_attitude_env.core.dynamics.propagate_one` repeats ``n_substeps`` times); this module
adds only the task.

Per-env state is one float64 row (``state[i, :]``), the task parameters one float64 vector
(``params``), both laid out by the index constants below and built by :func:`pack_params`.

Speed (see ``benchmarks/``). There is one implementation of the per-env step,
:func:`_step_block`, which steps up to ``LANES`` consecutive rows; :func:`step_batch` runs it over
the batch serially, or in parallel over the threads of numba's pool (``prange``) from
``PARALLEL_MIN_ROWS`` rows on. Inside a block the rows are copied to a small structure-of-arrays
scratch so that LLVM vectorises the integration across rows (SIMD); the RK4 arithmetic per row is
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
from numba.extending import intrinsic

from sc_attitude_env.core.dynamics import rk4_scalar
from sc_attitude_env.envs.config import AttitudeConfig, ObsMode

# --- state row layout ---------------------------------------------------------------------------
Q = slice(0, 4)  # attitude L (reference -> body), unit quaternion
W = slice(4, 7)  # inertial body rate w [rad/s], body components
TGT = slice(7, 11)  # target L_S
TIME, FUEL, HOLD = 11, 12, 13  # [s], Q = int sum|M_i| dt [N m s], time inside tolerance [s]
TORQUE = slice(14, 17)  # control torque applied over the last step [N m]
ANGLE, RATE, STEPS = 17, 18, 19  # error angle [rad], |w_rel| [rad/s], control steps taken
STATE_DIM = 20

# --- params layout ------------------------------------------------------------------------------
P_J, P_JINV, P_MT = 0, 9, 18  # inertia (9), its inverse (9), max torque (3)
(
    P_WSTAR,
    P_GGC,
    P_H,
    P_NSUB,
    P_DT,
    P_MAXRATE,
    P_SANG,
    P_SRATE,
    P_HOLD,
    P_MAXSTEPS,
    P_RANG,
    P_RRATE,
    P_RTORQUE,
    P_RSUCC,
    P_RFAIL,
    P_SIGNED,
    P_ORBITAL,
) = range(21, 38)
PARAMS_DIM = 38

# --- status codes returned per env --------------------------------------------------------------
RUNNING, SUCCESS, FAILURE = 0, 1, 2

# --- batch execution ----------------------------------------------------------------------------
LANES = 16
"""Rows stepped together by :func:`_step_block` (the SIMD width of the integration, with room)."""
PARALLEL_MIN_ROWS = 4096
"""From this batch size on, :func:`step_batch` spreads the blocks over numba's thread pool.

Below it the parallel gain is under ~0.1 ms per step on 2 cores. On cores busy with other
processes a parallel step can instead wait for a descheduled worker thread (several ms); the
vector env therefore measures both paths and keeps the faster (``parallel=None``)."""
_CHUNK_BLOCKS = 16  # blocks per parallel work item (256 rows)

# error_model="numpy": no ZeroDivisionError branches (every divisor is validated > 0 by the config),
# which lets LLVM vectorise the loops. Same IEEE results.
_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_parallel = nb.njit(cache=True, nogil=True, error_model="numpy", parallel=True)
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")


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


def pack_params(cfg: AttitudeConfig, max_episode_steps: int | None = None) -> np.ndarray:
    """The config as the flat float64 vector the kernels read.

    ``max_episode_steps``: truncate after that many control steps (the vector env); ``None``: never
    (the single env, which ``gym.make`` wraps in ``TimeLimit``).
    """
    p = np.zeros(PARAMS_DIM)
    J = cfg.inertia_matrix
    p[P_J : P_J + 9] = J.ravel()
    p[P_JINV : P_JINV + 9] = np.linalg.inv(J).ravel()
    p[P_MT : P_MT + 3] = cfg.max_torque_array
    p[P_WSTAR] = cfg.wstar3
    p[P_GGC] = cfg.gg_coefficient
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
    return p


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


@_jit_inline
def _error_angle(vn, d0):
    """Rotation angle [rad] of the error quaternion ``d`` from ``|vec d|`` and ``d0`` (in [0, pi])."""
    return 2.0 * math.atan2(vn, abs(d0))


@_jit_inline
def _reward_status(angle, rate, usum, hold, p):
    """Reward, status and new hold time [s] of one env after a step (scalars in, scalars out).

    ``angle`` error angle [rad], ``rate`` ``|w_rel|`` [rad/s], ``usum = sum|u_i|``, ``hold`` the
    time already spent inside the tolerances [s].
    """
    dt = p[P_DT]
    if angle <= p[P_SANG] and rate <= p[P_SRATE]:
        hold += dt
    else:
        hold = 0.0
    r = -(p[P_RANG] * angle / math.pi + p[P_RRATE] * min(rate / p[P_MAXRATE], 1.0) + p[P_RTORQUE] * usum / 3.0)
    st = RUNNING
    if rate > p[P_MAXRATE]:
        st = FAILURE
        r -= p[P_RFAIL]
    elif hold >= p[P_HOLD] - 1e-9 * dt:
        st = SUCCESS
        r += p[P_RSUCC]
    return r, st, hold


@_jit
def _observe(s, p, obs):
    """Fill ``obs`` for one state row; store error angle and |w_rel| in the row; return them."""
    d0, d1, d2, d3, o4, o5, o6, s2x, s2y, s2z, s3x, s3y, s3z, vn, rate = _obs_values(
        s[0],
        s[1],
        s[2],
        s[3],
        s[4],
        s[5],
        s[6],
        s[7],
        s[8],
        s[9],
        s[10],
        p[P_WSTAR],
        1.0 / p[P_MAXRATE],
        p[P_SIGNED] != 0.0,
    )
    obs[0], obs[1], obs[2], obs[3], obs[4], obs[5], obs[6] = d0, d1, d2, d3, o4, o5, o6
    if p[P_ORBITAL] != 0.0:
        obs[7], obs[8], obs[9], obs[10], obs[11], obs[12] = s2x, s2y, s2z, s3x, s3y, s3z
    angle = _error_angle(vn, d0)
    s[ANGLE] = angle
    s[RATE] = rate
    return angle, rate


@_jit
def observe_batch(state, params, obs):
    """Observation of every row (reset, and the step after integration)."""
    state, params, obs = _unmanaged(state), _unmanaged(params), _unmanaged(obs)
    for i in range(state.shape[0]):
        _observe(state[i], params, obs[i])


# scratch rows of a block (x[k * LANES + lane])
_XQ, _XM, _XU, _XMS, _XT, _XO, _XVN, _XRATE, _XANG = 0, 7, 10, 11, 12, 16, 29, 30, 31
_NX = 32


@_jit
def _step_block(state, action, params, obs, reward, terminated, truncated, status, i0, nrows, x, J, Jinv):
    """The per-env step of rows ``i0 .. i0 + nrows - 1`` (``nrows <= LANES``), in place.

    The one implementation used for every batch size, serial or parallel. ``x`` is a scratch of
    ``_NX * LANES`` floats; ``J``, ``Jinv`` the (3, 3) views of ``params``. Each phase is a loop
    over the rows (lanes) of the block; the arithmetic ones (integration, observation) are
    vectorised by LLVM, the others touch the rows' memory.
    """
    state, action, params, obs = _unmanaged(state), _unmanaged(action), _unmanaged(params), _unmanaged(obs)
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    x, J, Jinv = _unmanaged(x), _unmanaged(J), _unmanaged(Jinv)
    L = LANES
    # 1. load the rows, scale the action: M_c = clip(u, -1, 1) * max_torque
    for b in range(nrows):
        i = i0 + b
        usum = 0.0
        msum = 0.0
        for j in range(3):
            u = min(1.0, max(-1.0, action[i, j]))
            m = u * params[P_MT + j]
            x[(_XM + j) * L + b] = m
            usum += abs(u)
            msum += abs(m)
        x[_XU * L + b] = usum
        x[_XMS * L + b] = msum
        for k in range(7):
            x[(_XQ + k) * L + b] = state[i, k]
        for k in range(4):
            x[(_XT + k) * L + b] = state[i, 7 + k]
    # 2. integrate: n_substeps RK4 steps of h, torque held (= propagate_one, lane by lane)
    ws, ggc, h = params[P_WSTAR], params[P_GGC], params[P_H]
    for _ in range(int(params[P_NSUB])):
        for b in range(nrows):
            (x[b], x[L + b], x[2 * L + b], x[3 * L + b], x[4 * L + b], x[5 * L + b], x[6 * L + b]) = rk4_scalar(
                x[b],
                x[L + b],
                x[2 * L + b],
                x[3 * L + b],
                x[4 * L + b],
                x[5 * L + b],
                x[6 * L + b],
                x[_XM * L + b],
                x[(_XM + 1) * L + b],
                x[(_XM + 2) * L + b],
                J,
                Jinv,
                ws,
                ggc,
                h,
            )
    # 3. observe (= _observe, lane by lane)
    inv = 1.0 / params[P_MAXRATE]
    signed = params[P_SIGNED] != 0.0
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
    for b in range(nrows):  # libm atan2: scalar
        x[_XANG * L + b] = _error_angle(x[_XVN * L + b], x[_XO * L + b])
    # 4. store: state row, observation, reward, episode end
    nobs = obs.shape[1]
    dt = params[P_DT]
    for b in range(nrows):
        i = i0 + b
        s = state[i]
        for k in range(7):
            s[k] = x[(_XQ + k) * L + b]
        for j in range(3):
            s[14 + j] = x[(_XM + j) * L + b]
        s[TIME] += dt
        s[FUEL] += x[_XMS * L + b] * dt  # seed 000 eq. (13), torque constant over the step
        s[STEPS] += 1.0
        angle = x[_XANG * L + b]
        rate = x[_XRATE * L + b]
        s[ANGLE] = angle
        s[RATE] = rate
        for k in range(nobs):
            obs[i, k] = x[(_XO + k) * L + b]
        r, st, s[HOLD] = _reward_status(angle, rate, x[_XU * L + b], s[HOLD], params)
        reward[i] = r
        status[i] = st
        terminated[i] = st != RUNNING
        truncated[i] = s[STEPS] >= params[P_MAXSTEPS]  # as gymnasium's TimeLimit: also on a terminal step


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


@_jit
def _step_serial(state, action, params, obs, reward, terminated, truncated, status, scratch):
    state, action, params, obs = _unmanaged(state), _unmanaged(action), _unmanaged(params), _unmanaged(obs)
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    x = _unmanaged(scratch)[0]
    J = params[P_J : P_J + 9].reshape((3, 3))
    Jinv = params[P_JINV : P_JINV + 9].reshape((3, 3))
    n = state.shape[0]
    for i0 in range(0, n, LANES):
        _step_block(
            state, action, params, obs, reward, terminated, truncated, status, i0, min(LANES, n - i0), x, J, Jinv
        )


@_jit_parallel
def _step_parallel(state, action, params, obs, reward, terminated, truncated, status, scratch):
    state, action, params, obs = _unmanaged(state), _unmanaged(action), _unmanaged(params), _unmanaged(obs)
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    scratch = _unmanaged(scratch)
    J = params[P_J : P_J + 9].reshape((3, 3))
    Jinv = params[P_JINV : P_JINV + 9].reshape((3, 3))
    n = state.shape[0]
    nblocks = (n + LANES - 1) // LANES
    nchunks = scratch.shape[0]
    for c in nb.prange(nchunks):  # numba's scheduler shares the chunks evenly among its threads
        x = scratch[c]
        for blk in range(c * _CHUNK_BLOCKS, min(nblocks, (c + 1) * _CHUNK_BLOCKS)):
            i0 = blk * LANES
            _step_block(
                state, action, params, obs, reward, terminated, truncated, status, i0, min(LANES, n - i0), x, J, Jinv
            )


@_jit
def _step_rows(state, action, params, obs, reward, terminated, truncated, status, parallel):
    state, action, params, obs = _unmanaged(state), _unmanaged(action), _unmanaged(params), _unmanaged(obs)
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    bad = _first_nonfinite(action)
    if bad >= 0:
        return bad
    n = state.shape[0]
    if parallel:
        nchunks = (n + LANES * _CHUNK_BLOCKS - 1) // (LANES * _CHUNK_BLOCKS)
        scratch = np.empty((nchunks, _NX * LANES))  # owned here, alive for the call
        _step_parallel(state, action, params, obs, reward, terminated, truncated, status, scratch)
    else:
        scratch = np.empty((1, _NX * LANES))
        _step_serial(state, action, params, obs, reward, terminated, truncated, status, scratch)
    return -1


@_jit
def step_batch(state, action, params, obs, reward, terminated, truncated, status):
    """Advance every env one control step in place.

    Returns ``-1`` on success, or the index of the first env whose action is not finite (nothing
    is stepped then). ``action`` (N, 3) is the normalised torque, clipped to [-1, 1]. Serial below
    :data:`PARALLEL_MIN_ROWS` rows, parallel from there on; the numbers do not depend on it.
    """
    parallel = state.shape[0] >= PARALLEL_MIN_ROWS
    return _step_rows(state, action, params, obs, reward, terminated, truncated, status, parallel)


@_jit
def step_batch_serial(state, action, params, obs, reward, terminated, truncated, status):
    """:func:`step_batch` on the calling thread only, whatever the batch size (same numbers)."""
    return _step_rows(state, action, params, obs, reward, terminated, truncated, status, False)


@_jit
def step_batch_parallel(state, action, params, obs, reward, terminated, truncated, status):
    """:func:`step_batch` on numba's thread pool, whatever the batch size (same numbers)."""
    return _step_rows(state, action, params, obs, reward, terminated, truncated, status, True)
