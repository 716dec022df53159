"""What rl-baselines3-zoo needs to train the project's agents from ``agents/hyperparams/zoo/*.yml``.

::

    python -m rl_zoo3.train --algo ppo --env ScAttitude/Reorient-v0 --gym-packages sc_attitude_env \\
        -conf agents/hyperparams/zoo/ppo.yml

(from the checkout, so that ``agents`` is importable; ``python -m rl_zoo3.enjoy`` likewise). The zoo
files name these hooks by import path:

* ``policy: agents.zoo.MultiScalePPOPolicy`` / ``agents.zoo.MultiScaleSACPolicy``: SB3's MLP
  policies with :class:`agents.features.MultiScaleExtractor` as their feature layer (the
  ``features: multiscale`` of ``agents/hyperparams/*.yml``; zoo's ``policy_kwargs`` string is
  evaluated where the project's classes are not in scope, a policy class is imported by name);
* ``callback: agents.zoo.RewardCurriculum`` with ``stages: [{at: steps, env_kwargs: {...}}]``:
  the ``curriculum`` of ``agents.train`` (reward weights changed at ``at`` env steps, envs
  restarted, ``VecNormalize`` statistics kept).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnvWrapper
from stable_baselines3.ppo.policies import ActorCriticPolicy
from stable_baselines3.sac.policies import SACPolicy

from agents.features import MultiScaleExtractor

__all__ = ["MultiScalePPOPolicy", "MultiScaleSACPolicy", "RewardCurriculum"]


class MultiScalePPOPolicy(ActorCriticPolicy):
    """``MlpPolicy`` (PPO, A2C) over :class:`~agents.features.MultiScaleExtractor` features."""

    def __init__(self, *args: Any, **kwargs: Any):
        kwargs.setdefault("features_extractor_class", MultiScaleExtractor)
        super().__init__(*args, **kwargs)


class MultiScaleSACPolicy(SACPolicy):
    """SAC's ``MlpPolicy`` over :class:`~agents.features.MultiScaleExtractor` features."""

    def __init__(self, *args: Any, **kwargs: Any):
        kwargs.setdefault("features_extractor_class", MultiScaleExtractor)
        super().__init__(*args, **kwargs)


def _check_stages(stages: Any) -> list[tuple[int, dict[str, Any]]]:
    from agents.callbacks import TRAINING_ONLY_FIELDS

    if not isinstance(stages, list) or not all(isinstance(s, dict) and set(s) == {"at", "env_kwargs"} for s in stages):
        raise ValueError(f"stages must be a list of {{at: steps, env_kwargs: {{...}}}}, got {stages!r}")
    out = []
    for s in sorted(stages, key=lambda s: float(s["at"])):
        bad = sorted(set(s["env_kwargs"]) - TRAINING_ONLY_FIELDS)
        if bad:
            raise ValueError(f"a curriculum may only change {sorted(TRAINING_ONLY_FIELDS)}, got {bad}")
        at = int(float(s["at"]))
        if at <= 0:
            raise ValueError(f"curriculum stage at {at} must be > 0 env steps")
        out.append((at, dict(s["env_kwargs"])))
    return out


class RewardCurriculum(BaseCallback):
    """At each stage's ``at`` (env steps), every training env is rebuilt with ``env_kwargs`` updated.

    The stage switches at the end of the rollout that crosses ``at`` (before that rollout's
    update), as ``agents.train`` does between its ``learn`` calls: each sub-env's attitude env is
    replaced (its wrappers, ``Monitor`` files and the ``VecNormalize`` statistics stay), and all
    episodes restart. Needs a ``DummyVecEnv`` of single envs (rl-zoo's default).
    """

    def __init__(self, stages: list[dict[str, Any]], verbose: int = 1):
        super().__init__(verbose)
        self.stages = _check_stages(stages)
        self.env_kwargs: dict[str, Any] = {}

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        changed = False
        while self.stages and self.num_timesteps >= self.stages[0][0]:
            at, kw = self.stages.pop(0)
            self.env_kwargs.update(kw)
            changed = True
        if changed:
            self._rebuild(self.env_kwargs)

    def _rebuild(self, env_kwargs: dict[str, Any]) -> None:
        venv = self.model.get_env()
        base = venv
        while isinstance(base, VecEnvWrapper):
            base = base.venv
        if not isinstance(base, DummyVecEnv):
            raise TypeError(f"RewardCurriculum needs a DummyVecEnv of single envs, got {type(base).__name__}")
        for env in base.envs:
            outer = env
            while getattr(outer.env, "env", None) is not None:  # down to the wrapper holding the attitude env
                outer = outer.env
            old = outer.env
            outer.env = type(old)(render_mode=old.render_mode, config=old.config, **env_kwargs)
        obs = venv.reset()
        self.model._last_obs = obs
        self.model._last_episode_starts = np.ones((venv.num_envs,), dtype=bool)
        if hasattr(venv, "get_original_obs"):
            self.model._last_original_obs = venv.get_original_obs()
        if self.verbose:
            print(f"[curriculum] from step {self.num_timesteps}: env kwargs {env_kwargs}", flush=True)
