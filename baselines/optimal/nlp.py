"""The transcription of the minimum-time problem and its IPOPT solve, with the warm start.

Transcription: direct multiple shooting on ``N`` intervals of equal length ``T/N`` (``t = T tau``,
``tau in [0, 1]``, ``T`` free), the torque held constant on each interval (zero-order hold, as in
the env), the state propagated over an interval by ``n_substeps`` classical RK4 steps with the
quaternion renormalised after each step -- the *same* integrator as the env
(:func:`sc_attitude_env.core.dynamics.rk4_step`), written symbolically in CasADi. The NLP is
solved by IPOPT. Variables are scaled (time by ``t_ref = sqrt(lambda_max(J)/min(max_torque))``,
rate by ``1/t_ref``, torque by ``max_torque``) so that it is well conditioned for any units.

Warm start (:func:`_guess`): the exact eigenaxis schedule
(:func:`baselines.eigenaxis.eigenaxis_min_time`), i.e. the states along the eigenaxis and its
torques, plus a small deterministic perturbation of the torques: the eigenaxis slew is a
stationary point of the NLP whenever the problem has a reflection symmetry (e.g. a
principal-axis rotation), and IPOPT started exactly on it would not leave it. Mesh refinement
(:func:`_transfer`): a coarse solve warm-starts the fine one, which is cheaper and more robust
than a cold fine solve on bang-bang solutions. No regularisation of the torque is used by
default: the objective is ``T`` alone (IPOPT copes with the bang-bang structure); a smoothness
penalty ``rho sum |dU|^2`` is available. A solution counts only if re-integrating its torques
(:func:`_ok`) reaches the target: IPOPT's "success" alone is not trusted.
"""

from __future__ import annotations

import functools
import time
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from baselines.eigenaxis import eigenaxis_from_quaternions, eigenaxis_min_time
from baselines.optimal.problem import _casadi, _time_scale
from sc_attitude_env.core.dynamics import rk4_step
from sc_attitude_env.core.quaternion import error_angle, quat_mul

# IPOPT statuses accepted as a solution.
_OK_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# A solution is rejected if re-integrating it misses the target by more than this [rad] / [rad/s
# relative to 1/t_ref]: IPOPT said "success" but the constraints do not hold.
_ACCEPT_ANGLE = 1e-6
_ACCEPT_RATE = 1e-6
# Amplitude (fraction of the bound) of the symmetry-breaking perturbation of the warm start.
_PERTURB = 0.1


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


# --- guesses and mesh transfer -----------------------------------------------------------------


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
