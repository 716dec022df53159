"""Training-side reward shaping: a per-step time cost and potential-based shaping, as a VecEnv wrapper.

The env's own reward (``-(w_a theta/pi + w_r |w_rel|/max_rate + w_u sum|u_i|/3)`` per step, a
success bonus and a failure penalty) rewards a small integrated error, not a short slew: near the
target the per-step angle cost is tiny (``1/180`` per step at 1 deg), so a policy loses almost
nothing by creeping into the tolerance. A minimum-time objective is a constant cost per step until
success. :class:`ShapedRewardVecEnv` adds, on top of the env's reward,

    r' = r - time_cost + gamma * Phi(s') - Phi(s),
    Phi(s) = -(angle_potential * theta / pi + rate_potential * |w_rel| / max_rate),

with ``Phi = 0`` on terminal states (success or failure; Ng, Harada & Russell 1999: the shaping
term then changes no policy's ranking, so the optimum of ``r - time_cost`` is kept). With the env's
``reward_angle = reward_rate = 0`` (config fields, set through ``env_kwargs``) the training
objective is the minimum time to success plus ``reward_torque`` times the fuel proxy.

``theta`` and ``|w_rel|`` are read from the observation (both envs start with the error quaternion
``d`` and the relative rate scaled by ``max_rate``; SPEC section 4), so the wrapper needs no info
keys and works over any SB3 VecEnv of these envs. It is a training-only wrapper: the evaluation
(the scoring harness) always scores the env's own suites, never the shaped reward.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from sc_attitude_env.envs.layout import CORE_OBSERVATION

__all__ = ["SHAPING_KEYS", "ShapedRewardVecEnv", "check_shaping", "potential"]

SHAPING_KEYS = ("time_cost", "angle_potential", "rate_potential")
"""Keys of the ``reward_shaping`` hyperparameter (all >= 0, default 0)."""


def check_shaping(spec: Any) -> dict[str, float]:
    """``reward_shaping`` mapping -> validated floats (raises ``ValueError`` naming the bad key)."""
    if spec is None:
        return {}
    if not isinstance(spec, dict):
        raise ValueError(f"reward_shaping must be a mapping with keys {SHAPING_KEYS}, got {spec!r}")
    bad = sorted(set(spec) - set(SHAPING_KEYS))
    if bad:
        raise ValueError(f"reward_shaping: unknown key(s) {bad}; valid: {', '.join(SHAPING_KEYS)}")
    out = {}
    for k, v in spec.items():
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"reward_shaping.{k} must be a finite number >= 0, got {v!r}") from None
        if not math.isfinite(x) or x < 0.0:
            raise ValueError(f"reward_shaping.{k} must be a finite number >= 0, got {v!r}")
        out[k] = x
    return out


_D, _RATE = CORE_OBSERVATION.error_quaternion, CORE_OBSERVATION.rate  # first in every env's observation


def potential(obs: np.ndarray, angle_potential: float, rate_potential: float) -> np.ndarray:
    """``Phi(obs)``: (n, obs_dim) -> (n,), from the error quaternion and the scaled rate entries."""
    obs = np.asarray(obs, dtype=np.float64)
    d = obs[:, _D]
    vn = np.linalg.norm(d[:, 1:], axis=1)
    theta = 2.0 * np.arctan2(vn, np.abs(d[:, 0]))  # [0, pi], either quaternion sign
    rate = np.minimum(np.linalg.norm(obs[:, _RATE], axis=1), 1.0)  # |w_rel| / max_rate
    return -(angle_potential * theta / math.pi + rate_potential * rate)


class ShapedRewardVecEnv(VecEnvWrapper):
    """``r - time_cost + gamma Phi(s') - Phi(s)`` (module docstring); observations unchanged.

    Goes under ``VecNormalize`` and over ``VecMonitor`` (the logged episode returns stay the env's
    own). ``gamma``: the learner's discount (the shaping term must use the same one).
    """

    def __init__(
        self,
        venv: VecEnv,
        gamma: float,
        time_cost: float = 0.0,
        angle_potential: float = 0.0,
        rate_potential: float = 0.0,
    ):
        super().__init__(venv)
        check_shaping({"time_cost": time_cost, "angle_potential": angle_potential, "rate_potential": rate_potential})
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma!r}")
        self.gamma = float(gamma)
        self.time_cost = float(time_cost)
        self.angle_potential = float(angle_potential)
        self.rate_potential = float(rate_potential)
        self._phi = np.zeros(self.num_envs)

    def _potential(self, obs: np.ndarray) -> np.ndarray:
        if self.angle_potential == 0.0 and self.rate_potential == 0.0:
            return np.zeros(len(obs))
        return potential(obs, self.angle_potential, self.rate_potential)

    def reset(self):
        obs = self.venv.reset()
        self._phi = self._potential(obs)
        return obs

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        phi_obs = self._potential(obs)  # where done: the next episode's first observation
        phi_next = phi_obs.copy()
        for i in np.flatnonzero(dones):
            final = infos[i].get("terminal_observation")
            truncated = infos[i].get("TimeLimit.truncated", False)
            # terminal state (success or failure): Phi = 0; time limit: the last state's own potential
            phi_next[i] = self._potential(final[None])[0] if truncated and final is not None else 0.0
        shaped = rewards - self.time_cost + self.gamma * phi_next - self._phi
        self._phi = phi_obs
        return obs, shaped.astype(np.float32), dones, infos
