"""The SB3 adapter over the native vector env: value-for-value the same as SB3's DummyVecEnv of
single envs, PPO trains on it directly (with VecNormalize and VecMonitor on top), and the rest of
the VecEnv API."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor, VecNormalize

import sc_attitude_env
from sc_attitude_env.envs.vector import ReorientVectorEnv
from sc_attitude_env.sb3 import Sb3VecEnv, make_sb3_vec_env

REORIENT, ORBITAL = sc_attitude_env.ENV_IDS[:2]
ENDS = dict(
    initial_angle=(0.0, 0.01),
    success_angle=0.05,
    success_rate=0.02,
    hold_time=0.4,
    max_torque=(20.0, 20.0, 20.0),
    max_rate=0.5,
)


def _assert_infos_equal(a: list[dict], b: list[dict]) -> None:
    assert len(a) == len(b)
    for ia, ib in zip(a, b):
        assert ia.keys() == ib.keys()
        for k in ia:
            np.testing.assert_array_equal(ia[k], ib[k], err_msg=k)


@pytest.mark.parametrize("env_id", sc_attitude_env.ENV_IDS[:2])  # the v0 ids
def test_adapter_equals_dummy_vec_env_of_single_envs(env_id):
    n, steps, seed = 5, 150, 3
    ours = Sb3VecEnv(env_id, n_envs=n, max_episode_steps=10, **ENDS)
    ref = DummyVecEnv([lambda: gym.make(env_id, max_episode_steps=10, **ENDS) for _ in range(n)])
    assert ours.seed(seed) == ref.seed(seed) == [seed + i for i in range(n)]
    np.testing.assert_array_equal(ours.reset(), ref.reset())
    _assert_infos_equal(ours.reset_infos, ref.reset_infos)
    rng = np.random.default_rng(0)
    n_done = n_trunc = 0
    for _ in range(steps):
        a = rng.choice([0.0, 0.3, 1.0], (n, 1)) * rng.uniform(-1, 1, (n, 3))
        o1, r1, d1, i1 = ours.step(a.astype(np.float32))
        o2, r2, d2, i2 = ref.step(a.astype(np.float32))
        np.testing.assert_array_equal(o1, o2)
        assert r1.dtype == r2.dtype == np.float32 and o1.dtype == o2.dtype
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        _assert_infos_equal(i1, i2)
        _assert_infos_equal(ours.reset_infos, ref.reset_infos)
        n_done += int(d1.sum())
        n_trunc += sum(info["TimeLimit.truncated"] for info in i1)
    assert n_done >= 20 and n_trunc >= 3, (n_done, n_trunc)
    # a reset without seed continues every generator
    np.testing.assert_array_equal(ours.reset(), ref.reset())


def test_ppo_trains_directly_with_vecnormalize_and_monitor():
    venv = Sb3VecEnv(REORIENT, n_envs=4, max_episode_steps=16)
    assert isinstance(venv, VecEnv)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps == 128

    wrapped = VecNormalize(make_sb3_vec_env(REORIENT, 4, seed=0, max_episode_steps=16))
    assert isinstance(wrapped.venv, VecMonitor)
    model = PPO("MlpPolicy", wrapped, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(128)
    assert len(model.ep_info_buffer) == 4 * (128 // 4 // 16)  # VecMonitor saw every episode end
    assert all(ep["l"] == 16 for ep in model.ep_info_buffer)
    action, _ = model.predict(wrapped.reset(), deterministic=True)
    assert action.shape == (4, 3)


def test_seed_used_once_and_reproducible():
    venv = make_sb3_vec_env(REORIENT, 3, seed=42, monitor=False)
    first = venv.reset()
    second = venv.reset()  # seeds are used once: the next reset continues the generators
    assert not np.array_equal(first, second)
    venv.seed(42)
    np.testing.assert_array_equal(venv.reset(), first)
    single = gym.make(REORIENT)
    np.testing.assert_array_equal(first[2], single.reset(seed=44)[0])


def test_per_env_options():
    venv = Sb3VecEnv(REORIENT, n_envs=2)
    venv.seed(0)
    venv.set_options([{"attitude": [1.0, 0, 0, 0], "target": [1.0, 0, 0, 0]}, {}])
    obs = venv.reset()
    np.testing.assert_array_equal(obs[0], [1, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(obs[1], gym.make(REORIENT).reset(seed=1)[0])


def test_attributes_methods_and_render():
    venv = Sb3VecEnv(REORIENT, n_envs=3, render_mode="rgb_array")
    venv.reset()
    assert venv.get_attr("render_mode") == ["rgb_array"] * 3
    assert venv.get_attr("observation_space", indices=1) == [venv.observation_space]
    assert venv.observation_space.shape == (7,) and venv.action_space.shape == (3,)
    rngs = venv.get_attr("np_random")
    assert len({id(r) for r in rngs}) == 3
    assert venv.get_attr("config")[0] is venv.venv.config
    assert venv.has_attr("config") and not venv.has_attr("no_such_attribute")
    assert venv.env_is_wrapped(Monitor) == [False] * 3
    venv.set_attr("render_mode", "rgb_array")
    with pytest.raises(ValueError, match="whole native batch"):
        venv.set_attr("render_mode", None, indices=[0])
    with pytest.raises(ValueError, match="whole native batch"):
        venv.env_method("reset", indices=[0, 1])
    images = venv.env_method("render", indices=[0, 2])
    assert len(images) == 2 and images[0].shape == (256, 256, 3)
    assert venv.env_method("get_wrapper_attr", "num_envs") == [3, 3, 3]
    big = venv.render()
    assert big.shape == (2 * 256, 2 * 256, 3)


def test_adapter_rejects_unsuitable_envs_and_minimal_info():
    same = dict(autoreset_mode="SameStep")
    with pytest.raises(ValueError, match="SameStep"):
        Sb3VecEnv(ReorientVectorEnv(num_envs=2))  # the native default is Gymnasium's NextStep
    with pytest.raises(ValueError, match="copy=True"):
        Sb3VecEnv(ReorientVectorEnv(num_envs=2, copy=False, **same))
    with pytest.raises(ValueError, match="AttitudeVectorEnv"):
        Sb3VecEnv(gym.wrappers.vector.RecordEpisodeStatistics(ReorientVectorEnv(num_envs=2, **same)))
    with pytest.raises(ValueError, match="only with an env id"):
        Sb3VecEnv(ReorientVectorEnv(num_envs=2, **same), n_envs=3)
    venv = Sb3VecEnv(ReorientVectorEnv(num_envs=2, info_mode="minimal", max_episode_steps=1, **same))
    venv.reset()
    _, _, dones, infos = venv.step(np.zeros((2, 3)))
    assert dones.all()
    assert set(infos[0]) == {"is_success", "is_failure", "TimeLimit.truncated", "terminal_observation"}
    assert infos[0]["TimeLimit.truncated"] is True and infos[0]["is_success"] is False


def test_core_library_does_not_import_sb3():
    code = (
        "import sys, gymnasium as gym, sc_attitude_env; v = gym.make_vec('ScAttitude/Reorient-v0', num_envs=2); "
        "v.reset(seed=0); assert 'stable_baselines3' not in sys.modules, 'sb3 imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def test_robust_env_nested_reset_info_and_history():
    """Robust-v0's reset info holds a nested dict (``episode_params``: the drawn plant): one per sub-env,
    equal to the single env's; observations (with history) equal DummyVecEnv's."""
    n, kw = 3, dict(history_length=2, max_episode_steps=5)
    ours = Sb3VecEnv(sc_attitude_env.ENV_IDS[3], n_envs=n, **kw)
    ref = DummyVecEnv([lambda: gym.make(sc_attitude_env.ENV_IDS[3], **kw) for _ in range(n)])
    ours.seed(11), ref.seed(11)
    np.testing.assert_array_equal(ours.reset(), ref.reset())
    _assert_nested_infos_equal(ours.reset_infos, ref.reset_infos)
    for _ in range(7):  # through an autoreset: reset_infos hold the new episodes' drawn plants too
        act = np.full((n, 3), 0.5, np.float32)
        o1, r1, d1, i1 = ours.step(act)
        o2, r2, d2, i2 = ref.step(act)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        _assert_nested_infos_equal(i1, i2)
        _assert_nested_infos_equal(ours.reset_infos, ref.reset_infos)


def _assert_nested_infos_equal(a: list[dict], b: list[dict]) -> None:
    assert len(a) == len(b)
    for ia, ib in zip(a, b):
        assert ia.keys() == ib.keys()
        for k in ib:
            if isinstance(ib[k], dict):
                _assert_nested_infos_equal([ia[k]], [ib[k]])
            else:
                np.testing.assert_array_equal(ia[k], ib[k], err_msg=k)
