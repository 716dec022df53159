"""Quaternion PID: the Lyapunov law (12) of Volosov & Shevchenko (2017) plus integral action with anti-windup.

A proportional-derivative law on the quaternion error leaves a constant disturbance torque
``M_d`` uncompensated: near the target law (12) is ``M_c = -alpha vec(d) - K w`` with
``vec(d) ~ theta/2``, so it settles at ``theta_ss = 2 |M_d| / alpha`` off (1.24 deg for 5 % of a
1 N m bound on every axis at the default ``alpha = 8 N m``: outside a 1 deg tolerance). The
integral of the error removes that offset (Wie 2008, section 7.3; Markley & Crassidis 2014,
section 7.5):

    M_c = -alpha e + rho w x Jw - K w - K_i z,    z = integral of e dt,    e = sign(d0) vec(d)

with two standard anti-windup measures so that the integral cannot spoil a large slew:

* **conditional integration**: ``z`` integrates only while the error angle is below
  ``integral_zone`` (default 3 deg: the last of the approach and the hold) and is frozen otherwise;
  on an axis whose commanded torque is saturated in the direction the integral would push it
  further, that axis does not integrate;
* **clamping**: ``|K_i z_i| <= integral_limit * M_max,i`` (default 0.25 of the bound: a fault or
  a disturbance larger than that is not the integrator's job).

The same torque bounds (per-axis saturation) and the same P and D gains as
:class:`~baselines.lyapunov.LyapunovController`. Stability of the linearised loop per axis
``J theta''' + K theta'' + (alpha/2) theta' + (K_i/2) theta = 0`` (Routh) needs
``K_i < K alpha / J``: 2.7 N m/s for ``J = 60 kg m^2`` (the largest moment of the ``inertia``
robustness suite). An actuator that delivers a fraction ``a`` of the command scales ``alpha``
and ``K`` by ``a`` and ``K_i`` by ``a``: the bound becomes ``K_i < a K alpha / J``, 1.2 N m/s at
``a = 0.3`` and ``J = 40 kg m^2``. The default ``K_i = 0.5 N m/s`` keeps a margin of 2.4 there
(with ``K_i = 1`` two of the ten ``authority`` slews at 0.3 never settle) and rejects a constant
disturbance with a time constant of about ``alpha / K_i = 16 s``. Tuned on the first 10 ``slew``
scenarios (zone 3 or 5 deg, ``K_i`` 0.5, 1 or 2): with these defaults the nominal settle time is
0.98 of law (12)'s and a bias of 5 % or 10 % of the bound on every axis is held 30 s inside
1 deg (law (12) settles 1.24 deg off at 5 %); zone 5 deg with ``K_i = 2`` overshoots (1.42 of
law (12)'s settle time), as does a 10 deg zone with ``K_i = 1`` (1.49).

The integral is the policy ``state`` (``(n_envs, 3)``, ``z`` [s]), reset by ``episode_start``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.lyapunov import DEFAULT_ALPHA, DEFAULT_K, DEFAULT_RHO, _QuaternionFeedback
from baselines.policy import DEFAULT_CAPACITY_MARGIN, PlantModel, Saturation, WheelArray
from sc_attitude_env.core import validation as V

__all__ = ["QuaternionPIDController", "DEFAULT_KI", "DEFAULT_INTEGRAL_ZONE", "DEFAULT_INTEGRAL_LIMIT"]

DEFAULT_KI = 0.5
"""Integral gain ``K_i`` [N m / s] (see the module docstring for the stability bound)."""
DEFAULT_INTEGRAL_ZONE = math.radians(3.0)
"""Error angle [rad] below which the integral runs (conditional integration). It must exceed the
offset ``2 asin(|M_d| / alpha)`` that law (12) leaves: 3 deg covers ``|M_d| <= 0.21 N m`` (21 %
of a 1 N m bound) at the default ``alpha``."""
DEFAULT_INTEGRAL_LIMIT = 0.25
"""Largest integral torque as a fraction of each axis's bound (clamping)."""


def _number(name: str, value: Any, lo: float, hi: float = math.inf, *, open_lo: bool = True) -> float:
    """A finite real number in ``(lo, hi]`` (``[lo, hi]`` without ``open_lo``): the shared check
    (strings and booleans are not read as numbers)."""
    return V.in_range(value, name, lo, hi, lo_open=open_lo)


class QuaternionPIDController(_QuaternionFeedback):
    """Law (12) with integral action and anti-windup (see the module docstring).

    Parameters
    ----------
    inertia, max_torque, max_rate, alpha, K, rho, saturation : as :class:`~baselines.lyapunov.LyapunovController`.
    control_dt : float > 0 [s]
        The env's control step (the integration step of ``z``).
    ki : float >= 0 [N m / s]
        Integral gain (0: law (12) exactly; see the stability bound above).
    integral_zone : float in (0, pi] [rad]
        Error angle below which the integral runs.
    integral_limit : float in [0, 1]
        Clamp of ``|K_i z_i|`` as a fraction of ``M_max,i``.
    wheels, capacity_margin : the momentum limit on an env with wheels (as
        :class:`~baselines.lyapunov.LyapunovController`; ``from_env`` fills ``wheels``).
    """

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        control_dt: float,
        *,
        alpha: float = DEFAULT_ALPHA,
        K: ArrayLike = DEFAULT_K,
        rho: float = DEFAULT_RHO,
        ki: float = DEFAULT_KI,
        integral_zone: float = DEFAULT_INTEGRAL_ZONE,
        integral_limit: float = DEFAULT_INTEGRAL_LIMIT,
        saturation: Saturation | str = Saturation.CLIP,
        wheels: WheelArray | None = None,
        capacity_margin: float = DEFAULT_CAPACITY_MARGIN,
    ) -> None:
        super().__init__(
            inertia,
            max_torque,
            max_rate,
            alpha=alpha,
            K=K,
            rho=rho,
            saturation=saturation,
            wheels=wheels,
            capacity_margin=capacity_margin,
        )
        self.control_dt = _number("control_dt", control_dt, 0.0)
        self.ki = _number("ki", ki, 0.0, open_lo=False)
        self.integral_zone = _number("integral_zone", integral_zone, 0.0, math.pi)
        self.integral_limit = _number("integral_limit", integral_limit, 0.0, 1.0, open_lo=False)

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Also the control step (the integration step of ``z``)."""
        args, kwargs = super().plant_arguments(plant)
        return (*args, plant.control_dt), kwargs

    def torque(self, obs: NDArray[np.float64], state: Any, episode_start: NDArray[np.bool_]):
        parts = self.split(obs)
        d, w = parts["d"], parts["w_rel"]
        n = d.shape[0]
        z = np.zeros((n, 3)) if state is None else np.array(state, dtype=np.float64)
        if z.shape != (n, 3) or not np.all(np.isfinite(z)):
            raise ValueError(f"state must be None or the (n_envs, 3) array returned by predict, got shape {z.shape}")
        z[episode_start] = 0.0
        h = np.where(d[:, 0] >= 0.0, 1.0, -1.0)  # sign(L_S^T L), sign(0) = +1 (law 12)
        e = h[:, None] * d[:, 1:]
        m = self.law(e, w, parts) - self.ki * z
        # anti-windup: integrate near the target only, not into a saturated axis, and clamp
        angle = 2.0 * np.arctan2(np.linalg.norm(d[:, 1:], axis=1), np.abs(d[:, 0]))
        pushes_deeper = (np.abs(m) >= self.max_torque) & (np.sign(m) == -np.sign(e))
        run = (angle < self.integral_zone)[:, None] & ~pushes_deeper
        z_next = np.where(run, z + self.control_dt * e, z)
        if self.ki > 0.0:
            zmax = self.integral_limit * self.max_torque / self.ki
            z_next = np.clip(z_next, -zmax, zmax)
        return m, z_next
