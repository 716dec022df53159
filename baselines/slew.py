"""Eigenaxis slew (Petrov, Bodner & Alekseev 1970) as a policy: a time-optimal or fixed-time schedule with a trim.

At the start of an episode the controller finds, from the observed error quaternion, the body
axis ``e`` and angle ``Phi`` of the shorter rotation from the current to the target attitude
(Petrov, Bodner & Alekseev 1970, eq. 2, from quaternions: ``r = conj(d)``, ``e = vec(r)/|vec(r)|``,
``Phi = 2 atan2(|vec r|, r0)``), plans the rest-to-rest slew about ``e`` with
:func:`baselines.eigenaxis.eigenaxis_min_time` (bang-bang, exact phase-plane schedule, any
inertia; the closed form (29) is the special case one axis binds throughout) or, given a
``duration``, with :func:`baselines.eigenaxis.eigenaxis_fixed_time` (accelerate-coast-brake,
minimum fuel for that time, eq. 32), then plays it with its own clock.

Torque each control step ``[t, t + dt]`` (``w = phidot e``, ``c = J e``, ``g = e x J e``):

* **feedforward**: the step average of the schedule's torque ``M(t) = c phiddot + g phidot^2``
  (Petrov, Bodner & Alekseev 1970, eq. 16), i.e. ``c (phidot(t+dt) - phidot(t))/dt + g mean(phidot^2)`` (4-point
  Gauss): the zero-order hold then delivers the schedule's exact rate change along ``e``, and as
  an average of admissible torques it is admissible;
* **gyroscopic correction**: ``w x Jw - w_ref x J w_ref`` (the schedule compensates only its own);
* **feedback trim**: ``-J (wn^2 theta_err + 2 zeta wn (w - w_ref))`` with ``theta_err = 2 vec(dq)``,
  ``dq = conj(L_ref) (x) L`` the attitude error from the scheduled attitude
  ``L_ref(t) = L_0 (x) (cos(phi(t)/2), e sin(phi(t)/2))`` and ``w_ref = S(dq) phidot(t) e``.
  The open-loop schedule alone drifts (zero-order hold of a time-varying torque, the float32
  observation, torque clipping, any unmodelled initial rate); the trim keeps the body on the
  scheduled path. After ``T`` the reference is the target at rest, so the same terms become a
  Lyapunov-type capture law (law (12) form with gains ``J wn^2`` and ``2 zeta wn J``,
  ``rho = 1``) that holds the target.

The schedule is planned with the bounds reduced to ``torque_margin * max_torque`` (default
95 %) so that the trim has headroom before the per-axis clipping binds, and with the rate
limited to ``rate_margin * max_rate`` (the env fails above ``max_rate``). The slew therefore
takes slightly longer than the exact minimum time with the full bounds
(``eigenaxis_min_time(J, e, Phi, max_torque).time``, the scoring reference); for an
inertia-dominated slew the factor is ``1/sqrt(torque_margin)`` = 1.026.

Valid for **rest-to-rest** manoeuvres in the **inertial** frame (``ScAttitude/Reorient-v0``
with ``initial_rate = 0``): from a non-zero initial rate the trim pulls the body back onto a
path planned from rest, which works for small rates but is not time-optimal.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.eigenaxis import EigenaxisSchedule, eigenaxis_closed_form, eigenaxis_fixed_time, eigenaxis_min_time
from baselines.policy import AttitudePolicy, PlantModel, Saturation, per_env_state
from sc_attitude_env.core import validation as V
from sc_attitude_env.core.quaternion import dcm, quat_canonical, quat_conj, quat_mul
from sc_attitude_env.core.wheels import validate_axes
from sc_attitude_env.envs.config import Frame

__all__ = ["EigenaxisSlewController", "SlewMode", "SlewPlan"]

# Below this angle [rad] there is nothing to slew: only the capture law acts.
_MIN_ANGLE = 1e-8
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


class SlewMode(str, enum.Enum):
    """Which eigenaxis schedule the controller plays."""

    MIN_TIME = "min_time"
    """Bang-bang minimum-time slew (Petrov, Bodner & Alekseev 1970, eqs. 20-29, exact phase-plane schedule)."""
    FIXED_TIME = "fixed_time"
    """Accelerate-coast-brake slew lasting ``duration`` (Petrov, Bodner & Alekseev 1970, eq. 32, minimum fuel)."""


@dataclass
class SlewPlan:
    """One env's plan and clock (an element of the policy ``state``).

    ``d_start`` (4,) error quaternion at the start (canonical); ``axis`` (3,) body axis;
    ``angle`` ``Phi`` [rad]; ``schedule`` the :class:`~baselines.eigenaxis.EigenaxisSchedule`
    (``None`` if ``Phi`` is ~0); ``mode`` the mode actually used (a ``duration`` shorter than the
    minimum time falls back to :attr:`SlewMode.MIN_TIME`); ``t`` the clock [s] (time of the next
    step's start); ``closed_form_time`` [s] the closed form (29) of Petrov, Bodner & Alekseev
    (1970) with the planning bounds when it applies (one axis binds throughout), else ``None``; it
    equals ``duration`` (the exact phase-plane time) to rounding, which the tests check.
    """

    d_start: NDArray[np.float64]
    axis: NDArray[np.float64]
    angle: float
    schedule: EigenaxisSchedule | None
    mode: SlewMode
    t: float = 0.0
    closed_form_time: float | None = field(default=None)

    @property
    def duration(self) -> float:
        """Planned slew time [s] (0 if nothing to slew)."""
        return 0.0 if self.schedule is None else float(self.schedule.time)


class EigenaxisSlewController(AttitudePolicy):
    """Eigenaxis slew of Petrov, Bodner & Alekseev (1970) (minimum time, or fixed time / minimum fuel) with a trim.

    Parameters
    ----------
    inertia : 3 moments or (3, 3) [kg m^2]
        Any SPD inertia (the axis need not be principal).
    max_torque : scalar or (3,) [N m]
        Per-axis bounds ``|M_i| <= M_max,i``.
    max_rate : float [rad/s]
        The env's rate scale and failure bound (``config.max_rate``).
    control_dt : float [s]
        The env's control step: the controller's clock advances by it on every ``predict`` call.
    duration : float [s] or None
        ``None``: minimum-time mode. A number: fixed-time mode (eq. 32); if it is shorter than the
        minimum time (with the reduced bounds) the minimum-time schedule is used instead.
    torque_margin : float in (0, 1]
        The schedule is planned with ``torque_margin * max_torque`` (default 0.95) to leave
        headroom for the trim.
    rate_margin : float in (0, 1]
        The schedule's rate is limited to ``rate_margin * max_rate`` (default 0.9).
    trim_bandwidth : float > 0 [rad/s]
        ``wn`` of the trim and capture law (default 0.5; ``wn * control_dt`` should stay below ~0.3).
    trim_damping : float > 0
        ``zeta`` of the trim and capture law (default 0.9).
    wheel_axes, wheel_capacity, wheel_initial_momentum : reaction wheels (``from_env`` fills them
        from the config of an env with wheels, e.g. ``ScAttitude/ReorientWheels-v0``)
        Spin axes (3, N), capacity ``I_w Omega_max`` [N m s] and momentum at reset (N,) [N m s].
        The schedule then respects the capacity: with the wheels' momenta
        ``h = h_0 - A+ J e phidot`` (a rest-to-rest slew from zero total momentum, allocation by
        the pseudo-inverse) its rate is capped so that ``|h_k| <= capacity_margin * capacity``
        on every wheel. A non-zero total momentum moves between the wheels as the body turns;
        the cap does not model that (it uses the momenta at reset).
    capacity_margin : float in (0, 1]
        Fraction of the capacity the schedule may use (default 0.9).

    The per-env memory is ``state``: an object array ``(n_envs,)`` of :class:`SlewPlan`, created
    at ``episode_start`` (or at the first call, ``state=None``) and advanced one ``control_dt``
    per call. :meth:`plan` computes the plan for an observation without stepping.
    """

    #: the schedule is planned from rest (harnesses skip scenarios with an initial rate).
    rest_to_rest_only = True

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        control_dt: float,
        *,
        duration: float | None = None,
        torque_margin: float = 0.95,
        rate_margin: float = 0.9,
        trim_bandwidth: float = 0.5,
        trim_damping: float = 0.9,
        saturation: Saturation | str = Saturation.CLIP,
        wheel_axes: ArrayLike | None = None,
        wheel_capacity: float | None = None,
        wheel_initial_momentum: ArrayLike | None = None,
        capacity_margin: float = 0.9,
    ) -> None:
        super().__init__(inertia, max_torque, max_rate, frame=Frame.INERTIAL, saturation=saturation)
        self.capacity_margin = V.in_range(capacity_margin, "capacity_margin", 0.0, 1.0, lo_open=True)
        if wheel_capacity is None:
            if wheel_axes is not None or wheel_initial_momentum is not None:
                raise ValueError("wheel_axes and wheel_initial_momentum need wheel_capacity (the wheels' capacity)")
            self.wheel_allocation = None
        else:
            if wheel_axes is None:
                raise ValueError("wheel_axes (3, N) must be given with wheel_capacity")
            A = validate_axes(np.asarray(wheel_axes, dtype=np.float64).T, "wheel_axes")
            self.wheel_capacity = V.positive(wheel_capacity, "wheel_capacity")
            self.wheel_allocation = np.linalg.pinv(A)
            h0 = np.zeros(A.shape[1])
            if wheel_initial_momentum is not None:
                h0 = V.float_array(wheel_initial_momentum, "wheel_initial_momentum", "finite momenta (N,) [N m s]")
                if h0.shape != (A.shape[1],) or not np.all(np.isfinite(h0)):
                    raise ValueError(
                        f"wheel_initial_momentum must be {A.shape[1]} finite momenta (one per wheel) [N m s], "
                        f"got {wheel_initial_momentum!r}"
                    )
            self.wheel_headroom = self.capacity_margin * self.wheel_capacity - np.abs(h0)
            if np.any(self.wheel_headroom <= 0.0):
                raise ValueError(
                    f"wheel_initial_momentum {h0.tolist()} leaves no capacity to slew "
                    f"(capacity_margin * wheel_capacity = {self.capacity_margin * self.wheel_capacity:g} N m s)"
                )

        def number(name: str, value: Any, lo: float, hi: float = math.inf) -> float:
            return V.in_range(value, name, lo, hi, lo_open=True)

        self.control_dt = number("control_dt", control_dt, 0.0)
        self.duration = None if duration is None else number("duration", duration, 0.0)
        self.mode = SlewMode.MIN_TIME if duration is None else SlewMode.FIXED_TIME
        self.torque_margin = number("torque_margin", torque_margin, 0.0, 1.0)
        self.rate_margin = number("rate_margin", rate_margin, 0.0, 1.0)
        self.trim_bandwidth = number("trim_bandwidth", trim_bandwidth, 0.0)
        self.trim_damping = number("trim_damping", trim_damping, 0.0)

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Also the control step (the schedule is played on the env's grid)."""
        args, kwargs = super().plant_arguments(plant)
        if plant.wheel_axes is not None:  # the schedule respects the wheels' capacity
            kwargs = dict(
                kwargs,
                wheel_axes=plant.wheel_axes,
                wheel_capacity=plant.wheel_capacity,
                wheel_initial_momentum=plant.wheel_initial_momentum,
            )
        return (*args, plant.control_dt), kwargs

    def wheel_rate_cap(self, axis: NDArray[np.float64]) -> float:
        """Largest rate [rad/s] about ``axis`` whose body momentum ``J e phidot`` the wheels can
        hold (``inf`` without wheels): ``min_k headroom_k / |(A+ J e)_k|``."""
        if self.wheel_allocation is None:
            return math.inf
        need = np.abs(self.wheel_allocation @ (self.inertia @ axis))
        with np.errstate(divide="ignore"):
            return float(np.min(np.where(need > 0.0, self.wheel_headroom / need, math.inf)))

    # ---------------------------------------------------------------- planning
    @property
    def planning_torque(self) -> NDArray[np.float64]:
        """(3,) bounds the schedule is planned with [N m]."""
        return self.torque_margin * self.max_torque

    def plan(self, observation: ArrayLike) -> SlewPlan:
        """The slew plan for one observation ``(obs_dim,)`` taken at rest at the start of a manoeuvre."""
        obs = np.asarray(observation, dtype=np.float64).reshape(-1)
        if obs.shape != (self.obs_dim,) or not np.all(np.isfinite(obs)):
            raise ValueError(
                f"observation must be {self.obs_dim} finite numbers, got {np.asarray(observation).tolist()}"
            )
        return self._plan(self.split(obs[None, :])["d"][0])

    def _plan(self, d: NDArray[np.float64]) -> SlewPlan:
        d = quat_canonical(d)
        vec = -d[1:]  # r = conj(d): body rotation from the current to the target attitude
        s = float(np.linalg.norm(vec))
        angle = 2.0 * math.atan2(s, float(d[0]))
        if angle < _MIN_ANGLE:
            return SlewPlan(d, np.array([1.0, 0.0, 0.0]), 0.0, None, self.mode)
        axis = vec / s
        mt = self.planning_torque
        rate_cap = min(self.rate_margin * self.max_rate, self.wheel_rate_cap(axis))
        mode = self.mode
        sched = eigenaxis_min_time(self.inertia, axis, angle, mt, max_rate=rate_cap).schedule
        if mode is SlewMode.FIXED_TIME:
            if self.duration is not None and self.duration > sched.time:
                sched = eigenaxis_fixed_time(self.inertia, axis, angle, mt, self.duration, max_rate=rate_cap)
            else:
                mode = SlewMode.MIN_TIME
        closed = None
        if mode is SlewMode.MIN_TIME and sched.peak_rate < rate_cap:
            cf = eigenaxis_closed_form(self.inertia, axis, angle, mt)
            if cf is not None:
                closed = float(cf.time)
        return SlewPlan(d, axis, angle, sched, mode, 0.0, closed)

    # ---------------------------------------------------------------- the law
    def _reference(self, plan: SlewPlan, t: float) -> tuple[NDArray, NDArray, NDArray]:
        """Scheduled error quaternion (4,), body rate (3,) at ``t``, feedforward torque (3,) over ``[t, t+dt]``."""
        if plan.schedule is None:
            return plan.d_start, np.zeros(3), np.zeros(3)
        sch, e, dt = plan.schedule, plan.axis, self.control_dt
        phi = float(sch.phi(t))
        rate = float(sch.rate(t))
        half = 0.5 * phi
        d_ref = quat_mul(plan.d_start, np.concatenate([[math.cos(half)], math.sin(half) * e]))
        # step average of M(t) = c phiddot + g phidot^2 (Petrov, Bodner & Alekseev 1970, eq. 16)
        tg = t + 0.5 * dt * (_GAUSS_X + 1.0)
        mean_s2 = 0.5 * float(np.sum(_GAUSS_W * np.asarray(sch.rate(tg)) ** 2))
        mean_acc = (float(sch.rate(t + dt)) - rate) / dt
        m_ff = sch.c * mean_acc + sch.g * mean_s2
        return d_ref, rate * e, m_ff

    def torque(self, obs, state, episode_start):
        parts = self.split(obs)
        d, w = parts["d"], parts["w_rel"]
        n = d.shape[0]
        plans = per_env_state(state, n, SlewPlan)
        J = self.inertia
        wn, zeta = self.trim_bandwidth, self.trim_damping
        out = np.empty((n, 3))
        for i in range(n):
            if episode_start[i] or plans[i] is None:
                plans[i] = self._plan(d[i])
            plan = plans[i]
            d_ref, w_ref, m_ff = self._reference(plan, plan.t)
            dq = quat_canonical(quat_mul(quat_conj(d_ref), d[i]))  # conj(L_ref) (x) L
            w_ref_b = dcm(dq) @ w_ref
            theta_err = 2.0 * dq[1:]
            m_gyro = np.cross(w[i], J @ w[i]) - np.cross(w_ref_b, J @ w_ref_b)
            m_trim = -J @ (wn * wn * theta_err + 2.0 * zeta * wn * (w[i] - w_ref_b))
            out[i] = m_ff + m_gyro + m_trim
            plans[i] = SlewPlan(
                plan.d_start,
                plan.axis,
                plan.angle,
                plan.schedule,
                plan.mode,
                plan.t + self.control_dt,
                plan.closed_form_time,
            )
        return out, plans
