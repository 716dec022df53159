"""The declared row layouts and what is built on them: generated offsets, the exported observation
layout, per-episode (per-row) inertia and torque authority in the batch kernel, and the worked
example effect, the constant body-fixed disturbance torque ``disturbance_body_bias``."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import sc_attitude_env
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs import layout as LY
from sc_attitude_env.envs.attitude import observe
from sc_attitude_env.envs.config import make_config
from sc_attitude_env.envs.reset import initial_state
from tests.test_vector import ENDS, run_against_single_envs

REORIENT, ORBITAL = sc_attitude_env.ENV_IDS[:2]
FULL_INERTIA = ((40.0, 1.5, -2.0), (1.5, 20.0, 0.8), (-2.0, 0.8, 30.0))


# --- the layouts --------------------------------------------------------------------------------


def test_layout_offsets_are_generated_back_to_back():
    lay = LY.Layout([LY.Field("a", 4), LY.Field("b", 1), LY.Field("c", 3)])
    assert (lay.a, lay.b, lay.c, lay.dim) == (slice(0, 4), slice(4, 5), slice(5, 8), 8)
    assert lay.offset("c") == 5 and lay.index("b") == 4 and lay.size("a") == 4 and "b" in lay
    assert lay.extended([LY.Field("d", 2)]).d == slice(8, 10)
    with pytest.raises(ValueError, match="has size 4, not 1"):
        lay.index("a")
    with pytest.raises(AttributeError, match="no field 'z'"):
        lay.z  # noqa: B018
    with pytest.raises(ValueError, match="unique identifiers"):
        LY.Layout([LY.Field("a", 1), LY.Field("a", 2)])
    clone = pickle.loads(pickle.dumps(lay))
    assert clone == lay and clone.c == slice(5, 8)


def test_core_layouts_keep_the_v0_positions():
    """The documented observation table and the state row the info keys read."""
    inertial, orbital = LY.core_observation_layout(False), LY.core_observation_layout(True)
    assert inertial.dim == 7 and orbital.dim == 13
    assert (orbital.error_quaternion, orbital.rate) == (slice(0, 4), slice(4, 7))
    assert (orbital.local_vertical, orbital.orbit_normal) == (slice(7, 10), slice(10, 13))
    assert (K.Q, K.W, K.TGT, K.TORQUE) == (slice(0, 4), slice(4, 7), slice(7, 11), slice(14, 17))
    assert (K.TIME, K.FUEL, K.HOLD, K.ANGLE, K.RATE, K.STEPS, K.STATE_DIM) == (11, 12, 13, 17, 18, 19, 20)


@pytest.mark.parametrize("env_id", [e for e in sc_attitude_env.ENV_IDS if e != "ScAttitude/Robust-v0"])
def test_observation_layout_is_exported_and_names_the_entries(env_id):  # Robust-v0 observes measurements
    env = gym.make(env_id, initial_rate=0.05)
    lay = env.unwrapped.obs_layout
    assert lay == LY.observation_layout(env.unwrapped.config)
    assert env.observation_space.shape == (lay.dim,) == (env.unwrapped.config.obs_dim,)
    venv = gym.make_vec(env_id, num_envs=2)
    assert venv.obs_layout == lay
    obs, info = env.reset(seed=3)
    cfg = env.unwrapped.config
    ref = observe(cfg, info["attitude"], info["rate"], info["target"], dtype=np.float64)
    np.testing.assert_array_equal(obs[lay.error_quaternion], ref[:4].astype(np.float32))
    s3 = np.zeros(3) if not cfg.orbital else ref[lay.orbit_normal]
    w_rel = info["rate"] - cfg.wstar3 * s3
    np.testing.assert_allclose(obs[lay.rate], w_rel / cfg.max_rate, rtol=1e-6)
    assert ("orbit_normal" in lay) == cfg.orbital


# --- per-episode parameters in the kernel ----------------------------------------------------------


def _outputs(cfg, n):
    return (
        np.zeros((n, cfg.obs_dim), np.float32),
        np.zeros(n),
        np.zeros(n, bool),
        np.zeros(n, bool),
        np.zeros(n, np.int8),
    )


def test_episode_rows_hold_the_config_values_after_reset():
    venv = gym.make_vec(REORIENT, num_envs=3, inertia=FULL_INERTIA, max_torque=(1.0, 2.0, 3.0))
    venv.reset(seed=0)
    ep = venv.unwrapped._episode
    J = np.array(FULL_INERTIA)
    np.testing.assert_array_equal(ep[:, K.EPISODE.inertia], np.tile(J.ravel(), (3, 1)))
    np.testing.assert_array_equal(ep[:, K.EPISODE.inertia_inv], np.tile(np.linalg.inv(J).ravel(), (3, 1)))
    np.testing.assert_array_equal(ep[:, K.EPISODE.authority], 1.0)


def test_per_row_inertia_and_authority_equal_configs_of_their_own():
    """Rows with different per-episode inertias and torque authorities, stepped in one batch
    (per-row spec), equal each row stepped alone with a config holding that inertia and the
    scaled torque bound (config-wide spec)."""
    base = make_config(None, initial_rate=0.2)
    rng = np.random.default_rng(5)
    n = 37  # more than two blocks of LANES rows, the last one partial
    inertias, scales = [], rng.uniform(0.3, 1.0, (n, 3))
    for _ in range(n):
        J = np.diag(rng.uniform(25.0, 40.0, 3))  # physical with margin: J1 + J2 >= 50 > J3 + 2
        J[0, 1] = J[1, 0] = rng.uniform(-1.0, 1.0)
        J[0, 2] = J[2, 0] = rng.uniform(-1.0, 1.0)
        inertias.append(J)
    state = np.array([initial_state(base, np.random.default_rng(i)) for i in range(n)])
    _, episode = K.new_rows(base, n)
    for i in range(n):
        episode[i, K.EPISODE.inertia] = inertias[i].ravel()
        episode[i, K.EPISODE.inertia_inv] = np.linalg.inv(inertias[i]).ravel()
        episode[i, K.EPISODE.authority] = scales[i]
    spec = K.physics_spec(base, per_row=True)
    assert spec[K.S_J] is None and spec[K.S_AUTHORITY] is not None
    params = K.pack_params(base)
    actions = rng.uniform(-1.2, 1.2, (30, n, 3))
    singles = []
    for i in range(n):
        cfg = base.replace(inertia=inertias[i], max_torque=np.asarray(base.max_torque) * scales[i])
        singles.append((cfg, state[i : i + 1].copy(), K.pack_params(cfg), K.physics_spec(cfg)))
    for parallel in (False, True):
        batch = state.copy()
        out = _outputs(base, n)
        for a in actions:
            assert K.step(batch, episode, a, params, *out, spec, parallel=parallel) == -1
        for i, (cfg, row, p, sp) in enumerate(singles):
            row = row.copy()
            _, ep1 = K.new_rows(cfg, 1)
            K.nominal_episode_rows(ep1, p, sp)
            o1 = _outputs(cfg, 1)
            for a in actions:
                K.step(row, ep1, a[i : i + 1], p, *o1, sp)
            # the same operations: the bound max_torque * scale, J as a full matrix either way
            np.testing.assert_array_equal(batch[i], row[0])


# --- the worked example effect: a constant body-fixed disturbance torque ------------------------------


def test_body_bias_is_off_by_default_and_compiled_out():
    cfg = make_config(None)
    assert cfg.disturbance_body_bias == (0.0, 0.0, 0.0)
    assert K.physics_spec(cfg)[K.S_BODY_BIAS] is None
    assert "body_bias" not in LY.episode_layout(cfg)
    on = cfg.replace(disturbance_body_bias=(0.01, 0.0, -0.02))
    assert "body_bias" in LY.episode_layout(on) and K.physics_spec(on)[K.S_BODY_BIAS] is not None


def test_body_bias_spins_up_a_body_at_rest_as_the_closed_form():
    """Diagonal J, bias along a principal axis, no control: w = b/J t and the rotation angle is
    b t^2 / (2 J) about that axis (w x Jw = 0 on a principal axis)."""
    b, J3 = 0.03, 30.0
    env = gym.make(REORIENT, disturbance_body_bias=(0.0, 0.0, b), initial_attitude=(1, 0, 0, 0), max_rate=0.5)
    env.reset(seed=0)
    for _ in range(50):
        _, _, term, trunc, info = env.step(np.zeros(3, np.float32))
        assert not (term or trunc)
    t = info["time"]
    np.testing.assert_allclose(info["rate"], [0.0, 0.0, b / J3 * t], rtol=1e-12, atol=1e-15)
    angle = b * t * t / (2.0 * J3)
    np.testing.assert_allclose(info["attitude"], [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)], atol=1e-12)
    np.testing.assert_array_equal(info["torque"], 0.0)  # info["torque"] is the control torque only


def test_body_bias_step_against_dop853(ref):
    """Full inertia, orbital frame with gravity gradient, random command: one control step with
    the bias equals the reference ODE with control + bias torque (DOP853 at 1e-12)."""
    bias = np.array([0.02, -0.05, 0.03])
    kw = dict(inertia=FULL_INERTIA, initial_rate=0.05, disturbance_body_bias=tuple(bias))
    env = gym.make(ORBITAL, **kw)
    _, info = env.reset(seed=4)
    cfg = env.unwrapped.config
    u = np.array([0.3, -0.7, 0.5], np.float32)
    q0, w0 = info["attitude"], info["rate"]
    _, _, _, _, info = env.step(u)
    m = u.astype(np.float64) * np.asarray(cfg.max_torque) + bias
    q, w = ref.solve(q0, w0, m, cfg.inertia_matrix, cfg.control_dt, cfg.wstar3, cfg.gg_coefficient)
    assert ref.same_quaternion(info["attitude"], q) < 1e-10
    np.testing.assert_allclose(info["rate"], w, rtol=0, atol=1e-12)


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_vector_env_equals_single_envs_with_body_bias(mode):
    ends = run_against_single_envs(ORBITAL, mode, disturbance_body_bias=(0.5, -1.0, 2.0), **ENDS)
    assert ends["success"] + ends["failure"] + ends["truncation"] >= 10, ends


@pytest.mark.parametrize(
    "value, match",
    [((0.0, 0.0), "3 finite torques"), ((0.0, float("nan"), 0.0), "3 finite torques"), ("x", "3 finite torques")],
)
def test_body_bias_bad_input_names_the_field(value, match):
    with pytest.raises(ValueError, match=f"disturbance_body_bias must be {match}"):
        make_config(None, disturbance_body_bias=value)


def test_parallel_path_with_an_effect_slot_equals_the_serial_path():
    """An effect's slot (an int64 offsets array in the flat spec) through numba's parallel loop."""
    n = K.PARALLEL_MIN_ROWS + 5
    kw = dict(num_envs=n, initial_rate=0.02, max_episode_steps=None, disturbance_body_bias=(0.1, -0.2, 0.3))
    envs = [gym.make_vec(ORBITAL, parallel=p, **kw) for p in (True, False)]
    for env in envs:
        env.reset(seed=9)
    for a in np.random.default_rng(2).uniform(-1.0, 1.0, (4, n, 3)):
        outs = [env.step(a) for env in envs]
        np.testing.assert_array_equal(outs[0][0], outs[1][0])
        np.testing.assert_array_equal(outs[0][1], outs[1][1])
    np.testing.assert_array_equal(envs[0].unwrapped._state, envs[1].unwrapped._state)
