"""The public solvers: the free-time minimum, the fastest slew on the env's grid, the harness's reference.

* :func:`optimal_min_time`: the minimum-time manoeuvre on ``N`` equal intervals (free ``T``):
  a coarse solve (``N/3`` intervals) from the eigenaxis warm start, then the fine one from it.
* :func:`optimal_grid_slew`: the env holds the torque over ``control_dt``, so this re-solves the
  problem on exactly that grid (``K`` steps of ``control_dt``, the smallest ``K`` for which the
  ``K``-interval optimum fits, i.e. at most about one step longer than the optimum); its torques
  played in the env reach the target to solver precision.
  :class:`~baselines.optimal.policy.OptimalSlewController` plays them with a small trim.
* :func:`optimal_reference`: the minimum time of an env task (config, attitude, target), under
  the env's rate bound: the ``Settle/opt`` reference of the scoring harness.

Every result is cached on disk (:mod:`baselines.optimal.cache`).
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from baselines.optimal.cache import _cache_path, _lookup, _problem_key, _store
from baselines.optimal.nlp import _check, _guess, _ok, _Raw, _solve_nlp, _transfer
from baselines.optimal.problem import (
    OptimalSlew,
    OptimalSolveError,
    SlewKind,
    _as_bounds,
    _as_inertia,
    _as_int,
    _as_positive,
    _as_rate,
    _casadi,
)
from baselines.policy import env_config
from sc_attitude_env.core.quaternion import IDENTITY, as_quaternion, error_angle, quat_conj, quat_mul

__all__ = ["optimal_grid_slew", "optimal_min_time", "optimal_reference"]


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
    key = _problem_key(
        SlewKind.MIN_TIME,
        J,
        mmax,
        q0,
        qf,
        w0,
        wf,
        n=n,
        nsub=nsub,
        max_rate=max_rate,
        smoothing=float(smoothing),
        tol=tol,
    )
    path = _cache_path(cache, key)
    hit = _lookup(path)
    if hit is not None:
        return hit
    problem = {"inertia": J, "max_torque": mmax, "q0": q0, "qf": qf, "w0": w0, "wf": wf, "n_substeps": nsub}

    rest = not (np.any(w0) or np.any(wf))
    if rest and float(error_angle(q0, qf)) == 0.0:  # nothing to do
        result = OptimalSlew.zero_length(
            SlewKind.MIN_TIME,
            problem,
            eigenaxis_time=0.0,
            reference_time=0.0,
            status="Trivial",
            meta={"max_rate": max_rate},
        )
        return _store(result, path)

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
        kind=SlewKind.MIN_TIME,
        time=raw.T,
        times=np.linspace(0.0, raw.T, n + 1),
        torques=(raw.U * mmax[:, None]).T.copy(),
        states=raw.X.T.copy(),
        eigenaxis_time=t_eig,
        reference_time=raw.T,
        solve_seconds=seconds,
        iterations=iters,
        status=raw.status,
        meta={"max_rate": max_rate, "smoothing": float(smoothing), "stages": stages},
        **problem,
    )
    return _store(result, path)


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
    key = _problem_key(
        SlewKind.GRID,
        J,
        mmax,
        q0,
        qf,
        w0,
        wf,
        n=ref.n_intervals,
        nsub=nsub,
        max_rate=ref.meta.get("max_rate"),
        dt=dt,
        margin=margin,
    )
    path = _cache_path(cache, key)
    hit = _lookup(path)
    if hit is not None:
        return hit
    meta = {"max_rate": ref.meta.get("max_rate"), "dt": dt, "torque_margin": margin}
    if ref.time == 0.0:
        result = dataclasses.replace(ref, kind=SlewKind.GRID, meta=meta, from_cache=False)
        return _store(result, path)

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
        kind=SlewKind.GRID,
        time=T,
        times=dt * np.arange(K + 1),
        torques=(U * mmax[:, None]).T.copy(),
        states=X.T.copy(),
        eigenaxis_time=ref.eigenaxis_time,
        reference_time=ref.time,
        solve_seconds=ref.solve_seconds + seconds,
        iterations=ref.iterations + iters,
        status=status,
        meta=meta,
        **ref.problem,
    )
    return _store(result, path)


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
