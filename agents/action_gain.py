"""A PPO policy whose Gaussian mean is multiplied by a gain before SB3 clips it to the action box
(imported by saved models: keep importable).

The env's action is ``Box(-1, 1, (3,))``, the torque command over its per-axis bound; SB3 samples
``a ~ N(mu, sigma)`` and clips ``a`` to the box, and the deterministic action (the one the scoring
harness flies) is ``clip(mu)``. A minimum-time slew with per-axis bounds rides the corners of the
torque box (all three axes saturated for most of the slew), so the mean has to sit at or beyond
``+-1`` on every axis. :class:`GainActorCriticPolicy` computes ``mu = action_gain * net(obs)``:
with ``action_gain = g > 1`` the network output has to reach only ``+-1/g`` to saturate, and the
deterministic action is ``clip(g * net(obs), -1, 1)``, a saturating map with slope ``g`` (a gain
before the clip). ``sigma`` (``exp(log_std)``, ``log_std_init``) stays in the env's action units.

The gain is part of the policy (a constructor argument saved in the model zip), so a model
trained with it is scored by ``python -m agents.evaluate`` like any SB3 model, with no extra flag;
the env, its action space and its reward are unchanged. Train with the hyperparameter
``action_gain: g`` (:mod:`agents.train`; PPO only: SAC squashes its actions with tanh).
"""

from __future__ import annotations

import math
from typing import Any

from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy

__all__ = ["GainActorCriticPolicy", "check_action_gain"]


def check_action_gain(value: Any, name: str = "action_gain") -> float:
    """``value`` as a float in [1, 100] (``ValueError`` naming ``name`` otherwise)."""
    try:
        g = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in [1, 100], got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(g) or not 1.0 <= g <= 100.0:
        raise ValueError(f"{name} must be a number in [1, 100], got {value!r}")
    return g


class GainActorCriticPolicy(ActorCriticPolicy):
    """SB3's ``ActorCriticPolicy`` (``MlpPolicy``) with the Gaussian mean ``action_gain * action_net(latent)``.

    Only for a ``Box`` action space with a diagonal Gaussian (``use_sde`` False); ``action_gain``
    in [1, 100] (1: exactly ``MlpPolicy``).
    """

    def __init__(self, *args: Any, action_gain: float = 1.0, **kwargs: Any):
        self.action_gain = check_action_gain(action_gain)
        super().__init__(*args, **kwargs)
        if not isinstance(self.action_dist, DiagGaussianDistribution):
            raise ValueError(
                f"action_gain needs a Box action space with a diagonal Gaussian (use_sde false), "
                f"got {type(self.action_dist).__name__}"
            )

    def _get_action_dist_from_latent(self, latent_pi: Any) -> Distribution:
        mean_actions = self.action_gain * self.action_net(latent_pi)
        return self.action_dist.proba_distribution(mean_actions, self.log_std)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["action_gain"] = self.action_gain
        return data
