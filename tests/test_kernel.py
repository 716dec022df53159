"""The compiled pieces behind the envs: NumPy's random stream reimplemented (bitwise), the shared
initial-state sampler, the vectorised error angle, the type-specialised physics, and the on-disk
cache of the compiled code surviving many specialisations across processes."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from sc_attitude_env.core.dynamics import propagate
from sc_attitude_env.core.quaternion import axis_angle_to_quat, error_angle, quat_mul
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs import rng as R
from sc_attitude_env.envs.config import make_config
from sc_attitude_env.envs.reset import initial_state, options_vector

SEEDS = (0, 1, 7, 2**40 + 3)


# --- NumPy's stream in compiled code --------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_pcg64_raw_normal_uniform_are_numpys_bit_for_bit(seed):
    g = np.random.default_rng(seed)
    p = R.pcg_state(g)[None].copy()
    _, raw = R._draw(p, 0, 0, 2000, 0.0, 1.0)
    np.testing.assert_array_equal(raw, np.random.PCG64(seed).random_raw(2000))
    g = np.random.default_rng(seed)
    p = R.pcg_state(g)[None].copy()
    normals, _ = R._draw(p, 0, 1, 100_000, 0.0, 1.0)  # enough draws to take the ziggurat's rare paths
    np.testing.assert_array_equal(normals, g.standard_normal(100_000))
    np.testing.assert_array_equal(p[0], R.pcg_state(g))  # same generator state afterwards
    uniforms, _ = R._draw(p, 0, 2, 1000, -0.3, 0.7)
    np.testing.assert_array_equal(uniforms, g.uniform(-0.3, 0.7, 1000))  # vector form: same numbers
    np.testing.assert_array_equal(p[0], R.pcg_state(g))


def test_pcg_state_round_trip_and_other_rows_untouched():
    a, b = np.random.default_rng(5), np.random.default_rng(6)
    rows = R.pcg_rows([a, b])
    R._draw(rows, 1, 1, 10, 0.0, 1.0)  # row 1 only
    np.testing.assert_array_equal(rows[0], R.pcg_state(a))
    b.standard_normal(10)
    np.testing.assert_array_equal(rows[1], R.pcg_state(b))
    c = np.random.default_rng(99)
    R.set_pcg_state(c, rows[1])
    assert c.random() == b.random()


def test_non_pcg64_generator_is_a_clear_error():
    with pytest.raises(ValueError, match="np_random must be a numpy Generator on the PCG64"):
        R.pcg_state(np.random.Generator(np.random.Philox(1)))


# --- the initial-state sampler ------------------------------------------------------------------


def _reference_initial_state(cfg, rng, options=None):
    """The sampler written with NumPy's own generator calls (the documented draw order)."""
    options = options or {}

    def attitude():
        q = rng.standard_normal(4)
        return q * (1.0 if q[0] >= 0.0 else -1.0) / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)

    if "target" in options:
        t = np.asarray(options["target"], float)
    elif cfg.target is not None:
        t = np.array(cfg.target)
    else:
        t = attitude()
    if "attitude" in options:
        q = np.asarray(options["attitude"], float)
    elif cfg.initial_attitude is not None:
        q = np.array(cfg.initial_attitude)
    elif cfg.initial_angle is not None:
        v = rng.standard_normal(3)
        q = quat_mul(t, axis_angle_to_quat(v, rng.uniform(*cfg.initial_angle)))
    else:
        q = attitude()
    q0, q1, q2, q3 = q
    frame = cfg.wstar3 * np.array([2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0**2 - q1**2 - q2**2 + q3**2])
    if "rate" in options:
        w = np.asarray(options["rate"], float)
    elif "relative_rate" in options:
        w = np.asarray(options["relative_rate"], float) + frame
    elif cfg.initial_rate > 0:
        w = rng.uniform(-cfg.initial_rate, cfg.initial_rate, 3) + frame
    else:
        w = frame
    return q, w, t


CONFIGS = {
    "default": {},
    "orbital": {"frame": "orbital", "initial_rate": 0.01},
    "around target": {"initial_angle": (0.2, 0.9), "initial_rate": 0.05},
    "fixed": {"target": (0.5, 0.5, 0.5, 0.5), "initial_attitude": (1.0, 0.0, 0.0, 0.0)},
}


@pytest.mark.parametrize("name", CONFIGS)
def test_sampler_follows_the_documented_draws(name):
    cfg = make_config(None, **CONFIGS[name])
    for seed in SEEDS:
        rng, ref = np.random.default_rng(seed), np.random.default_rng(seed)
        for _ in range(3):  # consecutive resets continue the stream
            row = initial_state(cfg, rng)
            q, w, t = _reference_initial_state(cfg, ref)
            np.testing.assert_allclose(row[K.Q], q, rtol=0, atol=4e-16)
            np.testing.assert_allclose(row[K.W], w, rtol=0, atol=4e-16)
            np.testing.assert_allclose(row[K.TGT], t, rtol=0, atol=4e-16)
            assert not row[[K.TIME, K.FUEL, K.HOLD, K.STEPS]].any() and not row[K.TORQUE].any()
            np.testing.assert_array_equal(R.pcg_state(rng), R.pcg_state(ref))  # same number of draws


def test_sampler_options_skip_their_draws():
    cfg = make_config(None, initial_rate=0.1)
    opts = {"target": (1.0, 0.0, 0.0, 0.0), "relative_rate": (0.01, 0.0, -0.02)}
    rng, ref = np.random.default_rng(3), np.random.default_rng(3)
    row = initial_state(cfg, rng, opts)
    q, w, t = _reference_initial_state(cfg, ref, opts)
    np.testing.assert_allclose(row[K.Q], q, atol=4e-16)
    np.testing.assert_array_equal(row[K.W], w)
    np.testing.assert_array_equal(R.pcg_state(rng), R.pcg_state(ref))
    ov = options_vector({"attitude": (0.0, 0.0, 0.0), "rate": (1.0, 2.0, 3.0)})
    assert ov[K.OV_A] == 1.0 and ov[K.OV_R] == K.RATE_INERTIAL and ov[K.OV_T] == 0.0
    with pytest.raises(ValueError, match="unknown reset option"):
        options_vector({"spin": 1})


def test_sampled_attitudes_are_uniform_on_so3():
    """Uniform on SO(3): the rotation angle of L has density (1 - cos a)/pi on [0, pi]; its mean
    is pi/2 + 2/pi and the mean of cos(a) is -1/2."""
    cfg = make_config(None)
    rng = np.random.default_rng(0)
    q = np.array([initial_state(cfg, rng)[K.Q] for _ in range(20000)])
    angle = error_angle(q, np.array([1.0, 0.0, 0.0, 0.0]))
    assert abs(angle.mean() - (math.pi / 2 + 2 / math.pi)) < 0.01
    assert abs(np.cos(angle).mean() + 0.5) < 0.01
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)


# --- error angle, physics specialisations ---------------------------------------------------------


def test_vectorised_error_angle_matches_libm_atan2():
    rng = np.random.default_rng(0)
    half = np.concatenate([rng.uniform(0, math.pi / 2, 200_000), np.linspace(0, math.pi / 2, 1001)])
    vn, d0 = np.sin(half), np.cos(half)
    vn = np.concatenate([vn, [0.0, 1.0, 1e-300, 1e-9]])
    d0 = np.concatenate([d0, [1.0, 0.0, 1.0, -1.0]])  # also a negative d0 (|d0| is used)
    got = K._error_angles(vn, d0)
    ref = np.array([2.0 * math.atan2(a, abs(b)) for a, b in zip(vn, d0)])
    assert np.max(np.abs(got - ref)) <= 4.5e-16  # a few ulp of pi
    assert got[-4] == 0.0 and got[-3] == math.pi


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"inertia": ((40.0, 1.0, -2.0), (1.0, 20.0, 0.5), (-2.0, 0.5, 30.0))}, {"frame": "orbital"}],
    ids=["diagonal inertial", "full inertia", "orbital"],
)
def test_specialised_kernel_equals_the_general_integrator(kwargs):
    """The env kernel (diagonal J / no frame rate / no gravity gradient compiled out) against the
    public general RK4 of core.dynamics (full J, floats) over 50 control steps."""
    cfg = make_config(None, initial_rate=0.3, **kwargs)
    spec = K.physics_spec(cfg)
    assert (spec[K.S_J].ndim == 1) == ("inertia" not in kwargs)
    assert (spec[K.S_WSTAR3] is None) == (cfg.wstar3 == 0.0)
    p = K.pack_params(cfg)
    n = 20
    state = np.array([initial_state(cfg, np.random.default_rng(i)) for i in range(n)])
    _, episode = K.new_rows(cfg, n)
    K.nominal_episode_rows(episode, p, spec)
    q, w = state[:, K.Q].copy(), state[:, K.W].copy()
    out = (
        np.zeros((n, cfg.obs_dim), np.float32),
        np.zeros(n),
        np.zeros(n, bool),
        np.zeros(n, bool),
        np.zeros(n, np.int8),
    )
    actions = np.random.default_rng(1).uniform(-0.2, 0.2, (50, n, 3))  # within the bounds: no clipping
    J, Jinv = cfg.inertia_matrix, np.linalg.inv(cfg.inertia_matrix)
    h = cfg.control_dt / cfg.n_substeps
    for a in actions:
        assert K.step(state, episode, a, p, *out, spec) == -1
        m = a * np.asarray(cfg.max_torque_array)
        propagate(q, w, m, J, Jinv, cfg.wstar3, cfg.gg_coefficient, h, cfg.n_substeps)
    np.testing.assert_allclose(state[:, K.Q], q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(state[:, K.W], w, rtol=0, atol=1e-13)


# --- numba's on-disk cache ------------------------------------------------------------------------

_CACHE_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    import gymnasium as gym
    import sc_attitude_env
    from sc_attitude_env.envs import kernel as K

    order = sys.argv[1]
    variants = [
        ("ScAttitude/Reorient-v0", {}),
        ("ScAttitude/Orbital-v0", {}),
        ("ScAttitude/Reorient-v0", {"inertia": ((40.0, 1.0, 0.0), (1.0, 20.0, 0.0), (0.0, 0.0, 30.0))}),
    ]
    if order == "reversed":
        variants = variants[::-1]
    for env_id, kw in variants:
        for dtype in (np.float32, np.float64) if order == "reversed" else (np.float64, np.float32):
            env = gym.make(env_id, **kw)
            env.reset(seed=0)
            env.step(np.zeros(3, dtype))
            for parallel in (True, False):
                venv = gym.make_vec(env_id, num_envs=40, parallel=parallel, max_episode_steps=3, **kw)
                venv.reset(seed=0)
                for _ in range(4):
                    venv.step(np.zeros((40, 3), dtype))
    print("ok")
    """
)


@pytest.mark.slow
def test_compiled_cache_survives_specialisations_across_processes(tmp_path):
    """Processes that compile different specialisations (frames, inertia forms, action dtypes,
    serial/parallel) in different orders into one cache, then processes that only load it: all
    run (numba's cache used to crash here, numba issues #6713 and #8578)."""
    script = tmp_path / "run.py"
    script.write_text(_CACHE_SCRIPT)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    root = Path(__file__).resolve().parents[1]
    for order in ("forward", "reversed", "forward", "reversed"):
        out = subprocess.run(
            [sys.executable, str(script), order], cwd=root, env=env, capture_output=True, text=True, timeout=600
        )
        assert out.returncode == 0 and out.stdout.strip() == "ok", (order, out.returncode, out.stderr[-2000:])
