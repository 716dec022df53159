"""The minimum-time manoeuvre as a policy: :class:`OptimalSlewController`."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.optimal.problem import OptimalSlew, OptimalSolveError, SlewKind, _as_int, _as_positive, _casadi
from baselines.policy import AttitudePolicy, PlantModel, Saturation, per_env_state
from sc_attitude_env.core.quaternion import IDENTITY, quat_conj, quat_mul
from sc_attitude_env.envs.config import Frame

__all__ = ["OptimalSlewController", "OptimalTrack"]


@dataclass
class OptimalTrack:
    """One env's plan and clock (an element of the policy ``state``).

    ``plan`` the :func:`optimal_grid_slew` from the error quaternion observed at the start;
    ``step`` the number of control steps taken since then (the clock, ``t = step * control_dt``).
    """

    plan: OptimalSlew
    step: int = 0


def _failed_plan(J, mmax, d, w, nsub, reason: str) -> OptimalSlew:
    """A zero-length plan (the controller then only holds), used when the solver fails."""
    problem = {
        "inertia": J,
        "max_torque": mmax,
        "q0": d,
        "qf": IDENTITY.copy(),
        "w0": w,
        "wf": np.zeros(3),
        "n_substeps": nsub,
    }
    return OptimalSlew.zero_length(SlewKind.GRID, problem, eigenaxis_time=None, reference_time=math.nan, status=reason)


class OptimalSlewController(AttitudePolicy):
    """Plays the minimum-time manoeuvre on the env's control grid, with a small feedback trim.

    At the start of an episode it reads the error quaternion ``d`` (canonicalised) and the rate
    ``w`` from the observation and gets (solving, or from the cache) :func:`optimal_grid_slew`
    from ``(d, w)`` to the identity at rest, on the env's ``control_dt`` grid with its
    ``n_substeps``. In the inertial frame the dynamics do not depend on the target attitude
    (``d = conj(L_S) (x) L`` obeys the same kinematics as ``L``), so this is the env's slew.
    At step ``k < K`` the torque is

        M = M_k - J (wn^2 theta_err + 2 zeta wn (w - w_k)),   theta_err = 2 vec(conj(d_k) (x) d)

    with ``(d_k, w_k)`` the planned state: the plan alone reaches the target to solver precision
    in the env (same integrator, same zero-order hold), so the trim only absorbs the float32
    observation and rounding. After the plan (``k >= K``) it holds the target with the capture
    law ``M = w x Jw - J (wn^2 2 sign(d0) vec(d) + 2 zeta wn w)`` (law (12) form). Torques are
    saturated by the base class.

    **Reaction wheels are ignored**: on an env with wheels (``ScAttitude/ReorientWheels-v0``) the
    plan uses the torque bounds only, not the wheels' momentum capacity, so on the largest slews
    it can drive a wheel into its speed limit, where the env cuts that wheel's torque and the plan
    is no longer flown. :class:`~baselines.slew.EigenaxisSlewController` caps its rate to respect
    the capacity.

    Parameters
    ----------
    inertia, max_torque, max_rate : as :class:`~baselines.policy.AttitudePolicy`.
    control_dt : float [s]
        The env's control step (the grid of the plan).
    n_substeps : int
        The env's RK4 steps per control step (the plan is integrated the same way).
    torque_margin : float in [0, 1)
        The plan keeps ``|M_k,i| <= (1 - torque_margin) max_torque_i`` for the trim (default 0:
        the rounding of ``K`` up to a whole step already leaves some).
    rate_margin : float in (0, 1]
        If the unconstrained plan's rate exceeds ``rate_margin * max_rate`` (the env fails above
        ``max_rate``), the plan is re-solved with that bound (default 0.9).
    trim_bandwidth, trim_damping : float > 0
        ``wn`` [rad/s] and ``zeta`` of the trim and of the capture law (defaults 0.5, 0.9, as
        :class:`~baselines.slew.EigenaxisSlewController`).
    n_intervals : int
        Intervals of the free-time reference solve (warm start and ``plan.reference_time``).
    cache : True, a directory, or False
        Disk cache of the plans (see :func:`cache_dir`).

    ``state`` is an object array ``(n_envs,)`` of :class:`OptimalTrack` (plan and clock), created
    at ``episode_start`` (or at the first call, ``state=None``) and advanced one step per call.
    Identical starts reuse the plan (memo in the controller, then the disk cache). Needs CasADi:
    the constructor raises ``ImportError`` with the install hint without it. Inertial frame
    (``ScAttitude/Reorient-v0``); rest-to-rest is the intended use, a non-zero initial rate is
    planned for as well (fixed-time NLP).
    """

    rest_to_rest_only = True

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        control_dt: float,
        n_substeps: int = 2,
        *,
        torque_margin: float = 0.0,
        rate_margin: float = 0.9,
        trim_bandwidth: float = 0.5,
        trim_damping: float = 0.9,
        n_intervals: int = 60,
        cache: bool | str | os.PathLike | None = True,
        saturation: Saturation | str = Saturation.CLIP,
    ) -> None:
        super().__init__(inertia, max_torque, max_rate, frame=Frame.INERTIAL, saturation=saturation)
        _casadi()  # fail at construction, with the install hint, rather than mid-episode
        self.control_dt = _as_positive(control_dt, "control_dt")
        self.n_substeps = _as_int(n_substeps, "n_substeps", 1)
        if not (0.0 <= float(torque_margin) < 1.0):
            raise ValueError(f"torque_margin must be in [0, 1), got {torque_margin!r}")
        self.torque_margin = float(torque_margin)
        if not (0.0 < float(rate_margin) <= 1.0):
            raise ValueError(f"rate_margin must be in (0, 1], got {rate_margin!r}")
        self.rate_margin = float(rate_margin)
        self.trim_bandwidth = _as_positive(trim_bandwidth, "trim_bandwidth")
        self.trim_damping = _as_positive(trim_damping, "trim_damping")
        self.n_intervals = _as_int(n_intervals, "n_intervals", 2)
        self.cache = cache
        self._memo: dict[bytes, OptimalSlew] = {}

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Also the control step and the RK4 sub-steps (the plan is solved on the env's grid)."""
        args, kwargs = super().plant_arguments(plant)
        return (*args, plant.control_dt, plant.n_substeps), kwargs

    # ---------------------------------------------------------------- planning
    def plan(self, observation: ArrayLike) -> OptimalSlew:
        """The grid slew for one observation ``(obs_dim,)`` taken at the start of a manoeuvre."""
        obs = np.asarray(observation, dtype=np.float64).reshape(-1)
        if obs.shape != (self.obs_dim,) or not np.all(np.isfinite(obs)):
            raise ValueError(
                f"observation must be {self.obs_dim} finite numbers, got {np.asarray(observation).tolist()}"
            )
        parts = self.split(obs[None, :])
        return self._plan(parts["d"][0], parts["w_rel"][0])

    def _plan(self, d: NDArray[np.float64], w: NDArray[np.float64]) -> OptimalSlew:
        d = d if d[0] >= 0.0 else -d
        memo = np.concatenate([d, w]).tobytes()
        hit = self._memo.get(memo)
        if hit is not None:
            return hit
        kw = dict(
            dt=self.control_dt,
            n_substeps=self.n_substeps,
            torque_margin=self.torque_margin,
            n_intervals=self.n_intervals,
            cache=self.cache,
        )
        limit = self.rate_margin * self.max_rate
        # Looked up on the package at call time, so that a replaced ``baselines.optimal.optimal_grid_slew``
        # (a test's stand-in, a user's own solver) is the one used.
        from baselines import optimal as package

        optimal_grid_slew = package.optimal_grid_slew
        try:
            plan = optimal_grid_slew(self.inertia, self.max_torque, d, IDENTITY, w, None, **kw)
            if plan.n_intervals and np.max(np.linalg.norm(plan.states[:, 4:7], axis=1)) > limit:
                plan = optimal_grid_slew(self.inertia, self.max_torque, d, IDENTITY, w, None, max_rate=limit, **kw)
        except OptimalSolveError as exc:
            warnings.warn(
                f"OptimalSlewController: {exc}; holding with the capture law instead", RuntimeWarning, stacklevel=4
            )
            plan = _failed_plan(self.inertia, self.max_torque, d, w, self.n_substeps, "Failed")
        self._memo[memo] = plan
        return plan

    # ---------------------------------------------------------------- the law
    def torque(self, obs, state, episode_start):
        parts = self.split(obs)
        d, w = parts["d"], parts["w_rel"]  # inertial frame: w_rel = w
        n = d.shape[0]
        tracks = per_env_state(state, n, OptimalTrack)
        J = self.inertia
        wn, zeta = self.trim_bandwidth, self.trim_damping
        out = np.empty((n, 3))
        for i in range(n):
            if episode_start[i] or tracks[i] is None:
                tracks[i] = OptimalTrack(self._plan(d[i], w[i]), 0)
            plan, k = tracks[i].plan, tracks[i].step
            if k < plan.n_intervals:
                dk, wk = plan.states[k, :4], plan.states[k, 4:]
                e = quat_mul(quat_conj(dk), d[i])
                e = e if e[0] >= 0.0 else -e
                out[i] = plan.torques[k] - J @ (wn * wn * 2.0 * e[1:] + 2.0 * zeta * wn * (w[i] - wk))
            else:
                s = 1.0 if d[i, 0] >= 0.0 else -1.0
                out[i] = self.gyroscopic(w[i][None])[0] - J @ (wn * wn * 2.0 * s * d[i, 1:] + 2.0 * zeta * wn * w[i])
            tracks[i] = OptimalTrack(plan, k + 1)
        return out, tracks

    def __repr__(self) -> str:
        return (
            f"OptimalSlewController(inertia={np.round(self.inertia, 6).tolist()}, "
            f"max_torque={self.max_torque.tolist()}, control_dt={self.control_dt}, n_substeps={self.n_substeps})"
        )
