"""Tests of the minimum-time trajectory optimiser and its policy (SPEC section 7, issue 7).

References independent of the optimiser: the exact eigenaxis time (phase-plane schedule of
:mod:`baselines.eigenaxis`), Bilimoria & Wie's (1993) minimum time 3.243 for the normalised
symmetric body turned 180 deg about a principal axis, and scipy's DOP853 (``tests/conftest.py``)
integrating the optimiser's torques. CasADi is optional: the tests that solve are skipped
without it, the tests of its absence always run.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import sc_attitude_env  # noqa: F401  (registers the env ids)
from baselines import optimal as opt
from baselines.optimal import (
    INSTALL_HINT,
    OptimalSlewController,
    OptimalSolveError,
    SlewKind,
    is_available,
    optimal_grid_slew,
    optimal_min_time,
    optimal_reference,
)
from sc_attitude_env.core.dynamics import rk4_step
from sc_attitude_env.core.quaternion import IDENTITY, error_angle, quat_conj, quat_mul, random_quaternion

needs_casadi = pytest.mark.skipif(not is_available(), reason=INSTALL_HINT)

EYE = np.ones(3)
J_ENV = (40.0, 20.0, 30.0)  # the env's default inertia [kg m^2]
Q_Z180 = np.array([0.0, 0.0, 0.0, 1.0])  # 180 deg about the body z axis
# Bilimoria & Wie (1993): J = I, unit bounds, 180 deg about a principal axis, rest to rest.
BW_TIME = 3.243
EIGENAXIS_TIME = 2.0 * math.sqrt(math.pi)  # 3.5449: bang-bang about the axis, T = 2 sqrt(Phi J/M)


def axis_angle(axis, angle):
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    return np.concatenate([[math.cos(angle / 2.0)], math.sin(angle / 2.0) * a])


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    """Every test writes its cache under its own tmp dir, never in the user's cache."""
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path / "cache"))


# --------------------------------------------------------------------------------------------
# Optimum vs eigenaxis
# --------------------------------------------------------------------------------------------


@needs_casadi
def test_symmetric_body_principal_axis_is_strictly_faster_than_eigenaxis():
    """J = I, 180 deg about z: ratio 0.915 (8.5 % faster); N = 30 is already within 3e-4 of it."""
    r = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=30, cache=False)
    assert r.kind is SlewKind.MIN_TIME
    assert r.eigenaxis_time == pytest.approx(EIGENAXIS_TIME, rel=1e-12)
    assert r.time == pytest.approx(BW_TIME, abs=3e-3)  # measured 3.2439 (N = 30)
    assert r.time < 0.92 * r.eigenaxis_time  # measured ratio 0.9151
    assert r.ratio == pytest.approx(r.time / r.eigenaxis_time)


@needs_casadi
@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0)])
def test_symmetric_body_every_principal_axis_same_gain(axis):
    r = optimal_min_time(EYE, EYE, IDENTITY, axis_angle(axis, math.pi), n_intervals=30, cache=False)
    assert 0.91 < r.ratio < 0.92


@needs_casadi
@pytest.mark.slow
def test_reproduces_bilimoria_wie_on_a_fine_mesh():
    """N = 160: T = 3.24309 (N = 240: 3.24309), Bilimoria & Wie 3.243; eigenaxis 3.54491."""
    r = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=160, cache=False)
    assert r.time == pytest.approx(BW_TIME, abs=5e-4)
    assert r.ratio == pytest.approx(0.91486, abs=2e-4)


@needs_casadi
@pytest.mark.parametrize(
    ("inertia", "bounds"),
    [(J_ENV, EYE), ((10.0, 12.0, 15.0), (0.5, 1.0, 2.0)), (EYE, EYE)],
    ids=["env", "unequal-bounds", "symmetric"],
)
def test_never_slower_than_eigenaxis_random_slews(inertia, bounds):
    """Random rest-to-rest slews: the optimum is at least 0.5 % faster (measured 3-18 %)."""
    rng = np.random.default_rng(11)
    for _ in range(3):
        r = optimal_min_time(
            inertia, bounds, random_quaternion(rng), random_quaternion(rng), n_intervals=24, cache=False
        )
        assert r.time < 0.995 * r.eigenaxis_time, r


@needs_casadi
@pytest.mark.parametrize("axis", [(1, 1, 1), (1, 1, 0)])
def test_diagonal_axis_of_symmetric_body_eigenaxis_is_already_optimal(axis):
    """Where the eigenaxis slew saturates the axes it uses together (J = I, axis (1,1,1) or
    (1,1,0)), no faster manoeuvre is found: the optimum equals the eigenaxis time. With an even
    N the switch falls on a node and the two agree to the solver tolerance; this is the bound
    'never slower' is tested against (with an odd N the mesh costs 1.3e-4 relative)."""
    r = optimal_min_time(EYE, EYE, IDENTITY, axis_angle(axis, math.pi), n_intervals=20, cache=False)
    assert r.time <= r.eigenaxis_time * (1.0 + 1e-6)
    assert r.time == pytest.approx(r.eigenaxis_time, rel=1e-6)


# --------------------------------------------------------------------------------------------
# Verification of the trajectory
# --------------------------------------------------------------------------------------------


@needs_casadi
def test_verify_with_env_integrator_hits_target():
    """Same RK4 as the NLP: 1e-6 deg; 8x finer RK4 (the discretisation error): 1e-3 deg."""
    r = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=30, cache=False)
    same = r.verify()
    assert same.final_error_deg < 1e-6  # measured ~2e-12 deg
    assert same.final_rate_error < 1e-8
    fine = r.verify(8 * r.n_substeps)
    assert fine.final_error_deg < 1e-3  # measured 7e-6 deg
    assert fine.final_rate_error < 1e-8
    # the NLP's node states are the integrated ones
    q, w = r.q0, r.w0
    for k in range(r.n_intervals):
        qb, wb = rk4_step(q, w, r.torques[k], r.inertia, r.times[k + 1] - r.times[k], r.n_substeps)
        q, w = qb[0], wb[0]
        assert np.allclose(np.concatenate([q, w]), r.states[k + 1], atol=1e-8)
    assert np.all(np.abs(r.torques) <= r.max_torque * (1.0 + 1e-9))
    # zero-order-hold lookup
    assert np.array_equal(r.torque(r.times[:-1] + 1e-12), r.torques)
    assert np.array_equal(r.torque([-1.0, r.time, r.time + 1.0]), np.zeros((3, 3)))


@needs_casadi
def test_verify_against_independent_dop853(ref):
    """The torques integrated by scipy's DOP853 (no shared code) end within 1e-4 deg, 1e-6 rad/s."""
    rng = np.random.default_rng(5)
    q0 = random_quaternion(rng)
    r = optimal_min_time(J_ENV, EYE, q0, IDENTITY, n_intervals=24, cache=False)
    q, w = r.q0, r.w0
    for k in range(r.n_intervals):
        q, w = ref.solve(q, w, r.torques[k], r.inertia, r.times[k + 1] - r.times[k])
    assert math.degrees(float(error_angle(q, IDENTITY))) < 1e-4
    assert np.linalg.norm(w) < 1e-6


@needs_casadi
def test_initial_and_final_rates():
    w0 = np.array([0.3, -0.2, 0.1])
    wf = np.array([0.0, 0.1, 0.0])
    r = optimal_min_time(EYE, EYE, IDENTITY, axis_angle((1, 2, 3), 2.0), w0, wf, n_intervals=24, cache=False)
    assert r.eigenaxis_time is None and r.ratio is None
    chk = r.verify()
    assert chk.final_error_deg < 1e-6 and chk.final_rate_error < 1e-8
    assert np.allclose(r.states[0, 4:], w0) and np.allclose(r.states[-1, 4:], wf, atol=1e-8)


@needs_casadi
def test_stop_and_return_no_slower_than_single_axis_bang_bang():
    """J = I at the target spinning at v about x: the single-axis time-optimal stop-and-return
    (double integrator) takes v + sqrt(2) v = 0.7243 s for v = 0.3; with all three axes the
    optimum may only be faster (measured 0.7219)."""
    v = 0.3
    r = optimal_min_time(EYE, EYE, IDENTITY, IDENTITY, w0=(v, 0.0, 0.0), n_intervals=30, cache=False)
    assert r.time <= (v + math.sqrt(2.0) * v) * (1.0 + 1e-6)
    assert r.time > 0.95 * (v + math.sqrt(2.0) * v)
    chk = r.verify()
    assert chk.final_error_deg < 1e-6 and chk.final_rate_error < 1e-8


@needs_casadi
def test_rate_bound_is_respected():
    free = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=24, cache=False)
    peak = float(np.max(np.linalg.norm(free.states[:, 4:], axis=1)))
    bound = 0.8 * peak
    r = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=24, max_rate=bound, cache=False)
    assert np.max(np.linalg.norm(r.states[:, 4:], axis=1)) <= bound * (1.0 + 1e-7)
    assert r.time > free.time
    assert r.time <= r.eigenaxis_time  # the eigenaxis time is computed with the same rate bound


def test_zero_rotation_is_trivial_without_solver():
    r = optimal_min_time(J_ENV, EYE, IDENTITY, -IDENTITY, cache=False)  # -L is the same attitude
    assert r.time == 0.0 and r.n_intervals == 0 and r.eigenaxis_time == 0.0
    assert r.verify().final_error_deg == 0.0


# --------------------------------------------------------------------------------------------
# The env grid and the controller
# --------------------------------------------------------------------------------------------


@needs_casadi
def test_grid_slew_played_open_loop_in_env_reaches_target():
    """The grid plan's torques, played without feedback in the env, end within 1e-5 deg at rest."""
    env = gym.make("ScAttitude/Reorient-v0", inertia=EYE.tolist(), max_rate=3.0)  # the slew peaks at ~1.6 rad/s
    cfg = env.unwrapped.config
    rng = np.random.default_rng(3)
    q0, target = random_quaternion(rng), random_quaternion(rng)
    env.reset(seed=0, options={"attitude": q0, "target": target})
    d = quat_mul(quat_conj(target), q0)
    plan = optimal_grid_slew(
        cfg.inertia_matrix,
        cfg.max_torque_array,
        d,
        dt=cfg.control_dt,
        n_substeps=cfg.n_substeps,
        n_intervals=24,
        cache=False,
    )
    assert plan.kind is SlewKind.GRID
    assert plan.time == pytest.approx(plan.n_intervals * cfg.control_dt)
    assert plan.reference_time <= plan.time < plan.reference_time + 2 * cfg.control_dt
    for k in range(plan.n_intervals):
        _, _, term, _, info = env.step((plan.torques[k] / cfg.max_torque_array).astype(np.float32))
        assert not term or k == plan.n_intervals - 1
    assert math.degrees(info["error_angle"]) < 1e-5
    assert info["relative_rate_norm"] < 1e-6


@needs_casadi
def test_controller_in_env_beats_eigenaxis_and_succeeds():
    """Default env (J = 40, 20, 30): success, and inside the tolerance exactly at K * dt."""
    from baselines.slew import EigenaxisSlewController

    env = gym.make("ScAttitude/Reorient-v0")
    ctrl = OptimalSlewController.from_env(env, n_intervals=24)
    eig = EigenaxisSlewController.from_env(env)
    times = {}
    for name, pol in (("opt", ctrl), ("eig", eig)):
        obs, info = env.reset(seed=1)
        state, start = None, np.array([True])
        while True:
            action, state = pol.predict(obs, state, start)
            start = np.array([False])
            obs, _, term, trunc, info = env.step(action)
            if term or trunc:
                break
        assert info["is_success"], name
        times[name] = info["time"]
        if name == "opt":
            plan = state[0].plan
    assert times["opt"] < times["eig"]
    # success = inside the tolerance for hold_time; the plan enters it at (or a step or two
    # before, while braking) its end K * dt, and the trim keeps it there
    cfg = env.unwrapped.config
    assert plan.time + cfg.hold_time - 3 * cfg.control_dt - 1e-9 <= times["opt"]
    assert times["opt"] <= plan.time + cfg.hold_time - cfg.control_dt + 1e-9
    assert plan.time < plan.eigenaxis_time


@needs_casadi
def test_controller_keeps_rate_inside_env_bound():
    """J = I: the free optimum peaks at ~1.6 rad/s > max_rate = 1; the plan is re-solved with
    |w| <= 0.9 max_rate and the episode succeeds without a rate failure."""
    env = gym.make("ScAttitude/Reorient-v0", inertia=EYE.tolist())
    ctrl = OptimalSlewController.from_env(env, n_intervals=12)
    obs, info = env.reset(seed=4, options={"attitude": IDENTITY, "target": Q_Z180})
    state, peak = None, 0.0
    for _ in range(200):
        action, state = ctrl.predict(obs, state)
        obs, _, term, trunc, info = env.step(action)
        peak = max(peak, info["relative_rate_norm"])
        if term or trunc:
            break
    assert info["is_success"]
    assert peak <= 0.9 * env.unwrapped.config.max_rate * (1.0 + 1e-3)
    assert state[0].plan.meta["max_rate"] == pytest.approx(0.9)


@needs_casadi
def test_controller_protocol_batch_state_and_reset():
    env = gym.make("ScAttitude/Reorient-v0", inertia=EYE.tolist())
    ctrl = OptimalSlewController.from_env(env, n_intervals=12)
    obs_a, _ = env.reset(seed=0)
    obs_b, _ = env.reset(seed=1)
    obs = np.stack([obs_a, obs_b])
    action, state = ctrl.predict(obs)
    assert action.shape == (2, 3) and action.dtype == np.float32
    assert np.all(np.abs(action) <= 1.0)
    assert [t.step for t in state] == [1, 1]
    a2, state2 = ctrl.predict(obs, state, episode_start=np.array([False, True]))
    assert [t.step for t in state2] == [2, 1]  # env 1 restarted its clock
    assert [t.step for t in state] == [1, 1]  # the passed state is not mutated
    assert np.allclose(a2[1], action[1])  # same start, same plan, same step
    single, s1 = ctrl.predict(obs_a)
    assert single.shape == (3,) and np.allclose(single, action[0])
    assert s1[0].plan is state[0].plan  # memo of identical starts
    with pytest.raises(ValueError, match="observation"):
        ctrl.predict(np.zeros(5))


@needs_casadi
def test_controller_falls_back_to_capture_law_if_the_solver_fails(monkeypatch):
    def fail(*args, **kwargs):
        raise OptimalSolveError("status Maximum_Iterations_Exceeded")

    monkeypatch.setattr(opt, "optimal_grid_slew", fail)
    env = gym.make("ScAttitude/Reorient-v0", initial_angle=(0.2, 0.3))
    ctrl = OptimalSlewController.from_env(env)
    obs, _ = env.reset(seed=0)
    with pytest.warns(RuntimeWarning, match="capture law"):
        action, state = ctrl.predict(obs)
    assert state[0].plan.n_intervals == 0 and state[0].plan.status == "Failed"
    for _ in range(300):  # the capture law alone still brings a small slew in
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            break
        action, state = ctrl.predict(obs, state)
    assert info["is_success"]


def test_controller_rejects_orbital_env():
    pytest.importorskip("casadi")
    env = gym.make("ScAttitude/Orbital-v0")
    with pytest.raises(ValueError, match="inertial"):
        OptimalSlewController.from_env(env)


@needs_casadi
def test_optimal_reference_from_env_config():
    env = gym.make("ScAttitude/Reorient-v0")
    rng = np.random.default_rng(2)
    q0, target = random_quaternion(rng), random_quaternion(rng)
    a = optimal_reference(env, q0, target, n_intervals=24)
    # invariant to the reference attitude: rotate both by the same inertial rotation
    p = random_quaternion(rng)
    b = optimal_reference(env.unwrapped.config, quat_mul(p, q0), quat_mul(p, target), n_intervals=24)
    assert a.time == pytest.approx(b.time, rel=1e-6)
    assert a.time < a.eigenaxis_time


@needs_casadi
def test_optimal_reference_respects_env_rate_bound():
    """J = I, 180 deg: the free optimum peaks at ~1.6 rad/s, above the env's max_rate = 1."""
    env = gym.make("ScAttitude/Reorient-v0", inertia=EYE.tolist())
    free = optimal_reference(env, IDENTITY, Q_Z180, rate_bound=False, n_intervals=24)
    bounded = optimal_reference(env, IDENTITY, Q_Z180, n_intervals=24)
    assert free.meta["max_rate"] is None and bounded.meta["max_rate"] == 1.0
    assert np.max(np.linalg.norm(bounded.states[:, 4:], axis=1)) <= 1.0 + 1e-7
    assert free.time < bounded.time < bounded.eigenaxis_time  # eigenaxis under the same bound: 1 + pi


# --------------------------------------------------------------------------------------------
# Cache and solve time
# --------------------------------------------------------------------------------------------


@needs_casadi
def test_cache_round_trip(tmp_path):
    root = tmp_path / "mine"
    a = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=12, cache=root)
    assert not a.from_cache and len(list(root.glob("*.npz"))) == 1
    b = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=12, cache=root)
    assert b.from_cache and b.time == a.time and b.kind is a.kind
    for name in ("times", "torques", "states", "q0", "qf"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    c = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=14, cache=root)  # other input: other key
    assert not c.from_cache and len(list(root.glob("*.npz"))) == 2


@needs_casadi
def test_default_cache_dir_follows_env_var(tmp_path):
    assert opt.cache_dir() == tmp_path / "cache" / "optimal"
    optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=12)
    assert len(list(opt.cache_dir().glob("*.npz"))) == 1


@needs_casadi
def test_one_slew_solves_in_seconds():
    """Env inertia, random slew, N = 60 (the default): measured 0.2-0.5 s (shared 2-core box)."""
    rng = np.random.default_rng(8)
    optimal_min_time(J_ENV, EYE, IDENTITY, Q_Z180, n_intervals=60, cache=False)  # build the N=60/20 solvers
    t0 = time.perf_counter()
    r = optimal_min_time(J_ENV, EYE, random_quaternion(rng), IDENTITY, cache=False)
    wall = time.perf_counter() - t0
    print(f"one slew (N=60): {wall:.3f} s wall, {r.solve_seconds:.3f} s in IPOPT, {r.iterations} iterations")
    assert wall < 15.0


# --------------------------------------------------------------------------------------------
# Without the solver
# --------------------------------------------------------------------------------------------


def test_solver_absent_gives_clear_message(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)  # makes `import casadi` raise ImportError
    assert not is_available()
    with pytest.raises(ImportError, match=r"sc-attitude-env\[optimal\]"):
        optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, cache=False)
    with pytest.raises(ImportError, match="casadi"):
        OptimalSlewController(EYE, EYE, 1.0, 0.2)
    # nothing to solve: works without the solver
    assert optimal_min_time(EYE, EYE, IDENTITY, IDENTITY, cache=False).time == 0.0


@needs_casadi
def test_cached_solution_loads_without_solver(monkeypatch, tmp_path):
    a = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=12, cache=tmp_path)
    monkeypatch.setitem(sys.modules, "casadi", None)
    b = optimal_min_time(EYE, EYE, IDENTITY, Q_Z180, n_intervals=12, cache=tmp_path)
    assert b.from_cache and b.time == a.time


def test_project_imports_without_casadi():
    """A fresh interpreter in which casadi cannot be imported: baselines and the env still work."""
    code = textwrap.dedent(
        """
        import sys
        sys.modules["casadi"] = None
        import baselines, baselines.optimal as o, sc_attitude_env, gymnasium as gym
        assert not o.is_available()
        env = gym.make("ScAttitude/Reorient-v0")
        obs, _ = env.reset(seed=0)
        ctrl = baselines.LyapunovController.from_env(env)
        env.step(ctrl.predict(obs)[0])
        try:
            o.optimal_min_time((1, 1, 1), 1.0, (1, 0, 0, 0), (0, 0, 0, 1), cache=False)
        except ImportError as exc:
            print("MESSAGE:", exc)
        """
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "pip install 'sc-attitude-env[optimal]'" in out.stdout


# --------------------------------------------------------------------------------------------
# Input validation
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(inertia=(1.0, -1.0, 1.0)), "inertia"),
        (dict(max_torque=(1.0, 0.0, 1.0)), "max_torque"),
        (dict(q0=(0.0, 0.0, 0.0, 0.0)), "q0"),
        (dict(qf=(1.0, 0.0, 0.0)), "qf"),
        (dict(w0=(1.0, 2.0)), "w0"),
        (dict(n_intervals=1), "n_intervals"),
        (dict(n_substeps=0), "n_substeps"),
        (dict(max_rate=-1.0), "max_rate"),
        (dict(smoothing=-1.0), "smoothing"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    args = dict(inertia=EYE, max_torque=EYE, q0=IDENTITY, qf=Q_Z180)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        optimal_min_time(
            args.pop("inertia"), args.pop("max_torque"), args.pop("q0"), args.pop("qf"), cache=False, **args
        )


def test_solve_error_is_runtime_error():
    assert issubclass(OptimalSolveError, RuntimeError)
