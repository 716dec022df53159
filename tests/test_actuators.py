"""Actuator models (SPEC 8.2): first-order lag exact over a held step, pure delay, fault draws and
fault outputs."""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sc_attitude_env.core import actuators as A


@nb.njit(cache=False)
def _lag_run(mc, ma0, alpha, beta):
    """Lag states and mean outputs over a sequence of held commands ``mc (K,)``."""
    k = mc.shape[0]
    ma = np.empty(k + 1)
    mean = np.empty(k)
    ma[0] = ma0
    for j in range(k):
        mean[j] = A.lag_mean(ma[j], mc[j], beta)
        ma[j + 1] = A.lag_update(ma[j], mc[j], alpha)
    return ma, mean


@nb.njit(cache=False)
def _delay_run(cmds, k):
    n_steps, n = cmds.shape
    buf = np.zeros(3 + k * n + 2)  # the buffer inside a larger row, at an offset
    out = np.empty((n_steps, n))
    tmp = np.empty(n)
    for j in range(n_steps):
        A.delay_push(buf, 3, k, n, cmds[j], tmp)
        out[j] = tmp
    return out, buf


@nb.njit(cache=False)
def _fault(value, failed, mode, stuck):
    return A.fault_value(value, failed, mode, stuck)


@nb.njit(cache=False)
def _draw_faults(u, probability, n_act, fixed, t_lo, t_hi, dt):
    n = u.shape[0]
    act = np.empty(n, dtype=np.int64)
    step = np.empty(n)
    for i in range(n):
        act[i], step[i] = A.draw_fault(u[i, 0], u[i, 1], u[i, 2], probability, n_act, fixed, t_lo, t_hi, dt)
    return act, step


@pytest.mark.parametrize("tau, dt", [(0.2, 0.05), (0.2, 0.2), (1.0, 0.1), (0.5, 0.5)])
def test_lag_step_response_reaches_63_2_percent_after_tau(tau, dt):
    alpha, beta = A.lag_factors(dt, tau)
    steps = round(tau / dt)
    ma, _ = _lag_run(np.full(steps, 2.0), 0.0, alpha, beta)
    assert ma[steps] / 2.0 == pytest.approx(1.0 - math.exp(-1.0), rel=1e-14)  # 0.632120558...
    assert ma[steps] / 2.0 == pytest.approx(0.6321205588285577, abs=1e-15)


def test_lag_matches_an_independent_ode_solution_with_its_impulse():
    """States and per-step mean torques against DOP853 on dM/dt = (M_c - M)/tau, with the
    integral of M as a second state."""
    rng = np.random.default_rng(0)
    tau, dt = 0.3, 0.2
    mc = rng.uniform(-1.0, 1.0, 20)
    alpha, beta = A.lag_factors(dt, tau)
    ma, mean = _lag_run(mc, 0.4, alpha, beta)
    y = np.array([0.4, 0.0])
    for j in range(len(mc)):
        sol = solve_ivp(
            lambda _t, s, c=mc[j]: [(c - s[0]) / tau, s[0]], (0, dt), y, method="DOP853", rtol=1e-13, atol=1e-14
        )
        y = sol.y[:, -1].copy()
        assert y[0] == pytest.approx(ma[j + 1], abs=1e-12)
        assert y[1] / dt == pytest.approx(mean[j], abs=1e-12)
        y[1] = 0.0
    assert A.lag_at(0.4, mc[0], dt, tau) == pytest.approx(ma[1], rel=1e-15)


def test_zero_lag_is_the_command():
    assert A.lag_factors(0.2, 0.0) == (0.0, 0.0)
    mc = np.random.default_rng(1).uniform(-1, 1, 10)
    ma, mean = _lag_run(mc, 0.7, 0.0, 0.0)
    np.testing.assert_array_equal(ma[1:], mc)  # bit for bit: mc + (ma - mc) * 0
    np.testing.assert_array_equal(mean, mc)


@pytest.mark.parametrize("k", [1, 2, 5])
def test_delay_applies_the_command_k_steps_earlier(k):
    cmds = np.random.default_rng(k).uniform(-1, 1, (40, 3))
    out, buf = _delay_run(cmds, k)
    np.testing.assert_array_equal(out[:k], 0.0)  # nothing was commanded before the episode
    np.testing.assert_array_equal(out[k:], cmds[:-k])
    np.testing.assert_array_equal(buf[3 : 3 + 3 * k].reshape(k, 3), cmds[-k:])
    assert buf[0] == buf[1] == buf[2] == buf[-1] == buf[-2] == 0.0  # nothing outside the buffer touched


def test_fault_values_are_exact():
    assert _fault(0.37, False, A.FaultMode.OFF, 0.5) == 0.37
    assert _fault(0.37, True, A.FaultMode.OFF, 0.5) == 0.0
    assert _fault(0.37, True, A.FaultMode.STUCK, -0.25) == -0.25


def test_fault_draws():
    u = np.random.default_rng(2).random((100_000, 3))
    act, step = _draw_faults(u, 0.1, 4, A.NO_FAULT, 10.0, 60.0, 0.2)
    has = act != A.NO_FAULT
    assert abs(has.mean() - 0.1) < 4 * math.sqrt(0.1 * 0.9 / len(u))
    assert np.all(np.isinf(step[~has]))
    counts = np.bincount(act[has], minlength=4)
    assert len(counts) == 4 and np.all(np.abs(counts / has.sum() - 0.25) < 0.02)
    t = step[has] * 0.2
    assert np.all(step[has] == np.round(step[has]))
    assert t.min() >= 10.0 - 1e-9 and t.max() <= 60.0 + 0.2
    assert abs(t.mean() - 35.1) < 0.5  # uniform on [10, 60], rounded up by dt/2 on average
    act, step = _draw_faults(u[:100], 1.0, 3, 2, 5.0, 5.0, 0.2)
    assert np.all(act == 2) and np.all(step == 25.0)  # fixed actuator and time: t_f = 5 s is step 25
    act, _ = _draw_faults(u[:100], 0.0, 3, A.NO_FAULT, 5.0, 5.0, 0.2)
    assert np.all(act == A.NO_FAULT)
