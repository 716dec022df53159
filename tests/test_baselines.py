"""Tests of the scripted baselines: laws (12), (14), (18)/(22)/(26) of Volosov & Shevchenko (2017), the eigenaxis slew
of Petrov, Bodner & Alekseev (1970).

* the laws against direct NumPy implementations of SPEC section 4 written with the full ``L``
  and ``L_S`` (``B(L)``, ``S(L)`` from the reference model in ``conftest.py``);
* the SB3 protocol (shapes, dtype, bounds, state, errors), SB3's ``evaluate_policy``;
* "the controller actually solves the task", with numbers: success rates on the default envs,
  the eigenaxis slew through the env with torque bounds (pointing, bounds, time, fuel).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import sc_attitude_env  # noqa: F401
from baselines import (
    EigenaxisSlewController,
    LyapunovController,
    OrbitalController,
    SlewMode,
    UnwindingController,
    eigenaxis_min_time,
)
from baselines.eigenaxis import eigenaxis_closed_form, eigenaxis_from_quaternions
from baselines.eigenaxis import eigenaxis_min_time as eigenaxis_min_time_module
from baselines.orbital import commanded_rate, commanded_rate_rate
from baselines.policy import Saturation, env_config
from sc_attitude_env.core.quaternion import axis_angle_to_quat, error_angle, quat_conj, quat_mul
from sc_attitude_env.envs.attitude import observe
from sc_attitude_env.envs.config import AttitudeConfig, Frame, ObsMode, make_config

REORIENT = "ScAttitude/Reorient-v0"
ORBITAL = "ScAttitude/Orbital-v0"
J_TRI = np.diag([40.0, 20.0, 30.0])


def _full_inertia() -> np.ndarray:
    """Principal moments (40, 20, 30) in rotated axes: no body axis is principal."""
    r = Rotation.from_euler("zyx", [0.4, -0.7, 1.1]).as_matrix()
    return r @ J_TRI @ r.T


def _random_states(rng, n, rate=0.3):
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    t = rng.standard_normal((n, 4))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    w = rng.uniform(-rate, rate, (n, 3))
    return q, w, t


def _obs(q, w, t, cfg):
    return np.array([observe(cfg, qi, wi, ti, np.float64) for qi, wi, ti in zip(q, w, t)])


def _raw(policy, obs):
    """The law's torque [N m] before saturation (memoryless policies)."""
    m, _ = policy.torque(np.asarray(obs, dtype=np.float64), None, np.ones(len(obs), dtype=bool))
    return m


# --------------------------------------------------------------------------------------------
# The laws against SPEC section 4 written with the full quaternions
# --------------------------------------------------------------------------------------------


def test_identity_bt_ls_is_minus_vec_d(ref):
    """B^T(L) L_S = -vec(d), L_S^T L = d0 with d = conj(L_S) (x) L (SPEC section 4)."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        q, ls = ref.random_unit_quaternion(rng), ref.random_unit_quaternion(rng)
        d = quat_mul(quat_conj(ls), q)
        np.testing.assert_allclose(ref.bmat(q).T @ ls, -d[1:], atol=1e-14)
        np.testing.assert_allclose(ref.bmat(q).T @ ls, -ref.bmat(ls).T @ q, atol=1e-14)
        assert ls @ q == pytest.approx(d[0], abs=1e-14)


@pytest.mark.parametrize("obs_mode", [ObsMode.INVARIANT, ObsMode.SIGNED])
def test_law12_matches_spec(ref, obs_mode):
    """M_c = alpha B^T(L) L_S sign(L_S^T L) + rho w x Jw - K w, on either observation mode."""
    cfg = make_config(None, inertia=J_TRI, max_torque=1e6, obs_mode=obs_mode)
    K = np.array([[12.0, 1.0, 0.5], [1.0, 9.0, -0.3], [0.5, -0.3, 7.0]])
    pol = LyapunovController.from_env(cfg, alpha=3.5, K=K, rho=0.7)
    q, w, t = _random_states(np.random.default_rng(1), 50)
    got = _raw(pol, _obs(q, w, t, cfg))
    for i in range(len(q)):
        sign = 1.0 if t[i] @ q[i] >= 0.0 else -1.0
        want = 3.5 * ref.bmat(q[i]).T @ t[i] * sign + 0.7 * np.cross(w[i], J_TRI @ w[i]) - K @ w[i]
        np.testing.assert_allclose(got[i], want, rtol=1e-10, atol=1e-12)
    # even in L: the invariant law does not see the quaternion's sign
    np.testing.assert_allclose(_raw(pol, _obs(-q, w, t, cfg)), got, atol=1e-12)


def test_law14_matches_spec_and_is_odd(ref):
    """Law (14) generalised: M_c = alpha B^T(L) L_S + rho w x Jw - K w (no sign choice)."""
    cfg = make_config(None, inertia=J_TRI, max_torque=1e6, obs_mode="signed")
    pol = UnwindingController.from_env(cfg, alpha=5.0, K=30.0, rho=1.0)
    q, w, t = _random_states(np.random.default_rng(2), 50)
    got = _raw(pol, _obs(q, w, t, cfg))
    for i in range(len(q)):
        want = 5.0 * ref.bmat(q[i]).T @ t[i] + np.cross(w[i], J_TRI @ w[i]) - 30.0 * w[i]
        np.testing.assert_allclose(got[i], want, rtol=1e-10, atol=1e-12)
    flipped = _raw(pol, _obs(-q, w, t, cfg))
    np.testing.assert_allclose(
        flipped - (np.cross(w, w @ J_TRI) - 30.0 * w), -(got - (np.cross(w, w @ J_TRI) - 30.0 * w)), atol=1e-12
    )
    # target identity: exactly Volosov & Shevchenko 2017, eq. (14), M_c = -alpha l + ...
    ident = np.tile([1.0, 0.0, 0.0, 0.0], (len(q), 1))
    got = _raw(pol, _obs(q, w, ident, cfg))
    np.testing.assert_allclose(got, -5.0 * q[:, 1:] + np.cross(w, w @ J_TRI) - 30.0 * w, atol=1e-12)


def _spec_orbital(ref, q, w, ls, J, wstar3, ggc, tau, gain=1.0):
    """Volosov & Shevchenko 2017, eqs. (18), (22), (26) with the full L, L_S (SPEC section 4)."""
    S = ref.dcm(q)
    wstar = np.array([0.0, 0.0, wstar3])
    w_rel = w - S @ wstar
    w_c = S @ wstar + gain * ref.bmat(q).T @ ls * (ls @ q)
    Bw = ref.bmat(q) @ w_rel
    f = -np.cross(w, S @ wstar) - 0.5 * gain * ref.bmat(ls).T @ (Bw * (ls @ q) + q * (ls @ Bw))
    s2 = S[:, 1]
    m_g = ggc * np.cross(s2, J @ s2)
    return -m_g + np.cross(w, J @ w) + J @ f - J @ (w - w_c) / tau, w_c, f


@pytest.mark.parametrize("gain", [1.0, 0.4])
def test_orbital_law_matches_spec(ref, gain):
    J = _full_inertia()
    cfg = make_config(None, frame="orbital", inertia=J, max_torque=1e6)
    pol = OrbitalController.from_env(cfg, tau=7.0, gain=gain)
    q, w, t = _random_states(np.random.default_rng(3), 40, rate=0.05)
    obs = _obs(q, w, t, cfg)
    got = _raw(pol, obs)
    for i in range(len(q)):
        want, w_c, f = _spec_orbital(ref, q[i], w[i], t[i], J, cfg.wstar3, cfg.gg_coefficient, 7.0, gain)
        np.testing.assert_allclose(got[i], want, rtol=1e-9, atol=1e-12)
        d = quat_mul(quat_conj(t[i]), q[i])[None]
        s3 = obs[i : i + 1, 10:13]
        w_rel = obs[i : i + 1, 4:7] * cfg.max_rate
        np.testing.assert_allclose(commanded_rate(d, s3, cfg.wstar3, gain)[0], w_c, atol=1e-12)
        np.testing.assert_allclose(commanded_rate_rate(d, w_rel, s3, cfg.wstar3, gain)[0], f, atol=1e-12)
        np.testing.assert_allclose(commanded_rate_rate(-d, w_rel, s3, cfg.wstar3, gain)[0], f, atol=1e-12)


def test_orbital_rate_command_derivative_is_the_time_derivative(ref):
    """dw_C/dt of eq. (26) equals the derivative of w_C(L(t)) along the motion (central difference)."""
    J = J_TRI
    cfg = make_config(None, frame="orbital", inertia=J, max_torque=1e6)
    rng = np.random.default_rng(4)
    ls = ref.random_unit_quaternion(rng)
    for _ in range(5):
        q, w = ref.random_unit_quaternion(rng), rng.uniform(-0.1, 0.1, 3)
        _, _, f = _spec_orbital(ref, q, w, ls, J, cfg.wstar3, 0.0, 1.0)
        h = 1e-5
        y0 = np.concatenate([q, w])

        def w_c(tt, y0=y0):
            y = y0 + tt * ref.rhs(y0, np.zeros(3), J, cfg.wstar3, 0.0)
            qq, ww = y[:4], y[4:]
            return _spec_orbital(ref, qq, ww, ls, J, cfg.wstar3, 0.0, 1.0)[1]

        # only the kinematics of L enter w_C: dL/dt from the reference rhs
        np.testing.assert_allclose((w_c(h) - w_c(-h)) / (2 * h), f, atol=1e-7)


def test_orbital_law_closed_loop_rate_error_decays_with_tau():
    """sigma = w - w_C obeys tau dsigma/dt + sigma = 0 (Volosov & Shevchenko 2017, after eq. 24), no torque bound."""
    cfg = make_config(
        None, frame="orbital", inertia=(40.0, 20.0, 40.0), max_torque=1e6, control_dt=0.05, n_substeps=4, hold_time=1e9
    )
    tau = 5.0
    pol = OrbitalController.from_env(cfg, tau=tau, gain=1.0)
    env = gym.make(ORBITAL, config=cfg, max_episode_steps=200)
    obs, _ = env.reset(
        seed=0, options={"attitude": np.radians([90.0, -90.0, 120.0]), "target": [1, 0, 0, 0], "rate": [0.0, 0.0, 0.0]}
    )

    def sigma(o):
        d = o[None, 0:4].astype(float)
        return o[4:7] * cfg.max_rate + d[0, 0] * d[0, 1:]

    s0 = np.linalg.norm(sigma(obs))
    for _ in range(200):
        a, _ = pol.predict(obs)
        obs, *_ = env.step(a)
    # 10 s = 2 tau: |sigma| / |sigma0| = exp(-2) (ZOH at 0.05 s: within 2 %)
    assert np.linalg.norm(sigma(obs)) / s0 == pytest.approx(math.exp(-2.0), rel=0.02)


# --------------------------------------------------------------------------------------------
# Hysteresis (SPEC section 7)
# --------------------------------------------------------------------------------------------


def test_hysteresis_zero_is_law12():
    cfg = make_config(None)
    q, w, t = _random_states(np.random.default_rng(5), 30)
    obs = _obs(q, w, t, cfg)
    plain = LyapunovController.from_env(cfg)
    a0, s0 = plain.predict(obs)
    assert s0 is None
    hyst = LyapunovController.from_env(cfg, hysteresis=0.0)
    np.testing.assert_array_equal(hyst.predict(obs)[0], a0)


@pytest.mark.parametrize("obs_mode", [ObsMode.INVARIANT, ObsMode.SIGNED])
def test_hysteresis_removes_chattering_under_noise(obs_mode):
    """At L_S^T L ~ 0 a noisy d0 flips sign(d0) and so law (12)'s torque; the hysteresis keeps it."""
    rng = np.random.default_rng(6)
    cfg = make_config(None, obs_mode=obs_mode)
    axis = np.array([0.6, 0.0, 0.8])
    sign_plain, sign_hyst = [], []
    plain = LyapunovController.from_env(cfg, alpha=8.0, K=1e-6)
    hyst = LyapunovController.from_env(cfg, alpha=8.0, K=1e-6, hysteresis=0.1)
    state = None
    for k in range(200):
        d0 = 0.01 * rng.standard_normal()  # measured L_S^T L around 0 (180 deg away)
        d = np.concatenate([[d0], math.sqrt(1 - d0 * d0) * axis])
        if obs_mode is ObsMode.INVARIANT and d0 < 0.0:
            d = -d
        obs = np.concatenate([d, np.zeros(3)]).astype(np.float32)
        sign_plain.append(np.sign(plain.predict(obs)[0] @ axis))
        a, state = hyst.predict(obs, state, np.array([k == 0]))
        sign_hyst.append(np.sign(a @ axis))
    assert np.sum(np.diff(sign_plain) != 0) > 50
    assert np.sum(np.diff(sign_hyst) != 0) == 0


def test_hysteresis_state_resets_on_episode_start():
    cfg = make_config(None)
    pol = LyapunovController.from_env(cfg, hysteresis=0.2)
    obs = np.array([[0.9, 0.1, -0.3, 0.3, 0.0, 0.0, 0.0], [0.05, 0.7, 0.7, 0.1, 0.0, 0.0, 0.0]])
    _, state = pol.predict(obs)
    assert state.shape == (2, 5)
    state[1, 0] = -1.0  # pretend env 1 is on the other branch
    a_keep, s_keep = pol.predict(obs, state, np.array([False, False]))
    a_reset, s_reset = pol.predict(obs, state, np.array([False, True]))
    assert s_keep[1, 0] == -1.0 and s_reset[1, 0] == 1.0
    np.testing.assert_allclose(a_keep[0], a_reset[0])
    with pytest.raises(ValueError, match="state"):
        pol.predict(obs, np.zeros((3, 5)), np.array([False, False]))


# --------------------------------------------------------------------------------------------
# Protocol
# --------------------------------------------------------------------------------------------

CASES = [
    ("lyapunov", LyapunovController, REORIENT, {}),
    ("lyapunov_hysteresis", LyapunovController, REORIENT, {"hysteresis": 0.1}),
    ("unwinding", UnwindingController, REORIENT, {}),
    ("orbital", OrbitalController, ORBITAL, {}),
    ("orbital_inertial", OrbitalController, REORIENT, {}),
    ("eigenaxis", EigenaxisSlewController, REORIENT, {}),
    ("eigenaxis_fixed", EigenaxisSlewController, REORIENT, {"duration": 40.0}),
]


def _make(cls, env_id, **kw):
    env = gym.make(env_id, **dict(cls.required_env_kwargs), **kw)
    return env


@pytest.mark.parametrize("name,cls,env_id,kw", CASES, ids=[c[0] for c in CASES])
def test_predict_protocol(name, cls, env_id, kw):
    env = _make(cls, env_id)
    pol = cls.from_env(env, **kw)
    obs, _ = env.reset(seed=0)
    a, state = pol.predict(obs)
    assert a.shape == (3,) and a.dtype == np.float32 and np.all(np.abs(a) <= 1.0)
    a2, state2 = pol.predict(obs, state, np.array([False]), deterministic=True)
    assert a2.shape == (3,)
    batch = np.stack([obs, obs, obs])
    ab, sb = pol.predict(batch)
    assert ab.shape == (3, 3) and ab.dtype == np.float32
    np.testing.assert_allclose(ab[0], a, atol=1e-7)
    ab2, _ = pol.predict(batch, sb, np.array([False, True, False]))
    assert ab2.shape == (3, 3)
    with pytest.raises(ValueError, match="observation"):
        pol.predict(np.full_like(obs, np.nan))
    with pytest.raises(ValueError, match="observation"):
        pol.predict(np.zeros(len(obs) + 1))
    with pytest.raises(ValueError, match="observation"):
        pol.predict(np.zeros((2, 2, len(obs))))


@pytest.mark.parametrize("name,cls,env_id,kw", CASES, ids=[c[0] for c in CASES])
def test_finite_saturated_actions_from_any_observation(name, cls, env_id, kw):
    """Any finite observation in the box (even a zero or non-unit quaternion) gives actions in [-1, 1]."""
    env = _make(cls, env_id)
    pol = cls.from_env(env, **kw)
    rng = np.random.default_rng(7)
    n = env.observation_space.shape[0]
    obs = rng.uniform(-1.0, 1.0, (64, n)).astype(np.float32)
    obs[0] = 0.0
    obs[1] = 1.0
    obs[2] = -1.0
    obs[3, :4] = [1.0, 0.0, 0.0, 0.0]
    a, state = pol.predict(obs)
    assert a.shape == (64, 3) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0)
    for _ in range(3):  # stateful policies keep stepping
        a, state = pol.predict(obs, state, np.zeros(64, dtype=bool))
        assert np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0)


@pytest.mark.parametrize("name,cls,env_id,kw", CASES, ids=[c[0] for c in CASES])
def test_accepted_by_sb3_evaluate_policy(name, cls, env_id, kw):
    venv = DummyVecEnv([lambda: Monitor(_make(cls, env_id, max_episode_steps=60))] * 2)
    pol = cls.from_env(venv, **kw)  # from an SB3 VecEnv too
    venv.seed(0)
    rewards, lengths = evaluate_policy(pol, venv, n_eval_episodes=2, return_episode_rewards=True)
    assert len(rewards) == 2 and np.all(np.isfinite(rewards))


def test_from_env_errors():
    with pytest.raises(ValueError, match="obs_mode='signed'"):
        UnwindingController.from_env(gym.make(REORIENT))
    with pytest.raises(ValueError, match="frame"):
        LyapunovController.from_env(gym.make(ORBITAL))
    with pytest.raises(ValueError, match="frame"):
        EigenaxisSlewController.from_env(gym.make(ORBITAL))
    with pytest.raises(ValueError, match="env"):
        LyapunovController.from_env(object())
    with pytest.raises(ValueError, match="alpha"):
        LyapunovController(J_TRI, 1.0, 1.0, alpha=-1.0)
    with pytest.raises(ValueError, match="K"):
        LyapunovController(J_TRI, 1.0, 1.0, K=[[1, 2, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="rho"):
        LyapunovController(J_TRI, 1.0, 1.0, rho=2.0)
    with pytest.raises(ValueError, match="hysteresis"):
        LyapunovController(J_TRI, 1.0, 1.0, hysteresis=1.0)
    with pytest.raises(ValueError, match="tau"):
        OrbitalController(J_TRI, 1.0, 1.0, tau=0.0)
    with pytest.raises(ValueError, match="max_torque"):
        OrbitalController(J_TRI, [1.0, 0.0, 1.0], 1.0)
    with pytest.raises(ValueError, match="torque_margin"):
        EigenaxisSlewController(J_TRI, 1.0, 1.0, 0.2, torque_margin=1.5)
    with pytest.raises(ValueError, match="saturation"):
        LyapunovController(J_TRI, 1.0, 1.0, saturation="bogus")


def test_env_config_and_required_kwargs():
    env = gym.make(REORIENT, obs_mode="signed")
    assert isinstance(env_config(env), AttitudeConfig)
    assert env_config(env.unwrapped.config) is env.unwrapped.config
    assert UnwindingController.required_env_kwargs == {"obs_mode": "signed"}
    assert UnwindingController.from_env(env).frame is Frame.INERTIAL
    assert eigenaxis_min_time is eigenaxis_min_time_module


def test_saturation_modes():
    pol_clip = LyapunovController(J_TRI, [1.0, 2.0, 4.0], 1.0)
    pol_scale = LyapunovController(J_TRI, [1.0, 2.0, 4.0], 1.0, saturation=Saturation.SCALE)
    m = np.array([[3.0, -1.0, 2.0]])
    np.testing.assert_allclose(pol_clip.normalise(m), [[1.0, -0.5, 0.5]])
    np.testing.assert_allclose(pol_scale.normalise(m), [[1.0, -1.0 / 6.0, 1.0 / 6.0]], rtol=1e-6)


# --------------------------------------------------------------------------------------------
# The controllers solve the tasks (numbers)
# --------------------------------------------------------------------------------------------


def _success_rate(policy, env_id, n_episodes=50, seed=0, **env_kw):
    venv = DummyVecEnv([lambda: Monitor(gym.make(env_id, **env_kw))])
    venv.seed(seed)
    succ = []

    def cb(locals_, _globals):
        if locals_["dones"][0]:
            succ.append(bool(locals_["infos"][0]["is_success"]))

    evaluate_policy(policy, venv, n_eval_episodes=n_episodes, callback=cb)
    return float(np.mean(succ))


def test_lyapunov_default_gains_solve_reorient():
    """Default gains on Reorient-v0: measured 50/50 (seeds from venv.seed(0))."""
    pol = LyapunovController.from_env(gym.make(REORIENT))
    assert _success_rate(pol, REORIENT) >= 0.95


def test_lyapunov_hysteresis_solves_reorient_with_initial_rate():
    pol = LyapunovController.from_env(gym.make(REORIENT), hysteresis=0.1)
    assert _success_rate(pol, REORIENT, n_episodes=30, initial_rate=0.05) >= 0.95


def test_orbital_default_gains_solve_orbital():
    """Default tau = 2 s, k = 0.6 on Orbital-v0: measured 50/50."""
    pol = OrbitalController.from_env(gym.make(ORBITAL))
    assert _success_rate(pol, ORBITAL) >= 0.95


def test_eigenaxis_slew_solves_reorient():
    """Rest-to-rest Reorient-v0 episodes: measured 50/50."""
    pol = EigenaxisSlewController.from_env(gym.make(REORIENT))
    assert _success_rate(pol, REORIENT) >= 0.95


def test_unwinding_turns_the_long_way_on_reorient():
    """Law (14) reaches the attitude too, but from d0 < 0 turns > 180 deg (here: the env's E1 start)."""
    env = gym.make(REORIENT, obs_mode="signed", inertia=(40.0, 20.0, 40.0))
    pol = UnwindingController.from_env(env)
    q0 = np.array([-math.sqrt(3.0) / 2.0, 0.0, 0.0, 0.5])
    obs, info = env.reset(seed=0, options={"attitude": q0, "target": [1, 0, 0, 0]})
    turned = 0.0
    for _ in range(500):
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        turned += np.linalg.norm(info["rate"]) * 0.2
        if term or trunc:
            break
    assert info["is_success"]
    assert math.degrees(turned) > 290.0


# --------------------------------------------------------------------------------------------
# Eigenaxis slew through the env with torque bounds
# --------------------------------------------------------------------------------------------

POINTING_TOL_DEG = 0.1
"""Pointing tolerance at the planned end of the slew [deg]."""
TIME_MARGIN = 1.03
"""Arrival within ``TIME_MARGIN * T_min + control_dt`` (planning at 95 % torque costs 1/sqrt(0.95) = 1.026)."""


def _slew(cfg, q0, target, **kw):
    """Run one slew; returns dict with times, pointing, torques, demand, fuel."""
    pol = EigenaxisSlewController.from_env(cfg, **kw)
    env = gym.make(REORIENT, config=cfg, max_episode_steps=600)
    obs, info = env.reset(seed=0, options={"attitude": q0, "target": target, "rate": [0.0, 0.0, 0.0]})
    state, start = None, True
    out = {"torque": [], "demand": [], "t_arrive": None, "fuel_arrive": None}
    while True:
        starts = np.array([start])
        demand, _ = pol.torque(np.asarray(obs, dtype=np.float64)[None], state, starts)
        action, state = pol.predict(obs, state, starts)
        start = False
        obs, _, term, trunc, info = env.step(action)
        out["torque"].append(info["torque"])
        out["demand"].append(demand[0])
        plan = state[0]
        if abs(info["time"] - round(plan.duration / cfg.control_dt) * cfg.control_dt) < 1e-9:
            out["error_at_end_deg"] = math.degrees(info["error_angle"])
        if (
            out["t_arrive"] is None
            and info["error_angle"] <= cfg.success_angle
            and info["relative_rate_norm"] <= cfg.success_rate
        ):
            out["t_arrive"], out["fuel_arrive"] = info["time"], info["fuel"]
        if term or trunc:
            break
    out.update(plan=plan, success=info["is_success"], torque=np.array(out["torque"]), demand=np.array(out["demand"]))
    return out


SLEW_CASES = [
    ("principal_J_one_axis_binds", (40.0, 20.0, 30.0), (1.0, 1.0, 1.0), (1.0, 0.4, 0.6), 150.0),
    ("principal_J_several_bind", (40.0, 20.0, 30.0), (1.0, 1.0, 1.0), (0.3, 0.5, 0.81), 150.0),
    ("full_J", "full", (1.0, 1.0, 1.0), (0.2, -0.5, 0.8), 170.0),
    ("per_axis_bounds", (40.0, 20.0, 30.0), (1.0, 0.4, 0.7), (0.5, 0.5, -0.7), 120.0),
    ("seed_J_symmetric", (40.0, 20.0, 40.0), (1.0, 1.0, 1.0), (0.0, 0.0, 1.0), 90.0),
]


@pytest.mark.parametrize("name,J,mt,axis,deg", SLEW_CASES, ids=[c[0] for c in SLEW_CASES])
def test_eigenaxis_slew_through_env(name, J, mt, axis, deg):
    J = _full_inertia() if J == "full" else np.diag(J)
    cfg = make_config(None, inertia=J, max_torque=mt)
    axis = np.asarray(axis) / np.linalg.norm(axis)
    q0 = axis_angle_to_quat(np.array([0.3, -0.2, 0.9]), 0.7)
    target = quat_mul(q0, axis_angle_to_quat(axis, math.radians(deg)))
    ax, ang = eigenaxis_from_quaternions(q0, target)
    np.testing.assert_allclose(ax, axis, atol=1e-12)
    t_min = eigenaxis_min_time(J, ax, ang, cfg.max_torque_array, max_rate=cfg.max_rate).time
    r = _slew(cfg, q0, target)
    plan = r["plan"]
    np.testing.assert_allclose(plan.axis, axis, atol=1e-6)
    assert plan.angle == pytest.approx(ang, abs=1e-6)
    assert plan.mode is SlewMode.MIN_TIME
    # the plan: minimum time with 95 % torque, <= 1/sqrt(0.95) longer than with the full bounds
    assert t_min < plan.duration <= TIME_MARGIN * t_min
    # reaches the target within the pointing tolerance at the planned end, then holds it (success)
    assert r["error_at_end_deg"] <= POINTING_TOL_DEG
    assert r["success"]
    # takes the computed minimum time within the margin
    assert 0.97 * t_min <= r["t_arrive"] <= TIME_MARGIN * t_min + cfg.control_dt
    # never exceeds a bound: applied torques, and even the demand before clipping
    assert np.all(np.abs(r["torque"]) <= cfg.max_torque_array * (1 + 1e-12))
    assert np.all(np.abs(r["demand"]) <= cfg.max_torque_array)
    if name == "seed_J_symmetric":  # symmetric about the axis: T = 2 sqrt(Phi J / M)
        assert t_min == pytest.approx(2.0 * math.sqrt(ang * 40.0 / 1.0), rel=1e-12)
    cf = eigenaxis_closed_form(J, ax, ang, cfg.max_torque_array)
    if plan.closed_form_time is not None:
        assert cf is not None and plan.closed_form_time == pytest.approx(plan.duration, rel=1e-9)
    if name == "principal_J_one_axis_binds":
        assert cf is not None and cf.time == pytest.approx(t_min, rel=1e-9)


def test_eigenaxis_fixed_time_saves_fuel_and_arrives_on_time():
    cfg = make_config(None)
    axis = np.array([1.0, 0.4, 0.6]) / np.linalg.norm([1.0, 0.4, 0.6])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    target = axis_angle_to_quat(axis, math.radians(150.0))
    fast = _slew(cfg, q0, target)
    duration = 1.5 * fast["plan"].duration
    slow = _slew(cfg, q0, target, duration=duration)
    assert slow["plan"].mode is SlewMode.FIXED_TIME
    assert slow["plan"].duration == pytest.approx(duration, rel=1e-9)
    assert slow["success"] and slow["error_at_end_deg"] <= POINTING_TOL_DEG
    # arrives on time: within one control step of the requested duration
    assert duration - 2 * cfg.control_dt <= slow["t_arrive"] <= duration + cfg.control_dt
    # less fuel to get there (measured: about half)
    assert slow["fuel_arrive"] < 0.7 * fast["fuel_arrive"]
    assert np.all(np.abs(slow["demand"]) <= cfg.max_torque_array)


def test_eigenaxis_duration_shorter_than_min_time_falls_back():
    cfg = make_config(None)
    pol = EigenaxisSlewController.from_env(cfg, duration=1.0)
    obs = np.array([0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0])
    plan = pol.plan(obs)
    assert plan.mode is SlewMode.MIN_TIME and plan.duration > 1.0


def test_eigenaxis_per_env_plans_and_clock():
    cfg = make_config(None)
    pol = EigenaxisSlewController.from_env(cfg)
    obs = np.array([[0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0], [0.9, 0.0, 0.0, math.sqrt(0.19), 0.0, 0.0, 0.0]])
    _, state = pol.predict(obs)
    assert [p.t for p in state] == [pytest.approx(0.2)] * 2
    _, state = pol.predict(obs, state, np.array([False, False]))
    _, state2 = pol.predict(obs, state, np.array([False, True]))
    assert state2[0].t == pytest.approx(0.6) and state2[1].t == pytest.approx(0.2)
    assert state[0].t == pytest.approx(0.4)  # the state passed in is not mutated
    assert state2[0].angle == pytest.approx(2 * math.acos(0.5)) and state2[1].angle == pytest.approx(2 * math.acos(0.9))


def test_eigenaxis_trim_corrects_model_error():
    """With a 5 % inertia error the open-loop schedule misses by degrees; the trim captures the target."""
    cfg = make_config(None)
    axis = np.array([0.2, -0.5, 0.8]) / np.linalg.norm([0.2, -0.5, 0.8])
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    target = axis_angle_to_quat(axis, math.radians(150.0))
    env = gym.make(REORIENT, config=cfg)
    results = {}
    for name, bw in (("trim", 0.5), ("open", 1e-9)):
        pol = EigenaxisSlewController(
            1.05 * cfg.inertia_matrix, cfg.max_torque, cfg.max_rate, cfg.control_dt, trim_bandwidth=bw
        )
        obs, info = env.reset(seed=0, options={"attitude": q0, "target": target, "rate": [0, 0, 0]})
        state = None
        for _ in range(150):  # 30 s
            a, state = pol.predict(obs, state, np.array([state is None]))
            obs, _, term, trunc, info = env.step(a)
            if term or trunc:
                break
        results[name] = (info["is_success"], math.degrees(error_angle(info["attitude"], target)))
    assert results["trim"][0]
    assert not results["open"][0] and results["open"][1] > 1.0
