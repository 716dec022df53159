"""Policy feature extractors for the attitude envs (imported by saved models: keep importable).

The observation is already in [-1, 1], but the fine-pointing signal is tiny: at the default
tolerance (1 deg, 0.5 deg/s) the error-quaternion vector part is ``sin(0.5 deg) ~ 0.0087`` and the
scaled rate ``0.0087``. :class:`MultiScaleExtractor` gives the network the same observation at
several gains, squashed by ``tanh``, so that both the slew (large errors) and the hold (errors
near 0) are resolved without the network having to learn very large first-layer weights.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

__all__ = ["MultiScaleExtractor"]


class MultiScaleExtractor(BaseFeaturesExtractor):
    """``obs -> concat(obs, tanh(g_1 obs), ..., tanh(g_k obs))``.

    obs: (batch, n) in [-1, 1]; output (batch, n * (1 + len(gains))). No trainable parameters.
    """

    def __init__(self, observation_space: gym.spaces.Box, gains: Sequence[float] = (10.0, 100.0)):
        n = int(observation_space.shape[0])
        super().__init__(observation_space, features_dim=n * (1 + len(gains)))
        self.register_buffer("gains", torch.as_tensor(list(gains), dtype=torch.float32))

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        scaled = torch.tanh(observations.unsqueeze(-1) * self.gains)  # (batch, n, k)
        return torch.cat([observations, scaled.flatten(1)], dim=1)
