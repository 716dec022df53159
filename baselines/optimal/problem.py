"""The minimum-time problem's inputs, its result type, and the optional CasADi import.

States ``x = (q, w)``: attitude quaternion ``q`` (4,) (reference -> body, scalar-first Hamilton,
SPEC section 1) and inertial body rate ``w`` (3,) [rad/s]; controls ``M`` (3,) [N m] with
``|M_i| <= max_torque_i``; inertial frame (``w* = 0``, no gravity gradient)::

    minimise T   s.t.  dq/dt = 1/2 q (x) (0, w),   J dw/dt = M - w x (J w)     (Volosov & Shevchenko 2017, eqs. 1, 2)
                       q(0) = q0, w(0) = w0,   vec(conj(qf) (x) q(T)) = 0, w(T) = wf,
                       |M_i(t)| <= max_torque_i,   optionally |w(t_k)| <= max_rate.

The terminal condition ``vec(conj(qf) (x) q(T)) = 0`` accepts ``q(T) = +qf`` and ``-qf`` (the
same attitude). A solution is an :class:`OptimalSlew`: piecewise-constant torques on a mesh, the
states at its nodes, and what the solve cost; :meth:`OptimalSlew.verify` re-integrates the
torques with the env's own integrator and reports the final pointing and rate errors.

CasADi is an optional dependency (``pip install 'sc-attitude-env[optimal]'``). It is imported only
when a problem is solved (:func:`_casadi`): the package, and everything else in the project,
imports without it; :func:`is_available` tells whether it is installed.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.dynamics import rk4_step
from sc_attitude_env.core.quaternion import error_angle

INSTALL_HINT = (
    "the minimum-time optimiser needs CasADi with IPOPT: pip install 'sc-attitude-env[optimal]' (or pip install casadi)"
)


class OptimalSolveError(RuntimeError):
    """IPOPT did not find a minimum-time manoeuvre (status in the message)."""


class SlewKind(str, enum.Enum):
    """What an :class:`OptimalSlew` is."""

    MIN_TIME = "min_time"
    """Free final time, ``N`` equal intervals: the minimum-time reference."""
    GRID = "grid"
    """Fixed control grid ``K * control_dt`` (the env's): the fastest manoeuvre the env can play."""


def _casadi():
    """The ``casadi`` module, or ``ImportError`` with the install hint."""
    try:
        import casadi
    except ImportError as exc:
        raise ImportError(f"baselines.optimal: {INSTALL_HINT}") from exc
    if not casadi.has_nlpsol("ipopt"):
        raise ImportError(f"baselines.optimal: this CasADi build has no IPOPT plugin; {INSTALL_HINT}")
    return casadi


def is_available() -> bool:
    """True if CasADi with IPOPT can be imported (the optimiser can solve)."""
    try:
        _casadi()
    except ImportError:
        return False
    return True


# --- validation of the inputs ------------------------------------------------------------------


def _as_inertia(inertia: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(inertia, dtype=np.float64)
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise ValueError(f"inertia must be 3 finite principal moments or a (3, 3) matrix [kg m^2], got {inertia!r}")
    scale = float(np.max(np.abs(arr)))
    if scale == 0.0 or np.max(np.abs(arr - arr.T)) > 1e-9 * scale:
        raise ValueError(f"inertia must be symmetric and non-zero [kg m^2], got {arr.tolist()}")
    arr = 0.5 * (arr + arr.T)
    if np.linalg.eigvalsh(arr)[0] <= 0.0:
        raise ValueError(f"inertia must be positive definite (moments > 0 kg m^2), got {arr.tolist()}")
    return arr


def _as_bounds(max_torque: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(max_torque, dtype=np.float64)
    if arr.shape == ():
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(f"max_torque must be a scalar or 3 finite bounds > 0 [N m], got {max_torque!r}")
    return arr


def _as_rate(w: ArrayLike | None, name: str) -> NDArray[np.float64]:
    if w is None:
        return np.zeros(3)
    arr = np.asarray(w, dtype=np.float64)
    if arr.shape == ():
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be None, 0 or 3 finite body rates [rad/s], got {w!r}")
    return arr


def _as_int(value: Any, name: str, lo: int) -> int:
    return V.integer(value, name, lo=lo)


def _as_positive(value: Any, name: str, allow_none: bool = False) -> float | None:
    return None if value is None and allow_none else V.positive(value, name)


def _time_scale(J: NDArray, mmax: NDArray) -> float:
    """``t_ref = sqrt(lambda_max(J) / min(max_torque))`` [s]: time to turn ~1 rad at full torque."""
    return math.sqrt(float(np.linalg.eigvalsh(J)[-1]) / float(np.min(mmax)))


# --- the result -------------------------------------------------------------------------------


class SlewCheck(NamedTuple):
    """Re-integration of a manoeuvre's torques with the env's RK4 (:meth:`OptimalSlew.verify`)."""

    final_error_deg: float
    """Angle between the final attitude and ``qf`` [deg]."""
    final_rate_error: float
    """``|w(T) - wf|`` [rad/s]."""
    final_attitude: NDArray[np.float64]
    """(4,) ``q(T)``."""
    final_rate: NDArray[np.float64]
    """(3,) ``w(T)`` [rad/s]."""
    n_substeps: int
    """RK4 steps per interval used for the check."""


PROBLEM_FIELDS = ("inertia", "max_torque", "q0", "qf", "w0", "wf", "n_substeps")
"""The fields of :class:`OptimalSlew` that state the problem it solves (inputs, not results)."""


@dataclass(frozen=True, eq=False)
class OptimalSlew:
    """A manoeuvre from ``(q0, w0)`` to ``(qf, wf)`` with piecewise-constant torques.

    Times [s], torques [N m], rates [rad/s]; quaternions as in the module docstring.
    """

    kind: SlewKind
    time: float
    """Duration ``T`` [s] (the minimum time for :attr:`SlewKind.MIN_TIME`)."""
    times: NDArray[np.float64]
    """(K+1,) node times ``0 = t_0 < ... < t_K = T`` [s]."""
    torques: NDArray[np.float64]
    """(K, 3) body torque [N m] held on ``[t_k, t_{k+1})``."""
    states: NDArray[np.float64]
    """(K+1, 7) ``(q, w)`` at the nodes (from the NLP)."""
    inertia: NDArray[np.float64]
    max_torque: NDArray[np.float64]
    q0: NDArray[np.float64]
    qf: NDArray[np.float64]
    w0: NDArray[np.float64]
    wf: NDArray[np.float64]
    n_substeps: int
    """RK4 steps per interval in the transcription (and in :meth:`verify` by default)."""
    eigenaxis_time: float | None
    """Minimum time of the eigenaxis slew for the same rotation [s] (rest-to-rest only, else None)."""
    reference_time: float
    """The free-time optimum [s]: equal to ``time`` for MIN_TIME, ``<= time`` for GRID."""
    solve_seconds: float
    """Wall time of the solve(s) that produced it [s] (as first solved, also when read from cache)."""
    iterations: int
    """IPOPT iterations (all stages)."""
    status: str
    """IPOPT status of the last stage."""
    from_cache: bool = False
    meta: dict = field(default_factory=dict)
    """Extra settings (max_rate, dt, torque_margin, ...)."""

    @property
    def problem(self) -> dict[str, Any]:
        """The problem solved: ``inertia``, ``max_torque``, ``q0``, ``qf``, ``w0``, ``wf``, ``n_substeps``."""
        return {k: getattr(self, k) for k in PROBLEM_FIELDS}

    @classmethod
    def zero_length(
        cls,
        kind: SlewKind,
        problem: dict[str, Any],
        *,
        eigenaxis_time: float | None,
        reference_time: float,
        status: str,
        meta: dict | None = None,
    ) -> OptimalSlew:
        """A manoeuvre of no intervals (nothing to do, or a failed solve): the state stays ``(q0, w0)``.

        ``problem``: the fields of :data:`PROBLEM_FIELDS`.
        """
        return cls(
            kind=kind,
            time=0.0,
            times=np.zeros(1),
            torques=np.zeros((0, 3)),
            states=np.concatenate([problem["q0"], problem["w0"]])[None],
            eigenaxis_time=eigenaxis_time,
            reference_time=reference_time,
            solve_seconds=0.0,
            iterations=0,
            status=status,
            meta=dict(meta or {}),
            **problem,
        )

    @property
    def n_intervals(self) -> int:
        return int(self.torques.shape[0])

    @property
    def ratio(self) -> float | None:
        """``time / eigenaxis_time`` (< 1: faster than the eigenaxis slew), or None."""
        if self.eigenaxis_time is None or self.eigenaxis_time == 0.0:
            return None
        return self.time / self.eigenaxis_time

    def torque(self, t: ArrayLike) -> NDArray[np.float64]:
        """Torque at time(s) ``t`` [s] (zero-order hold; zero outside ``[0, T)``), shape (..., 3)."""
        t = np.asarray(t, dtype=np.float64)
        k = np.searchsorted(self.times, t, side="right") - 1
        inside = (k >= 0) & (k < self.n_intervals)
        m = self.torques[np.clip(k, 0, max(self.n_intervals - 1, 0))] if self.n_intervals else np.zeros(t.shape + (3,))
        return np.where(inside[..., None], m, 0.0)

    def verify(self, n_substeps: int | None = None) -> SlewCheck:
        """Integrate the torques with the env's integrator (:func:`rk4_step`) from ``(q0, w0)``.

        ``n_substeps`` RK4 steps per interval (default: the transcription's, which must then
        match the NLP to solver precision; more steps measure the discretisation error).
        """
        nsub = self.n_substeps if n_substeps is None else _as_int(n_substeps, "n_substeps", 1)
        q, w = self.q0.copy(), self.w0.copy()
        for k in range(self.n_intervals):
            qb, wb = rk4_step(q, w, self.torques[k], self.inertia, self.times[k + 1] - self.times[k], nsub)
            q, w = qb[0], wb[0]
        angle = float(error_angle(q, self.qf))
        return SlewCheck(math.degrees(angle), float(np.linalg.norm(w - self.wf)), q, w, nsub)

    def __repr__(self) -> str:
        r = f", ratio={self.ratio:.4f}" if self.ratio is not None else ""
        return (
            f"OptimalSlew(kind={self.kind.value}, time={self.time:.6g} s, eigenaxis_time="
            f"{self.eigenaxis_time if self.eigenaxis_time is None else round(self.eigenaxis_time, 6)} s{r}, "
            f"intervals={self.n_intervals}, solve={self.solve_seconds:.3g} s, status={self.status})"
        )
