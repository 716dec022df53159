"""RLlib connector pieces of the RLlib trainer (imports Ray: load only with the ``[distributed]`` extra).

:class:`MultiScaleObservation` is the env-to-module connector that gives RLlib's default RL
module the same input as the SB3 agents' feature layer (:class:`agents.features.MultiScaleExtractor`):
``concat(obs, tanh(10 obs), tanh(100 obs))``. It runs inside every env runner and is saved with
the checkpoint; :class:`agents.rllib_policy.RLlibPolicy` applies the same function when scoring.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ray.rllib.connectors.env_to_module.observation_preprocessor import SingleAgentObservationPreprocessor

from agents.rllib_policy import DEFAULT_GAINS, multiscale_features, multiscale_space

__all__ = ["MultiScaleObservation"]


class MultiScaleObservation(SingleAgentObservationPreprocessor):
    """``obs -> agents.rllib_policy.multiscale_features(obs, gains)`` for every new observation."""

    def __init__(self, *args: Any, gains: Sequence[float] = DEFAULT_GAINS, **kwargs: Any):
        self.gains = tuple(float(g) for g in gains)
        super().__init__(*args, **kwargs)

    def recompute_output_observation_space(self, input_observation_space, input_action_space):
        return multiscale_space(input_observation_space, self.gains)

    def preprocess(self, observation, episode):
        return multiscale_features(observation, self.gains)
