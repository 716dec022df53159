"""Minimum-time reorientation by trajectory optimisation: the physical limit as a reference.

With an independent bound on each body-axis torque, the eigenaxis slew of Petrov, Bodner & Alekseev (1970) is not the
fastest rest-to-rest reorientation: the true minimum-time manoeuvre turns about a moving axis
(it nutates) and saturates several axes at once (SPEC section 7; Bilimoria & Wie 1993). This
module finds it numerically, so that agents and baselines can be measured against it.

Problem
-------
States ``x = (q, w)``: attitude quaternion ``q`` (4,) (reference -> body, scalar-first Hamilton,
SPEC section 1) and inertial body rate ``w`` (3,) [rad/s]; controls ``M`` (3,) [N m] with
``|M_i| <= max_torque_i``; inertial frame (``w* = 0``, no gravity gradient)::

    minimise T   s.t.  dq/dt = 1/2 q (x) (0, w),   J dw/dt = M - w x (J w)     (Volosov & Shevchenko 2017, eqs. 1, 2)
                       q(0) = q0, w(0) = w0,   vec(conj(qf) (x) q(T)) = 0, w(T) = wf,
                       |M_i(t)| <= max_torque_i,   optionally |w(t_k)| <= max_rate.

The terminal condition ``vec(conj(qf) (x) q(T)) = 0`` accepts ``q(T) = +qf`` and ``-qf`` (the
same attitude).

Transcription: direct multiple shooting on ``N`` intervals of equal length ``T/N`` (``t = T tau``,
``tau in [0, 1]``, ``T`` free), the torque held constant on each interval (zero-order hold, as in
the env), the state propagated over an interval by ``n_substeps`` classical RK4 steps with the
quaternion renormalised after each step -- the *same* integrator as the env
(:func:`sc_attitude_env.core.dynamics.rk4_step`), written symbolically in CasADi. The NLP is
solved by IPOPT. Variables are scaled (time by ``t_ref = sqrt(lambda_max(J)/min(max_torque))``,
rate by ``1/t_ref``, torque by ``max_torque``) so that it is well conditioned for any units.

Warm start: the exact eigenaxis schedule (:func:`baselines.eigenaxis.eigenaxis_min_time`),
i.e. the states along the eigenaxis and its torques, plus a small deterministic perturbation of
the torques: the eigenaxis slew is a stationary point of the NLP whenever the problem has a
reflection symmetry (e.g. a principal-axis rotation), and IPOPT started exactly on it would not
leave it. Mesh refinement: a coarse solve (``N/3`` intervals) warm-starts the fine one, which is
cheaper and more robust than a cold fine solve on bang-bang solutions. No regularisation of the
torque is used: the objective is ``T`` alone (IPOPT copes with the bang-bang structure). A
smoothness penalty ``rho sum |dU|^2`` is available (``smoothing=``); in the reference case below
``rho = 1e-6`` leaves ``T`` unchanged to 1e-8 relative, ``1e-4`` adds 1.7e-5, ``1e-2`` adds 4e-3.

Results (``python -m baselines.optimal [--intervals N ...]``), symmetric body ``J = I``, unit
bounds, 180 deg about a principal axis, rest to rest; eigenaxis ``2 sqrt(pi) = 3.54491``:

    N       20       30       40       60       80       160      240
    T       3.28545  3.24391  3.24415  3.24343  3.24310  3.24309  3.24309
    ratio   0.9268   0.9151   0.9152   0.9150   0.9149   0.9149   0.9149

i.e. 8.5 % faster than the eigenaxis slew, reproducing Bilimoria & Wie's 3.243. Same body,
90 deg: ratio 0.9659; 17 deg: 0.9949. 20 uniformly random slews (N = 60): env default body
(J = 40, 20, 30, unit bounds) ratio mean 0.917 (0.806-0.988); J = I mean 0.923 (0.873-0.985).
For the symmetric body turned about ``(1, 1, 1)`` or ``(1, 1, 0)`` the eigenaxis slew (all the
axes it uses saturated together) is already optimal: no faster manoeuvre is found from any
start tried. Because ``T_N >= T*`` (a mesh only restricts the controls), the discrete optimum
can exceed the eigenaxis time there by the mesh error: 0 for an even ``N`` (the switch falls on
a node), 1.3e-4 relative for ``N = 61``.

Solve time (one core of a shared 2-core machine): 0.1-0.8 s per slew at ``N = 60`` with 2 RK4
sub-steps (median 0.3 s; 20-50 IPOPT iterations per stage), plus ~0.1 s once per mesh size to
build the NLP and ~1 s to import CasADi; ``N = 160``: 0.6 s, ``N = 240``: 2.6 s. The env-grid
plan of :func:`optimal_grid_slew` (``K ~ 60-100`` steps of 0.2 s) adds one solve of that size.

Verification: :meth:`OptimalSlew.verify` re-integrates the piecewise-constant torques with the
env's own integrator and reports the final pointing error [deg] and rate error [rad/s].

Env grid: the env holds the torque over ``control_dt``; :func:`optimal_grid_slew` re-solves the
problem on exactly that grid (``K`` steps of ``control_dt``, the smallest ``K`` for which the
``K``-interval optimum fits, i.e. at most about one step longer than the optimum) so that playing
its torques in the env reaches the target to solver precision. :class:`OptimalSlewController`
plays them with a small feedback trim.

Cache: solutions are stored as ``.npz`` files in ``$SC_ATTITUDE_CACHE/optimal`` (default
``$XDG_CACHE_HOME/sc_attitude_env/optimal`` or ``~/.cache/sc_attitude_env/optimal``), keyed by a
hash of every input, so that an evaluation run twice solves each scenario once.

CasADi is an optional dependency (``pip install 'sc-attitude-env[optimal]'``). It is imported only
when a problem is solved: this module, and everything else in the project, imports without it;
:func:`is_available` tells whether it is installed.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import json
import math
import os
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from baselines.eigenaxis import eigenaxis_from_quaternions, eigenaxis_min_time
from baselines.policy import AttitudePolicy, PlantModel, Saturation, env_config, per_env_state
from sc_attitude_env.core.dynamics import rk4_step
from sc_attitude_env.core.quaternion import IDENTITY, as_quaternion, error_angle, quat_conj, quat_mul
from sc_attitude_env.envs.config import Frame

__all__ = [
    "INSTALL_HINT",
    "OptimalSlew",
    "OptimalSlewController",
    "OptimalSolveError",
    "OptimalTrack",
    "SlewCheck",
    "SlewKind",
    "cache_dir",
    "is_available",
    "optimal_grid_slew",
    "optimal_min_time",
    "optimal_reference",
]

INSTALL_HINT = (
    "the minimum-time optimiser needs CasADi with IPOPT: pip install 'sc-attitude-env[optimal]' (or pip install casadi)"
)

# Bump when the transcription or the solver settings change: old cache entries are then ignored.
_CACHE_VERSION = 1
# IPOPT statuses accepted as a solution.
_OK_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# A solution is rejected if re-integrating it misses the target by more than this [rad] / [rad/s
# relative to 1/t_ref]: IPOPT said "success" but the constraints do not hold.
_ACCEPT_ANGLE = 1e-6
_ACCEPT_RATE = 1e-6
# Amplitude (fraction of the bound) of the symmetry-breaking perturbation of the warm start.
_PERTURB = 0.1


class OptimalSolveError(RuntimeError):
    """IPOPT did not find a minimum-time manoeuvre (status in the message)."""


class SlewKind(str, enum.Enum):
    """What an :class:`OptimalSlew` is."""

    MIN_TIME = "min_time"
    """Free final time, ``N`` equal intervals: the minimum-time reference."""
    GRID = "grid"
    """Fixed control grid ``K * control_dt`` (the env's): the fastest manoeuvre the env can play."""


# --------------------------------------------------------------------------------------------
# CasADi (optional, imported lazily)
# --------------------------------------------------------------------------------------------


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


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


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
    try:
        v = int(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}") from None
    if v != value or v < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}")
    return v


def _as_positive(value: Any, name: str, allow_none: bool = False) -> float | None:
    if value is None and allow_none:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _time_scale(J: NDArray, mmax: NDArray) -> float:
    """``t_ref = sqrt(lambda_max(J) / min(max_torque))`` [s]: time to turn ~1 rad at full torque."""
    return math.sqrt(float(np.linalg.eigvalsh(J)[-1]) / float(np.min(mmax)))


# --------------------------------------------------------------------------------------------
# Result
# --------------------------------------------------------------------------------------------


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

    # ---------------------------------------------------------------- (de)serialisation
    def _save(self, path: Path) -> None:
        meta = {
            "kind": self.kind.value,
            "time": self.time,
            "n_substeps": self.n_substeps,
            "eigenaxis_time": self.eigenaxis_time,
            "reference_time": self.reference_time,
            "solve_seconds": self.solve_seconds,
            "iterations": self.iterations,
            "status": self.status,
            "meta": self.meta,
        }
        arrays = {
            k: getattr(self, k) for k in ("times", "torques", "states", "inertia", "max_torque", "q0", "qf", "w0", "wf")
        }
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
            os.replace(tmp, path)  # atomic: concurrent workers never read half a file
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    @classmethod
    def _load(cls, path: Path) -> OptimalSlew | None:
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                arrays = {
                    k: np.array(z[k])
                    for k in ("times", "torques", "states", "inertia", "max_torque", "q0", "qf", "w0", "wf")
                }
        except (OSError, ValueError, KeyError):
            return None
        return cls(
            kind=SlewKind(meta["kind"]),
            time=meta["time"],
            n_substeps=meta["n_substeps"],
            eigenaxis_time=meta["eigenaxis_time"],
            reference_time=meta["reference_time"],
            solve_seconds=meta["solve_seconds"],
            iterations=meta["iterations"],
            status=meta["status"],
            from_cache=True,
            meta=meta["meta"],
            **arrays,
        )


# --------------------------------------------------------------------------------------------
# Cache
# --------------------------------------------------------------------------------------------


def cache_dir() -> Path:
    """Directory of cached solutions: ``$SC_ATTITUDE_CACHE/optimal``, else the user cache dir."""
    root = os.environ.get("SC_ATTITUDE_CACHE")
    if root:
        return Path(root).expanduser() / "optimal"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "sc_attitude_env" / "optimal"


def _cache_path(cache: bool | str | os.PathLike | None, key: dict) -> Path | None:
    if cache is None or cache is False:
        return None
    root = cache_dir() if cache is True else Path(cache)
    blob = json.dumps({"version": _CACHE_VERSION, **key}, sort_keys=True)
    return root / f"{key['kind']}-{hashlib.sha256(blob.encode()).hexdigest()[:32]}.npz"


def _key_floats(a: ArrayLike) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=np.float64).ravel()]


# --------------------------------------------------------------------------------------------
# The NLP
# --------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _build_solver(J_key: tuple, mmax_key: tuple, n: int, n_substeps: int, rate_bound: bool, tol: float):
    """IPOPT solver for the scaled multiple-shooting NLP (memoised: pure function of its arguments).

    Decision vector ``z = [T/t_ref, X (7, n+1) column-major, U (3, n)]`` with ``X = (q, w t_ref)``
    and ``U = M / max_torque``. Parameters ``p = [qf (4), wf t_ref (3), weight_T, weight_E, rho,
    (max_rate t_ref)^2]``; objective ``weight_T T/t_ref + weight_E mean |U|^2 + rho sum |dU|^2``.
    ``X[:, 0]`` and (for a fixed time) ``T`` are fixed through the variable bounds at solve time.
    """
    ca = _casadi()
    J = np.array(J_key).reshape(3, 3)
    mmax = np.array(mmax_key)
    t_ref = _time_scale(J, mmax)
    Jd, Jinv = ca.DM(J), ca.DM(np.linalg.inv(J))
    A = ca.DM(t_ref**2 * np.linalg.inv(J) @ np.diag(mmax))  # dw~/dt~ = A U - J^-1 (w~ x J w~)

    def f(x, u):
        q0, q1, q2, q3 = x[0], x[1], x[2], x[3]
        r0, r1, r2 = x[4], x[5], x[6]
        w = x[4:7]
        dq = 0.5 * ca.vertcat(
            -q1 * r0 - q2 * r1 - q3 * r2,  # dL/dt = 1/2 B(L) w  (Volosov & Shevchenko 2017, eq. 1)
            q0 * r0 + q2 * r2 - q3 * r1,
            q0 * r1 + q3 * r0 - q1 * r2,
            q0 * r2 + q1 * r1 - q2 * r0,
        )
        dw = A @ u - Jinv @ ca.cross(w, Jd @ w)  # J dw/dt = M - w x Jw (Volosov & Shevchenko 2017, eq. 2)
        return ca.vertcat(dq, dw)

    xs, us, hs = ca.SX.sym("x", 7), ca.SX.sym("u", 3), ca.SX.sym("h")
    xk, h = xs, hs / n_substeps
    for _ in range(n_substeps):  # the env's RK4 (sc_attitude_env.core.dynamics.rk4_scalar), renormalised
        k1 = f(xk, us)
        k2 = f(xk + 0.5 * h * k1, us)
        k3 = f(xk + 0.5 * h * k2, us)
        k4 = f(xk + h * k3, us)
        xk = xk + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
        xk = ca.vertcat(xk[0:4] / ca.sqrt(ca.sumsqr(xk[0:4])), xk[4:7])
    step = ca.Function("step", [xs, us, hs], [xk])

    # The interval map is SX (fast to evaluate), the NLP around it MX (fast to build for any n).
    T = ca.MX.sym("T")
    X = ca.MX.sym("X", 7, n + 1)
    U = ca.MX.sym("U", 3, n)
    p = ca.MX.sym("p", 11)
    qf, wf, w_T, w_E, rho, rate2 = p[0:4], p[4:7], p[7], p[8], p[9], p[10]
    nxt = step.map(n)(X[:, :n], U, ca.repmat(T / n, 1, n))
    g = [ca.vec(nxt - X[:, 1:])]
    qN = X[0:4, n]
    # vec(conj(qf) (x) q(T)) = 0  <=>  q(T) = +-qf
    g.append(qf[0] * qN[1:4] - qN[0] * qf[1:4] - ca.cross(qf[1:4], qN[1:4]))
    g.append(X[4:7, n] - wf)
    if rate_bound:
        g.append(ca.vec(ca.sum1(X[4:7, 1:] ** 2)) - rate2)  # |w(t_k)|^2 <= max_rate^2, k >= 1
    obj = w_T * T + w_E * ca.sumsqr(U) / n
    if n > 1:
        obj += rho * ca.sumsqr(U[:, 1:] - U[:, :-1])
    z = ca.vertcat(T, ca.vec(X), ca.vec(U))
    opts = {
        "ipopt.print_level": 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.tol": tol,
        "ipopt.constr_viol_tol": 1e-10,
        "ipopt.max_iter": 1500,
    }
    solver = ca.nlpsol("optimal_slew", "ipopt", {"x": z, "f": obj, "g": ca.vertcat(*g), "p": p}, opts)
    n_eq = 7 * n + 6
    return solver, n_eq, t_ref


class _Raw(NamedTuple):
    T: float  # [s]
    X: NDArray  # (7, n+1) physical (q, w)
    U: NDArray  # (3, n) normalised torque
    status: str
    iterations: int
    seconds: float


def _solve_nlp(
    J,
    mmax,
    x0,
    qf,
    wf,
    n,
    n_substeps,
    guess_T,
    guess_X,
    guess_U,
    *,
    fixed_T=None,
    weight_T=1.0,
    weight_E=0.0,
    rho=0.0,
    max_rate=None,
    tol=1e-9,
) -> _Raw:
    """One IPOPT solve from the guess (physical units in and out)."""
    solver, n_eq, t_ref = _build_solver(tuple(J.ravel()), tuple(mmax), n, n_substeps, max_rate is not None, tol)
    scale_x = np.array([1.0] * 4 + [t_ref] * 3)
    Xs = guess_X * scale_x[:, None]
    z0 = np.concatenate([[guess_T / t_ref], Xs.ravel(order="F"), np.clip(guess_U, -1.0, 1.0).ravel(order="F")])
    lbz = np.full(z0.size, -np.inf)
    ubz = np.full(z0.size, np.inf)
    lbz[0], ubz[0] = 1e-6, np.inf
    if fixed_T is not None:
        lbz[0] = ubz[0] = z0[0] = fixed_T / t_ref
    x0s = x0 * scale_x
    lbz[1:8] = ubz[1:8] = x0s
    lbz[1 + 7 * (n + 1) :] = -1.0
    ubz[1 + 7 * (n + 1) :] = 1.0
    lbg = np.zeros(n_eq + (n if max_rate is not None else 0))
    ubg = lbg.copy()
    if max_rate is not None:
        lbg[n_eq:] = -np.inf
    p = np.concatenate([qf, wf * t_ref, [weight_T, weight_E, rho, (max_rate or 0.0) ** 2 * t_ref**2]])
    t0 = time.perf_counter()
    sol = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg, p=p)
    seconds = time.perf_counter() - t0
    stats = solver.stats()
    z = np.array(sol["x"]).ravel()
    X = z[1 : 1 + 7 * (n + 1)].reshape(7, n + 1, order="F") / scale_x[:, None]
    U = z[1 + 7 * (n + 1) :].reshape(3, n, order="F")
    return _Raw(float(z[0] * t_ref), X, U, str(stats["return_status"]), int(stats["iter_count"]), seconds)


# --------------------------------------------------------------------------------------------
# Guesses and mesh transfer
# --------------------------------------------------------------------------------------------


def _brake(J, mmax, q0, w0, t_ref):
    """Simulated saturated braking from ``(q0, w0)`` to rest (env RK4, step ``t_ref/50``).

    Returns node times (m+1,), attitudes (m+1, 4), rates (m+1, 3) and torques (m, 3) [N m];
    the last rate is set to 0 (the braking law converges exponentially at the end).
    """
    h = t_ref / 50.0
    ts, qs, ws, ms = [0.0], [q0], [w0], []
    q, w = q0, w0
    for _ in range(100_000):
        if np.linalg.norm(w) * t_ref < 1e-6:
            break
        m = np.clip(np.cross(w, J @ w) - J @ w / h, -mmax, mmax)  # deadbeat when unsaturated
        qb, wb = rk4_step(q, w, m, J, h, 1)
        q, w = qb[0], wb[0]
        ts.append(ts[-1] + h)
        qs.append(q)
        ws.append(w)
        ms.append(m)
    ws[-1] = np.zeros(3)
    return np.array(ts), np.array(qs), np.array(ws), np.array(ms).reshape(-1, 3)


def _guess(J, mmax, q0, qf, w0, wf, n, max_rate):
    """Initial guess ``(T, X (7, n+1), U (3, n))`` and the eigenaxis time (rest-to-rest) or None.

    Rest to rest: the exact eigenaxis slew. From a rate ``w0`` to rest: brake to rest first
    (simulated), then the eigenaxis slew from where the body stopped -- an admissible manoeuvre,
    so IPOPT starts from a nearly feasible point. To a non-zero ``wf``: the eigenaxis slew with
    the rates blended linearly from ``w0`` to ``wf``. The torques are then perturbed slightly to
    break the symmetry of the eigenaxis slew (see the module docstring).
    """
    t_ref = _time_scale(J, mmax)
    rest = not (np.any(w0) or np.any(wf))
    brake = bool(np.any(w0)) and not np.any(wf)
    if brake:
        bt, bq, bw, bm = _brake(J, mmax, q0, w0, t_ref)
        tb, qb = float(bt[-1]), bq[-1]
    else:
        tb, qb = 0.0, q0
    axis, angle = eigenaxis_from_quaternions(qb, qf)
    sched = eigenaxis_min_time(J, axis, angle, mmax, max_rate).schedule if angle > 0.0 else None
    t_slew = 0.0 if sched is None else float(sched.time)
    t_eig = t_slew if rest else None
    T = tb + t_slew
    if T <= 0.0:
        T = t_ref
    tau = np.linspace(0.0, 1.0, n + 1)
    t_node = tau * T
    t_mid = 0.5 * (t_node[:-1] + t_node[1:])
    # eigenaxis part (times measured from the end of the braking)
    s_node = np.clip(t_node - tb, 0.0, None)
    s_mid = np.clip(t_mid - tb, 0.0, None)
    if sched is not None:
        phi = np.asarray(sched.phi(s_node))
        rate = np.asarray(sched.rate(s_node))
        M = np.asarray(sched.torque(s_mid)).reshape(n, 3)
    else:
        phi, rate, M = np.zeros(n + 1), np.zeros(n + 1), np.zeros((n, 3))
    r = np.concatenate([np.cos(0.5 * phi)[None], np.sin(0.5 * phi)[None] * axis[:, None]])
    X = np.empty((7, n + 1))
    X[0:4] = quat_mul(qb, r.T).T  # q(t) = q_b (x) r(phi(t))
    X[4:7] = axis[:, None] * rate
    if brake:
        early = t_node < tb
        for i in range(4):
            X[i, early] = np.interp(t_node[early], bt, bq[:, i])
        for i in range(3):
            X[4 + i, early] = np.interp(t_node[early], bt, bw[:, i])
        X[0:4, early] /= np.linalg.norm(X[0:4, early], axis=0)
        k = np.minimum(np.searchsorted(bt, t_mid, side="right") - 1, len(bm) - 1)
        M = np.where((t_mid < tb)[:, None], bm[np.maximum(k, 0)], M)
    elif not rest:
        X[4:7] += np.outer(w0, 1.0 - tau) + np.outer(wf, tau)
    U = M.T / mmax[:, None]
    freq = np.array([1.0, 2.0, 3.0])
    U = np.clip(
        U + _PERTURB * np.sin(np.pi * np.outer(freq, tau[:-1] + 0.5 / n) + np.array([[0.3], [1.1], [2.0]])), -1.0, 1.0
    )
    return T, X, U, t_eig


def _transfer(X, U, n_new):
    """Coarse (X (7, n+1), U (3, n)) to a uniform mesh of n_new intervals (linear states, ZOH torque)."""
    n = U.shape[1]
    tau_old = np.linspace(0.0, 1.0, n + 1)
    tau_new = np.linspace(0.0, 1.0, n_new + 1)
    Xn = np.stack([np.interp(tau_new, tau_old, X[i]) for i in range(7)])
    Xn[0:4] /= np.linalg.norm(Xn[0:4], axis=0)
    mid = 0.5 * (tau_new[:-1] + tau_new[1:])
    k = np.minimum((mid * n).astype(int), n - 1)
    return Xn, U[:, k]


def _check(J, mmax, x0, qf, wf, raw: _Raw, n_substeps) -> tuple[float, float]:
    """Re-integrate a raw solution: (final angle error [rad], |w(T) - wf| * t_ref)."""
    n = raw.U.shape[1]
    q, w = x0[:4].copy(), x0[4:].copy()
    for k in range(n):
        qb, wb = rk4_step(q, w, raw.U[:, k] * mmax, J, raw.T / n, n_substeps)
        q, w = qb[0], wb[0]
    return float(error_angle(q, qf)), float(np.linalg.norm(w - wf)) * _time_scale(J, mmax)


def _ok(J, mmax, x0, qf, wf, raw, n_substeps) -> bool:
    if raw.status not in _OK_STATUS or not np.isfinite(raw.T):
        return False
    ang, rate = _check(J, mmax, x0, qf, wf, raw, n_substeps)
    return ang <= _ACCEPT_ANGLE and rate <= _ACCEPT_RATE


# --------------------------------------------------------------------------------------------
# Public solvers
# --------------------------------------------------------------------------------------------


def optimal_min_time(
    inertia: ArrayLike,
    max_torque: ArrayLike,
    q0: ArrayLike,
    qf: ArrayLike = IDENTITY,
    w0: ArrayLike | None = None,
    wf: ArrayLike | None = None,
    *,
    n_intervals: int = 60,
    n_substeps: int = 2,
    max_rate: float | None = None,
    smoothing: float = 0.0,
    tol: float = 1e-9,
    cache: bool | str | os.PathLike | None = True,
) -> OptimalSlew:
    """Minimum-time reorientation from ``(q0, w0)`` to ``(qf, wf)`` (see the module docstring).

    ``inertia``: (3,) moments or (3, 3) [kg m^2]; ``max_torque``: scalar or (3,) per-axis bounds
    [N m]; ``q0``, ``qf``: (4,) attitudes (normalised here); ``w0``, ``wf``: (3,) body rates
    [rad/s] (default 0: rest-to-rest). ``n_intervals`` shooting intervals (zero-order-hold
    torque), ``n_substeps`` RK4 steps per interval, ``max_rate`` optional bound on ``|w|`` at the
    nodes [rad/s], ``smoothing`` weight ``rho`` of ``sum |dU|^2`` (0 = pure minimum time),
    ``tol`` IPOPT tolerance. ``cache``: True (default directory, :func:`cache_dir`), a directory,
    or False/None (always solve).

    Returns an :class:`OptimalSlew` of kind MIN_TIME; ``eigenaxis_time`` and ``ratio`` compare it
    with the eigenaxis slew (rest-to-rest). Raises ``ImportError`` (with the install hint) if
    CasADi is missing and the solution is not cached, :class:`OptimalSolveError` if IPOPT fails.
    """
    J = _as_inertia(inertia)
    mmax = _as_bounds(max_torque)
    q0 = as_quaternion(q0, "q0")
    qf = as_quaternion(qf, "qf")
    w0 = _as_rate(w0, "w0")
    wf = _as_rate(wf, "wf")
    n = _as_int(n_intervals, "n_intervals", 2)
    nsub = _as_int(n_substeps, "n_substeps", 1)
    max_rate = _as_positive(max_rate, "max_rate", allow_none=True)
    if not (math.isfinite(float(smoothing)) and float(smoothing) >= 0.0):
        raise ValueError(f"smoothing must be a finite number >= 0, got {smoothing!r}")
    tol = _as_positive(tol, "tol")
    key = {
        "kind": SlewKind.MIN_TIME.value,
        "inertia": _key_floats(J),
        "max_torque": _key_floats(mmax),
        "q0": _key_floats(q0),
        "qf": _key_floats(qf),
        "w0": _key_floats(w0),
        "wf": _key_floats(wf),
        "n": n,
        "nsub": nsub,
        "max_rate": max_rate,
        "smoothing": float(smoothing),
        "tol": tol,
    }
    path = _cache_path(cache, key)
    if path is not None and path.exists():
        hit = OptimalSlew._load(path)
        if hit is not None:
            return hit

    rest = not (np.any(w0) or np.any(wf))
    if rest and float(error_angle(q0, qf)) == 0.0:  # nothing to do
        t_eig = 0.0
        result = OptimalSlew(
            SlewKind.MIN_TIME,
            0.0,
            np.zeros(1),
            np.zeros((0, 3)),
            np.concatenate([q0, w0])[None],
            J,
            mmax,
            q0,
            qf,
            w0,
            wf,
            nsub,
            t_eig,
            0.0,
            0.0,
            0,
            "Trivial",
            meta={"max_rate": max_rate},
        )
        if path is not None:
            result._save(path)
        return result

    _casadi()  # clear ImportError before any work
    x0 = np.concatenate([q0, w0])
    # Coarse solve from the eigenaxis guess, then the fine mesh from the coarse solution.
    n_coarse = max(8, n // 3)
    stages = [n_coarse, n] if n >= 2 * n_coarse else [n]
    T_g, X_g, U_g, t_eig = _guess(J, mmax, q0, qf, w0, wf, stages[0], max_rate)
    seconds, iters, raw = 0.0, 0, None
    for m in stages:
        if raw is not None:
            X_g, U_g = _transfer(raw.X, raw.U, m)
            T_g = raw.T
        raw = _solve_nlp(J, mmax, x0, qf, wf, m, nsub, T_g, X_g, U_g, rho=float(smoothing), max_rate=max_rate, tol=tol)
        seconds += raw.seconds
        iters += raw.iterations
    if not _ok(J, mmax, x0, qf, wf, raw, nsub):
        # Retry once cold on the fine mesh (a bad coarse optimum can mislead the fine one).
        T_g, X_g, U_g, _ = _guess(J, mmax, q0, qf, w0, wf, n, max_rate)
        raw = _solve_nlp(J, mmax, x0, qf, wf, n, nsub, T_g, X_g, U_g, rho=float(smoothing), max_rate=max_rate, tol=tol)
        seconds += raw.seconds
        iters += raw.iterations
        if not _ok(J, mmax, x0, qf, wf, raw, nsub):
            ang, rate = _check(J, mmax, x0, qf, wf, raw, nsub)
            raise OptimalSolveError(
                f"IPOPT did not find a minimum-time manoeuvre (status {raw.status}, final error "
                f"{math.degrees(ang):.3g} deg, scaled rate error {rate:.3g}) for q0={q0.tolist()}, "
                f"qf={qf.tolist()}, w0={w0.tolist()}, wf={wf.tolist()}"
            )
    result = OptimalSlew(
        SlewKind.MIN_TIME,
        raw.T,
        np.linspace(0.0, raw.T, n + 1),
        (raw.U * mmax[:, None]).T.copy(),
        raw.X.T.copy(),
        J,
        mmax,
        q0,
        qf,
        w0,
        wf,
        nsub,
        t_eig,
        raw.T,
        seconds,
        iters,
        raw.status,
        meta={"max_rate": max_rate, "smoothing": float(smoothing), "stages": stages},
    )
    if path is not None:
        result._save(path)
    return result


def optimal_grid_slew(
    inertia: ArrayLike,
    max_torque: ArrayLike,
    q0: ArrayLike,
    qf: ArrayLike = IDENTITY,
    w0: ArrayLike | None = None,
    wf: ArrayLike | None = None,
    *,
    dt: float,
    n_substeps: int = 2,
    max_rate: float | None = None,
    torque_margin: float = 0.0,
    n_intervals: int = 60,
    cache: bool | str | os.PathLike | None = True,
) -> OptimalSlew:
    """The fastest manoeuvre on the env's control grid: ``K`` steps of ``dt`` [s], torque held.

    ``K`` is the smallest number of steps for which the problem solved on ``K`` equal intervals
    (free time ``T_K``) fits: ``T_K <= K dt sqrt(1 - torque_margin)``. Rest-to-rest, the
    ``K``-interval solution is then stretched exactly to ``K dt`` (Euler's equations and RK4 are
    invariant under ``t -> c t``, ``w -> w/c``, ``M -> M/c^2``), so its torques keep a margin
    ``1 - (T_K/(K dt))^2 >= torque_margin`` for feedback; otherwise a fixed-time NLP (minimum
    ``mean |M/M_max|^2``) is solved at ``T = K dt``. With ``n_substeps`` equal to the env's, the
    torques played open loop in the env reach ``(qf, wf)`` to solver precision. Other arguments as
    :func:`optimal_min_time` (whose solution, with ``n_intervals``, gives ``reference_time``).
    """
    dt = _as_positive(dt, "dt")
    margin = float(torque_margin)
    if not (0.0 <= margin < 1.0):
        raise ValueError(f"torque_margin must be in [0, 1), got {torque_margin!r}")
    ref = optimal_min_time(
        inertia,
        max_torque,
        q0,
        qf,
        w0,
        wf,
        n_intervals=n_intervals,
        n_substeps=n_substeps,
        max_rate=max_rate,
        cache=cache,
    )
    J, mmax, q0, qf, w0, wf, nsub = ref.inertia, ref.max_torque, ref.q0, ref.qf, ref.w0, ref.wf, ref.n_substeps
    key = {
        "kind": SlewKind.GRID.value,
        "inertia": _key_floats(J),
        "max_torque": _key_floats(mmax),
        "q0": _key_floats(q0),
        "qf": _key_floats(qf),
        "w0": _key_floats(w0),
        "wf": _key_floats(wf),
        "n": ref.n_intervals,
        "nsub": nsub,
        "max_rate": ref.meta.get("max_rate"),
        "dt": dt,
        "margin": margin,
    }
    path = _cache_path(cache, key)
    if path is not None and path.exists():
        hit = OptimalSlew._load(path)
        if hit is not None:
            return hit
    meta = {"max_rate": ref.meta.get("max_rate"), "dt": dt, "torque_margin": margin}
    if ref.time == 0.0:
        result = dataclasses.replace(ref, kind=SlewKind.GRID, meta=meta, from_cache=False)
        if path is not None:
            result._save(path)
        return result

    _casadi()
    x0 = np.concatenate([q0, w0])
    rest = not (np.any(w0) or np.any(wf))
    stretch = math.sqrt(1.0 - margin)
    seconds, iters = 0.0, 0
    X_src, U_src, T_src = ref.states.T, ref.torques.T / mmax[:, None], ref.time
    K = max(1, math.ceil(ref.time / (dt * stretch) - 1e-9))
    raw = None
    for _ in range(10):
        X_g, U_g = _transfer(X_src, U_src, K)
        raw = _solve_nlp(J, mmax, x0, qf, wf, K, nsub, T_src, X_g, U_g, max_rate=ref.meta.get("max_rate"))
        seconds += raw.seconds
        iters += raw.iterations
        if not _ok(J, mmax, x0, qf, wf, raw, nsub):
            K += 1  # too few steps to shape the manoeuvre at all (short slews): try one more
            continue
        if raw.T <= K * dt * stretch * (1.0 + 1e-12):
            break
        X_src, U_src, T_src = raw.X, raw.U, raw.T
        K = max(K + 1, math.ceil(raw.T / (dt * stretch) - 1e-9))
    else:
        raise OptimalSolveError(f"no feasible {dt} s grid found up to {K} steps (last status {raw.status})")
    T = K * dt
    c = T / raw.T  # stretch factor >= 1
    if rest:
        X = raw.X.copy()
        X[4:7] /= c
        U = raw.U / c**2
        status = raw.status
        if not _ok(J, mmax, x0, qf, wf, _Raw(T, X, U, status, 0, 0.0), nsub):  # exact up to rounding
            raise OptimalSolveError(f"the stretched {K}-step plan misses the target (status {status})")
    else:
        for _ in range(3):
            fixed = _solve_nlp(
                J,
                mmax,
                x0,
                qf,
                wf,
                K,
                nsub,
                T,
                raw.X,
                raw.U / c**2,
                fixed_T=T,
                weight_T=0.0,
                weight_E=1.0,
                max_rate=ref.meta.get("max_rate"),
            )
            seconds += fixed.seconds
            iters += fixed.iterations
            if _ok(J, mmax, x0, qf, wf, fixed, nsub):
                break
            K += 1
            T = K * dt
            X_g, U_g = _transfer(raw.X, raw.U, K)
            raw = _Raw(raw.T, X_g, U_g, raw.status, 0, 0.0)
        else:
            raise OptimalSolveError(f"the fixed-time problem on the {dt} s grid failed (status {fixed.status})")
        X, U, status = fixed.X, fixed.U, fixed.status
    result = OptimalSlew(
        SlewKind.GRID,
        T,
        dt * np.arange(K + 1),
        (U * mmax[:, None]).T.copy(),
        X.T.copy(),
        J,
        mmax,
        q0,
        qf,
        w0,
        wf,
        nsub,
        ref.eigenaxis_time,
        ref.time,
        ref.solve_seconds + seconds,
        ref.iterations + iters,
        status,
        meta=meta,
    )
    if path is not None:
        result._save(path)
    return result


def optimal_reference(
    config: Any,
    attitude: ArrayLike,
    target: ArrayLike,
    rate: ArrayLike | None = None,
    *,
    rate_bound: bool = True,
    n_intervals: int = 60,
    cache: bool | str | os.PathLike | None = True,
) -> OptimalSlew:
    """Minimum-time slew of an inertial-frame env task: the reference of the scoring harness.

    ``config``: an :class:`~sc_attitude_env.envs.config.AttitudeConfig` or an env (its inertia,
    ``max_torque``, ``n_substeps`` and ``max_rate`` are used); ``attitude``, ``target``: (4,) as
    in ``info``; ``rate``: initial inertial body rate [rad/s] (default 0). The dynamics do not
    depend on the reference attitude in the inertial frame, so the problem is solved from the
    error quaternion ``d = conj(target) (x) attitude`` (canonical ``d0 >= 0``) to the identity at
    rest; the cache then hits for every target with the same relative attitude.

    ``rate_bound``: the env fails above ``config.max_rate``, so if the unconstrained optimum
    exceeds it (at a node) the problem is re-solved with ``|w| <= max_rate`` (and the eigenaxis
    time of the result is the one under the same bound). ``result.time`` is the minimum time [s],
    ``result.ratio`` its ratio to the eigenaxis slew (rest-to-rest), ``result.meta["max_rate"]``
    the bound used (None if inactive).
    """
    config = env_config(config)
    if config.orbital:
        raise ValueError("optimal_reference supports the inertial frame only (config.frame='inertial')")
    d = quat_mul(quat_conj(as_quaternion(target, "target")), as_quaternion(attitude, "attitude"))
    d = d if d[0] >= 0.0 else -d
    kw = dict(n_intervals=n_intervals, n_substeps=config.n_substeps, cache=cache)
    J, mmax = config.inertia_matrix, config.max_torque_array
    result = optimal_min_time(J, mmax, d, IDENTITY, rate, None, **kw)
    if rate_bound and result.n_intervals and np.max(np.linalg.norm(result.states[:, 4:], axis=1)) > config.max_rate:
        result = optimal_min_time(J, mmax, d, IDENTITY, rate, None, max_rate=config.max_rate, **kw)
    return result


# --------------------------------------------------------------------------------------------
# The policy
# --------------------------------------------------------------------------------------------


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
    return OptimalSlew(
        SlewKind.GRID,
        0.0,
        np.zeros(1),
        np.zeros((0, 3)),
        np.concatenate([d, w])[None],
        J,
        mmax,
        d,
        IDENTITY.copy(),
        w,
        np.zeros(3),
        nsub,
        None,
        math.nan,
        0.0,
        0,
        reason,
    )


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
    def from_env(cls, env: Any, **kwargs: Any) -> OptimalSlewController:
        """Build from the env's public config (inertia, bounds, rate bound, control step, sub-steps)."""
        cfg = env_config(env)
        plant = PlantModel.from_config(cfg)
        cls._check_plant(plant)
        return cls(plant.inertia, plant.max_torque, plant.max_rate, plant.control_dt, cfg.n_substeps, **kwargs)

    # ---------------------------------------------------------------- planning
    def plan(self, observation: ArrayLike) -> OptimalSlew:
        """The grid slew for one observation ``(7,)`` taken at the start of a manoeuvre."""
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


# --------------------------------------------------------------------------------------------
# Command line: the reference case and a measurement of the solve time
# --------------------------------------------------------------------------------------------


def _main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m baselines.optimal",
        description="Minimum-time slew vs eigenaxis slew (symmetric body, 180 deg about a principal axis by default).",
    )
    parser.add_argument("--inertia", type=float, nargs=3, default=(1.0, 1.0, 1.0), help="principal moments [kg m^2]")
    parser.add_argument("--max-torque", type=float, nargs=3, default=(1.0, 1.0, 1.0), help="bounds [N m]")
    parser.add_argument("--axis", type=float, nargs=3, default=(0.0, 0.0, 1.0), help="rotation axis (body)")
    parser.add_argument("--angle", type=float, default=180.0, help="rotation angle [deg]")
    parser.add_argument("--intervals", type=int, nargs="+", default=[40, 60, 80], help="shooting intervals")
    parser.add_argument("--substeps", type=int, default=2)
    args = parser.parse_args(argv)
    if not is_available():
        print(INSTALL_HINT)
        return 1
    axis = np.asarray(args.axis) / np.linalg.norm(args.axis)
    half = math.radians(args.angle) / 2.0
    qf = np.concatenate([[math.cos(half)], math.sin(half) * axis])
    for n in args.intervals:
        r = optimal_min_time(
            args.inertia, args.max_torque, IDENTITY, qf, n_intervals=n, n_substeps=args.substeps, cache=False
        )
        chk = r.verify()
        fine = r.verify(8 * args.substeps)
        print(
            f"N={n:4d}  T={r.time:.6f} s  eigenaxis={r.eigenaxis_time:.6f} s  ratio={r.ratio:.5f}  "
            f"solve={r.solve_seconds:.3f} s ({r.iterations} it)  verify: {chk.final_error_deg:.2e} deg, "
            f"{chk.final_rate_error:.2e} rad/s; 8x finer RK4: {fine.final_error_deg:.2e} deg, "
            f"{fine.final_rate_error:.2e} rad/s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
