"""Reaction wheels and disturbance torques (core models) against independent references.

The reference right-hand side below is written from ``docs/SPEC.md`` section 8.1/8.3 in NumPy with
its own matrices (``ref_dcm`` from conftest, ``np.cross``, ``np.linalg.solve``, the disturbance
with ``sin(k n t + phi)`` evaluated directly) and shares no code with the compiled models.

Measured on this code (tolerances assert a margin of about 10x or state the issue's bound):

* one control step (0.2 s, 2 RK4 steps) against DOP853 at rtol = atol = 1e-12 with pyramid or
  orthogonal wheels, friction, all disturbance terms, full random inertia: <= 2e-10 (bound 1e-8);
* total inertial angular momentum over 1000 s of random commands with the speed limit binding:
  relative drift 7e-11 at h = 0.025 s (bound 1e-9), with and without friction. It is RK4's
  truncation error, fourth order in h: 1.2e-9 at h = 0.05 s, 1.9e-8 at the env's default h = 0.1 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sc_attitude_env.core import disturbance as D
from sc_attitude_env.core import spacecraft as SC
from sc_attitude_env.core import wheels as W
from tests.conftest import random_inertia, random_unit_quaternion, ref_dcm, same_quaternion

IW, OMAX = 0.02, 200.0  # wheel axial inertia [kg m^2], speed limit [rad/s]: capacity 4 N m s


def ref_disturbance(t, q, b_body, b_ref, c1, phi1, c2, phi2, n):
    """SPEC 8.3 directly: ``b_body + S(L) b_ref + c_1 sin(n t + phi_1) + c_2 sin(2 n t + phi_2)``."""
    return b_body + ref_dcm(q) @ b_ref + c1 * np.sin(n * t + phi1) + c2 * np.sin(2 * n * t + phi2)


def ref_rhs(t, y, J, A, Iw, motor, cv, cc, omc, dist):
    """SPEC 8.1: ``J dw/dt = M_d - A u - w x (J w + A h)``, ``dh/dt = u = motor - f(Omega)``."""
    nw = A.shape[1]
    q, w, h = y[:4], y[4:7], y[7 : 7 + nw]
    omega = h / Iw - A.T @ w
    u = motor - (cv * omega + cc * np.tanh(omega / omc))
    m = -A @ u - np.cross(w, J @ w + A @ h)
    if dist is not None:
        m = m + ref_disturbance(t, q / np.linalg.norm(q), *dist)
    qv = q[1:]
    dq = 0.5 * np.concatenate([[-qv @ w], q[0] * w + np.cross(qv, w)])
    return np.concatenate([dq, np.linalg.solve(J, m), u])


def random_dist(rng, scale=0.05, n=1.1e-3):
    b_body, b_ref, c1, c2 = rng.uniform(-scale, scale, (4, 3))
    phi1, phi2 = rng.uniform(0, 2 * np.pi, (2, 3))
    return (b_body, b_ref, c1, phi1, c2, phi2, n)


@pytest.mark.parametrize("layout", ["orthogonal", "pyramid"])
@pytest.mark.parametrize("friction", [False, True])
def test_one_step_matches_dop853(layout, friction):
    rng = np.random.default_rng(13 + (layout == "pyramid") + 2 * friction)
    A = W.orthogonal_axes() if layout == "orthogonal" else W.pyramid_axes()
    nw = A.shape[1]
    cv, cc, omc = (2e-4, 5e-3, 2.0) if friction else (0.0, 0.0, 1.0)
    wp = SC.wheel_params(IW, 1e9, cv, cc, omc)  # limit out of reach: smooth dynamics
    worst = 0.0
    for _ in range(6):
        J = random_inertia(rng)
        q = random_unit_quaternion(rng)
        w = rng.uniform(-0.3, 0.3, 3)
        # wheel speeds 20..150 rad/s either way: no wheel crosses the Coulomb layer |Omega| < Omega_c
        # within the step (see test_friction_zero_crossing_converges for that case)
        h = IW * (rng.choice([-1, 1], nw) * rng.uniform(20, 150, nw) + A.T @ w)
        motor = rng.uniform(-1, 1, nw)
        t0 = rng.uniform(0, 5000)
        dist = random_dist(rng)
        b_body, b_ref, c1, phi1, c2, phi2, n = dist
        cf = D.coefficients(b_body, b_ref, c1, phi1, c2, phi2)
        q1, w1, h1 = SC.propagate(q, w, J, 0.2, 2, h=h, t=t0, motor=motor, A=A, wp=wp, cf=cf, n=n)
        sol = solve_ivp(
            ref_rhs,
            (t0, t0 + 0.2),
            np.concatenate([q, w, h]),
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
            args=(J, A, IW, motor, cv, cc, omc, dist),
        )
        y = sol.y[:, -1]
        err = max(same_quaternion(q1, y[:4] / np.linalg.norm(y[:4])), np.abs(w1 - y[4:7]).max())
        err = max(err, np.abs(h1 - y[7:]).max() / 3.0)  # h relative to its scale (3 N m s)
        worst = max(worst, err)
    assert worst < 1e-8, worst


def test_friction_zero_crossing_converges():
    """A wheel driven through zero speed inside the step crosses the Coulomb layer (``tanh``, width
    ``Omega_c``) that a 0.1 s step does not resolve: the error is then 1.1e-5 N m s in ``h`` (a 1 %
    error on the friction impulse ``c_c dt``), and falls 50x, 40x, 16x per halving of ``h`` (measured)."""
    A, J = W.orthogonal_axes(), np.diag([33.2, 33.5, 34.0])
    cv, cc, omc = 2e-4, 5e-3, 2.0
    wp = SC.wheel_params(IW, 1e9, cv, cc, omc)
    q, w = np.array([1.0, 0, 0, 0]), np.array([0.1, -0.2, 0.05])
    h = IW * (np.array([50.0, 3.0, -40.0]) + w)
    motor = np.array([0.3, -1.0, 0.2])
    sol = solve_ivp(
        ref_rhs,
        (0, 0.2),
        np.concatenate([q, w, h]),
        method="DOP853",
        rtol=1e-13,
        atol=1e-13,
        args=(J, A, IW, motor, cv, cc, omc, None),
    )
    errs = []
    for nsub in (2, 4, 8, 16):
        _, w1, h1 = SC.propagate(q, w, J, 0.2, nsub, h=h, motor=motor, A=A, wp=wp)
        errs.append(max(np.abs(w1 - sol.y[4:7, -1]).max(), np.abs(h1 - sol.y[7:, -1]).max()))
    assert errs[0] < 1e-4
    assert min(errs[0] / errs[1], errs[1] / errs[2], errs[2] / errs[3]) > 10, errs


def test_derivatives_match_reference():
    rng = np.random.default_rng(5)
    A = W.pyramid_axes(0.7)
    wp = SC.wheel_params(IW, 1e9, 1e-4, 2e-3, 3.0)
    for _ in range(10):
        J = random_inertia(rng)
        q, w = random_unit_quaternion(rng), rng.uniform(-1, 1, 3)
        h, motor = rng.uniform(-2, 2, 4), rng.uniform(-1, 1, 4)
        dist = random_dist(rng)
        t = rng.uniform(0, 1e4)
        dq, dw, dh = SC.derivatives(q, w, J, h=h, t=t, motor=motor, A=A, wp=wp, cf=D.coefficients(*dist[:6]), n=dist[6])
        expected = ref_rhs(t, np.concatenate([q, w, h]), J, A, IW, motor, 1e-4, 2e-3, 3.0, dist)
        np.testing.assert_allclose(np.concatenate([dq, dw, dh]), expected, rtol=0, atol=1e-13)


def _run_random_commands(friction: bool, seconds: float, rng, A=None, J=None, step=0.025):
    """Random body-torque commands every 0.2 s through the whole actuation (allocation, motor
    limit, speed limit, clamp); returns the momenta ``S(L)^T H`` and wheel speeds at every step."""
    A = W.orthogonal_axes() if A is None else A
    J = np.diag([40.0, 20.0, 30.0]) if J is None else J
    nw = A.shape[1]
    Ap = W.allocation_matrix(A)
    cv, cc, omc = (5e-4, 1e-2, 1.0) if friction else (0.0, 0.0, 1.0)
    wp = SC.wheel_params(IW, OMAX, cv, cc, omc)
    q, w, h = random_unit_quaternion(rng), rng.uniform(-0.05, 0.05, 3), rng.uniform(-2, 2, nw)
    u, om = np.zeros(nw), np.zeros(nw)
    momenta, speeds = [], []
    dt = 0.2
    nsteps = int(round(seconds / dt))
    bias = np.array([0.3, -0.2, 0.25])  # drives the wheels into their limits, one way then back
    for i in range(nsteps):
        m = np.clip(rng.uniform(-1, 1, 3) + (bias if i < nsteps // 2 else -bias), -1, 1)
        m *= 1.0 if rng.random() < 0.8 else 0.0
        W.command_wheels(Ap, m[0], m[1], m[2], 1.0, 1.0, A, h, w[0], w[1], w[2], IW, OMAX, dt, om, u)
        q, w, h = SC.propagate(q, w, J, dt, int(round(dt / step)), h=h, motor=u, A=A, wp=wp)
        momenta.append(W.total_momentum(q, w, h, J, A))
        W.wheel_speeds(A, h, w[0], w[1], w[2], IW, om)
        speeds.append(om.copy())
    return np.array(momenta), np.array(speeds)


@pytest.mark.parametrize("friction", [False, True])
def test_total_momentum_conserved_and_speed_limit_holds(friction):
    """No external torque: S(L)^T (J w + A h) constant to 1e-9 relative over 1000 s of random
    commands, while the speed limit binds; wheel speeds never above it."""
    rng = np.random.default_rng(21 + friction)
    H, speeds = _run_random_commands(friction, 1000.0, rng)
    H0 = H[0]
    drift = np.abs(H - H0).max() / np.linalg.norm(H0)
    assert drift < 1e-9, drift
    assert np.abs(speeds).max() <= OMAX * (1 + 1e-12)
    # the limit really binds (with friction the wheels settle a little below it)
    assert (np.abs(speeds) >= OMAX * (1 - 1e-2)).mean() > 0.1


def test_momentum_conserved_pyramid_full_inertia():
    rng = np.random.default_rng(4)
    H, speeds = _run_random_commands(True, 300.0, rng, A=W.pyramid_axes(), J=random_inertia(rng))
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 1e-9
    assert np.abs(speeds).max() <= OMAX * (1 + 1e-12)


def test_total_momentum_matches_reference():
    rng = np.random.default_rng(8)
    A, J = W.pyramid_axes(), random_inertia(rng)
    q, w, h = random_unit_quaternion(rng), rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 4)
    np.testing.assert_allclose(W.total_momentum(q, w, h, J, A), ref_dcm(q).T @ (J @ w + A @ h), atol=1e-14)


def test_allocation_reproduces_the_command():
    rng = np.random.default_rng(0)
    for A in (W.orthogonal_axes(), W.pyramid_axes(), W.pyramid_axes(1.0), W.validate_axes(rng.normal(size=(5, 3)))):
        Ap = W.allocation_matrix(A)
        u = np.zeros(A.shape[1])
        for m in rng.uniform(-1, 1, (5, 3)):
            W.allocate(Ap, m[0], m[1], m[2], u)
            np.testing.assert_allclose(-A @ u, m, atol=1e-14)  # reaction on the body = command
            # minimum norm: no component in the null space of A
            np.testing.assert_allclose(u, -np.linalg.lstsq(A, m, rcond=None)[0], atol=1e-14)
    np.testing.assert_array_equal(W.allocation_matrix(np.eye(3)), np.eye(3))  # A+ = A^T


def test_pyramid_geometry():
    A = W.pyramid_axes()
    np.testing.assert_allclose(A @ A.T, 4 / 3 * np.eye(3), atol=1e-15)  # isotropic
    np.testing.assert_allclose(np.degrees(np.arccos(A[2])), 54.7356, atol=1e-4)  # from the z axis
    beta = math.radians(60.0)
    al = math.radians(135.0)  # the second wheel
    expected = [math.cos(beta) * math.cos(al), math.cos(beta) * math.sin(al), math.sin(beta)]
    np.testing.assert_allclose(W.pyramid_axes(beta)[:, 1], expected)


def test_motor_limit_is_per_wheel():
    u = np.array([2.0, -0.5, -3.0, 0.9])
    W.limit_motor(u, 1.0)
    np.testing.assert_array_equal(u, [1.0, -0.5, -1.0, 0.9])


def test_speed_limit_cuts_only_the_offending_direction():
    om_max, Iw, dt = 100.0, 0.01, 0.2
    g = Iw / dt
    omega = np.array([100.0, 100.0, -100.0, 99.0, -99.5, 0.0])
    u = np.array([0.5, -0.5, 0.5, 0.5, -0.5, 1.0])
    W.limit_speed(u, omega, om_max, Iw, dt)
    # at +limit: driving outward cut to zero; braking kept. At -limit: towards zero kept.
    # near the limit: reduced to what just reaches it; far from it: untouched.
    np.testing.assert_allclose(u, [0.0, -0.5, 0.5, 1.0 * g, -0.5 * g, 1.0], rtol=1e-15)
    # beyond the limit (e.g. after friction changed sign, or by coupling): never pushed further
    u = np.array([0.3, -0.3])
    W.limit_speed(u, np.array([101.0, 101.0]), om_max, Iw, dt)
    np.testing.assert_array_equal(u, [0.0, -0.3])


def test_saturated_wheel_leaves_the_other_axes_alone():
    """Wheel x at its limit, commands on all axes: the body gets exactly the y and z torques and
    nothing about x (3 orthogonal wheels, body at rest, inertial, no friction)."""
    A = W.orthogonal_axes()
    Ap = W.allocation_matrix(A)
    h = np.array([IW * OMAX, 1.0, -1.0])  # wheel x at +limit (body at rest)
    u, om = np.zeros(3), np.zeros(3)
    # body torque -1 about x needs the x wheel to speed up (u_x = +1): cut
    W.command_wheels(Ap, -1.0, 0.4, -0.6, 1.0, 1.0, A, h, 0.0, 0.0, 0.0, IW, OMAX, 0.2, om, u)
    np.testing.assert_allclose(u, [0.0, -0.4, 0.6], rtol=1e-15)
    # and the opposite command (slowing the x wheel) passes in full
    W.command_wheels(Ap, 1.0, 0.4, -0.6, 1.0, 1.0, A, h, 0.0, 0.0, 0.0, IW, OMAX, 0.2, om, u)
    np.testing.assert_allclose(u, [-1.0, -0.4, 0.6], rtol=1e-15)


def test_clamp_conserves_momentum_and_reaches_the_limit():
    rng = np.random.default_rng(3)
    A, J = W.pyramid_axes(), random_inertia(rng)
    Jinv = np.linalg.inv(J)
    w = rng.uniform(-0.2, 0.2, 3)
    om = np.array([OMAX * 1.01, -OMAX * 1.02, 10.0, OMAX * 0.5])
    h = IW * (om + A.T @ w)
    H0 = J @ w + A @ h
    count = W.clamp_speeds(A, h, w, Jinv, IW, OMAX)
    assert count >= 2
    om1 = h / IW - A.T @ w
    np.testing.assert_allclose(om1[:2], [OMAX, -OMAX], rtol=1e-12)
    assert np.all(np.abs(om1) <= OMAX * (1 + 1e-12))
    np.testing.assert_allclose(J @ w + A @ h, H0, rtol=0, atol=1e-13)
    assert W.clamp_speeds(A, h, w, Jinv, IW, OMAX * 1.5) == 0  # nothing to do inside the limit


def test_friction_formula_and_sign():
    for om in (-50.0, -0.3, 0.0, 0.3, 50.0):
        f = W.friction(om, 1e-4, 2e-3, 0.5)
        assert f == pytest.approx(1e-4 * om + 2e-3 * math.tanh(om / 0.5), rel=1e-15, abs=1e-300)
        assert f * om >= 0.0  # opposes the motion (the net torque is motor - f)


def test_friction_spins_a_free_wheel_down_and_keeps_momentum():
    A, J = W.orthogonal_axes(), np.diag([40.0, 20.0, 30.0])
    wp = SC.wheel_params(IW, OMAX, 1e-3, 1e-2, 1.0)
    q, w, h = np.array([1.0, 0, 0, 0]), np.zeros(3), np.array([2.0, 0.0, 0.0])
    H0 = W.total_momentum(q, w, h, J, A)
    q, w, h = SC.propagate(q, w, J, 100.0, 1000, h=h, A=A, wp=wp)
    om = h / IW - A.T @ w
    assert 0 < om[0] < 0.5 * 2.0 / IW  # spun down, not reversed
    assert w[0] > 0.0  # the momentum went to the body
    np.testing.assert_allclose(W.total_momentum(q, w, h, J, A), H0, atol=1e-12)


@pytest.mark.parametrize(
    ("axes", "match"),
    [
        ([[1, 0, 0], [0, 1, 0], [1, 1, 0]], "span 3-D"),
        ([[1, 0, 0], [0, 1, 0], [np.nan, 0, 1]], "finite"),
        ([[1, 0, 0], [0, 1, 0], [0, 0, 0]], "non-zero"),
        ([[1, 0, 0], [0, 1, 0]], r"\(N, 3\)"),
        ([[1, 0], [0, 1], [1, 1]], r"\(N, 3\)"),
        ("abc", r"\(N, 3\)"),
    ],
)
def test_axes_rejected_naming_the_field(axes, match):
    with pytest.raises(ValueError, match="wheel_axes") as exc:
        W.validate_axes(axes)
    assert exc.match(match)


def test_axes_normalised():
    A = W.validate_axes([[2, 0, 0], [0, 3, 0], [0, 0, 0.5], [1, 1, 1]])
    np.testing.assert_allclose(np.linalg.norm(A, axis=0), 1.0)
    assert A.shape == (3, 4)


# --- disturbance torques ------------------------------------------------------------------------


def test_disturbance_matches_formula():
    rng = np.random.default_rng(9)
    for _ in range(5):
        dist = random_dist(rng, scale=0.1, n=rng.uniform(5e-4, 2e-3))
        cf = D.coefficients(*dist[:6])
        q = np.array([random_unit_quaternion(rng) for _ in range(50)])
        t = rng.uniform(0, 6e4, 50)
        got = D.evaluate(cf, q, t, dist[6])
        expected = np.array([ref_disturbance(ti, qi, *dist) for ti, qi in zip(t, q)])
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-14)


def test_disturbance_terms_separately():
    q = np.array([math.cos(0.3), 0.0, 0.0, math.sin(0.3)])  # 0.6 rad about z
    n = 1e-3
    # body bias: the same whatever the attitude and time
    np.testing.assert_allclose(D.evaluate(D.coefficients(b_body=[1, 2, 3]), q, 123.0, n)[0], [1, 2, 3])
    # reference bias: rotates into body axes, S(L) b_ref
    got = D.evaluate(D.coefficients(b_ref=[1, 0, 0]), q, 0.0, n)[0]
    np.testing.assert_allclose(got, [math.cos(0.6), -math.sin(0.6), 0.0], atol=1e-15)
    # periodic at n and 2n: periods 2 pi / n and pi / n
    cf1 = D.coefficients(c1=[1, 1, 1], phi1=[0, 0.5, 1.0])
    cf2 = D.coefficients(c2=[1, 1, 1], phi2=[0, 0.5, 1.0])
    T = 2 * math.pi / n
    for t in (0.0, 100.0, 1000.0):
        np.testing.assert_allclose(D.evaluate(cf1, q, t + T, n), D.evaluate(cf1, q, t, n), atol=1e-12)
        np.testing.assert_allclose(D.evaluate(cf2, q, t + T / 2, n), D.evaluate(cf2, q, t, n), atol=1e-12)
        np.testing.assert_allclose(D.evaluate(cf1, q, t, n)[0], np.sin(n * t + np.array([0, 0.5, 1.0])), atol=1e-15)
    zero = D.evaluate(np.zeros(D.N_COEFFS), q, 77.0, n)
    np.testing.assert_array_equal(zero, 0.0)
