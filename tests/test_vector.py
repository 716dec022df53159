"""The native vector env: equals N single envs number for number (all three autoreset modes,
across episode ends), autoreset semantics, seeding, reset masks, info modes, bad input, and the kernel's
serial and parallel paths."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import sc_attitude_env
from sc_attitude_env.envs import kernel as K
from sc_attitude_env.envs.attitude import EPISODE_PARAMS_KEY as EPISODE_PARAMS
from sc_attitude_env.envs.vector import AttitudeVectorEnv, InfoMode, OrbitalVectorEnv, ReorientVectorEnv

REORIENT, ORBITAL = sc_attitude_env.ENV_IDS[:2]
IDS = pytest.mark.parametrize(
    "env_id", sc_attitude_env.ENV_IDS[:2]
)  # the v0 ids; ReorientWheels-v0: test_reorient_wheels.py
INFO_KEYS = (
    "attitude",
    "rate",
    "target",
    "error_angle",
    "relative_rate_norm",
    "torque",
    "time",
    "fuel",
    "is_success",
    "is_failure",
)

# Episodes that end often and in all three ways: success (start within 0.01 rad of the target at
# rest, tolerance 0.05 rad held 2 steps), failure (20 N m torques against max_rate 0.5 rad/s) and
# truncation after 12 steps.
ENDS = dict(
    initial_angle=(0.0, 0.01),
    success_angle=0.05,
    success_rate=0.02,
    hold_time=0.4,
    max_torque=(20.0, 20.0, 20.0),
    max_rate=0.5,
)
T_MAX = 12


def mixed_actions(rng: np.random.Generator, steps: int, n: int, block: int = 6) -> np.ndarray:
    """float32 actions (steps, n, 3): per sub-env, blocks of ``block`` steps of zero torque, small
    random torques, or one full-scale torque held (which fails within a few steps)."""
    nb = -(-steps // block)
    regime = rng.integers(0, 3, (nb, n, 1))
    held = rng.choice([-1.0, 1.0], (nb, n, 3))
    small = 0.3 * rng.uniform(-1.0, 1.0, (nb * block, n, 3))
    a = (
        np.where(regime == 2, held, 0.0).repeat(block, axis=0)
        + np.where(regime == 1, 1.0, 0.0).repeat(block, axis=0) * small
    )
    return a[:steps].astype(np.float32)


def assert_info_row(vinfo: dict, i: int, info: dict, extra: tuple[str, ...] = ()) -> None:
    """Row ``i`` of the vector env's full info equals the single env's ``info`` (the core keys and
    the config's effects' ``extra`` keys)."""
    assert set(info) - {EPISODE_PARAMS} == set(INFO_KEYS + extra)
    for k in INFO_KEYS + extra:
        assert vinfo["_" + k][i], k
        np.testing.assert_array_equal(vinfo[k][i], info[k], err_msg=k)
    if EPISODE_PARAMS in info:  # drawn at reset, also at autoresets (as SyncVectorEnv batches reset infos)
        assert vinfo["_" + EPISODE_PARAMS][i]
        params = vinfo[EPISODE_PARAMS]
        assert set(params) == set(info[EPISODE_PARAMS]) | {"_" + k for k in info[EPISODE_PARAMS]}
        for k, v in info[EPISODE_PARAMS].items():
            assert params["_" + k][i], k
            np.testing.assert_array_equal(params[k][i], v, err_msg=k)
    elif EPISODE_PARAMS in vinfo:
        assert not vinfo["_" + EPISODE_PARAMS][i]


def run_against_single_envs(
    env_id: str, mode: AutoresetMode, n: int = 6, steps: int = 240, seed: int = 11, extra: tuple[str, ...] = (), **kw
):
    """Step the vector env and n single envs (``gym.make`` + ``TimeLimit``) with the same seeds
    and actions, asserting exact equality of everything (``extra``: the effects' info keys);
    return the counts of episode ends."""
    venv = gym.make_vec(env_id, num_envs=n, max_episode_steps=T_MAX, autoreset_mode=mode, info_mode="full", **kw)
    envs = [gym.make(env_id, max_episode_steps=T_MAX, **kw) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    for i, env in enumerate(envs):
        obs, info = env.reset(seed=seed + i)
        np.testing.assert_array_equal(vobs[i], obs)
        assert_info_row(vinfo, i, info, extra)
    actions = mixed_actions(np.random.default_rng(seed), steps, n)
    pending = np.zeros(n, dtype=bool)  # NEXT_STEP: sub-envs to reset on this step
    ends = {"success": 0, "failure": 0, "truncation": 0}
    for t in range(steps):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions[t])
        assert vobs.dtype == np.float32 and venv.observation_space.contains(vobs)
        for i, env in enumerate(envs):
            if mode is AutoresetMode.NEXT_STEP and pending[i]:
                obs, info = env.reset()
                rew, term, trunc = 0.0, False, False
            else:
                obs, rew, term, trunc, info = env.step(actions[t, i])
            assert vrew[i] == rew and vterm[i] == term and vtrunc[i] == trunc, (t, i)
            if term or trunc:
                ends["success"] += info["is_success"]
                ends["failure"] += info["is_failure"]
                ends["truncation"] += trunc and not term
            if mode is AutoresetMode.SAME_STEP:
                if term or trunc:
                    assert vinfo["_final_obs"][i] and vinfo["_final_info"][i]
                    np.testing.assert_array_equal(vinfo["final_obs"][i], obs)
                    assert_info_row(vinfo["final_info"], i, info, extra)
                    obs, info = env.reset()
                elif "final_obs" in vinfo:
                    assert not vinfo["_final_obs"][i] and not vinfo["_final_info"][i]
            np.testing.assert_array_equal(vobs[i], obs, err_msg=f"step {t} sub-env {i}")
            assert_info_row(vinfo, i, info, extra)
            pending[i] = term or trunc
        if mode is AutoresetMode.DISABLED and pending.any():  # the caller resets the ended sub-envs
            assert "final_obs" not in vinfo
            vobs, vinfo = venv.reset(options={"reset_mask": pending.copy()})
            for i in np.flatnonzero(pending):
                obs, info = envs[i].reset()
                np.testing.assert_array_equal(vobs[i], obs, err_msg=f"reset after step {t} sub-env {i}")
                assert_info_row(vinfo, i, info, extra)
            pending[:] = False
    return ends


# --- equivalence with single envs --------------------------------------------------------------


@IDS
@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_vector_env_equals_single_envs(env_id, mode):
    ends = run_against_single_envs(env_id, mode, **ENDS)
    # every way of ending happened several times, so autoresets were exercised
    assert ends["success"] >= 5 and ends["failure"] >= 5 and ends["truncation"] >= 5, ends


def test_vector_env_equals_single_envs_default_config_and_orbital_rates():
    # registered defaults (uniform SO(3) attitudes and targets) and an orbital env with initial rates
    run_against_single_envs(REORIENT, AutoresetMode.SAME_STEP, n=3, steps=30)
    run_against_single_envs(ORBITAL, AutoresetMode.SAME_STEP, n=3, steps=30, initial_rate=0.02, obs_mode="signed")


def test_kernel_parallel_path_equals_row_by_row():
    """From PARALLEL_MIN_ROWS rows on, kernel.step can run in parallel: same numbers as rows stepped
    alone, whichever path the env uses (forced parallel, forced serial, or measured)."""
    n = K.PARALLEL_MIN_ROWS + 37
    envs = [
        OrbitalVectorEnv(num_envs=n, initial_rate=0.02, max_episode_steps=None, info_mode="minimal", parallel=parallel)
        for parallel in (True, False, None)
    ]
    for env in envs:
        env.reset(seed=3)
    state0 = envs[0]._state.copy()
    actions = np.random.default_rng(0).uniform(-1.2, 1.2, (8, n, 3))  # the chooser times both paths within 8 steps
    for a in actions:
        for env in envs:
            env.step(a)
    p = envs[0]._params
    rows = state0.copy()
    for a in actions:  # batches of one row: the serial path
        for i in range(n):
            out = (
                np.zeros((1, 13), np.float32),
                np.zeros(1),
                np.zeros(1, bool),
                np.zeros(1, bool),
                np.zeros(1, np.int8),
            )
            ep = envs[0]._episode[i : i + 1]
            assert K.step(rows[i : i + 1], ep, a[i : i + 1], p, *out, envs[0]._spec) == -1
    for env in envs:
        np.testing.assert_array_equal(env._state, rows)
    chooser = envs[2]._chooser
    assert chooser is not None and None not in chooser.cost  # both paths were timed
    assert envs[0]._chooser is None and OrbitalVectorEnv(num_envs=8)._chooser is None
    with pytest.raises(ValueError, match="parallel"):
        OrbitalVectorEnv(num_envs=8, parallel="yes")


# --- autoreset semantics -----------------------------------------------------------------------


@pytest.mark.parametrize("info_mode", list(InfoMode))
def test_same_step_autoreset_gives_final_obs_and_fresh_episode(info_mode):
    venv = ReorientVectorEnv(num_envs=3, max_episode_steps=3, info_mode=info_mode, autoreset_mode="SameStep")
    assert venv.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    obs0, _ = venv.reset(seed=1)
    a = np.full((3, 3), 0.5)
    for _ in range(2):
        obs, rew, term, trunc, info = venv.step(a)
        assert "final_obs" not in info and not trunc.any()
    last_obs = obs
    obs, rew, term, trunc, info = venv.step(a)
    assert trunc.all() and not term.any()
    assert info["_final_obs"].all() and info["_final_info"].all()
    assert info["final_obs"].shape == (3, 7) and info["final_obs"].dtype == np.float32
    assert not np.array_equal(info["final_obs"], last_obs)  # the third step's observation ...
    assert not np.array_equal(obs, info["final_obs"])  # ... is not the returned (reset) one
    assert rew.shape == (3,) and np.all(rew < 0.0)  # reward of the ending step, not 0
    if info_mode is InfoMode.FULL:
        np.testing.assert_allclose(info["final_info"]["time"], 0.6)
        np.testing.assert_array_equal(info["time"], 0.0)  # the new episodes' reset info
        np.testing.assert_array_equal(info["torque"], 0.0)
    else:
        assert set(info) == {
            "is_success",
            "_is_success",
            "is_failure",
            "_is_failure",
            "final_obs",
            "_final_obs",
            "final_info",
            "_final_info",
        }
    # the new episodes start fresh: the same as a reset without seed of single envs, and run 3 steps
    for _ in range(2):
        obs, rew, term, trunc, info = venv.step(a)
        assert not trunc.any()
    assert venv.step(a)[3].all()


def test_next_step_autoreset_ignores_action_and_returns_reset():
    venv = ReorientVectorEnv(num_envs=2, max_episode_steps=2, info_mode="full")  # the default mode
    assert venv.autoreset_mode is AutoresetMode.NEXT_STEP and venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    venv.reset(seed=4)
    venv.step(np.zeros((2, 3)))
    obs, rew, term, trunc, info = venv.step(np.zeros((2, 3)))
    assert trunc.all() and "final_obs" not in info
    # the reset step: action ignored (even NaN would be), reward 0, not done, time 0
    obs, rew, term, trunc, info = venv.step(np.full((2, 3), np.nan))
    np.testing.assert_array_equal(rew, 0.0)
    assert not term.any() and not trunc.any()
    np.testing.assert_array_equal(info["time"], 0.0)
    single = gym.make(REORIENT)
    single.reset(seed=4)
    np.testing.assert_array_equal(obs[0], single.reset()[0])  # second episode of sub-env 0


def test_disabled_autoreset_needs_masked_reset():
    venv = ReorientVectorEnv(num_envs=3, max_episode_steps=1, autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0)
    obs1, _, _, trunc, info = venv.step(np.zeros((3, 3)))
    assert trunc.all() and "final_obs" not in info
    obs2, _ = venv.reset(options={"reset_mask": np.array([True, False, False])})
    np.testing.assert_array_equal(obs2[1:], obs1[1:])
    assert not np.array_equal(obs2[0], obs1[0])


def test_default_autoreset_is_gymnasiums_and_its_observation_wrappers_accept_it():
    """Gymnasium's stateful/vectorized observation wrappers require NEXT_STEP: the default works
    with each, and episode statistics count max_episode_steps per episode across autoresets."""
    assert AttitudeVectorEnv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert gym.make_vec(REORIENT, num_envs=2).metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    W = gym.wrappers.vector
    space = gym.spaces.Box(-2.0, 2.0, (7,), np.float32)
    for wrap in (
        W.NormalizeObservation,
        W.FlattenObservation,
        lambda e: W.DtypeObservation(e, np.float64),
        lambda e: W.TransformObservation(e, lambda o: 2.0 * o, gym.vector.utils.batch_space(space, 3)),
    ):
        venv = W.RecordEpisodeStatistics(wrap(gym.make_vec(REORIENT, num_envs=3, max_episode_steps=4)))
        venv.reset(seed=0)
        lengths = []
        for _ in range(3 * 5):  # three episodes of 4 steps, each followed by the reset step
            obs, _, term, trunc, info = venv.step(np.zeros((3, 3)))
            assert obs.shape == (3, 7) and np.isfinite(obs).all()
            if "episode" in info:
                lengths += info["episode"]["l"][info["_episode"]].tolist()
        assert lengths == [4] * 9, lengths


def test_gymnasium_record_episode_statistics_runs():
    venv = gym.wrappers.vector.RecordEpisodeStatistics(gym.make_vec(REORIENT, num_envs=4, max_episode_steps=5))
    venv.reset(seed=0)
    total = np.zeros(4)
    for _ in range(5):
        _, rew, _, trunc, info = venv.step(np.zeros((4, 3)))
        total += rew
    assert trunc.all()
    np.testing.assert_allclose(info["episode"]["r"], total)
    np.testing.assert_array_equal(info["episode"]["l"], 5)


def test_gymnasium_benchmark_vector_step_runs():
    from gymnasium.utils import performance

    if not hasattr(performance, "benchmark_vector_step"):
        pytest.skip(f"gymnasium {gym.__version__} has no utils.performance.benchmark_vector_step (newer releases do)")
    assert performance.benchmark_vector_step(gym.make_vec(REORIENT, num_envs=8), target_duration=0.05, seed=0) > 0


# --- seeding and reset options -----------------------------------------------------------------


def test_seeding_per_sub_env_and_continuation():
    venv = ReorientVectorEnv(num_envs=3)
    a, _ = venv.reset(seed=7)
    b, _ = venv.reset(seed=7)
    np.testing.assert_array_equal(a, b)
    assert venv.np_random_seed == (7, 8, 9)
    c, _ = venv.reset()  # continues each generator: the second episode of single envs seeded 7, 8, 9
    singles = [gym.make(REORIENT) for _ in range(3)]
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(a[i], env.reset(seed=7 + i)[0])
        np.testing.assert_array_equal(c[i], env.reset()[0])
    assert len({tuple(row) for row in a}) == 3  # sub-envs differ
    d, _ = venv.reset(seed=[7, None, 20])  # per-sub-env seeds; None continues
    np.testing.assert_array_equal(d[0], a[0])
    np.testing.assert_array_equal(d[1], singles[1].reset()[0])
    np.testing.assert_array_equal(d[2], gym.make(REORIENT).reset(seed=20)[0])
    e1, _ = ReorientVectorEnv(num_envs=2).reset(seed=np.array([3, 4]))
    np.testing.assert_array_equal(e1, ReorientVectorEnv(num_envs=2).reset(seed=3)[0])


def test_reset_mask_and_options():
    venv = ReorientVectorEnv(num_envs=4)
    obs, _ = venv.reset(seed=0)
    mask = np.array([False, True, False, True])
    new, info = venv.reset(seed=100, options={"reset_mask": mask, "attitude": [1.0, 0, 0, 0], "target": [1.0, 0, 0, 0]})
    np.testing.assert_array_equal(new[~mask], obs[~mask])
    np.testing.assert_array_equal(new[mask], [[1, 0, 0, 0, 0, 0, 0]] * 2)
    np.testing.assert_array_equal(info["_is_success"], mask)
    assert venv.np_random_seed[1] == 101 and venv.np_random_seed[0] == 0
    allset, _ = venv.reset(options={"relative_rate": [0.1, 0.0, 0.0]})
    np.testing.assert_allclose(allset[:, 4], 0.1, rtol=1e-6)


@pytest.mark.parametrize(
    "mask, match",
    [
        (np.array([True, False]), r"shape \(3,\)"),
        (np.array([1, 0, 1]), "bool"),
        ([True, False, True], "bool numpy array"),
        (np.zeros(3, dtype=bool), "at least one"),
    ],
)
def test_bad_reset_mask(mask, match):
    venv = ReorientVectorEnv(num_envs=3)
    with pytest.raises(ValueError, match=match):
        venv.reset(options={"reset_mask": mask})


def test_bad_seed_and_options():
    venv = ReorientVectorEnv(num_envs=3)
    with pytest.raises(ValueError, match="seed must be"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed must be"):
        venv.reset(seed="1")
    with pytest.raises(ValueError, match="unknown reset option"):
        venv.reset(options={"atitude": [1, 0, 0, 0]})
    with pytest.raises(ValueError, match="options must be a dict"):
        venv.reset(options=[("attitude", 1)])


# --- bad actions -------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(4,), (4, 2), (5, 3), (3,), (1, 4, 3), ()])
def test_wrong_action_shape_raises(shape):
    venv = ReorientVectorEnv(num_envs=4)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(num_envs, 3\) = \(4, 3\)"):
        venv.step(np.zeros(shape))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_names_sub_env_and_steps_nothing(bad):
    venv = ReorientVectorEnv(num_envs=4, initial_rate=0.05, info_mode="full")
    ref = ReorientVectorEnv(num_envs=4, initial_rate=0.05, info_mode="full")
    venv.reset(seed=2)
    ref.reset(seed=2)
    a = np.full((4, 3), 0.3)
    a[2, 1] = bad
    with pytest.raises(ValueError, match=r"actions\[2\] \(sub-env 2\) must be finite"):
        venv.step(a)
    a[2, 1] = 0.3
    out, expected = venv.step(a), ref.step(a)  # the failed call changed nothing
    np.testing.assert_array_equal(out[0], expected[0])
    np.testing.assert_array_equal(out[4]["time"], 0.2)


def test_non_numeric_actions_and_step_before_reset():
    venv = ReorientVectorEnv(num_envs=2)
    with pytest.raises(gym.error.ResetNeeded):
        venv.step(np.zeros((2, 3)))
    venv.reset(seed=0, options={"reset_mask": np.array([True, False])})
    with pytest.raises(gym.error.ResetNeeded, match=r"\[1\] never reset"):
        venv.step(np.zeros((2, 3)))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions must be real numbers"):
        venv.step(np.array([["a", "b", "c"], ["d", "e", "f"]]))
    with pytest.raises(ValueError, match="actions must be real numbers"):
        venv.step(np.full((2, 3), 1 + 1j))
    venv.step(np.ones((2, 3), dtype=np.int64))  # integers are fine


# --- construction, registration, spaces, rendering ------------------------------------------


def test_make_vec_returns_native_class_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = gym.make_vec(REORIENT, num_envs=4)
        assert type(venv) is ReorientVectorEnv and isinstance(venv, gym.vector.VectorEnv)
        assert venv.num_envs == 4 and venv.max_episode_steps == sc_attitude_env.DEFAULT_MAX_EPISODE_STEPS
        assert isinstance(venv.metadata["autoreset_mode"], AutoresetMode)
        assert venv.spec.id == REORIENT
        orb = gym.make_vec(ORBITAL, num_envs=2, render_mode="rgb_array", max_episode_steps=7, inertia=(30, 30, 30))
    assert type(orb) is OrbitalVectorEnv and orb.config.orbital and orb.max_episode_steps == 7
    assert orb.config.inertia == (30.0, 30.0, 30.0)
    assert orb.single_observation_space == gym.make(ORBITAL).observation_space
    assert orb.observation_space.shape == (2, 13) and orb.action_space.shape == (2, 3)
    assert orb.single_action_space == gym.make(ORBITAL).action_space
    orb.reset(seed=0)
    frames = orb.render()
    assert len(frames) == 2 and frames[0].shape == (256, 256, 3) and frames[0].dtype == np.uint8
    assert ReorientVectorEnv(num_envs=1).render() is None


def test_get_attr_call_set_attr_as_sync_vector_env():
    """``get_attr`` / ``call`` / ``set_attr`` answer as Gymnasium's SyncVectorEnv over single envs."""
    venv = gym.make_vec(REORIENT, num_envs=3, render_mode="rgb_array")
    sync = gym.make_vec(REORIENT, num_envs=3, render_mode="rgb_array", vectorization_mode="sync")
    venv.reset(seed=5), sync.reset(seed=5)
    for name in ("observation_space", "action_space", "np_random_seed", "render_mode", "metadata"):
        got, want = venv.get_attr(name), sync.get_attr(name)
        assert isinstance(got, tuple) and len(got) == 3, name
        if name == "metadata":
            assert [m["render_fps"] for m in got] == [m["render_fps"] for m in want]
        else:
            assert got == want, name
    assert [r.random() for r in venv.get_attr("np_random")] == [r.random() for r in sync.get_attr("np_random")]
    assert venv.get_attr("config") == (venv.config,) * 3 and venv.call("max_episode_steps") == (500,) * 3
    for a, b in zip(venv.call("render"), sync.call("render")):
        np.testing.assert_array_equal(a, b)
    assert venv.call("array_nbytes") == (venv.array_nbytes(),) * 3  # a method: called once, per sub-env
    with pytest.raises(AttributeError):
        venv.get_attr("no_such_attribute")
    venv.set_attr("render_mode", None)
    assert venv.render_mode is None and venv.call("render") == (None, None, None)
    venv.set_attr("render_mode", ["rgb_array"] * 3)
    assert venv.render_mode == "rgb_array"
    with pytest.raises(ValueError, match="share one value"):
        venv.set_attr("render_mode", ["rgb_array", None, None])
    with pytest.raises(ValueError, match="num_envs = 3"):
        venv.set_attr("render_mode", ["rgb_array"] * 2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(num_envs=0), "num_envs"),
        (dict(num_envs=2.5), "num_envs"),
        (dict(num_envs=True), "num_envs"),
        (dict(max_episode_steps=0), "max_episode_steps"),
        (dict(render_mode="human"), "render_mode"),
        (dict(autoreset_mode="sometimes"), "autoreset_mode"),
        (dict(info_mode="all"), "info_mode"),
        (dict(max_rate=-1.0), "max_rate"),
        (dict(nonsense=1), "unexpected keyword argument 'nonsense'"),
    ],
)
def test_bad_constructor_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        AttitudeVectorEnv(**kwargs)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_minimal_info_matches_full_and_copy_false_reuses_buffers(mode):
    kw = dict(num_envs=5, max_episode_steps=4, autoreset_mode=mode, **ENDS)
    full = ReorientVectorEnv(info_mode="full", **kw)
    mini = ReorientVectorEnv(info_mode="minimal", copy=False, **kw)
    full.reset(seed=5)
    mini.reset(seed=5)
    actions = mixed_actions(np.random.default_rng(1), 12, 5)
    for a in actions:
        f, m = full.step(a), mini.step(a)
        for k in range(4):
            np.testing.assert_array_equal(f[k], m[k])
        for key in ("is_success", "is_failure"):
            np.testing.assert_array_equal(f[4][key], m[4][key])
            if "final_info" in f[4]:
                np.testing.assert_array_equal(
                    f[4]["final_info"][key][f[4]["_final_info"]], m[4]["final_info"][key][m[4]["_final_info"]]
                )
    assert mini.step(actions[0])[0] is mini.step(actions[0])[0]
    # state row, episode row (inertia, inverse, authority), obs, reward, flags, action, masks, generator
    assert full.array_nbytes() == 5 * (20 * 8 + 21 * 8 + 7 * 4 + 8 + 1 + 1 + 1 + 3 * 8 + 1 + 1 + 4 * 8 + 1)


def test_returned_arrays_are_never_written_again_and_dropped_ones_are_recycled():
    """The env steps into fresh arrays (info holds views of the state array), recycling an array
    only once the caller has dropped everything that refers to it."""
    import copy

    venv = ReorientVectorEnv(num_envs=6, max_episode_steps=3, info_mode="full", autoreset_mode="SameStep", **ENDS)
    venv.reset(seed=2)
    actions = mixed_actions(np.random.default_rng(4), 12, 6)
    held = [venv.step(a) for a in actions[:6]]
    frozen = copy.deepcopy(held)
    for a in actions[6:-1]:
        venv.step(a)
    held.append(venv.step(actions[-1]))  # the last step's flags too: the reset below must not clear them
    frozen.append(copy.deepcopy(held[-1]))
    done = held[-1][2] | held[-1][3]
    assert done.any()
    venv.reset(options={"reset_mask": done})  # Disabled mode's pattern, here after SameStep
    for got, want in zip(held, frozen):
        for k in range(4):
            np.testing.assert_array_equal(got[k], want[k])
        assert set(got[4]) == set(want[4])
        for key in want[4]:
            if key == "final_info":
                for sub in want[4][key]:
                    np.testing.assert_array_equal(got[4][key][sub], want[4][key][sub])
            else:
                np.testing.assert_array_equal(got[4][key], want[4][key])
    # final_* rows of sub-envs that did not end are zeros
    ended = [h for h in held if "final_obs" in h[4]]
    assert ended
    for h in ended:
        keep = ~h[4]["_final_obs"]
        assert not h[4]["final_obs"][keep].any() and not h[4]["final_info"]["time"][keep].any()
    # dropped results: the next steps reuse the same two state buffers
    del held, frozen, ended, h, got, want
    ids = set()
    for a in actions:
        ids.add(id(venv.step(a)[4]["time"].base))
    assert len(ids) <= 2


def test_single_and_vector_env_share_the_compiled_kernel_types():
    """The state and episode arrays are column-major (structure of arrays); the kernels take them
    transposed. For one row that is the same memory as row-major, so the single env's arrays have
    the vector env's compiled types: one kernel per config, not two (cold compile time)."""
    import numba as nb

    venv = gym.make_vec("ScAttitude/ReorientWheels-v0", num_envs=5, vectorization_mode="vector_entry_point")
    env = gym.make("ScAttitude/ReorientWheels-v0").unwrapped
    venv.reset(seed=0)
    env.reset(seed=0)
    v = venv.unwrapped
    assert v._state.flags.f_contiguous and v._episode.flags.f_contiguous
    assert v._state.shape == (5, env._state.shape[1])
    for a, b in ((v._state, env._state), (v._episode, env._episode)):
        assert nb.typeof(a.T) == nb.typeof(b.T)
    assert nb.typeof(v._state.T).layout == "C"


def test_one_compiled_kernel_per_spec_whatever_the_action_dtype():
    """float32 actions (the action space's dtype) and float64 ones step the same compiled kernel
    (numba compiles one specialisation per argument type: a second one would double the compile
    time of every config that is stepped both ways), with the same numbers."""
    n = 4
    a32 = np.random.default_rng(0).uniform(-1, 1, (n, 3)).astype(np.float32)
    outs = []
    for actions in (a32.astype(np.float64), a32):
        env = gym.make_vec("ScAttitude/Reorient-v0", num_envs=n, vectorization_mode="vector_entry_point")
        env.reset(seed=3)
        outs.append(env.step(actions))
        if len(outs) == 1:
            compiled = len(K.step_serial.signatures)
    assert len(K.step_serial.signatures) == compiled
    for x, y in zip(outs[0][:4], outs[1][:4]):
        np.testing.assert_array_equal(x, y)
