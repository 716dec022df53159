"""The env step as one compiled batch kernel: scale action, integrate, observe, reward, terminate.

The single env is a batch of one; the vector env is a batch of N. Both call :func:`step_batch`
and :func:`observe_batch`, so their numbers are identical by construction. The physics itself is
the RK4 step of :mod:`sc_attitude_env.core.dynamics` (the scalar ``_rk4`` that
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

from sc_attitude_env.core.dynamics import _rk4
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
(P_WSTAR, P_GGC, P_H, P_NSUB, P_DT, P_MAXRATE, P_SANG, P_SRATE, P_HOLD, P_MAXSTEPS,
 P_RANG, P_RRATE, P_RTORQUE, P_RSUCC, P_RFAIL, P_SIGNED, P_ORBITAL) = range(21, 38)
PARAMS_DIM = 38

# --- status codes returned per env --------------------------------------------------------------
RUNNING, SUCCESS, FAILURE = 0, 1, 2

# --- batch execution ----------------------------------------------------------------------------
LANES = 16
"""Rows stepped together by :func:`_step_block` (the SIMD width of the integration, with room)."""
PARALLEL_MIN_ROWS = 4096
"""From this batch size on, :func:`step_batch` spreads the blocks over numba's thread pool."""
_NX = 12  # scratch rows per lane: q0..q3, w0..w2, torque m0..m2, sum|u|, sum|M|
_CHUNK_BLOCKS = 32  # blocks per parallel work item (512 rows)

# error_model="numpy": no ZeroDivisionError branches (every divisor is validated > 0 by the config),
# which lets LLVM vectorise the loops. Same IEEE results.
_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_parallel = nb.njit(cache=True, nogil=True, error_model="numpy", parallel=True)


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
        context.populate_array(out, data=src.data, shape=src.shape, strides=src.strides,
                               itemsize=src.itemsize, meminfo=None)
        return out._getvalue()

    return arr(arr), codegen


def pack_params(cfg: AttitudeConfig, max_episode_steps: int | None = None) -> np.ndarray:
    """The config as the flat float64 vector the kernels read.

    ``max_episode_steps``: truncate after that many control steps (the vector env); ``None``: never
    (the single env, which ``gym.make`` wraps in ``TimeLimit``).
    """
    p = np.zeros(PARAMS_DIM)
    J = cfg.inertia_matrix
    p[P_J:P_J + 9] = J.ravel()
    p[P_JINV:P_JINV + 9] = np.linalg.inv(J).ravel()
    p[P_MT:P_MT + 3] = cfg.max_torque_array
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


@_jit
def _observe(s, p, obs):
    """Fill ``obs`` for one state row; store error angle and |w_rel| in the row; return them."""
    q0, q1, q2, q3 = s[0], s[1], s[2], s[3]
    t0, t1, t2, t3 = s[7], s[8], s[9], s[10]
    # d = conj(L_S) (x) L  (SPEC section 4: d0 = L_S.L, vec d = -B(L)^T L_S)
    d0 = t0 * q0 + t1 * q1 + t2 * q2 + t3 * q3
    d1 = t0 * q1 - q0 * t1 - (t2 * q3 - t3 * q2)
    d2 = t0 * q2 - q0 * t2 - (t3 * q1 - t1 * q3)
    d3 = t0 * q3 - q0 * t3 - (t1 * q2 - t2 * q1)
    if p[P_SIGNED] == 0.0 and d0 < 0.0:  # canonical representative, sign(0) = +1
        d0, d1, d2, d3 = -d0, -d1, -d2, -d3
    w0, w1, w2 = s[4], s[5], s[6]
    ws = p[P_WSTAR]
    # columns 2 and 3 of S(L): local vertical and orbit normal in body axes
    s2x = 2.0 * (q1 * q2 + q0 * q3)
    s2y = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    s2z = 2.0 * (q2 * q3 - q0 * q1)
    s3x = 2.0 * (q1 * q3 - q0 * q2)
    s3y = 2.0 * (q2 * q3 + q0 * q1)
    s3z = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    r0, r1, r2 = w0 - ws * s3x, w1 - ws * s3y, w2 - ws * s3z
    inv = 1.0 / p[P_MAXRATE]
    obs[0], obs[1], obs[2], obs[3] = d0, d1, d2, d3
    # rates scaled by max_rate; clipped only on a failing (terminal) step where |w_rel| > max_rate
    obs[4] = min(1.0, max(-1.0, r0 * inv))
    obs[5] = min(1.0, max(-1.0, r1 * inv))
    obs[6] = min(1.0, max(-1.0, r2 * inv))
    if p[P_ORBITAL] != 0.0:
        obs[7], obs[8], obs[9] = s2x, s2y, s2z
        obs[10], obs[11], obs[12] = s3x, s3y, s3z
    vn = math.sqrt(d1 * d1 + d2 * d2 + d3 * d3)
    angle = 2.0 * math.atan2(vn, abs(d0))
    rate = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    s[ANGLE] = angle
    s[RATE] = rate
    return angle, rate


@_jit
def observe_batch(state, params, obs):
    """Observation of every row (reset, and the step after integration)."""
    state, params, obs = _unmanaged(state), _unmanaged(params), _unmanaged(obs)
    for i in range(state.shape[0]):
        _observe(state[i], params, obs[i])


@_jit
def _task(s, p, obs, m0, m1, m2, usum, msum):
    """After integration: bookkeeping, observation, reward and episode end of one row.

    ``m`` is the applied torque [N m], ``usum = sum|u_i|``, ``msum = sum|M_i|``. Returns
    ``(reward, status)``.
    """
    dt = p[P_DT]
    s[14], s[15], s[16] = m0, m1, m2
    s[TIME] += dt
    s[FUEL] += msum * dt  # seed 000 eq. (13), torque constant over the step
    s[STEPS] += 1.0
    angle, rate = _observe(s, p, obs)
    if angle <= p[P_SANG] and rate <= p[P_SRATE]:
        s[HOLD] += dt
    else:
        s[HOLD] = 0.0
    r = -(p[P_RANG] * angle / math.pi
          + p[P_RRATE] * min(rate / p[P_MAXRATE], 1.0)
          + p[P_RTORQUE] * usum / 3.0)
    st = RUNNING
    if rate > p[P_MAXRATE]:
        st = FAILURE
        r -= p[P_RFAIL]
    elif s[HOLD] >= p[P_HOLD] - 1e-9 * dt:
        st = SUCCESS
        r += p[P_RSUCC]
    return r, st


@_jit
def _step_block(state, action, params, obs, reward, terminated, truncated, status, i0, nrows, x, J, Jinv):
    """The per-env step of rows ``i0 .. i0 + nrows - 1`` (``nrows <= LANES``), in place.

    The one implementation used for every batch size, serial or parallel. ``x`` is a scratch of
    ``_NX * LANES`` floats; ``J``, ``Jinv`` the (3, 3) views of ``params``.
    """
    L = LANES
    # scale the action: M_c = clip(u, -1, 1) * max_torque
    for b in range(nrows):
        i = i0 + b
        usum = 0.0
        msum = 0.0
        for j in range(3):
            u = min(1.0, max(-1.0, action[i, j]))
            m = u * params[P_MT + j]
            x[(7 + j) * L + b] = m
            usum += abs(u)
            msum += abs(m)
        x[10 * L + b] = usum
        x[11 * L + b] = msum
        for k in range(7):
            x[k * L + b] = state[i, k]
    # integrate: n_substeps RK4 steps of h, torque held (= propagate_one, lane by lane; this
    # innermost loop over rows is what LLVM vectorises)
    ws, ggc, h = params[P_WSTAR], params[P_GGC], params[P_H]
    for _ in range(int(params[P_NSUB])):
        for b in range(nrows):
            (x[b], x[L + b], x[2 * L + b], x[3 * L + b],
             x[4 * L + b], x[5 * L + b], x[6 * L + b]) = _rk4(
                x[b], x[L + b], x[2 * L + b], x[3 * L + b], x[4 * L + b], x[5 * L + b], x[6 * L + b],
                x[7 * L + b], x[8 * L + b], x[9 * L + b], J, Jinv, ws, ggc, h,
            )
    # write back, observe, reward, terminate
    for b in range(nrows):
        i = i0 + b
        s = state[i]
        for k in range(7):
            s[k] = x[k * L + b]
        r, st = _task(s, params, obs[i], x[7 * L + b], x[8 * L + b], x[9 * L + b], x[10 * L + b], x[11 * L + b])
        reward[i] = r
        status[i] = st
        terminated[i] = st != RUNNING
        truncated[i] = (st == RUNNING) and s[STEPS] >= params[P_MAXSTEPS]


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
def _step_serial(state, action, params, obs, reward, terminated, truncated, status):
    J = params[P_J:P_J + 9].reshape((3, 3))
    Jinv = params[P_JINV:P_JINV + 9].reshape((3, 3))
    x = np.empty(_NX * LANES)
    n = state.shape[0]
    for i0 in range(0, n, LANES):
        _step_block(state, action, params, obs, reward, terminated, truncated, status,
                    i0, min(LANES, n - i0), x, J, Jinv)


@_jit_parallel
def _step_parallel(state, action, params, obs, reward, terminated, truncated, status):
    n = state.shape[0]
    nblocks = (n + LANES - 1) // LANES
    nchunks = (nblocks + _CHUNK_BLOCKS - 1) // _CHUNK_BLOCKS
    for c in nb.prange(nchunks):  # numba's scheduler shares the chunks evenly among its threads
        J = params[P_J:P_J + 9].reshape((3, 3))
        Jinv = params[P_JINV:P_JINV + 9].reshape((3, 3))
        x = np.empty(_NX * LANES)
        for blk in range(c * _CHUNK_BLOCKS, min(nblocks, (c + 1) * _CHUNK_BLOCKS)):
            i0 = blk * LANES
            _step_block(state, action, params, obs, reward, terminated, truncated, status,
                        i0, min(LANES, n - i0), x, J, Jinv)


@_jit
def step_batch(state, action, params, obs, reward, terminated, truncated, status):
    """Advance every env one control step in place.

    Returns ``-1`` on success, or the index of the first env whose action is not finite (nothing
    is stepped then). ``action`` (N, 3) is the normalised torque, clipped to [-1, 1]. Serial below
    ``PARALLEL_MIN_ROWS`` rows, parallel from there on; the numbers do not depend on it.
    """
    state, action, params, obs = _unmanaged(state), _unmanaged(action), _unmanaged(params), _unmanaged(obs)
    reward, terminated = _unmanaged(reward), _unmanaged(terminated)
    truncated, status = _unmanaged(truncated), _unmanaged(status)
    bad = _first_nonfinite(action)
    if bad >= 0:
        return bad
    if state.shape[0] >= PARALLEL_MIN_ROWS:
        _step_parallel(state, action, params, obs, reward, terminated, truncated, status)
    else:
        _step_serial(state, action, params, obs, reward, terminated, truncated, status)
    return -1
