"""Recurrent policies for ``agents.train --algo recurrentppo`` (sb3-contrib's ``RecurrentPPO``; imported
by saved models: keep importable).

:class:`SkipLstmPolicy` is sb3-contrib's ``MlpLstmPolicy`` with a skip connection: the actor's (and
critic's) MLP reads the LSTM output **and** the features of the current observation, so the network
keeps the memoryless MLP's direct view of the observation (the fine-pointing signal, the last
frames of the history) and the LSTM only has to add what the observation lacks (e.g. an integral
over tens of seconds). Hyperparameter ``policy: SkipLstmPolicy`` with ``--algo recurrentppo``.
"""

from __future__ import annotations

from typing import Any

import torch as th
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.torch_layers import MlpExtractor

__all__ = ["POLICIES", "SkipLstmPolicy"]


class SkipLstmPolicy(RecurrentActorCriticPolicy):
    """``MlpLstmPolicy`` whose MLPs read ``concat(lstm output, features)`` (see the module docstring).
    Needs an LSTM for the critic too (``enable_critic_lstm`` true, or ``shared_lstm``)."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        if self.critic is not None:
            raise ValueError("SkipLstmPolicy needs enable_critic_lstm true or shared_lstm true")

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = MlpExtractor(
            self.lstm_output_dim + self.features_dim,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            device=self.device,
        )

    def _process_sequence(self, features, lstm_states, episode_starts, lstm):  # type: ignore[override]
        out, states = RecurrentActorCriticPolicy._process_sequence(features, lstm_states, episode_starts, lstm)
        return th.cat([out, features], dim=1), states


POLICIES = {"SkipLstmPolicy": SkipLstmPolicy}
"""The recurrent policy classes ``policy`` may name beyond sb3-contrib's aliases."""
