"""Tests of the eigenaxis slew baseline (Petrov, Bodner & Alekseev 1970, SPEC section 5).

References used here are independent of the module's Riccati formulas: a brute-force
admissible-acceleration interval integrated numerically (scipy ``solve_ivp``), the classical
double-integrator times, and rigid-body integration of Euler's equations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from baselines.eigenaxis import (
    EigenaxisSchedule,
    Phase,
    eigenaxis_closed_form,
    eigenaxis_fixed_time,
    eigenaxis_from_quaternions,
    eigenaxis_min_time,
    fuel,
)

M1 = np.ones(3)
J_SEED = np.diag([40.0, 20.0, 40.0])
J_TRI = np.diag([40.0, 20.0, 30.0])


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def full_inertia():
    """A non-diagonal SPD inertia (principal moments 40, 20, 30 in rotated axes)."""
    r = Rotation.from_euler("zyx", [0.4, -0.7, 1.1]).as_matrix()
    return r @ np.diag([40.0, 20.0, 30.0]) @ r.T


# --------------------------------------------------------------------------- references


def admissible(J, e, mmax, s):
    """Brute-force [u_lo, u_hi] of phiddot at rate s from |c_i u + g_i s^2| <= M_i."""
    c = J @ e
    g = np.cross(e, c)
    lo, hi = -np.inf, np.inf
    for ci, gi, mi in zip(c, g, mmax):
        if abs(ci) < 1e-12:
            continue
        a, b = (-mi - gi * s * s) / ci, (mi - gi * s * s) / ci
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return lo, hi


def numeric_min_time(J, e, phi_total, mmax):
    """Phase-plane minimum time by solve_ivp in the rate variable s (no coast assumed).

    One ODE in s for both curves: dt/ds = 1/u, dphi/ds = s/u with u = u_hi(s) (acceleration) and
    u = -u_lo(s) (braking, reversed time); a terminal event stops at phi_acc + phi_brk = Phi.
    Returns (T, t1).
    """
    g = np.cross(e, J @ e)
    s_end = math.sqrt(np.min(mmax / np.maximum(np.abs(g), 1e-300)))  # gyroscopic rate limit

    def rhs(s, y):
        lo, hi = admissible(J, e, mmax, s)
        return [1.0 / hi, s / hi, -1.0 / lo, -s / lo]

    def meet(s, y):
        return y[1] + y[3] - phi_total

    meet.terminal = True

    sol = solve_ivp(rhs, (0.0, s_end * (1 - 1e-9)), np.zeros(4), method="DOP853", rtol=1e-12, atol=1e-14, events=meet)
    assert sol.status == 1, "no switch found"
    y = sol.y_events[0][0]
    return y[0] + y[2], y[0]


def breakpoints(sched):
    return sorted({0.0, sched.time, *[p.t_start for p in sched.pieces], *[p.t_end for p in sched.pieces]})


# --------------------------------------------------------------------------- closed form


CLOSED_CASES = [
    (J_SEED, [0.19, -0.2, 0.96], 1.0),
    (J_SEED, [0.9, 0.3, -0.3], 3.0),
    (J_SEED, [0.37, 0.92, -0.11], 1.0),
    (J_TRI, [0.88, -0.43, 0.23], 3.0),
    (J_TRI, [-0.13, 0.59, 0.80], 2.0),
    (J_TRI, [0.77, 0.08, -0.63], math.pi),
]


@pytest.mark.parametrize("J, e, phi_total", CLOSED_CASES)
def test_closed_form_matches_exact_and_numeric(J, e, phi_total):
    e = unit(e)
    cf = eigenaxis_closed_form(J, e, phi_total, M1)
    assert cf is not None
    exact = eigenaxis_min_time(J, e, phi_total, M1)
    assert cf.time == pytest.approx(exact.time, rel=1e-6)
    assert cf.switch_times[0] == pytest.approx(exact.switch_times[0], rel=1e-6)
    # independent numerical phase plane (solve_ivp on the brute-force admissible interval)
    t_num, t1_num = numeric_min_time(J, e, phi_total, M1)
    assert exact.time == pytest.approx(t_num, rel=1e-8)
    assert exact.switch_times[0] == pytest.approx(t1_num, rel=1e-8)
    # gyroscopic term present, one axis binds, one switch
    g = np.cross(e, J @ e)
    assert np.max(np.abs(g)) > 1.0
    assert len(exact.switch_times) == 1
    assert {p.axis for p in exact.schedule.pieces} == {exact.schedule.pieces[0].axis}


def test_closed_form_phase_order_follows_gyroscopic_sign():
    """c_k g_k > 0: tanh law while accelerating (t1 = artanh(l)/n); -e swaps the phases."""
    e = unit([0.9, 0.3, -0.3])
    phi_total = 2.0
    k = 0
    c, g = J_SEED @ e, np.cross(e, J_SEED @ e)
    a, b = abs(c[k]), abs(g[k])
    n = math.sqrt(M1[k] * b) / a
    lam = math.sqrt(math.tanh(b / a * phi_total))
    t_tanh, t_tan = math.atanh(lam) / n, math.atan(lam) / n
    for axis in (e, -e):
        res = eigenaxis_closed_form(J_SEED, axis, phi_total, M1)
        ck, gk = (J_SEED @ axis)[k], np.cross(axis, J_SEED @ axis)[k]
        expected_t1 = t_tanh if ck * gk > 0 else t_tan
        assert res.time == pytest.approx(t_tanh + t_tan, rel=1e-12)
        assert res.switch_times[0] == pytest.approx(expected_t1, rel=1e-12)
        sched = eigenaxis_min_time(J_SEED, axis, phi_total, M1).schedule
        assert sched.switch_times[0] == pytest.approx(expected_t1, rel=1e-10)
        # tanh phase: rate (m/n) tanh(n t) (Petrov, Bodner & Alekseev 1970, eq. 22)
        if ck * gk > 0:
            t = np.linspace(0.0, expected_t1, 7)
            m = M1[k] / a
            np.testing.assert_allclose(sched.rate(t), m / n * np.tanh(n * t), rtol=1e-10, atol=1e-14)
    assert t_tanh > t_tan


def test_closed_form_none_when_axes_take_turns():
    e = unit([0.16, -0.82, 0.55])
    assert eigenaxis_closed_form(J_SEED, e, 1.0, M1) is not None
    res = eigenaxis_min_time(J_SEED, e, 3.0, M1)
    assert len({p.axis for p in res.schedule.pieces}) == 2
    assert eigenaxis_closed_form(J_SEED, e, 3.0, M1) is None
    t_num, _ = numeric_min_time(J_SEED, e, 3.0, M1)
    assert res.time == pytest.approx(t_num, rel=1e-8)


def test_closed_form_b_zero_limit():
    """Principal axis (no gyroscopic term): T = 2 sqrt(Phi J_k / M_k)."""
    res = eigenaxis_closed_form(J_TRI, [0.0, 1.0, 0.0], 1.5, [1.0, 2.0, 3.0])
    assert res.time == pytest.approx(2.0 * math.sqrt(1.5 * 20.0 / 2.0), rel=1e-14)
    assert res.switch_times[0] == pytest.approx(res.time / 2.0, rel=1e-14)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_symmetric_body(seed):
    """J = 40 I, uniform M: T = 2 sqrt(Phi J max|e_i| / M) (= 2 sqrt(Phi J/M) on a principal axis)."""
    rng = np.random.default_rng(seed)
    e = unit(rng.normal(size=3))
    phi_total = rng.uniform(0.1, math.pi)
    J = 40.0 * np.eye(3)
    expected = 2.0 * math.sqrt(phi_total * 40.0 * np.max(np.abs(e)) / 1.0)
    assert eigenaxis_min_time(J, e, phi_total, 1.0).time == pytest.approx(expected, rel=1e-12)
    assert eigenaxis_closed_form(J, e, phi_total, 1.0).time == pytest.approx(expected, rel=1e-12)
    assert eigenaxis_min_time(J, [0, 0, 1], phi_total, 1.0).time == pytest.approx(
        2.0 * math.sqrt(phi_total * 40.0), rel=1e-12
    )


# --------------------------------------------------------------------------- schedule


SCHEDULE_CASES = [
    (J_SEED, [0.16, -0.82, 0.55], 3.0, M1, None),  # two axes bind in turn
    (J_TRI, [0.6, -0.51, 0.61], 1.0, [1.0, 0.7, 1.3], None),
    (J_TRI, [1.0, 1.0, 0.0], 3.0, M1, None),  # c_3 = 0: gyroscopic rate limit, coast
    (full_inertia(), [0.3, -0.5, 0.8], 2.5, [1.0, 0.8, 1.2], None),
    (J_SEED, [0.9, 0.3, -0.3], 2.0, M1, 0.1),  # max_rate coast
]


@pytest.mark.parametrize("J, e, phi_total, mmax, max_rate", SCHEDULE_CASES)
def test_schedule_consistency(J, e, phi_total, mmax, max_rate):
    sched = eigenaxis_min_time(J, e, phi_total, mmax, max_rate).schedule
    T = sched.time
    mmax = np.broadcast_to(np.asarray(mmax, float), (3,))
    # end points and beyond
    assert sched.phi(0.0) == 0.0 and sched.rate(0.0) == 0.0
    assert sched.phi(T * (1 - 1e-12)) == pytest.approx(phi_total, abs=1e-9)
    assert sched.rate(T * (1 - 1e-12)) == pytest.approx(0.0, abs=1e-9)
    assert sched.phi(T) == phi_total and sched.rate(T) == 0.0 and sched.accel(T + 1.0) == 0.0
    np.testing.assert_array_equal(sched.torque(T + 1.0), np.zeros(3))
    # torques within bounds, and bang-bang: some axis saturated whenever accelerating/braking
    t = np.linspace(0.0, T, 4001)[:-1]
    m = sched.torque(t)
    assert m.shape == (4000, 3)
    assert np.all(np.abs(m) <= mmax * (1 + 1e-9))
    sat = np.max(np.abs(m) / mmax, axis=1)
    moving = sched.accel(t) != 0.0
    np.testing.assert_allclose(sat[moving], 1.0, atol=1e-9)
    # the rate never exceeds the limit and is non-negative
    rate = sched.rate(t)
    assert np.all(rate >= 0.0)
    if max_rate is not None:
        assert np.max(rate) <= max_rate * (1 + 1e-12)
        assert len(sched.switch_times) == 2
    # integrating phiddot reproduces phidot and phi (piecewise, between the switches)
    y = np.zeros(2)
    edges = breakpoints(sched)
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(
            lambda tt, yy: [yy[1], sched.accel(tt)],
            (a, b),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
            dense_output=True,
        )
        tt = np.linspace(a, b, 9)[1:-1]
        np.testing.assert_allclose(sol.sol(tt)[0], sched.phi(tt), rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(sol.sol(tt)[1], sched.rate(tt), rtol=1e-9, atol=1e-10)
        y = sol.y[:, -1]
    assert y[0] == pytest.approx(phi_total, abs=1e-9)
    assert y[1] == pytest.approx(0.0, abs=1e-9)
    # array shapes
    assert sched.phi(np.zeros((2, 3))).shape == (2, 3)
    assert sched.torque(np.zeros((2, 3))).shape == (2, 3, 3)
    assert isinstance(sched.rate(0.5), float)


def test_gyroscopic_rate_limit_coast():
    """J = diag(40,20,30), e = (1,1,0)/sqrt2: c_3 = 0, g_3 = -10, so phidot <= sqrt(M3/10)."""
    e = unit([1.0, 1.0, 0.0])
    res = eigenaxis_min_time(J_TRI, e, 3.0, M1)
    w_lim = math.sqrt(1.0 / 10.0)
    u = math.sqrt(2.0) / 40.0
    assert res.schedule.peak_rate == pytest.approx(w_lim, rel=1e-14)
    assert res.time == pytest.approx(3.0 / w_lim + w_lim / u, rel=1e-12)
    assert res.switch_times == pytest.approx((w_lim / u, res.time - w_lim / u), rel=1e-12)
    t_coast = 0.5 * (res.switch_times[0] + res.switch_times[1])
    np.testing.assert_allclose(res.schedule.torque(t_coast), [0.0, 0.0, -1.0], atol=1e-12)
    assert [p.phase for p in res.schedule.pieces] == [Phase.ACCELERATE, Phase.COAST, Phase.BRAKE]


def test_creeping_to_gyroscopic_limit():
    """Acceleration ends on an axis whose u_hi -> 0 at the gyroscopic rate limit: the rate creeps
    up to it asymptotically. Reference: time-domain solve_ivp of both phase-plane curves."""
    J, e, phi_total, mmax = np.diag([17.0, 24.5, 8.0]), unit([0.45, -0.88, -0.14]), 5.5, np.array([0.25, 2.2, 0.2])
    res = eigenaxis_min_time(J, e, phi_total, mmax)
    sched = res.schedule
    g = np.cross(e, J @ e)
    s_lim = math.sqrt(np.min(mmax / np.abs(g)))
    assert sched.peak_rate == pytest.approx(s_lim, rel=1e-7)  # approached asymptotically
    assert len(res.switch_times) == 1
    tmax = 1.2 * res.time
    opts = dict(method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True)
    fwd = solve_ivp(lambda t, y: [y[1], admissible(J, e, mmax, y[1])[1]], (0, tmax), [0, 0], **opts)
    bwd = solve_ivp(lambda t, y: [y[1], -admissible(J, e, mmax, y[1])[0]], (0, tmax), [0, 0], **opts)
    sigma = lambda t: brentq(lambda x: bwd.sol(x)[0] - (phi_total - fwd.sol(t)[0]), 0, tmax, xtol=1e-14)  # noqa: E731
    t1 = brentq(
        lambda t: fwd.sol(t)[1] - bwd.sol(sigma(t))[1],
        0.9 * res.switch_times[0],
        1.02 * res.switch_times[0],
        xtol=1e-14,
    )
    assert res.switch_times[0] == pytest.approx(t1, rel=1e-10)
    assert res.time == pytest.approx(t1 + sigma(t1), rel=1e-10)
    t = np.linspace(0.0, res.time, 50)
    np.testing.assert_allclose(sched.rate(t[t < t1]), fwd.sol(t[t < t1])[1], rtol=1e-9)


def test_max_rate_symmetric_trapezoid():
    w, phi_total = 0.05, 1.0
    res = eigenaxis_min_time(40.0 * np.eye(3), [0, 0, 1], phi_total, 2.0, max_rate=w)
    u = 2.0 / 40.0
    assert res.time == pytest.approx(phi_total / w + w / u, rel=1e-12)
    assert res.switch_times == pytest.approx((w / u, phi_total / w), rel=1e-12)


def test_time_monotonic_in_angle():
    e = unit([0.6, -0.51, 0.61])
    times = [eigenaxis_min_time(J_TRI, e, phi, M1).time for phi in np.linspace(0.0, 2 * math.pi, 40)]
    assert times[0] == 0.0
    assert np.all(np.diff(times) > 0.0)


def test_zero_angle():
    res = eigenaxis_min_time(J_TRI, [1, 2, 3], 0.0, M1)
    assert res.time == 0.0 and res.switch_times == ()
    assert res.schedule.phi(1.0) == 0.0
    np.testing.assert_array_equal(res.schedule.torque(0.0), np.zeros(3))


def test_full_inertia_rigid_body_stays_on_axis():
    """Euler's equations J dw/dt = M - w x Jw driven by the schedule keep w parallel to e."""
    J = full_inertia()
    q0 = unit([0.8, 0.1, -0.4, 0.3])
    qt = unit([0.2, -0.6, 0.5, 0.55])
    e, phi_total = eigenaxis_from_quaternions(q0, qt)
    mmax = np.array([1.0, 0.8, 1.2])
    sched = eigenaxis_min_time(J, e, phi_total, mmax).schedule
    assert np.max(np.abs(J - np.diag(np.diag(J)))) > 1.0
    Jinv = np.linalg.inv(J)

    def rhs(t, y):
        w, q = y[:3], y[3:]
        dw = Jinv @ (sched.torque(t) - np.cross(w, J @ w))
        dq = 0.5 * np.concatenate([[-q[1:] @ w], q[0] * w + np.cross(q[1:], w)])  # 1/2 B(q) w
        return np.concatenate([dw, dq])

    y = np.concatenate([np.zeros(3), q0])
    edges = breakpoints(sched)
    worst = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
        tt = np.linspace(a, b, 25)
        w = sol.sol(tt)[:3].T
        perp = w - np.outer(w @ e, e)
        worst = max(worst, float(np.max(np.linalg.norm(perp, axis=1))))
        np.testing.assert_allclose(w @ e, sched.rate(tt), atol=1e-7)
        y = sol.y[:, -1]
    assert worst < 1e-6 * sched.peak_rate
    np.testing.assert_allclose(y[:3], 0.0, atol=1e-8)
    q_end = y[3:] / np.linalg.norm(y[3:])
    assert abs(q_end @ qt) == pytest.approx(1.0, abs=1e-10)


# --------------------------------------------------------------------------- fixed time


def test_fixed_time_fuel():
    e = unit([0.6, -0.51, 0.61])
    phi_total = 2.0
    res = eigenaxis_min_time(J_TRI, e, phi_total, M1)
    q_min = fuel(res.schedule)
    fuels = []
    for factor in (1.05, 1.5, 2.0, 3.0):
        duration = factor * res.time
        sched = eigenaxis_fixed_time(J_TRI, e, phi_total, M1, duration)
        assert isinstance(sched, EigenaxisSchedule)
        assert sched.time == pytest.approx(duration, rel=1e-12)
        assert len(sched.switch_times) == 2
        assert sched.phi(duration * (1 - 1e-13)) == pytest.approx(phi_total, abs=1e-9)
        assert sched.rate(duration * (1 - 1e-13)) == pytest.approx(0.0, abs=1e-9)
        t1, t2 = sched.switch_times
        # coast: constant rate, torque only compensates the gyroscopic term g s_c^2
        tc = np.linspace(t1, t2, 5, endpoint=False)
        np.testing.assert_allclose(sched.rate(tc), sched.peak_rate, rtol=1e-14)
        np.testing.assert_allclose(
            sched.torque(tc), np.outer(np.ones(5), sched.g * sched.peak_rate**2), rtol=1e-12, atol=1e-15
        )
        # phi continuous across the switches
        for ts in (t1, t2):
            assert sched.phi(ts * (1 - 1e-14)) == pytest.approx(sched.phi(ts), abs=1e-9)
        fuels.append(fuel(sched))
    assert fuels[0] < q_min
    assert np.all(np.diff(fuels) < 0.0)
    assert eigenaxis_fixed_time(J_TRI, e, phi_total, M1, res.time).time == pytest.approx(res.time)
    with pytest.raises(ValueError, match="duration"):
        eigenaxis_fixed_time(J_TRI, e, phi_total, M1, 0.9 * res.time)


def test_fuel_quadrature_symmetric():
    """J = 40 I about z, M = 1: Q = |M_z| T = T (only axis 3 works)."""
    res = eigenaxis_min_time(40.0 * np.eye(3), [0, 0, 1], 1.0, 1.0)
    assert fuel(res.schedule) == pytest.approx(res.time, rel=1e-12)


# --------------------------------------------------------------------------- quaternions


def test_from_quaternions():
    e = unit([1.0, -2.0, 0.5])
    for theta in (0.3, 2.0, math.pi - 1e-3):
        qt = np.concatenate([[math.cos(theta / 2)], math.sin(theta / 2) * e])
        for target in (qt, -qt):
            axis, angle = eigenaxis_from_quaternions([1, 0, 0, 0], target)
            np.testing.assert_allclose(axis, e, atol=1e-12)
            assert angle == pytest.approx(theta, abs=1e-12)
    # long way given -> shorter way returned
    theta = 4.0
    qt = np.concatenate([[math.cos(theta / 2)], math.sin(theta / 2) * e])
    axis, angle = eigenaxis_from_quaternions([1, 0, 0, 0], qt)
    np.testing.assert_allclose(axis, -e, atol=1e-12)
    assert angle == pytest.approx(2 * math.pi - theta, abs=1e-12)
    # identical attitudes
    q = unit([0.3, 0.1, -0.5, 0.2])
    axis, angle = eigenaxis_from_quaternions(q, -q)
    assert angle == 0.0 and axis.tolist() == [1.0, 0.0, 0.0]


def test_from_quaternions_body_frame():
    """q_target = q_current (x) r(axis, angle): body-frame axis, error d = conj(qt) (x) qc = conj(r)."""
    qc = unit([0.8, 0.1, -0.4, 0.3])
    qt = unit([0.2, -0.6, 0.5, 0.55])
    axis, angle = eigenaxis_from_quaternions(qc, qt)
    rc = Rotation.from_quat(np.roll(qc, -1))  # scipy is scalar-last; active matrix = S(q)^T
    rt = Rotation.from_quat(np.roll(qt, -1))
    rel = (rc.inv() * rt).as_rotvec()  # rotation applied in body axes: R_t = R_c R_rel
    np.testing.assert_allclose(axis * angle, rel, atol=1e-12)
    assert 0.0 <= angle <= math.pi


# --------------------------------------------------------------------------- validation


BAD = [
    (dict(axis=[0.0, 0.0, 0.0]), "axis"),
    (dict(axis=[np.nan, 1.0, 0.0]), "axis"),
    (dict(axis=[1.0, 0.0]), "axis"),
    (dict(angle=-0.1), "angle"),
    (dict(angle=np.inf), "angle"),
    (dict(angle=7.0), "angle"),
    (dict(max_torque=[1.0, 0.0, 1.0]), "max_torque"),
    (dict(max_torque=[1.0, np.inf, 1.0]), "max_torque"),
    (dict(max_torque=-1.0), "max_torque"),
    (dict(inertia=[[40, 1, 0], [0, 20, 0], [0, 0, 30]]), "inertia"),
    (dict(inertia=np.diag([40.0, -20.0, 30.0])), "inertia"),
    (dict(inertia=[40.0, np.nan, 30.0]), "inertia"),
    (dict(max_rate=0.0), "max_rate"),
    (dict(max_rate=-1.0), "max_rate"),
]


@pytest.mark.parametrize("override, name", BAD)
def test_bad_inputs(override, name):
    args = dict(inertia=J_TRI, axis=[1.0, 0.0, 0.0], angle=1.0, max_torque=M1, max_rate=None)
    args.update(override)
    with pytest.raises(ValueError, match=name):
        eigenaxis_min_time(**args)
    if name != "max_rate":
        args.pop("max_rate")
        with pytest.raises(ValueError, match=name):
            eigenaxis_closed_form(**args)
        with pytest.raises(ValueError, match=name):
            eigenaxis_fixed_time(**args, duration=100.0)


def test_bad_duration_and_quaternion():
    with pytest.raises(ValueError, match="duration"):
        eigenaxis_fixed_time(J_TRI, [1, 0, 0], 1.0, M1, np.nan)
    with pytest.raises(ValueError, match="q_current"):
        eigenaxis_from_quaternions([0, 0, 0, 0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="q_target"):
        eigenaxis_from_quaternions([1, 0, 0, 0], [1, 0, 0])
