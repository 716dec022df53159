"""Training on several configs at once: one SB3 ``VecEnv`` over groups of native vector envs.

The native vector env runs one config for all its sub-envs, and some of the robustness effects
are fixed per config (``actuator_lag``, ``actuator_delay``, the sensor grades), not drawn per
episode. :class:`ConcatVecEnv` puts ``k`` SB3 ``VecEnv`` groups (e.g. one native env per lag) side
by side: sub-envs ``0 .. n_0 - 1`` are group 0's, and so on; ``step`` sends each group its slice of
the actions and concatenates what comes back. The ``env_groups`` hyperparameter of
:mod:`agents.train` builds one (a list of ``env_kwargs`` overrides, ``n_envs`` split evenly).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

__all__ = ["ConcatVecEnv", "split_envs"]


def split_envs(n_envs: int, n_groups: int) -> list[int]:
    """``n_envs`` split into ``n_groups`` near-equal counts (the first groups get the remainder)."""
    if n_groups < 1 or n_envs < n_groups:
        raise ValueError(f"need 1 <= number of env groups <= n_envs, got {n_groups} groups for {n_envs} envs")
    q, r = divmod(n_envs, n_groups)
    return [q + (i < r) for i in range(n_groups)]


class ConcatVecEnv(VecEnv):
    """The sub-envs of ``groups`` (SB3 VecEnvs with equal spaces) as one VecEnv, in order."""

    def __init__(self, groups: Sequence[VecEnv]):
        if not groups:
            raise ValueError("ConcatVecEnv needs at least one group")
        first = groups[0]
        for g in groups[1:]:
            if g.observation_space != first.observation_space or g.action_space != first.action_space:
                raise ValueError(
                    f"all env groups must have the same spaces, got {g.observation_space} and {first.observation_space}"
                )
        self.groups = list(groups)
        self._bounds = np.cumsum([0] + [g.num_envs for g in self.groups])
        super().__init__(int(self._bounds[-1]), first.observation_space, first.action_space)

    def _slices(self):
        return [slice(int(a), int(b)) for a, b in zip(self._bounds[:-1], self._bounds[1:])]

    def reset(self):
        obs = [g.reset() for g in self.groups]
        self.reset_infos = [info for g in self.groups for info in g.reset_infos]
        return np.concatenate(obs)

    def step_async(self, actions: np.ndarray) -> None:
        for g, s in zip(self.groups, self._slices()):
            g.step_async(actions[s])

    def step_wait(self):
        out = [g.step_wait() for g in self.groups]
        self.reset_infos = [info for g in self.groups for info in g.reset_infos]
        obs = np.concatenate([o[0] for o in out])
        rewards = np.concatenate([o[1] for o in out])
        dones = np.concatenate([o[2] for o in out])
        infos = [info for o in out for info in o[3]]
        return obs, rewards, dones, infos

    def seed(self, seed: int | None = None) -> list[Any]:
        """Group ``j`` gets ``seed + (index of its first sub-env)``: sub-env ``i`` gets ``seed + i``."""
        out: list[Any] = []
        for g, s in zip(self.groups, self._slices()):
            out += g.seed(None if seed is None else seed + s.start)
        return out

    def close(self) -> None:
        for g in self.groups:
            g.close()

    def _split(self, indices) -> list[tuple[VecEnv, list[int], list[int]]]:
        idx = list(self._get_indices(indices))
        out = []
        for g, s in zip(self.groups, self._slices()):
            mine = [i for i in idx if s.start <= i < s.stop]
            if mine:
                out.append((g, mine, [i - s.start for i in mine]))
        return out

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        res: dict[int, Any] = {}
        for g, glob, loc in self._split(indices):
            res.update(zip(glob, g.get_attr(attr_name, loc)))
        return [res[i] for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for g, _glob, loc in self._split(indices):
            g.set_attr(attr_name, value, loc)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        res: dict[int, Any] = {}
        for g, glob, loc in self._split(indices):
            res.update(zip(glob, g.env_method(method_name, *method_args, indices=loc, **method_kwargs)))
        return [res[i] for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        res: dict[int, bool] = {}
        for g, glob, loc in self._split(indices):
            res.update(zip(glob, g.env_is_wrapped(wrapper_class, loc)))
        return [res[i] for i in self._get_indices(indices)]
