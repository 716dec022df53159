"""The numba dynamics kernel against an independent reference and physical invariants.

Tolerances, measured on this code and asserted with a margin of about 10x:

* RK4 against DOP853 (rtol = atol = 1e-12) from random states (|w_i| <= 0.5 rad/s, random full
  physical inertia with moments 2..60 kg m^2, torque <= 1 N m): one control step (0.2 s in 2 steps
  of h = 0.1 s) <= 1.3e-9 in L and w; 10 s at h = 0.1 s 1.3e-8 (up to 8e-7 for other random
  states); the error falls 16x per halving of h. Through the env step: 5.7e-10 after 1 s.
* Torque-free over 2000 s: relative drift of the kinetic energy and of the inertial angular
  momentum <= 1.2e-8 at h = 0.02 s over the whole hypothesis range (worst corner: moments
  (31, 31, 2), |w| = 0.87 rad/s); 1.1e-6 at h = 0.05 s for that corner. For the default inertia
  (40, 20, 30) at the env's h = 0.1 s: <= 1.6e-7 (energy) and 1e-7 (momentum) for |w| <= 0.87 rad/s.
* Orbital Jacobi integral over one orbit at h = 0.5 s: ~1e-13 relative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sc_attitude_env.core import dynamics as D
from sc_attitude_env.core.quaternion import axis_angle_to_quat, dcm, error_angle, quat_mul

R_ORBIT = 7_070_000.0
WSTAR = D.orbital_rate(R_ORBIT)
GGC = D.gravity_gradient_coefficient(R_ORBIT)
FRAMES = {"inertial": (0.0, 0.0), "orbital": (WSTAR, GGC)}


def test_orbit_constants():
    # Volosov & Shevchenko 2017: mu = 398600.4 km^3/s^2, R = 7070 km -> period 2 pi sqrt(R^3/mu) ~ 5916 s
    assert D.MU_EARTH == pytest.approx(398600.4e9, rel=1e-15)
    assert WSTAR < 0.0
    assert 2 * math.pi / abs(WSTAR) == pytest.approx(5916.16, abs=0.01)
    assert GGC == pytest.approx(3.0 * WSTAR**2, rel=1e-14)


@pytest.mark.parametrize("frame", FRAMES)
def test_derivatives_match_reference(ref, frame):
    wstar3, ggc = FRAMES[frame]
    rng = np.random.default_rng(100)
    for _ in range(20):
        J = ref.random_inertia(rng)
        q = ref.random_unit_quaternion(rng)
        w, m = rng.uniform(-1, 1, (2, 3))
        dq, dw = D.derivatives(q, w, m, J, wstar3, ggc)
        expected = ref.rhs(np.r_[q, w], m, J, wstar3, ggc)
        np.testing.assert_allclose(np.r_[dq[0], dw[0]], expected, rtol=0, atol=1e-14)


def test_gravity_gradient_torque_enters(ref):
    # With ggc != 0 the derivative changes by J^-1 ggc s2 x (J s2): the kernel really applies it.
    rng = np.random.default_rng(3)
    J = ref.random_inertia(rng)
    q = ref.random_unit_quaternion(rng)
    w = np.zeros(3)
    _, dw_off = D.derivatives(q, w, np.zeros(3), J, WSTAR, 0.0)
    _, dw_on = D.derivatives(q, w, np.zeros(3), J, WSTAR, GGC)
    s2 = dcm(q)[:, 1]
    np.testing.assert_allclose(dw_on[0] - dw_off[0], np.linalg.solve(J, GGC * np.cross(s2, J @ s2)), atol=1e-20)
    assert np.linalg.norm(dw_on - dw_off) > 1e-8


@pytest.mark.parametrize("frame", FRAMES)
def test_rk4_matches_dop853_one_control_step(ref, frame):
    wstar3, ggc = FRAMES[frame]
    rng = np.random.default_rng(200)
    worst = 0.0
    for _ in range(8):
        J = ref.random_inertia(rng)
        q = ref.random_unit_quaternion(rng)
        w = rng.uniform(-0.5, 0.5, 3)
        m = rng.uniform(-1, 1, 3)
        q_ref, w_ref = ref.solve(q, w, m, J, 0.2, wstar3, ggc)
        q1, w1 = D.rk4_step(q, w, m, J, 0.2, 2, wstar3, ggc)  # h = 0.1 s
        worst = max(worst, ref.same_quaternion(q1[0], q_ref), np.abs(w1[0] - w_ref).max())
    assert worst < 2e-8, worst  # measured 1.3e-9


@pytest.mark.parametrize("frame", FRAMES)
def test_rk4_matches_dop853_long_run_and_is_fourth_order(ref, frame):
    wstar3, ggc = FRAMES[frame]
    rng = np.random.default_rng(300)
    J = ref.random_inertia(rng)
    q = ref.random_unit_quaternion(rng)
    w = rng.uniform(-0.5, 0.5, 3)
    m = rng.uniform(-1, 1, 3)
    q_ref, w_ref = ref.solve(q, w, m, J, 10.0, wstar3, ggc)
    errors = []
    for n in (50, 100, 200):  # h = 0.2, 0.1, 0.05 s
        q1, w1 = D.rk4_step(q, w, m, J, 10.0, n, wstar3, ggc)
        errors.append(max(ref.same_quaternion(q1[0], q_ref), np.abs(w1[0] - w_ref).max()))
    assert errors[1] < 2e-7, errors  # h = 0.1 s over 10 s: measured 1.3e-8
    # global error ~ h^4: halving h divides it by ~16
    for coarse, fine in zip(errors, errors[1:]):
        assert 10.0 < coarse / fine < 22.0, errors


def test_rk4_step_batch_and_substeps_consistent(ref):
    rng = np.random.default_rng(4)
    J = ref.random_inertia(rng)
    q = np.array([ref.random_unit_quaternion(rng) for _ in range(3)])
    w = rng.uniform(-0.5, 0.5, (3, 3))
    m = rng.uniform(-1, 1, (3, 3))
    qb, wb = D.rk4_step(q, w, m, J, 0.4, 4, WSTAR, GGC)
    for i in range(3):
        qi, wi = q[i], w[i]
        for _ in range(4):  # 4 single steps of 0.1 s == one call with 4 substeps
            qi, wi = D.rk4_step(qi, wi, m[i], J, 0.1, 1, WSTAR, GGC)
            qi, wi = qi[0], wi[0]
        np.testing.assert_array_equal(qb[i], qi)
        np.testing.assert_array_equal(wb[i], wi)
    # rk4_step copies: inputs untouched
    q_copy = q.copy()
    D.rk4_step(q, w, m, J, 0.4, 4)
    np.testing.assert_array_equal(q, q_copy)


# --- invariants (hypothesis) ------------------------------------------------------------------

moment = st.floats(1.0, 30.0)
rate = st.floats(-0.5, 0.5)
rotation = st.tuples(*[st.floats(-1, 1)] * 4).filter(lambda v: np.linalg.norm(v) > 0.1)
nonzero_rate = st.tuples(rate, rate, rate).filter(lambda v: np.linalg.norm(v) > 1e-3)


def _inertia(a, b, c, r):
    """Physical full inertia from (a, b, c) > 0 (moments a+b, b+c, c+a) and a rotation quaternion."""
    R = dcm(np.array(r))
    J = R.T @ np.diag([a + b, b + c, c + a]) @ R
    return 0.5 * (J + J.T)


def _drift(J, q, w, t, n):
    """Relative change of kinetic energy and of H = S(L)^T J w (inertial components), torque-free."""
    energy0 = 0.5 * w @ J @ w
    h0 = dcm(q).T @ J @ w
    q1, w1 = D.rk4_step(q, w, np.zeros(3), J, t, n)
    q1, w1 = q1[0], w1[0]
    assert abs(np.linalg.norm(q1) - 1.0) < 1e-14
    de = abs(0.5 * w1 @ J @ w1 - energy0) / max(energy0, 1e-300)
    dh = np.linalg.norm(dcm(q1).T @ J @ w1 - h0) / max(np.linalg.norm(h0), 1e-300)
    return de, dh


@settings(max_examples=12, deadline=None)
@given(moment, moment, moment, rotation, rotation, nonzero_rate)
def test_torque_free_conserves_energy_and_inertial_momentum(a, b, c, r, q, w):
    J = _inertia(a, b, c, r)
    de, dh = _drift(J, np.array(q) / np.linalg.norm(q), np.array(w), 2000.0, 100_000)  # h = 0.02 s
    assert de <= 2e-7 and dh <= 2e-7, (de, dh)  # measured worst 1.2e-8 / 1.0e-8


@pytest.mark.parametrize("w", [(0.3, -0.4, 0.2), (0.01, 0.5, 0.02), (0.5, 0.5, 0.5)])
def test_torque_free_conservation_at_the_env_step(w):
    # default inertia, the env's integration step h = 0.1 s, 2000 s (10000 control steps)
    J = np.diag([40.0, 20.0, 30.0])
    de, dh = _drift(J, axis_angle_to_quat([1.0, 2.0, 3.0], 1.0), np.array(w), 2000.0, 20_000)
    assert de <= 2e-6 and dh <= 1e-6, (de, dh)  # measured <= 1.6e-7 / 1.0e-7


@settings(max_examples=12, deadline=None)
@given(moment, moment, moment, rotation, rotation, st.tuples(rate, rate, rate), st.tuples(rate, rate, rate))
def test_quaternion_stays_unit_under_control(a, b, c, r, q, w, m):
    J = _inertia(a, b, c, r)
    q = np.array(q) / np.linalg.norm(q)
    # 20 s of up to 1 N m per axis on moments >= 2 kg m^2: |w| < 18 rad/s, h |w| < 1 (RK4 stable;
    # RK4 diverges for h |w| > ~2.8, which a 100 s run with h = 0.1 s reaches)
    q1, w1 = D.rk4_step(q, np.array(w), 2.0 * np.array(m), J, 20.0, 400, WSTAR, GGC)
    assert np.all(np.isfinite(w1))
    assert abs(np.linalg.norm(q1[0]) - 1.0) < 1e-14


@settings(max_examples=8, deadline=None)
@given(moment, moment, moment, rotation, rotation, st.tuples(*[st.floats(-0.01, 0.01)] * 3))
def test_orbital_jacobi_integral(a, b, c, r, q, w_rel):
    """Torque-free body in a circular orbit with gravity gradient: the Jacobi integral
    ``1/2 w_rel.J w_rel + 3/2 n^2 s2.J s2 - 1/2 n^2 s3.J s3`` is constant (Hughes, Spacecraft
    Attitude Dynamics, ch. 9). Checks the gravity-gradient torque and the frame rotation together,
    independently of the SPEC formulas. Measured drift ~1e-13 relative over one orbit."""
    J = _inertia(a, b, c, r)
    q = np.array(q) / np.linalg.norm(q)
    n2 = WSTAR**2

    def jacobi(q, w):
        S = dcm(q)
        wr = w - WSTAR * S[:, 2]
        return 0.5 * wr @ J @ wr + 1.5 * n2 * S[:, 1] @ J @ S[:, 1] - 0.5 * n2 * S[:, 2] @ J @ S[:, 2]

    w = np.array(w_rel) + WSTAR * dcm(q)[:, 2]
    e0 = jacobi(q, w)
    q1, w1 = D.rk4_step(q, w, np.zeros(3), J, 6000.0, 12_000, WSTAR, GGC)  # one orbit, h = 0.5 s
    scale = 0.5 * np.trace(J) * (n2 + w_rel[0] ** 2 + w_rel[1] ** 2 + w_rel[2] ** 2)
    assert abs(jacobi(q1[0], w1[0]) - e0) <= 1e-9 * scale


def test_jacobi_integral_detects_a_wrong_gravity_gradient():
    # The invariant above must be able to fail: 1% too strong a gravity gradient breaks it.
    J = np.diag([40.0, 20.0, 30.0])
    q = axis_angle_to_quat([1.0, 2.0, 3.0], 0.8)
    w = WSTAR * dcm(q)[:, 2]
    n2 = WSTAR**2

    def jacobi(q, w):
        S = dcm(q)
        wr = w - WSTAR * S[:, 2]
        return 0.5 * wr @ J @ wr + 1.5 * n2 * S[:, 1] @ J @ S[:, 1] - 0.5 * n2 * S[:, 2] @ J @ S[:, 2]

    e0 = jacobi(q, w)
    good = D.rk4_step(q, w, np.zeros(3), J, 3000.0, 6000, WSTAR, GGC)
    bad = D.rk4_step(q, w, np.zeros(3), J, 3000.0, 6000, WSTAR, 1.01 * GGC)
    assert abs(jacobi(good[0][0], good[1][0]) - e0) < 1e-12 * abs(e0)
    assert abs(jacobi(bad[0][0], bad[1][0]) - e0) > 1e-6 * abs(e0)


# --- orbital frame ----------------------------------------------------------------------------


def test_inertially_fixed_body_turns_backwards_in_the_orbital_frame():
    """w = 0 (no inertial rotation), no gravity gradient: relative to the orbital frame, which turns
    at w*3 about z0, the attitude is L(t) = q_z(-w*3 t) (x) L(0). Fixes the sign of w_rel = w - S w*."""
    J = np.diag([40.0, 20.0, 30.0])
    q0 = axis_angle_to_quat([1.0, -2.0, 0.5], 1.1)
    t = 1000.0
    q1, w1 = D.rk4_step(q0, np.zeros(3), np.zeros(3), J, t, 2000, WSTAR, 0.0)
    expected = quat_mul(axis_angle_to_quat([0.0, 0.0, 1.0], -WSTAR * t), q0)
    assert error_angle(q1[0], expected) < 1e-10
    np.testing.assert_array_equal(w1[0], 0.0)


def test_gravity_gradient_equilibrium():
    """Principal axes on the orbital axes, at rest in the orbital frame: an equilibrium."""
    J = np.diag([40.0, 20.0, 30.0])
    q = np.array([1.0, 0.0, 0.0, 0.0])
    w = np.array([0.0, 0.0, WSTAR])  # w_rel = 0
    q1, w1 = D.rk4_step(q, w, np.zeros(3), J, 1000.0, 2000, WSTAR, GGC)
    assert error_angle(q1[0], q) < 1e-12
    np.testing.assert_allclose(w1[0], w, rtol=0, atol=1e-15)
    # Any 90-degree permutation of principal axes onto orbital axes is an equilibrium too
    q90 = axis_angle_to_quat([1.0, 0.0, 0.0], math.pi / 2)
    q2, w2 = D.rk4_step(q90, WSTAR * dcm(q90)[:, 2], np.zeros(3), J, 1000.0, 2000, WSTAR, GGC)
    assert error_angle(q2[0], q90) < 1e-9
    # ... but a tilted body is not: the gravity gradient turns it (so this test can fail)
    q_tilt = axis_angle_to_quat([1.0, 1.0, 1.0], 0.3)
    q3, _ = D.rk4_step(q_tilt, WSTAR * dcm(q_tilt)[:, 2], np.zeros(3), J, 1000.0, 2000, WSTAR, GGC)
    assert error_angle(q3[0], q_tilt) > 1e-2


def test_pitch_libration_frequency():
    """Small pitch (about the orbit normal z0) oscillates at n sqrt(3 (Jx - Jy)/Jz), y0 the local
    vertical (textbook gravity-gradient libration, e.g. Wie, Space Vehicle Dynamics, sec. 6.3)."""
    J = np.diag([40.0, 20.0, 30.0])
    theta0 = 1e-3
    q = axis_angle_to_quat([0.0, 0.0, 1.0], theta0)
    w = WSTAR * dcm(q)[:, 2]
    omega = abs(WSTAR) * math.sqrt(3.0 * (40.0 - 20.0) / 30.0)
    half = math.pi / omega  # ~2092 s
    q1, _ = D.rk4_step(q, w, np.zeros(3), J, half, 4000, WSTAR, GGC)
    pitch = 2.0 * math.asin(q1[0][3])
    assert pitch == pytest.approx(-theta0, rel=1e-4)
    np.testing.assert_allclose(q1[0][1:3], 0.0, atol=1e-15)
    q2, _ = D.rk4_step(q, w, np.zeros(3), J, half / 2, 2000, WSTAR, GGC)
    assert abs(2.0 * math.asin(q2[0][3])) < 1e-3 * theta0
