"""Lyapunov attitude controllers of Volosov & Shevchenko (2017) in the inertial frame: law (12) and law (14).

Notation (SPEC section 4): target ``L_S``, attitude ``L``, error quaternion
``d = conj(L_S) (x) L`` (the observation's ``[0:4]``), so that ``L_S^T L = d0`` and
``B^T(L) L_S = -(d1, d2, d3) = -vec(d)``. With these identities

* law (12): ``M_c = alpha B^T(L) L_S sign(L_S^T L) - M_g + rho w x Jw - K w``
  ``= -alpha sign(d0) vec(d) - M_g + rho w x Jw - K w``;
* law (14) for any target: ``M_c = alpha B^T(L) L_S - M_g + rho w x Jw - K w = -alpha vec(d) - ...``.

Law (12) is even in ``d`` (``sign(d0) vec(d)`` does not change under ``d -> -d``), so the env's
default invariant observation (canonical ``d0 >= 0``) suffices and the law reduces to
``-alpha vec(d_canonical)``: it turns the body the shorter way to the nearer of ``+-L_S``.
Law (14) is odd in ``d``: it drives the propagated quaternion to ``+L_S`` and so from
``d0 < 0`` turns the long way round (unwinding); it needs the signed quaternion
(``obs_mode="signed"``).

In the inertial frame of this package the gravity-gradient torque is zero (``M_g = 0``), and the
rates in the observation are the inertial rates ``w``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.policy import DEFAULT_CAPACITY_MARGIN, AttitudePolicy, Saturation, WheelArray, as_gain_matrix
from sc_attitude_env.core import validation as V
from sc_attitude_env.envs.config import Frame, ObsMode

__all__ = ["LyapunovController", "UnwindingController", "DEFAULT_ALPHA", "DEFAULT_K", "DEFAULT_RHO"]

DEFAULT_ALPHA = 8.0
"""Default attitude gain ``alpha`` [N m] (tuned on ``ScAttitude/Reorient-v0``, see :class:`LyapunovController`)."""
DEFAULT_K = 20.0
"""Default rate gain ``K`` [N m s] (``K I``)."""
DEFAULT_RHO = 1.0
"""Default gyroscopic compensation ``rho`` (full compensation, as in all experiments of Volosov & Shevchenko 2017)."""


class _QuaternionFeedback(AttitudePolicy):
    """``M_c = -alpha h vec(d) + rho w x Jw - K w`` with the branch sign ``h`` chosen by a subclass.

    Momentum-aware on an env with wheels (``wheels``, docs/SPEC.md 8.6): the law is written as a
    rate loop ``M_c = -K (w - s w_c) + rho w x Jw``, ``w_c = -alpha K^-1 h vec(d)`` (the same law
    for ``s = 1``), and ``s`` in ``[0, 1]`` scales the commanded rate down so that the wheels'
    momenta stay within ``capacity_margin`` of their capacity (:class:`~baselines.policy.MomentumBudget`).
    """

    momentum_aware = True

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        *,
        alpha: float = DEFAULT_ALPHA,
        K: ArrayLike = DEFAULT_K,
        rho: float = DEFAULT_RHO,
        saturation: Saturation | str = Saturation.CLIP,
        wheels: WheelArray | None = None,
        capacity_margin: float = DEFAULT_CAPACITY_MARGIN,
    ) -> None:
        super().__init__(inertia, max_torque, max_rate, frame=Frame.INERTIAL, saturation=saturation)
        self.alpha = V.positive(alpha, "alpha", unit="[N m]")
        self.K = as_gain_matrix(K, "K")
        self.rho = V.in_range(rho, "rho", 0.0, 1.0)
        self.limit_momentum(wheels, capacity_margin)

    def law(self, vec_d: NDArray[np.float64], w: NDArray[np.float64], parts: dict | None = None) -> NDArray[np.float64]:
        """``-alpha vec_d + rho w x Jw - K w`` (n, 3) [N m]; ``vec_d`` already carries the branch sign.
        With a momentum limit, ``-K (w - s w_c) + rho w x Jw`` (class docstring; ``parts`` from
        :meth:`split` gives the wheels' momenta)."""
        if self.momentum is None:
            return -self.alpha * vec_d + self.rho * self.gyroscopic(w) - w @ self.K.T
        w_c = np.linalg.solve(self.K, -self.alpha * vec_d.T).T  # the rate the PD law drives to
        s = self.momentum_scale(parts or {}, w, None, w_c)
        return self.rho * self.gyroscopic(w) - (w - s[:, None] * w_c) @ self.K.T


class LyapunovController(_QuaternionFeedback):
    """Volosov & Shevchenko (2017) law (12): reaches the nearer of ``+-L_S`` (no unwinding), inertial frame.

    ``M_c = -alpha sign(d0) vec(d) + rho w x Jw - K w`` (``M_g = 0`` in the inertial frame),
    saturated per axis at the torque bounds.

    Parameters
    ----------
    inertia : 3 moments or (3, 3) [kg m^2]; max_torque : scalar or (3,) [N m];
    max_rate : [rad/s], the env's rate scale (``config.max_rate``).
    alpha : float > 0 [N m]
        Attitude gain (Volosov & Shevchenko 2017: 5 in E1, 3 in E2).
    K : scalar, 3 diagonal values or (3, 3) SPD [N m s]
        Rate gain (Volosov & Shevchenko 2017: ``30 I``).
    rho : float in [0, 1]
        Fraction of the gyroscopic torque ``w x Jw`` compensated (Volosov & Shevchenko 2017: 1).
    hysteresis : float in [0, 1)
        Width ``delta`` of a hysteresis on the sign (SPEC section 7; Mayhew, Sanfelice & Teel 2011):
        the branch sign ``h`` is kept in the policy ``state`` and flips only when
        ``h d0 < -delta`` along the continuous quaternion path. ``0`` (default) is law (12)
        exactly (memoryless, ``state`` is ``None``). A positive width removes the chattering of
        the discontinuous sign at ``d0 = 0`` under measurement noise; the price is that
        from ``|d0| < delta`` the body may keep turning the longer way (at most ``2 arcsin(delta)``
        beyond 180 deg).
    saturation : :class:`~baselines.policy.Saturation`
        Per-axis clipping (default) or direction-preserving scaling of an excessive demand.
    wheels : :class:`~baselines.policy.WheelArray` or None
        On an env with reaction wheels (``from_env`` fills it from the config): the law becomes
        momentum-aware (docs/SPEC.md 8.6): ``M_c = -K (w - s w_c) + rho w x Jw`` with the PD law's
        rate command ``w_c = -alpha K^-1 sign(d0) vec(d)`` scaled by ``s`` in ``[0, 1]`` so that no
        wheel is asked for more than ``capacity_margin`` of its capacity (``s = 1``: law (12)
        exactly). Near 180 deg the unlimited law commands ``alpha/K = 0.4`` rad/s, 16 N m s about
        the 40 kg m^2 axis, twice what a ReorientWheels-v0 wheel holds.
    capacity_margin : float in (0, 1]
        Fraction of the wheels' capacity the commanded rate may use (default 0.9).

    Hysteresis and the invariant observation: the env's default observation is canonical
    (``d0 >= 0``), so the branch is tracked by lifting: each step the sign of the observed ``d``
    is chosen to continue the previous one (``d . d_prev >= 0``), which reconstructs the
    propagated quaternion up to one overall sign (valid while the body turns less than 180 deg
    per control step). With ``obs_mode="signed"`` the lifting is the identity. The memory per env
    is ``state[i] = (h, d_prev)`` (n, 5), reset by ``episode_start``.

    Default gains (``alpha = 8 N m``, ``K = 20 I N m s``, ``rho = 1``) were tuned on
    ``ScAttitude/Reorient-v0`` (``J = diag(40, 20, 30)``, 1 N m per axis, ``control_dt = 0.2 s``)
    by a grid over ``alpha in [1, 24]``, ``K in [5, 40]``, minimising the mean time to success
    over 50 random episodes: all 50 succeed (mean 24 s, worst 31 s; the eigenaxis minimum time
    of a 180 deg turn about the 40 kg m^2 axis is 22.4 s). In a large turn the torques saturate
    and ``-K w`` brakes the body before it overshoots; near the target the closed loop per axis
    is ``J theta'' = -(alpha/2) theta - K theta'`` with damping ratio 0.8-1.1 for these inertias,
    well sampled at 0.2 s (``K dt / J <= 0.2``). The paper's values (``alpha = 5``, ``K = 30``)
    also succeed on all 50 but take 2.5 times longer (mean 58 s).
    """

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        *,
        alpha: float = DEFAULT_ALPHA,
        K: ArrayLike = DEFAULT_K,
        rho: float = DEFAULT_RHO,
        hysteresis: float = 0.0,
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
        try:
            self.hysteresis = float(hysteresis)
        except (TypeError, ValueError):
            raise ValueError(f"hysteresis must be a number in [0, 1), got {hysteresis!r}") from None
        if not 0.0 <= self.hysteresis < 1.0:
            raise ValueError(f"hysteresis must be a number in [0, 1), got {hysteresis!r}")

    def torque(self, obs, state, episode_start):
        parts = self.split(obs)
        d, w = parts["d"], parts["w_rel"]
        if self.hysteresis == 0.0:
            h = np.where(d[:, 0] >= 0.0, 1.0, -1.0)  # sign(L_S^T L), sign(0) = +1 (Volosov & Shevchenko 2017, eq. 10)
            return self.law(h[:, None] * d[:, 1:], w, parts), None
        n = d.shape[0]
        mem = np.zeros((n, 5)) if state is None else np.array(state, dtype=np.float64)
        if mem.shape != (n, 5) or not np.all(np.isfinite(mem)):
            raise ValueError(f"state must be None or the (n_envs, 5) array returned by predict, got shape {mem.shape}")
        prev = mem[:, 1:5]
        # Lifting: continue the previous quaternion (no-op in obs_mode="signed").
        flip = ~episode_start & (np.sum(d * prev, axis=1) < 0.0)
        d = np.where(flip[:, None], -d, d)
        h = np.where(episode_start, np.where(d[:, 0] >= 0.0, 1.0, -1.0), mem[:, 0])
        h = np.where(h * d[:, 0] < -self.hysteresis, -h, h)  # hysteretic sign (SPEC section 7)
        mem[:, 0] = h
        mem[:, 1:5] = d
        return self.law(h[:, None] * d[:, 1:], w, parts), mem


class UnwindingController(_QuaternionFeedback):
    """Volosov & Shevchenko (2017) law (14) (Wie, Weiss & Arapostathis 1989) generalised to any target: shows unwinding.

    ``M_c = alpha B^T(L) L_S - M_g + rho w x Jw - K w = -alpha vec(d) + rho w x Jw - K w``,
    with the *signed* error quaternion ``d`` (no sign choice). The law drives ``d`` to
    ``+(1, 0, 0, 0)``, i.e. the propagated quaternion to ``+L_S``: from ``d0 < 0`` it turns the
    body the long way round (up to 360 deg) although ``-L_S`` is the same attitude.

    The law depends on the quaternion's sign, not only on the attitude, so it needs the env
    created with ``obs_mode="signed"`` (:attr:`required_env_kwargs`):
    ``gym.make("ScAttitude/Reorient-v0", obs_mode="signed")``; :meth:`from_env` raises
    ``ValueError`` otherwise. On the default invariant observation (``d0 >= 0``) it would
    coincide with :class:`LyapunovController`. Parameters as :class:`LyapunovController` (no
    hysteresis); memoryless (``state`` is ``None``).
    """

    required_env_kwargs = {"obs_mode": ObsMode.SIGNED.value}

    def torque(self, obs, state, episode_start):
        parts = self.split(obs)
        return self.law(parts["d"][:, 1:], parts["w_rel"], parts), None
