"""Attitude control relative to the orbital frame: laws (18)/(25), (22), (26) of Volosov & Shevchenko (2017).

Kinematic part (18)/(25): the commanded inertial rate ``w_C = S(L) w* + B^T(L) L_S (L_S^T L)``.
Dynamic part (22): ``M_c = -M_g + w x Jw + J dw_C/dt - (1/tau) J (w - w_C)``, after which
``sigma = w - w_C`` obeys ``tau dsigma/dt + sigma = 0``; ``dw_C/dt`` from (26):
``dw_C/dt = -w x (S(L) w*) - 1/2 B^T(L_S) [ (B(L) w_rel)(L_S^T L) + L (L_S^T B(L) w_rel) ]``.

Everything is written here in the observation's quantities. With ``d = conj(L_S) (x) L``,
``B^T(L) L_S = -vec(d)``, ``B^T(L_S) X = vec(conj(L_S) (x) X)`` for any 4-vector ``X`` and
``B(L) w_rel = L (x) (0, w_rel)``:

* ``S(L) w* = w*3 s3`` (``s3`` = third column of ``S(L)``, observation ``[10:13]``);
* ``w_C = w*3 s3 - d0 vec(d)``;  ``sigma = w - w_C = w_rel + d0 vec(d)``;
* ``dw_C/dt = -w x (w*3 s3) - 1/2 [ d0 vec(d (x) (0, w_rel)) - vec(d) (vec(d) . w_rel) ]``;
* ``M_g = 3 mu/R^3 s2 x (J s2)`` (``s2`` observation ``[7:10]``), ``w = w_rel + w*3 s3``.

All are even in ``d``, so the invariant observation suffices (the law reaches the attitude
``S(L_S)``, i.e. the nearer of ``+-L_S``). :func:`commanded_rate` and :func:`commanded_rate_rate`
are checked against a direct implementation of (18)/(26) with the full ``L`` in the tests.

With ``w* = 0`` and no gravity gradient the same law controls the attitude relative to the
inertial frame (Volosov & Shevchenko 2017, after Statement 2), so :class:`OrbitalController` also runs on
``ScAttitude/Reorient-v0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.policy import DEFAULT_CAPACITY_MARGIN, AttitudePolicy, PlantModel, Saturation, WheelArray, cross, qmul
from sc_attitude_env.core import validation as V
from sc_attitude_env.envs.config import Frame

__all__ = ["OrbitalController", "commanded_rate", "commanded_rate_rate", "DEFAULT_TAU", "DEFAULT_GAIN"]

DEFAULT_TAU = 2.0
"""Default rate-loop time constant ``tau`` [s] for the 1 N m bounded envs (Volosov & Shevchenko 2017, E3: 40 s)."""
DEFAULT_GAIN = 0.6
"""Default kinematic gain ``k`` [1/s] of ``w_C`` for the bounded envs (Volosov & Shevchenko 2017: 1)."""


def commanded_rate(d: NDArray, s3: NDArray, wstar3: float, gain: float = 1.0) -> NDArray[np.float64]:
    """``w_C = w*3 s3 - k d0 vec(d)`` (n, 3) [rad/s] in observation terms: Volosov & Shevchenko 2017, eq. (18)/(25).

    ``d`` (n, 4) error quaternion (either sign), ``s3`` (n, 3), ``wstar3`` [rad/s], ``gain`` ``k`` [1/s]
    (the paper has ``k = 1``; a scalar, or (n, 1) per env).
    """
    return wstar3 * s3 - gain * d[:, :1] * d[:, 1:]


def commanded_rate_rate(
    d: NDArray, w_rel: NDArray, s3: NDArray, wstar3: float, gain: float = 1.0
) -> NDArray[np.float64]:
    """``dw_C/dt`` (n, 3) [rad/s^2]: Volosov & Shevchenko 2017, eq. (26) in observation terms (module docstring).

    ``-w x (w*3 s3) - k/2 [ d0 vec(d (x) (0, w_rel)) - vec(d) (vec(d) . w_rel) ]`` with
    ``w = w_rel + w*3 s3``.
    """
    frame_rate = wstar3 * s3
    w = w_rel + frame_rate
    dw = qmul(d, np.concatenate([np.zeros((d.shape[0], 1)), w_rel], axis=1))
    kin = d[:, :1] * dw[:, 1:] - d[:, 1:] * np.sum(d[:, 1:] * w_rel, axis=1, keepdims=True)
    return -cross(w, frame_rate) - 0.5 * gain * kin


class OrbitalController(AttitudePolicy):
    """Volosov & Shevchenko (2017) laws (18), (22), (26): attitude relative to the orbital (or inertial) frame.

    ``M_c = -M_g + w x Jw + J dw_C/dt - (1/tau) J (w - w_C)``, ``w_C = S(L) w* + k B^T(L) L_S (L_S^T L)``,
    saturated per axis at the torque bounds (the law assumes none: with a binding bound the
    rate error no longer decays exactly as ``exp(-t/tau)``).

    Parameters
    ----------
    inertia, max_torque, max_rate : as :class:`~baselines.lyapunov.LyapunovController`.
    wstar3 : float [rad/s]
        Orbital rate ``w*3 = -sqrt(mu/R^3)`` (``config.wstar3``; 0 in the inertial frame).
    gg_coefficient : float [1/s^2]
        ``3 mu / R^3`` if the gravity gradient acts (``config.gg_coefficient``), else 0.
    tau : float > 0 [s]
        Time constant of the rate loop ``tau dsigma/dt + sigma = 0`` (Volosov & Shevchenko 2017, E3: 40 s).
    gain : float > 0 [1/s]
        Kinematic gain ``k`` multiplying ``B^T(L) L_S (L_S^T L)`` in ``w_C`` (the paper has
        ``k = 1``; :meth:`dw_C/dt <commanded_rate_rate>` scales accordingly). Near the target the
        attitude error decays as ``exp(-k t / 2)``; the commanded rate peaks at ``k/2`` rad/s (90 deg).
    frame : ``Frame.ORBITAL`` (13-dim observation with ``s2``, ``s3``) or ``Frame.INERTIAL``
        (7-dim observation; then ``wstar3`` and ``gg_coefficient`` must be 0).
    wheels, capacity_margin : on an env with reaction wheels (``from_env`` fills ``wheels``), the
        law is momentum-aware (docs/SPEC.md 8.6): the kinematic gain ``k`` is scaled per step by
        ``s`` in ``[0, 1]`` so that the commanded rate ``w_C = S(L) w* + s k B^T(L) L_S (L_S^T L)``
        keeps every wheel within ``capacity_margin`` (default 0.9) of its capacity. While the budget
        binds (``s < 1``) the commanded momentum is held at the bound, so ``dw_C/dt`` keeps only
        its frame-rate term (the kinematic term of (26) with ``k`` would accelerate the body past
        the bound); with ``s = 1`` it is (26) exactly.

    Defaults (``tau = 2 s``, ``k = 0.6 1/s``) were tuned on ``ScAttitude/Orbital-v0``
    (``J = diag(40, 20, 30)``, 1 N m per axis, 0.2 s steps, 100 s episodes): all of 100 random
    episodes succeed (mean 24 s, worst 44 s), also on ``ScAttitude/Reorient-v0``. The commanded
    rate then peaks at 0.3 rad/s, and ``tau`` is 10 control steps. The paper's values
    (``tau = 40 s``, ``k = 1``: ``OrbitalController.from_env(env, tau=40, gain=1)``, experiment E3
    without a torque bound) converge in hundreds of seconds, longer than these episodes.
    """

    frames = (Frame.ORBITAL, Frame.INERTIAL)
    momentum_aware = True

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        *,
        wstar3: float = 0.0,
        gg_coefficient: float = 0.0,
        tau: float = DEFAULT_TAU,
        gain: float = DEFAULT_GAIN,
        frame: Frame | str = Frame.ORBITAL,
        saturation: Saturation | str = Saturation.CLIP,
        wheels: WheelArray | None = None,
        capacity_margin: float = DEFAULT_CAPACITY_MARGIN,
    ) -> None:
        super().__init__(inertia, max_torque, max_rate, frame=frame, saturation=saturation)
        self.limit_momentum(wheels, capacity_margin)
        self.tau = V.positive(tau, "tau", unit="[s]")
        self.gain = V.positive(gain, "gain")
        self.wstar3 = V.finite(wstar3, "wstar3", unit="[rad/s]")
        self.gg_coefficient = V.positive(gg_coefficient, "gg_coefficient", allow_zero=True, unit="[1/s^2]")
        if self.frame is Frame.INERTIAL and (self.wstar3 != 0.0 or self.gg_coefficient != 0.0):
            raise ValueError(
                "in the inertial frame wstar3 and gg_coefficient must be 0 (the observation has no s2, s3)"
            )

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Also the orbit (``wstar3``, ``gg_coefficient``) and the frame."""
        args, kwargs = super().plant_arguments(plant)
        return args, {**kwargs, "wstar3": plant.wstar3, "gg_coefficient": plant.gg_coefficient, "frame": plant.frame}

    def torque(self, obs, state, episode_start):
        parts = self.split(obs)
        d, w_rel = parts["d"], parts["w_rel"]
        n = d.shape[0]
        J = self.inertia
        if self.frame is Frame.ORBITAL:
            s2, s3 = parts["s2"], parts["s3"]
        else:
            s2 = s3 = np.zeros((n, 3))
        w = w_rel + self.wstar3 * s3
        gain = gain_ff = self.gain
        if self.momentum is not None:  # scale the kinematic gain: w_C within the wheels' budget (SPEC 8.6)
            frame_rate = self.wstar3 * s3
            scale = self.momentum_scale(parts, w, frame_rate, commanded_rate(d, s3, 0.0, self.gain))[:, None]
            gain = self.gain * scale
            # while the budget binds the commanded momentum is held constant: no relative feedforward
            gain_ff = np.where(scale < 1.0, 0.0, self.gain)
        w_c = commanded_rate(d, s3, self.wstar3, gain)  # Volosov & Shevchenko 2017, eq. (18)/(25)
        dw_c = commanded_rate_rate(d, w_rel, s3, self.wstar3, gain_ff)  # eq. (26)
        m_g = self.gg_coefficient * cross(s2, s2 @ J.T)  # Volosov & Shevchenko 2017, eq. (5)
        # Volosov & Shevchenko 2017, eq. (22)
        m = -m_g + self.gyroscopic(w) + dw_c @ J.T - (w - w_c) @ J.T / self.tau
        return m, None
