"""Training-side reward shaping: a per-step time cost and potential-based shaping, as a VecEnv wrapper.

The env's own reward (``-(w_a theta/pi + w_r |w_rel|/max_rate + w_u sum|u_i|/3)`` per step, a
success bonus and a failure penalty) rewards a small integrated error, not a short slew: near the
target the per-step angle cost is tiny (``1/180`` per step at 1 deg), so a policy loses almost
nothing by creeping into the tolerance. A minimum-time objective is a constant cost per step until
success. :class:`ShapedRewardVecEnv` adds, on top of the env's reward,

    r' = r - time_cost + gamma * Phi(s') - Phi(s),
    Phi(s) = -(angle_potential * theta / pi + rate_potential * |w_rel| / max_rate),

plus, with ``time_to_go_potential = k > 0``, the term ``-k T_go(s) / control_dt`` in ``Phi``:
``T_go`` is the minimum time of a rest-to-rest bang-bang slew of a double integrator from the
state (:func:`time_to_go`), so that ``-k T_go / dt`` estimates the remaining time cost in steps
(``k = time_cost`` makes the shaped per-step reward about 0 along a bang-bang slew),

with ``Phi = 0`` on terminal states (success or failure; Ng, Harada & Russell 1999: the shaping
term then changes no policy's ranking, so the optimum of ``r - time_cost`` is kept).

On wheel envs ``wheel_momentum_cost = c > 0`` adds a per-step cost (not potential-based: it does
change the optimum, towards slews that keep every wheel below ``wheel_momentum_margin`` ``m`` of its
capacity, as the momentum-aware baselines do, docs/SPEC.md 8.6)::

    r' -= c * max(0, (max_k |Omega_k| / Omega_max - m) / (1 - m)),

read from the observation's ``wheel_momentum`` entries (the current frame). Why: with wheels the
body rate cannot reach the env's failure bound (``max_rate`` 1 rad/s needs ~40 N m s about body x;
the pyramid's wheels hold ~18.5), so an early policy that spins the wheels up to their speed limit
is never stopped by the failure penalty that teaches PPO to bound the rate on Reorient-v0; it
tumbles at ~25 deg/s with its wheels saturated for the whole episode. Measured (seed 0,
ppo_time.yml, 32 native envs): ``wheels=pyramid`` 0 % success and 116 deg mean final error at 0.8M
steps; the same with ten times the wheel capacity learnt (2.9 deg at 0.8M steps), as did
Reorient-v0 (100 % at 0.5M); ``agents/hyperparams/ppo_robust.yml`` has the runs.

``action_rate_cost = c > 0`` adds a per-step cost on the change of the (clipped, normalised)
command, ``r' -= c * mean_i |a_i(t) - a_i(t-1)| / 2`` (:func:`action_rate`; none on an episode's
first step). Not potential-based either: it penalises chatter at the torque bound, which a motor
lag filters out in training but the lag-free torquers of the robustness classes do not.

With the env's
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

__all__ = [
    "SHAPING_KEYS",
    "ShapedRewardVecEnv",
    "TimeToGo",
    "check_shaping",
    "potential",
    "time_to_go",
    "wheel_momentum_excess",
    "action_rate",
]

SHAPING_KEYS = (
    "time_cost",
    "angle_potential",
    "rate_potential",
    "time_to_go_potential",
    "wheel_momentum_cost",
    "wheel_momentum_margin",
    "action_rate_cost",
)
"""Keys of the ``reward_shaping`` hyperparameter (all >= 0, default 0; ``wheel_momentum_margin`` in
[0, 1), default 0.8)."""

WHEEL_MOMENTUM_MARGIN = 0.8
"""Default ``wheel_momentum_margin``: the wheel cost starts at 0.8 of capacity (the momentum-aware
baselines' ``capacity_margin`` is 0.9)."""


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
        if k == "wheel_momentum_margin" and not x < 1.0:
            raise ValueError(f"reward_shaping.wheel_momentum_margin must be in [0, 1), got {v!r}")
        out[k] = x
    return out


_D, _RATE = CORE_OBSERVATION.error_quaternion, CORE_OBSERVATION.rate  # first in every env's observation


def wheel_momentum_excess(obs: np.ndarray, wheels: slice, margin: float) -> np.ndarray:
    """``max(0, (max_k |obs[wheels]_k| - margin) / (1 - margin))``: (n, obs_dim) -> (n,), 0 below
    ``margin`` of the capacity, 1 at the capacity (entries ``Omega_k / Omega_max``)."""
    s = np.max(np.abs(np.asarray(obs, dtype=np.float64)[:, wheels]), axis=1)
    return np.maximum(s - margin, 0.0) / (1.0 - margin)


def action_rate(action: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """``mean_i |a_i - a'_i| / 2``: (n, 3), (n, 3) -> (n,), the change of the normalised command
    between two control steps, 0 for a held command, 1 for a full-range reversal on every axis."""
    return np.mean(np.abs(np.asarray(action, np.float64) - np.asarray(previous, np.float64)), axis=1) / 2.0


def potential(obs: np.ndarray, angle_potential: float, rate_potential: float) -> np.ndarray:
    """``Phi(obs)``: (n, obs_dim) -> (n,), from the error quaternion and the scaled rate entries."""
    obs = np.asarray(obs, dtype=np.float64)
    d = obs[:, _D]
    vn = np.linalg.norm(d[:, 1:], axis=1)
    theta = 2.0 * np.arctan2(vn, np.abs(d[:, 0]))  # [0, pi], either quaternion sign
    rate = np.minimum(np.linalg.norm(obs[:, _RATE], axis=1), 1.0)  # |w_rel| / max_rate
    return -(angle_potential * theta / math.pi + rate_potential * rate)


class TimeToGo:
    """The env constants :func:`time_to_go` needs, from an env config (``inertia`` 3 principal
    moments or a 3x3 matrix, of which the diagonal is used; ``max_torque``; ``max_rate``;
    ``success_angle``)."""

    def __init__(self, cfg: Any):
        j = np.asarray(cfg.inertia, dtype=np.float64)
        self.inertia = np.diag(j).copy() if j.shape == (3, 3) else j.reshape(3)
        self.max_torque = np.asarray(cfg.max_torque, dtype=np.float64).reshape(3)
        self.max_rate = float(cfg.max_rate)
        self.success_angle = float(cfg.success_angle)


def time_to_go(obs: np.ndarray, c: TimeToGo) -> np.ndarray:
    """Estimated time to the target [s] from the observation: (n, obs_dim) -> (n,).

    About the error axis ``e`` (from the error quaternion) the attainable angular acceleration,
    gyroscopic terms neglected, is ``a = min_i M_i / (J_i |e_i|)``; with the angle to go
    ``x = max(theta - success_angle / 2, 0)`` and the closing rate ``v = -e . w_rel``, the
    double integrator's minimum time to ``x = v = 0`` is ``(2 sqrt(a x + v^2/2) - v) / a`` when it
    can stop in time (``v^2 <= 2 a x`` or ``v < 0``), else ``(v + 2 sqrt(v^2/2 - a x)) / a`` (brake,
    overshoot, come back); the rate across the axis adds ``|w_perp| / min_i(M_i / J_i)``. A
    heuristic, not the true minimum time (which nutates): any potential keeps the optimum.
    """
    obs = np.asarray(obs, dtype=np.float64)
    d = obs[:, _D]
    sgn = np.where(d[:, 0] < 0.0, -1.0, 1.0)
    vec = d[:, 1:] * sgn[:, None]
    vn = np.linalg.norm(vec, axis=1)
    theta = 2.0 * np.arctan2(vn, np.abs(d[:, 0]))
    e = vec / np.maximum(vn, 1e-12)[:, None]
    w = obs[:, _RATE] * c.max_rate
    a_min = float(np.min(c.max_torque / c.inertia))
    a = np.min(c.max_torque / (c.inertia * np.maximum(np.abs(e), 1e-9)), axis=1)
    a = np.where(vn > 1e-12, a, a_min)
    x = np.maximum(theta - 0.5 * c.success_angle, 0.0)
    along = np.sum(e * w, axis=1)
    v = -along  # closing rate
    perp = np.linalg.norm(w - along[:, None] * e, axis=1)
    stop = (v <= 0.0) | (v * v <= 2.0 * a * x)
    t_stop = (2.0 * np.sqrt(np.maximum(a * x + 0.5 * v * v, 0.0)) - v) / a
    t_over = (v + 2.0 * np.sqrt(np.maximum(0.5 * v * v - a * x, 0.0))) / a
    return np.where(stop, t_stop, t_over) + perp / a_min


class ShapedRewardVecEnv(VecEnvWrapper):
    """``r - time_cost + gamma Phi(s') - Phi(s)`` (module docstring); observations unchanged.

    Goes under ``VecNormalize`` and over ``VecMonitor`` (the logged episode returns stay the env's
    own). ``gamma``: the learner's discount (the shaping term must use the same one).
    ``time_to_go_potential`` needs the env's config (``venv.get_attr("config")``) and its
    ``control_dt``.
    """

    def __init__(
        self,
        venv: VecEnv,
        gamma: float,
        time_cost: float = 0.0,
        angle_potential: float = 0.0,
        rate_potential: float = 0.0,
        time_to_go_potential: float = 0.0,
        wheel_momentum_cost: float = 0.0,
        wheel_momentum_margin: float = WHEEL_MOMENTUM_MARGIN,
        action_rate_cost: float = 0.0,
    ):
        super().__init__(venv)
        check_shaping(
            {
                "time_cost": time_cost,
                "angle_potential": angle_potential,
                "rate_potential": rate_potential,
                "time_to_go_potential": time_to_go_potential,
                "wheel_momentum_cost": wheel_momentum_cost,
                "wheel_momentum_margin": wheel_momentum_margin,
                "action_rate_cost": action_rate_cost,
            }
        )
        if not 0.0 < gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {gamma!r}")
        self.gamma = float(gamma)
        self.time_cost = float(time_cost)
        self.angle_potential = float(angle_potential)
        self.rate_potential = float(rate_potential)
        self.time_to_go_potential = float(time_to_go_potential)
        self._tgo: TimeToGo | None = None
        self._dt = 1.0
        if self.time_to_go_potential > 0.0:
            cfg = venv.get_attr("config")[0]
            self._tgo, self._dt = TimeToGo(cfg), float(cfg.control_dt)
        self.wheel_momentum_cost = float(wheel_momentum_cost)
        self.wheel_momentum_margin = float(wheel_momentum_margin)
        self._wheels: slice | None = None
        if self.wheel_momentum_cost > 0.0:
            from sc_attitude_env.envs.layout import observation_layout

            cfg = venv.get_attr("config")[0]
            if not cfg.n_wheels:
                raise ValueError("reward_shaping.wheel_momentum_cost needs an env with wheels (wheels != 'none')")
            self._wheels = observation_layout(cfg).slice("wheel_momentum")
        self.action_rate_cost = float(action_rate_cost)
        self._prev_action: np.ndarray | None = None  # None: no step yet (or reset)
        self._action: np.ndarray | None = None
        self._fresh = np.ones(self.num_envs, dtype=bool)  # first step of an episode: no rate cost
        self._phi = np.zeros(self.num_envs)

    def step_async(self, actions: np.ndarray) -> None:
        self._action = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1).copy()
        self.venv.step_async(actions)

    def _potential(self, obs: np.ndarray) -> np.ndarray:
        phi = np.zeros(len(obs))
        if self.angle_potential != 0.0 or self.rate_potential != 0.0:
            phi += potential(obs, self.angle_potential, self.rate_potential)
        if self._tgo is not None:
            phi -= self.time_to_go_potential * time_to_go(obs, self._tgo) / self._dt
        return phi

    def reset(self):
        obs = self.venv.reset()
        self._phi = self._potential(obs)
        self._fresh[:] = True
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
        if self._wheels is not None:  # the state reached by this step (the last one where done)
            reached = obs.copy()
            for i in np.flatnonzero(dones):
                final = infos[i].get("terminal_observation")
                if final is not None:
                    reached[i] = final
            shaped = shaped - self.wheel_momentum_cost * wheel_momentum_excess(
                reached, self._wheels, self.wheel_momentum_margin
            )
        if self.action_rate_cost > 0.0 and self._action is not None:
            prev = self._action if self._prev_action is None else self._prev_action
            rate = action_rate(self._action, prev)
            rate[self._fresh] = 0.0
            shaped = shaped - self.action_rate_cost * rate
            self._prev_action = self._action
            self._fresh = np.asarray(dones, dtype=bool).copy()
        self._phi = phi_obs
        return obs, shaped.astype(np.float32), dones, infos
