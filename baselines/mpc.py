"""Nonlinear model-predictive control on the nominal rigid-body model (CasADi/IPOPT).

At every control step the controller solves, from the observed error quaternion ``d`` and rate
``w`` (inertial frame, rest-to-rest or not), a finite-horizon optimal control problem of the
*nominal* model (the env's public config: inertia and torque bounds; it never sees a
perturbation), applies the first torque for one control step and re-solves at the next
(receding horizon):

    minimise  sum_k dt_k (q_att |vec d_k|^2 + q_rate |w_k|^2 + r |M_k / M_max|^2)
              + q_final (|vec d_N|^2 + |w_N|^2)
    subject to  d_{k+1}, w_{k+1} = RK4 of  d' = d (x) (0, w)/2,  J w' = M - w x Jw  over dt_k,
                |M_i,k| <= M_max,i,   |w_i,k| <= rate_limit,   (d_0, w_0) = observed

with multiple shooting on a non-uniform grid: the first interval is the env's control step
(so the applied torque is exactly the solved one over its interval), the remaining
``n_intervals - 1`` are ``interval`` seconds each (default 9 x 2 s: an 18.2 s horizon, about
the duration of a 180 deg slew of the default spacecraft). Each solve is warm-started from the
previous solution shifted by one interval (states, controls and multipliers) - the per-env
``state`` of the policy. ``|vec d|^2 = sin^2(theta/2)`` is even in ``d``, so the controller
turns the shorter way to the nearer of ``+-L_S`` (no unwinding).

The compute time of every solve is recorded (``solve_times``); the harness reports every policy's
compute time per control step. Tuned on ``slew-000..002`` (``q_rate`` 20, 2 or 0.5; horizons
20 x 1 s, 12 x 1.6 s, 10 x 2 s): settle 1.25-1.41 x the true minimum time with these defaults
(1.67-2.04 with ``q_rate = 20``); a median 20-25 ms per solve on a loaded 2-core machine (load 6-7),
hence scored on a stated subset of each suite (:data:`MPC_SUBSET`, :data:`MPC_ROBUST_SUBSET`) and only when asked for
(``--policy all`` or ``--policy mpc``). CasADi's SQP with ``qrqp`` was tried: 12 ms median but
500 ms at the 95th percentile and a diverged solve, so IPOPT it is.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.policy import DEFAULT_CAPACITY_MARGIN, AttitudePolicy, PlantModel, Saturation, WheelArray
from sc_attitude_env.core import validation as V

__all__ = ["MPCController", "MPCPlan", "MPC_ROBUST_SUBSET", "MPC_SUBSET"]

MPC_SUBSET = 5
"""Slews per nominal suite the harness scores the MPC on: scenarios whose index (the last three
digits of the name) is below this: ``slew-000..004``."""
MPC_ROBUST_SUBSET = 2
"""Slews per robustness suite the harness scores the MPC on: slews 000 and 001 at every severity
(6 of 30 episodes per class; the nine classes at about 20-40 ms per step would otherwise take most
of an hour on 2 shared cores)."""


def _casadi():
    import casadi

    return casadi


MAX_INTERVALS = 1000
"""Largest ``n_intervals`` (the NLP has 10 variables per interval)."""
MAX_INTERVAL = 100.0
"""Largest ``interval`` [s]: each is integrated in RK4 steps of at most 0.5 s (symbolic, at build)."""


@dataclass
class MPCPlan:
    """One env's warm start: the last solution (``x`` primal, ``lam_g``, ``lam_x`` multipliers)."""

    x: NDArray[np.float64]
    lam_g: NDArray[np.float64]
    lam_x: NDArray[np.float64]


class MPCController(AttitudePolicy):
    """Receding-horizon nonlinear MPC on the nominal model (see the module docstring).

    Rest-to-rest scenarios only in the harness (:attr:`rest_to_rest_only`; it works from any
    state, but is scored on the subset :data:`MPC_SUBSET` of the slews).

    Parameters
    ----------
    inertia, max_torque, max_rate : the nominal plant (from the env's config).
    control_dt : float [s], the env's control step (the first interval).
    n_intervals : int >= 2, intervals of the horizon; interval : float [s], their length after the first.
    q_att, q_rate, r, q_final : cost weights (see the module docstring).
    rate_limit : float in (0, 1], fraction of ``max_rate`` allowed per axis.
    max_iter : IPOPT iterations per solve (a warm-started solve takes a few).
    wheels, capacity_margin : on an env with reaction wheels (``from_env`` fills ``wheels``), the
        wheels' momenta at every node of the horizon are constrained to ``capacity_margin``
        (default 0.9) of their capacity: ``|h_rest - G w_k| <= B`` with ``h_rest`` from the
        observed wheel momenta and rate (docs/SPEC.md 8.6, :class:`~baselines.policy.MomentumBudget`).
        The prediction model stays the rigid body of the nominal inertia.
    """

    rest_to_rest_only = True
    momentum_aware = True

    def __init__(
        self,
        inertia: ArrayLike,
        max_torque: ArrayLike,
        max_rate: float,
        control_dt: float,
        *,
        n_intervals: int = 10,
        interval: float = 2.0,
        q_att: float = 10.0,
        q_rate: float = 2.0,
        r: float = 0.01,
        q_final: float = 50.0,
        rate_limit: float = 0.5,
        max_iter: int = 20,
        saturation: Saturation | str = Saturation.CLIP,
        wheels: WheelArray | None = None,
        capacity_margin: float = DEFAULT_CAPACITY_MARGIN,
    ) -> None:
        super().__init__(inertia, max_torque, max_rate, saturation=saturation)
        self.limit_momentum(wheels, capacity_margin)
        self.control_dt = V.positive(control_dt, "control_dt", unit="[s]")
        self.n_intervals = V.integer(n_intervals, "n_intervals", lo=2, hi=MAX_INTERVALS)
        self.interval = V.in_range(interval, "interval", 0.0, MAX_INTERVAL, lo_open=True, unit="[s]")
        rate_limit = V.in_range(rate_limit, "rate_limit", 0.0, 1.0, lo_open=True)
        weights = dict(q_att=q_att, q_rate=q_rate, r=r, q_final=q_final)
        self.weights = {k: V.positive(v, k, allow_zero=True) for k, v in weights.items()}
        self.rate_limit = rate_limit * self.max_rate
        self.max_iter = V.integer(max_iter, "max_iter", lo=1)
        self.solve_times: list[float] = []
        self._build()

    @classmethod
    def plant_arguments(cls, plant: PlantModel) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Also the control step (the first interval of the horizon)."""
        args, kwargs = super().plant_arguments(plant)
        return (*args, plant.control_dt), kwargs

    # ---------------------------------------------------------------- the NLP
    def _build(self) -> None:
        ca = _casadi()
        J = ca.DM(self.inertia)
        Jinv = ca.DM(np.linalg.inv(self.inertia))
        x = ca.SX.sym("x", 7)
        m = ca.SX.sym("m", 3)
        h = ca.SX.sym("h")
        d, w = x[:4], x[4:]
        dd = 0.5 * ca.vertcat(-ca.dot(d[1:], w), d[0] * w + ca.cross(d[1:], w))
        dw = Jinv @ (m - ca.cross(w, J @ w))
        f = ca.Function("f", [x, m], [ca.vertcat(dd, dw)])
        k1 = f(x, m)
        k2 = f(x + h / 2 * k1, m)
        k3 = f(x + h / 2 * k2, m)
        k4 = f(x + h * k3, m)
        step = ca.Function("step", [x, m, h], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])

        N = self.n_intervals
        dts = [self.control_dt] + [self.interval] * (N - 1)
        X = ca.SX.sym("X", 7, N + 1)
        U = ca.SX.sym("U", 3, N)
        nw = 0 if self.momentum is None else self.momentum.n_wheels
        p = ca.SX.sym("p", 7 + nw)  # the state, then (wheels) the momenta at rest h_rest
        wq, wr, r, qf = (self.weights[k] for k in ("q_att", "q_rate", "r", "q_final"))
        mt = ca.DM(self.max_torque)
        cost = 0
        g = [X[:, 0] - p[:7]]
        for k in range(N):
            xs = X[:, k]
            n_k = U[:, k] / mt
            cost += dts[k] * (wq * ca.sumsqr(xs[1:4]) + wr * ca.sumsqr(xs[4:]) + r * ca.sumsqr(n_k))
            sub = max(1, int(math.ceil(dts[k] / 0.5)))
            xn = xs
            for _ in range(sub):
                xn = step(xn, U[:, k], dts[k] / sub)
            g.append(X[:, k + 1] - xn)
        cost += qf * (ca.sumsqr(X[1:4, N]) + ca.sumsqr(X[4:, N]))
        if nw:  # wheel momenta at every node: |h_rest - G w_k| <= B (bounds set per solve, SPEC 8.6)
            G = ca.DM(self.momentum.gain)
            for k in range(1, N + 1):
                g.append(p[7:] - G @ X[4:, k])
        z = ca.vertcat(ca.reshape(X, -1, 1), ca.reshape(U, -1, 1))
        nlp = {"x": z, "p": p, "f": cost, "g": ca.vertcat(*g)}
        opts = {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.max_iter": self.max_iter,
            "ipopt.tol": 1e-6,
            "ipopt.warm_start_init_point": "yes",
            "ipopt.mu_init": 1e-3,
        }
        self._solver = ca.nlpsol("mpc", "ipopt", nlp, opts)
        nx = 7 * (N + 1)
        lbx = np.full(nx + 3 * N, -np.inf)
        ubx = np.full(nx + 3 * N, np.inf)
        for k in range(N + 1):
            lbx[7 * k + 4 : 7 * k + 7] = -self.rate_limit
            ubx[7 * k + 4 : 7 * k + 7] = self.rate_limit
        lbx[nx:] = -np.tile(self.max_torque, N)
        ubx[nx:] = np.tile(self.max_torque, N)
        self._lbx, self._ubx = lbx, ubx
        self._ng = 7 * (N + 1) + nw * N
        self._nx = nx
        self._nw = nw

    def _initial_guess(self, x0: NDArray[np.float64]) -> MPCPlan:
        N = self.n_intervals
        z = np.concatenate([np.tile(x0, N + 1), np.zeros(3 * N)])
        return MPCPlan(z, np.zeros(self._ng), np.zeros(self._nx + 3 * N))

    def _shift(self, plan: MPCPlan) -> MPCPlan:
        """Warm start for the next step. The first interval is one control step long, so the
        previous solution at the next step is its own state 1 on the same grid up to the
        non-uniform spacing; reusing it unshifted is the better guess (states and controls)."""
        return plan

    def solve(
        self, x0: NDArray[np.float64], plan: MPCPlan | None, h_rest: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.float64], MPCPlan]:
        """First torque (3,) [N m] and the new warm start, from the state ``x0 = (d, w)`` (7,) and,
        with a momentum limit, the wheels' momenta at rest ``h_rest`` (N,) [N m s]
        (:meth:`~baselines.policy.MomentumBudget.at_rest`)."""
        if (h_rest is None) != (self.momentum is None):
            raise ValueError("h_rest must be given exactly when the controller limits the wheel momentum")
        guess = self._initial_guess(x0) if plan is None else self._shift(plan)
        if h_rest is None:
            p, lbg, ubg = x0, 0.0, 0.0
        else:
            p = np.concatenate([x0, h_rest])
            bound = np.maximum(
                self.momentum.margin * self.momentum.capacity, np.abs(h_rest - self.momentum.gain @ x0[4:])
            )
            lbg = np.concatenate([np.zeros(7 * (self.n_intervals + 1)), -np.tile(bound, self.n_intervals)])
            ubg = -lbg
        t0 = time.perf_counter()
        sol = self._solver(
            x0=guess.x,
            p=p,
            lbx=self._lbx,
            ubx=self._ubx,
            lbg=lbg,
            ubg=ubg,
            lam_g0=guess.lam_g,
            lam_x0=guess.lam_x,
        )
        self.solve_times.append(time.perf_counter() - t0)
        z = np.asarray(sol["x"]).ravel()
        m = z[self._nx : self._nx + 3]
        if not np.all(np.isfinite(m)):
            raise RuntimeError("the MPC solve returned a non-finite torque")
        return m, MPCPlan(z, np.asarray(sol["lam_g"]).ravel(), np.asarray(sol["lam_x"]).ravel())

    # ---------------------------------------------------------------- the policy
    def torque(self, obs: NDArray[np.float64], state: Any, episode_start: NDArray[np.bool_]):
        parts = self.split(obs)
        d, w = parts["d"], parts["w_rel"]
        n = d.shape[0]
        plans = np.empty(n, dtype=object) if state is None else np.array(state, dtype=object).reshape(-1).copy()
        if plans.shape != (n,):
            raise ValueError(f"state must be None or the (n_envs,) array returned by predict, got {state!r}")
        out = np.zeros((n, 3))
        h_rest = None
        if self.momentum is not None:
            self.momentum_scale(parts, w, None, w)  # checks that the observation has the wheels' momenta
            h_rest = self.momentum.at_rest(parts["wheel_momentum"], w)
        for i in range(n):
            plan = None if episode_start[i] else plans[i]
            out[i], plans[i] = self.solve(np.concatenate([d[i], w[i]]), plan, None if h_rest is None else h_rest[i])
        return out, plans
