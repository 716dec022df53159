"""The env step as one compiled batch kernel: scale action, integrate, observe, reward, terminate.

The single env is a batch of one; the vector env is a batch of N. Both call :func:`step_batch`
and :func:`observe_batch`, so their numbers are identical by construction. The physics itself is
:func:`sc_attitude_env.core.dynamics.propagate_one`; this module adds only the task.

Per-env state is one float64 row (``state[i, :]``), the task parameters one float64 vector
(``params``), both laid out by the index constants below and built by :func:`pack_params`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sc_attitude_env.core.dynamics import propagate_one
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

_jit = nb.njit(cache=True, nogil=True)


def pack_params(cfg: AttitudeConfig) -> np.ndarray:
    """The config as the flat float64 vector the kernels read."""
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
    p[P_MAXSTEPS] = cfg.max_episode_steps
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
    for i in range(state.shape[0]):
        _observe(state[i], params, obs[i])


@_jit
def step_batch(state, action, params, obs, reward, terminated, truncated, status):
    """Advance every env one control step in place.

    Returns ``-1`` on success, or the index of the first env whose action is not finite (nothing
    is stepped then). ``action`` (N, 3) is the normalised torque, clipped to [-1, 1].
    """
    n = state.shape[0]
    for i in range(n):
        for j in range(3):
            if not math.isfinite(action[i, j]):
                return i
    J = params[P_J:P_J + 9].reshape((3, 3))
    Jinv = params[P_JINV:P_JINV + 9].reshape((3, 3))
    h = params[P_H]
    nsub = int(params[P_NSUB])
    dt = params[P_DT]
    m = np.empty(3)
    for i in range(n):
        s = state[i]
        usum = 0.0
        msum = 0.0
        for j in range(3):
            u = min(1.0, max(-1.0, action[i, j]))
            m[j] = u * params[P_MT + j]
            usum += abs(u)
            msum += abs(m[j])
        propagate_one(s[0:4], s[4:7], m, J, Jinv, params[P_WSTAR], params[P_GGC], h, nsub)
        s[14], s[15], s[16] = m[0], m[1], m[2]
        s[TIME] += dt
        s[FUEL] += msum * dt  # seed 000 eq. (13), torque constant over the step
        s[STEPS] += 1.0
        angle, rate = _observe(s, params, obs[i])
        if angle <= params[P_SANG] and rate <= params[P_SRATE]:
            s[HOLD] += dt
        else:
            s[HOLD] = 0.0
        r = -(params[P_RANG] * angle / math.pi
              + params[P_RRATE] * min(rate / params[P_MAXRATE], 1.0)
              + params[P_RTORQUE] * usum / 3.0)
        st = RUNNING
        if rate > params[P_MAXRATE]:
            st = FAILURE
            r -= params[P_RFAIL]
        elif s[HOLD] >= params[P_HOLD] - 1e-9 * dt:
            st = SUCCESS
            r += params[P_RSUCC]
        reward[i] = r
        status[i] = st
        terminated[i] = st != RUNNING
        truncated[i] = (st == RUNNING) and s[STEPS] >= params[P_MAXSTEPS]
    return -1
