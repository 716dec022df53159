"""stable-baselines3 ``VecEnv`` over the native vector env: SB3 trains on the batch directly.

``PPO("MlpPolicy", Sb3VecEnv("ScAttitude/Reorient-v0", n_envs=16))``, or
``make_sb3_vec_env(env_id, n_envs, seed)`` (adds ``VecMonitor`` for episode statistics, as SB3's
own ``make_vec_env`` adds ``Monitor``); ``VecNormalize`` and the other SB3 wrappers go on top.

This module is the only place that imports stable-baselines3 (it is an optional dependency, the
``train`` extra); the core library never imports it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

try:
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor
    from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvObs, VecEnvStepReturn
except ImportError as exc:  # pragma: no cover - depends on the install
    raise ImportError("sc_attitude_env.sb3 needs stable-baselines3: pip install 'sc-attitude-env[train]'") from exc

from gymnasium.vector import AutoresetMode

from sc_attitude_env.envs.vector import AttitudeVectorEnv

__all__ = ["Sb3VecEnv", "make_sb3_vec_env"]

_SPECIAL_INFO = ("final_obs", "final_info")


def _info_rows(info: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """Batched Gymnasium ``info`` (dict of arrays with ``_k`` masks) -> one dict per sub-env.

    Scalars become Python ``float``/``bool`` (as the single env's info), vectors row views.
    """
    keys = [k for k in info if not k.startswith("_") and k not in _SPECIAL_INFO]
    if not keys:
        return [{} for _ in range(n)]
    cols = [_column(info[k], n) for k in keys]
    rows = [dict(zip(keys, values)) for values in zip(*cols)]
    for k in keys:  # a nested dict (Robust-v0's reset ``episode_params``): only the rows it was given for
        if isinstance(info[k], dict) and f"_{k}" in info:
            for i in np.flatnonzero(~np.asarray(info[f"_{k}"], dtype=bool)):
                del rows[i][k]
    if "non_finite_state" in info:  # as the single env: the key only where it happened
        for i in np.flatnonzero(~info["_non_finite_state"]):
            del rows[i]["non_finite_state"]
    return rows


def _column(value: Any, n: int) -> list[Any]:
    """One batched info entry -> its ``n`` per-sub-env values (nested dicts row by row)."""
    if isinstance(value, dict):
        return _info_rows(value, n)
    return value.tolist() if value.ndim == 1 else list(value)


class Sb3VecEnv(VecEnv):
    """SB3 ``VecEnv`` whose sub-envs are the rows of one native :class:`AttitudeVectorEnv`.

    Behaves as ``DummyVecEnv`` over ``gym.make(env_id)`` single envs, value for value:
    ``reset()`` returns the observations only (seeds from :meth:`seed`, used once, sub-env ``i``
    getting ``seed + i``); ``step`` returns ``(obs, rewards float32, dones, infos)`` with
    ``infos[i]`` the single env's info plus ``"TimeLimit.truncated"`` (truncated and not
    terminated) and, when the episode ended, ``"terminal_observation"``; the sub-env is then
    already reset (its reset info in ``reset_infos[i]``).

    ``env``: an env id (then ``n_envs`` and ``**kwargs`` go to ``gym.make_vec``, with
    ``autoreset_mode="SameStep"``) or a native vector env in ``SameStep`` mode.
    From an env id the native env is made with ``info_mode="full"``; ``info_mode="minimal"`` (a
    ``make_vec`` keyword) keeps only ``is_success``/``is_failure`` in ``infos``, which is cheaper
    for many envs.

    Attributes (:meth:`get_attr`) are those of the native env, shared by all sub-envs, except
    ``observation_space``/``action_space`` (the single spaces) and ``np_random`` (per sub-env);
    :meth:`set_attr` and :meth:`env_method` act on the whole batch, so they require all indices
    (``env_method("render")`` returns the images of the requested sub-envs).
    """

    def __init__(self, env: str | AttitudeVectorEnv, n_envs: int | None = None, **kwargs: Any):
        if isinstance(env, str):
            kwargs.setdefault("autoreset_mode", AutoresetMode.SAME_STEP)
            kwargs.setdefault("info_mode", "full")  # infos as DummyVecEnv's, value for value
            env = gym.make_vec(env, num_envs=1 if n_envs is None else n_envs, **kwargs)
        elif kwargs or n_envs not in (None, getattr(env, "num_envs", None)):
            raise ValueError("pass n_envs and make_vec keywords only with an env id, not with a vector env")
        native = getattr(env, "unwrapped", env)
        if not isinstance(native, AttitudeVectorEnv) or env is not native:
            raise ValueError(f"env must be an env id or an unwrapped AttitudeVectorEnv, got {env!r}")
        if native.autoreset_mode is not AutoresetMode.SAME_STEP:
            raise ValueError(
                f"the vector env must use autoreset_mode='SameStep' (SB3 expects same-step resets; pass an env id "
                f"to get it, or make the env with autoreset_mode='SameStep'), got {native.autoreset_mode.value!r}"
            )
        if not native.copy:
            raise ValueError("the vector env must return fresh arrays (copy=True): SB3 keeps the last observation")
        self.venv = native
        self._actions: np.ndarray | None = None
        super().__init__(native.num_envs, native.single_observation_space, native.single_action_space)
        self.metadata = {**self.metadata, "render_fps": native.metadata.get("render_fps")}

    # -- VecEnv API ------------------------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        n = self.num_envs
        seeds = list(self._seeds)
        if not any(self._options):
            obs, info = self.venv.reset(seed=seeds)
        else:  # per-sub-env options: one masked reset each (rare, e.g. evaluation suites)
            for i in range(n):
                mask = np.zeros(n, dtype=np.bool_)
                mask[i] = True
                # each call returns every row's current observation and info (only the masks differ)
                obs, info = self.venv.reset(seed=seeds, options={**self._options[i], "reset_mask": mask})
        self.reset_infos = _info_rows(info, n)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, info = self.venv.step(actions)
        n = self.num_envs
        infos = _info_rows(info, n)
        dones = terminated | truncated
        time_limit = (truncated & ~terminated).tolist()
        if "final_obs" in info:
            final_obs = info["final_obs"]
            final_rows = _info_rows(info["final_info"], n)
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = infos[i]
                infos[i] = final_rows[i]
                infos[i]["terminal_observation"] = final_obs[i]
        for i in range(n):
            infos[i]["TimeLimit.truncated"] = time_limit[i]
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds ``seed + i`` for the next :meth:`reset` (random if None), as ``DummyVecEnv``."""
        return super().seed(seed)

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.venv.render_mode != "rgb_array":
            warnings.warn(
                f"The render mode is {self.venv.render_mode}, but get_images() needs `rgb_array`.",
                stacklevel=2,
            )
            return [None] * self.num_envs
        return list(self.venv.render())

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        values = self.venv.get_attr(attr_name)  # AttributeError if absent (has_attr relies on it)
        return [values[i] for i in self._get_indices(indices)]

    def _require_all(self, indices: VecEnvIndices, what: str) -> list[int]:
        idx = list(self._get_indices(indices))
        if sorted(idx) != list(range(self.num_envs)):
            raise ValueError(f"{what} acts on the whole native batch: pass indices=None (all), got {indices!r}")
        return idx

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._require_all(indices, f"set_attr({attr_name!r})")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        if method_name == "render":
            idx = list(self._get_indices(indices))
            images = self.venv.render()
            return [None if images is None else images[i] for i in idx]
        if method_name == "get_wrapper_attr":
            return self.get_attr(*method_args, indices=indices)
        idx = self._require_all(indices, f"env_method({method_name!r})")
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def make_sb3_vec_env(
    env_id: str = "ScAttitude/Reorient-v0",
    n_envs: int = 1,
    seed: int | None = None,
    *,
    monitor: bool = True,
    **kwargs: Any,
) -> VecEnv:
    """SB3 ``VecEnv`` of ``n_envs`` native sub-envs of ``env_id`` (kwargs: ``gym.make_vec`` keywords).

    ``seed``: sub-env ``i`` gets ``seed + i`` at the first ``reset()``. ``monitor``: wrap in
    ``VecMonitor`` (episode return/length in ``infos[i]["episode"]``, logged by SB3), as SB3's
    ``make_vec_env`` wraps each single env in ``Monitor``.
    """
    venv: VecEnv = Sb3VecEnv(env_id, n_envs=n_envs, **kwargs)
    if seed is not None:
        venv.seed(seed)
    if monitor:
        venv = VecMonitor(venv)
    return venv
