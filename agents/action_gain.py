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

:func:`scale_policy_mean` multiplies a trained PPO policy's Gaussian mean by a factor in place
(``agents.train --resume ... --resume-action-scale k``): a warm start for a plant whose loop gain
differs from the training one's (measured: the ``ppo_robust.yml`` agent, trained with a 0.2 s
motor lag, holds on lag-free torquers with its commands halved; ``ppo_robust_scaled.yml``).
"""

from __future__ import annotations

import math
from typing import Any

from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy

__all__ = ["GainActorCriticPolicy", "check_action_gain", "scale_policy_mean", "set_policy_std"]


def _number_in(value: Any, name: str, lo: float, hi: float, lo_open: bool = False) -> float:
    """``value`` as a finite float in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``), else ``ValueError``
    naming ``name`` and the range."""
    rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {rng}, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(v) or not ((v > lo if lo_open else v >= lo) and v <= hi):
        raise ValueError(f"{name} must be a number in {rng}, got {value!r}")
    return v


def check_action_gain(value: Any, name: str = "action_gain") -> float:
    """``value`` as a float in [1, 100] (``ValueError`` naming ``name`` otherwise)."""
    return _number_in(value, name, 1.0, 100.0)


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


def scale_policy_mean(model: Any, k: float) -> None:
    """Multiply the Gaussian mean of a PPO ``model``'s policy by ``k`` in (0, 100], in place: the
    actor's output layer (``policy.action_net``, weight and bias) is scaled, so the deterministic
    action is ``clip(k * mu(obs))`` for the model's mean ``mu`` (with an ``action_gain`` ``g``,
    ``clip(k * g * net(obs))``); ``log_std`` and the value network are unchanged. ``ValueError``
    for another ``k`` or a policy without a linear ``action_net`` and a diagonal Gaussian."""
    import torch

    kk = _number_in(k, "the action scale", 0.0, 100.0, lo_open=True)
    policy = getattr(model, "policy", None)
    net = getattr(policy, "action_net", None)
    if not isinstance(net, torch.nn.Linear) or not isinstance(policy.action_dist, DiagGaussianDistribution):
        raise ValueError(
            "the action scale needs a policy with a linear action_net and a diagonal Gaussian (PPO MlpPolicy)"
        )
    with torch.no_grad():
        net.weight.mul_(kk)
        if net.bias is not None:
            net.bias.mul_(kk)


def set_policy_std(model: Any, std: float) -> None:
    """Set the Gaussian's standard deviation of a PPO ``model``'s policy to ``std`` in (0, 1] on
    every action entry, in place (``policy.log_std = log(std)``): a trained PPO policy's noise has
    shrunk (measured: 0.03 for the ``ppo_robust.yml`` agent at 4M steps, against the 0.61 it
    starts from), and a resumed run then explores little and its log-prob gradients scale with
    ``1/std**2``. ``ValueError`` for another ``std`` or a policy without a state-independent ``log_std``."""
    import torch

    s = _number_in(std, "the policy std", 0.0, 1.0, lo_open=True)
    log_std = getattr(getattr(model, "policy", None), "log_std", None)
    if not isinstance(log_std, torch.nn.Parameter):
        raise ValueError("the policy std needs a policy with a state-independent log_std (PPO MlpPolicy)")
    with torch.no_grad():
        log_std.fill_(math.log(s))
