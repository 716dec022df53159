"""RLlib policies behind the ``predict`` protocol, and what training with RLlib shares with scoring.

An RLlib checkpoint written by ``python -m agents.train --engine rllib`` (see
:mod:`agents.rllib_train`) is scored like any SB3 model: ``python -m agents.evaluate --policy
runs/<run>/checkpoint`` (or the run folder). :class:`RLlibPolicy` restores the checkpoint's RL
module only (no Ray cluster is started), applies the same observation features as training
(:func:`multiscale_features`, named in the checkpoint's ``policy.yml``) and returns the mean of
the action distribution (deterministic), clipped to the action bounds ``[-1, 1]``.

Ray is imported lazily: this module imports without it; loading a checkpoint without Ray raises
:class:`RLlibMissing` with the install hint.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "INSTALL_HINT",
    "POLICY_FILE",
    "RLlibMissing",
    "RLlibPolicy",
    "multiscale_features",
    "find_checkpoint",
    "is_rllib_checkpoint",
    "require_ray",
]

INSTALL_HINT = (
    "Ray RLlib is not installed. Install the optional extra, in its own venv since ray[rllib] pins "
    "gymnasium 1.2.2: python3 -m venv .venv-ray && . .venv-ray/bin/activate && pip install torch==2.13.0 "
    '&& pip install -e ".[all,distributed]"'
)

POLICY_FILE = "policy.yml"
"""Written into every checkpoint by the RLlib trainer: ``algo``, ``env_id``, ``env_kwargs``,
``features`` (and its ``features_kwargs``), so that a copied checkpoint scores on its own."""

DEFAULT_GAINS = (10.0, 100.0)


class RLlibMissing(ImportError):
    """Ray RLlib is needed but not installed (the message has the install command)."""


def require_ray() -> Any:
    """Import ``ray`` (with RLlib) or raise :class:`RLlibMissing` with :data:`INSTALL_HINT`."""
    try:
        import ray
        import ray.rllib  # noqa: F401
    except ImportError as exc:
        raise RLlibMissing(f"{INSTALL_HINT} ({exc})") from None
    return ray


def multiscale_features(obs: np.ndarray, gains: Sequence[float] = DEFAULT_GAINS) -> np.ndarray:
    """``obs -> concat(obs, tanh(g_1 obs), tanh(g_2 obs), ...)`` along the last axis, float32.

    The same numbers, in the same order, as :class:`agents.features.MultiScaleExtractor` (the SB3
    feature layer): for each observation component ``o_j`` its scaled copies ``tanh(g_k o_j)``
    follow one another.
    """
    obs = np.asarray(obs, dtype=np.float32)
    g = np.asarray(gains, dtype=np.float32)
    scaled = np.tanh(obs[..., None] * g).reshape(*obs.shape[:-1], obs.shape[-1] * g.size)
    return np.concatenate([obs, scaled], axis=-1).astype(np.float32, copy=False)


def multiscale_space(space: Any, gains: Sequence[float] = DEFAULT_GAINS) -> Any:
    """The observation space after :func:`multiscale_features` (``Box(-1, 1)``, float32)."""
    import gymnasium as gym

    n = int(space.shape[0]) * (1 + len(gains))
    return gym.spaces.Box(-1.0, 1.0, (n,), np.float32)


def is_rllib_checkpoint(path: str | Path) -> bool:
    """True for an RLlib algorithm checkpoint folder or a run folder holding one (``checkpoint/``)."""
    return find_checkpoint(path, strict=False) is not None


def find_checkpoint(path: str | Path, strict: bool = True) -> Path | None:
    """The checkpoint folder of ``path``: itself if it holds ``rllib_checkpoint.json``, else its
    ``checkpoint/`` (a run folder of ``agents.train --engine rllib``). None (or ``ValueError`` if
    ``strict``) otherwise."""
    p = Path(path)
    for cand in (p, p / "checkpoint"):
        if (cand / "rllib_checkpoint.json").is_file():
            return cand
    if strict:
        raise ValueError(f"{path} is not an RLlib checkpoint (no rllib_checkpoint.json in it or in its checkpoint/)")
    return None


def _read_policy_file(ckpt: Path) -> dict[str, Any]:
    import yaml

    f = ckpt / POLICY_FILE
    data = yaml.safe_load(f.read_text()) if f.is_file() else None
    return data if isinstance(data, dict) else {}


class RLlibPolicy:
    """An RLlib RL module behind SB3's ``predict(obs, state, episode_start, deterministic)``.

    ``module``: an RLlib ``RLModule`` (torch); ``features``: None or ``"multiscale"`` (applied to
    the observation first, as during training). Observations ``(obs_dim,)`` or ``(n, obs_dim)``;
    actions float32 of the matching shape, in ``[-1, 1]``. ``deterministic=True`` (what the harness
    uses) returns the distribution's deterministic action (the mean of PPO's Gaussian, SAC's
    squashed mean); ``False`` samples.
    """

    def __init__(
        self,
        module: Any,
        features: str | None = None,
        features_kwargs: dict[str, Any] | None = None,
        name: str = "rllib",
    ):
        if features not in (None, "multiscale"):
            raise ValueError(f"features must be None or 'multiscale', got {features!r}")
        self.module = module
        self.name = name
        self.features = features
        self.gains = tuple((features_kwargs or {}).get("gains", DEFAULT_GAINS))
        self._dist_cls = module.get_inference_action_dist_cls()
        self._exploration_dist_cls = module.get_exploration_action_dist_cls()

    @classmethod
    def from_checkpoint(cls, path: str | Path, name: str | None = None) -> RLlibPolicy:
        """Restore the default module of an algorithm checkpoint (or of a run folder's ``checkpoint/``)."""
        require_ray()
        from ray.rllib.core import COMPONENT_LEARNER, COMPONENT_LEARNER_GROUP, COMPONENT_RL_MODULE, DEFAULT_MODULE_ID
        from ray.rllib.core.rl_module.rl_module import RLModule

        ckpt = find_checkpoint(path)
        module_dir = ckpt / COMPONENT_LEARNER_GROUP / COMPONENT_LEARNER / COMPONENT_RL_MODULE / DEFAULT_MODULE_ID
        if not module_dir.is_dir():
            raise ValueError(f"{ckpt}: no RL module {DEFAULT_MODULE_ID!r} in the checkpoint (looked in {module_dir})")
        module = RLModule.from_checkpoint(module_dir)
        meta = _read_policy_file(ckpt)
        label = name or (ckpt.parent.name if ckpt.name == "checkpoint" else ckpt.name)
        policy = cls(module, meta.get("features"), meta.get("features_kwargs"), label)
        policy.meta = meta
        policy.checkpoint = ckpt
        return policy

    @property
    def observation_shape(self) -> tuple[int, ...]:
        """Shape of the env observation the policy takes (before its features)."""
        n = int(self.module.observation_space.shape[0])
        return (n // (1 + len(self.gains)),) if self.features else (n,)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        import torch
        from ray.rllib.core.columns import Columns

        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        batch = obs[None] if single else obs
        if self.features == "multiscale":
            batch = multiscale_features(batch, self.gains)
        with torch.no_grad():
            t = torch.from_numpy(np.ascontiguousarray(batch))
            if deterministic:
                out = self.module.forward_inference({Columns.OBS: t})
                dist = self._dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS]).to_deterministic()
            else:
                out = self.module.forward_exploration({Columns.OBS: t})
                dist = self._exploration_dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS])
            action = dist.sample().numpy()
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state
