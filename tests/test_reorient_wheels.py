"""The envs with reaction wheels, drawn disturbances and per-episode uncertainty (SPEC 8.1, 8.3,
8.5): ``ScAttitude/ReorientWheels-v0`` and the feature keywords, checked through the env itself
against the independent references of ``tests/test_wheels.py``.

Few distinct configs on purpose: each combination of features is its own compiled kernel.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import sc_attitude_env  # noqa: F401  (registers the ids)
from baselines.eigenaxis import EigenaxisSchedule
from sc_attitude_env.envs.attitude import REORIENT_WHEELS_CONFIG
from tests.conftest import ref_dcm, same_quaternion
from tests.test_wheels import ref_disturbance, ref_rhs

WHEELS = "ScAttitude/ReorientWheels-v0"
REORIENT = "ScAttitude/Reorient-v0"

# every feature on (3 wheels with friction, all disturbance terms, all uncertainty)
ALL_ON = dict(
    wheel_friction_viscous=2e-5,
    wheel_friction_coulomb=1e-3,
    wheel_friction_speed=1.0,
    wheel_initial_momentum_spread=1.0,
    disturbance_body=(0.01, 0.03),
    disturbance_reference=(0.0, 0.02),
    disturbance_periodic_1=(0.005, 0.01),
    disturbance_periodic_2=0.005,
    inertia_uncertainty=0.2,
    inertia_product_uncertainty=0.05,
    torque_authority_min=0.7,
    wheel_capacity_min=0.6,
    misalignment_max=0.02,
)
# the torquers (no wheels) with disturbances and uncertainty
TORQUERS_ON = {k: v for k, v in ALL_ON.items() if not k.startswith("wheel_")}


def _episode(info):
    return {k: np.array(v, copy=True) for k, v in info["episode_params"].items()}


# --- the id and its documented numbers ----------------------------------------------------------


def test_capacity_binds_on_the_largest_slews():
    """The docstring's numbers: per-wheel peak momentum of 180 deg eigenaxis slews at the full bound."""
    cfg = REORIENT_WHEELS_CONFIG
    J, cap = cfg.inertia_matrix, cfg.wheel_capacity
    assert cap == pytest.approx(8.0)

    def need(e):
        s = EigenaxisSchedule(J, e, math.pi, cfg.max_torque_array)
        return np.abs(J @ s.axis).max() * s.peak_rate, s.time

    hx, tx = need([1, 0, 0])
    hy, ty = need([0, 1, 0])
    hz, tz = need([0, 0, 1])
    assert (round(hx, 2), round(hz, 2), round(hy, 2)) == (11.21, 9.71, 7.93)
    assert (round(tx, 2), round(tz, 2), round(ty, 2)) == (22.42, 19.42, 15.85)
    assert hx > cap and hz > cap and hy < cap
    rng = np.random.default_rng(0)
    frac = np.mean([need(e)[0] > cap for e in rng.normal(size=(300, 3))])
    assert 0.35 < frac < 0.65, frac  # "about half"
    assert need([1, 0, 0])[0] / math.sqrt(2) < cap  # 90 deg about x fits


def test_new_id_layout():
    env = gym.make(WHEELS)
    assert env.observation_space.shape == (10,)
    assert env.action_space.shape == (3,)
    lay = env.unwrapped.obs_layout
    assert lay.wheel_momentum == slice(7, 10)
    cfg = env.unwrapped.config
    assert cfg.n_wheels == 3 and not cfg.has_disturbance and not cfg.has_uncertainty
    env.close()


@pytest.mark.parametrize("kwargs", [{}, ALL_ON], ids=["default", "all-on"])
def test_env_checkers_pass_with_warnings_as_errors(kwargs):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(WHEELS, **kwargs).unwrapped, skip_render_check=True)
        sb3_check_env(gym.make(WHEELS, **kwargs), warn=True)


def test_pickle_roundtrip_keeps_the_episode():
    import pickle

    env = gym.make(WHEELS, **ALL_ON)
    env.reset(seed=3)
    clone = pickle.loads(pickle.dumps(env))
    a = np.array([0.3, -0.2, 0.9], np.float32)
    o1, *_, i1 = env.step(a)
    o2, *_, i2 = clone.step(a)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(i1["wheel_momentum"], i2["wheel_momentum"])


# --- reproducibility and the vector env ---------------------------------------------------------


def test_drawn_parameters_reproducible_from_the_seed():
    env = gym.make(WHEELS, **ALL_ON)
    _, a = env.reset(seed=11)
    _, b = env.reset(seed=11)
    _, c = env.reset(seed=12)
    ea, eb, ec = _episode(a), _episode(b), _episode(c)
    assert ea.keys() == eb.keys()
    for k in ea:
        np.testing.assert_array_equal(ea[k], eb[k])
    assert not np.array_equal(ea["inertia"], ec["inertia"])
    # the initial state does not depend on the drawn parameters (drawn after it)
    _, base = gym.make(REORIENT).reset(seed=11)
    np.testing.assert_array_equal(a["attitude"], base["attitude"])
    np.testing.assert_array_equal(a["target"], base["target"])


def test_features_off_reduce_to_the_plain_env():
    """Zero ranges draw nothing and change nothing: torquers with every range at zero step bit
    for bit like Reorient-v0 (the same compiled path)."""
    off = {k: (0.0, 0.0) if k.startswith("disturbance") else 0.0 for k in TORQUERS_ON}
    off.update(torque_authority_min=1.0, wheel_capacity_min=1.0)
    e1, e2 = gym.make(REORIENT, **off), gym.make(REORIENT)
    o1, _ = e1.reset(seed=5)
    o2, _ = e2.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        r1, r2 = e1.step(a), e2.step(a)
        np.testing.assert_array_equal(r1[0], r2[0])
        assert r1[1] == r2[1]


@pytest.mark.parametrize(
    "kwargs", [ALL_ON, pytest.param(TORQUERS_ON, marks=pytest.mark.slow)], ids=["wheels", "torquers"]
)
def test_vector_env_equals_single_envs_bit_for_bit(kwargs):
    """Sub-env i of gym.make_vec equals gym.make(id).reset(seed=seed+i), every feature on, across
    autoresets (short episodes), serial and parallel paths."""
    env_id = WHEELS if kwargs is ALL_ON else REORIENT
    n, steps, T = 5, 40, 12
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (steps, n, 3)).astype(np.float32)
    for parallel in (False, True):
        vec = gym.make_vec(
            env_id,
            num_envs=n,
            max_episode_steps=T,
            autoreset_mode="SameStep",
            info_mode="full",
            parallel=parallel,
            **kwargs,
        )
        obs_v, info_v = vec.reset(seed=100)
        singles = [gym.make(env_id, max_episode_steps=T, **kwargs) for _ in range(n)]
        first = [s.reset(seed=100 + i) for i, s in enumerate(singles)]
        for i in range(n):
            np.testing.assert_array_equal(obs_v[i], first[i][0])
            for k, v in first[i][1]["episode_params"].items():
                np.testing.assert_array_equal(info_v["episode_params"][k][i], v)
        for t in range(steps):
            obs_v, rew_v, term_v, trunc_v, info_v = vec.step(actions[t])
            for i, s in enumerate(singles):
                o, r, te, tr, info = s.step(actions[t, i])
                if te or tr:
                    np.testing.assert_array_equal(info_v["final_obs"][i], o)
                    for key in ("wheel_momentum", "angular_momentum", "disturbance_torque"):
                        if key in info:
                            np.testing.assert_array_equal(info_v["final_info"][key][i], info[key])
                    o, info = s.reset()
                else:
                    for key in ("wheel_momentum", "wheel_speed", "angular_momentum", "disturbance_torque"):
                        if key in info:
                            np.testing.assert_array_equal(info_v[key][i], info[key])
                np.testing.assert_array_equal(obs_v[i], o)
                assert rew_v[i] == r and term_v[i] == te and trunc_v[i] == tr
        vec.close()


# --- physics through the env --------------------------------------------------------------------


def _held_motor_torque(cfg, action, ep, w, h):
    """SPEC 8.1 command path, independently: u = -A+ M_c, clip, authority, speed limit."""
    A_nom = cfg.wheel_axes_matrix
    m = np.clip(action, -1, 1) * cfg.max_torque_array
    u = np.clip(-np.linalg.pinv(A_nom) @ m, -cfg.wheel_max_torque, cfg.wheel_max_torque) * ep["torque_authority"]
    A = ep["wheel_axes"].T
    omax = ep["wheel_capacity"] / cfg.wheel_inertia
    om = h / cfg.wheel_inertia - A.T @ w
    g = cfg.wheel_inertia / cfg.control_dt
    u = np.where(u > 0, np.minimum(u, np.maximum(0.0, (omax - om) * g)), u)
    u = np.where(u < 0, np.maximum(u, np.minimum(0.0, (-omax - om) * g)), u)
    return u, A


def test_env_step_matches_dop853_with_every_feature():
    """One env step (0.2 s, 2 RK4 steps) with wheels, friction, all disturbances and the drawn
    parameters, against the NumPy right-hand side integrated by DOP853 at 1e-12: <= 1e-8."""
    kw = dict(ALL_ON, wheel_initial_momentum=3.0, wheel_initial_momentum_spread=1.0)  # |Omega| >= 100 rad/s
    env = gym.make(WHEELS, **kw)
    cfg = env.unwrapped.config
    rng = np.random.default_rng(7)
    worst = 0.0
    for seed in range(4):
        _, info = env.reset(seed=seed, options={"rate": rng.uniform(-0.1, 0.1, 3)})
        ep = _episode(info)
        for _ in range(3):  # a few steps in, from a non-zero time
            q, w, h, t = info["attitude"], info["rate"], info["wheel_momentum"], info["time"]
            action = rng.uniform(-1, 1, 3).astype(np.float32)
            motor, A = _held_motor_torque(cfg, action, ep, w, h)
            n = cfg.orbit_rate
            dist = (
                ep["disturbance_body"],
                ep["disturbance_reference"],
                ep["disturbance_periodic_1"],
                ep["disturbance_phase_1"],
                ep["disturbance_periodic_2"],
                ep["disturbance_phase_2"],
                n,
            )
            fr = (cfg.wheel_friction_viscous, cfg.wheel_friction_coulomb, cfg.wheel_friction_speed)
            sol = solve_ivp(
                ref_rhs,
                (t, t + cfg.control_dt),
                np.concatenate([q, w, h]),
                method="DOP853",
                rtol=1e-12,
                atol=1e-12,
                args=(ep["inertia"], A, cfg.wheel_inertia, motor, *fr, dist),
            )
            _, _, term, trunc, info = env.step(action)
            y = sol.y[:, -1]
            err = max(
                same_quaternion(info["attitude"], y[:4] / np.linalg.norm(y[:4])),
                np.abs(info["rate"] - y[4:7]).max(),
                np.abs(info["wheel_momentum"] - y[7:]).max() / 8.0,
            )
            worst = max(worst, err)
            np.testing.assert_allclose(info["torque"], -A @ motor, atol=1e-15)  # the reaction on the body
            assert not (term or trunc)
    assert worst < 1e-8, worst


@pytest.mark.parametrize(
    "friction",
    [False, pytest.param(True, marks=pytest.mark.slow)],  # slow: one more compiled kernel
    ids=["no-friction", "friction"],
)
def test_angular_momentum_conserved_and_speeds_bounded_over_1000_s(friction):
    """ReorientWheels-v0, no external torque: the env's info["angular_momentum"] stays constant to
    1e-9 relative over 1000 s of random commands (h = 0.0125 s) while the speed limit binds;
    wheel speeds never exceed it. (RK4's error is fourth order in h; with friction the wheels
    cross the Coulomb layer, which a coarse step does not resolve.)"""
    kw = dict(wheel_friction_viscous=2e-5, wheel_friction_coulomb=1e-3) if friction else {}
    env = gym.make(WHEELS, max_episode_steps=None, n_substeps=16, max_rate=2.0, wheel_initial_momentum_spread=4.0, **kw)
    cfg = env.unwrapped.config
    _, info = env.reset(seed=2, options={"rate": [0.05, -0.03, 0.02]})
    H0 = info["angular_momentum"].copy()
    rng = np.random.default_rng(3)
    bias = np.array([0.6, -0.5, 0.4])
    drift, top, at_limit = 0.0, 0.0, 0
    for k in range(5000):
        a = np.clip(rng.uniform(-1, 1, 3) + (bias if k < 2500 else -bias), -1, 1).astype(np.float32)
        _, _, term, trunc, info = env.step(a)
        assert not term, "the body must not exceed max_rate in this run"
        drift = max(drift, np.abs(info["angular_momentum"] - H0).max())
        sp = np.abs(info["wheel_speed"]).max()
        top = max(top, sp)
        at_limit += sp >= 0.99 * cfg.wheel_max_speed
    assert drift / np.linalg.norm(H0) < 1e-9, drift / np.linalg.norm(H0)
    assert top <= cfg.wheel_max_speed * (1 + 1e-12)
    assert at_limit > 500  # the limit binds for a good part of the run


def test_disturbance_info_matches_formula():
    env = gym.make(REORIENT, **TORQUERS_ON)
    cfg = env.unwrapped.config
    _, info = env.reset(seed=4)
    ep = _episode(info)
    dist = (
        ep["disturbance_body"],
        ep["disturbance_reference"],
        ep["disturbance_periodic_1"],
        ep["disturbance_phase_1"],
        ep["disturbance_periodic_2"],
        ep["disturbance_phase_2"],
        cfg.orbit_rate,
    )
    rng = np.random.default_rng(5)
    for _ in range(200):
        expected = ref_disturbance(info["time"], info["attitude"], *dist)
        np.testing.assert_allclose(info["disturbance_torque"], expected, rtol=0, atol=1e-14)
        _, _, term, trunc, info = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        if term or trunc:
            break
    assert info["time"] > 10.0


def test_torquer_authority_and_misalignment_applied():
    env = gym.make(REORIENT, **TORQUERS_ON)
    _, info = env.reset(seed=8)
    ep = _episode(info)
    lo, dmax = TORQUERS_ON["torque_authority_min"], TORQUERS_ON["misalignment_max"]
    assert np.all((ep["torque_authority"] >= lo) & (ep["torque_authority"] <= 1.0))
    angle = np.arccos(np.clip((np.trace(ep["misalignment"]) - 1) / 2, -1, 1))
    assert 0.0 < angle <= dmax + 1e-12
    a = np.array([0.5, -1.0, 0.25], np.float32)
    _, _, _, _, info = env.step(a)
    expected = ep["misalignment"] @ (a.astype(np.float64) * ep["torque_authority"] * 1.0)
    np.testing.assert_allclose(info["torque"], expected, rtol=1e-15, atol=1e-16)


def test_controllers_read_the_nominal_config():
    env = gym.make(WHEELS, **ALL_ON)
    _, info = env.reset(seed=9)
    cfg = env.unwrapped.config
    assert not np.allclose(info["episode_params"]["inertia"], cfg.inertia_matrix)  # drawn
    np.testing.assert_array_equal(cfg.inertia_matrix, np.diag([40.0, 20.0, 30.0]))  # nominal, unchanged


def test_reference_frame_momentum_matches_reference_formula():
    env = gym.make(WHEELS, **ALL_ON)
    _, info = env.reset(seed=10, options={"rate": [0.02, 0.01, -0.03]})
    ep = _episode(info)
    for _ in range(5):
        _, _, _, _, info = env.step(np.array([0.2, 0.4, -0.6], np.float32))
    A = ep["wheel_axes"].T
    H = ref_dcm(info["attitude"]).T @ (ep["inertia"] @ info["rate"] + A @ info["wheel_momentum"])
    np.testing.assert_allclose(info["angular_momentum"], H, rtol=0, atol=1e-13)
    speed = info["wheel_momentum"] / env.unwrapped.config.wheel_inertia - A.T @ info["rate"]
    np.testing.assert_allclose(info["wheel_speed"], speed, rtol=1e-13)
