"""Eigenaxis slew: rest-to-rest rotation about one body-fixed axis (Petrov, Bodner & Alekseev 1970, SPEC section 5).

Petrov, Bodner & Alekseev (1970) turn the spacecraft about a single axis ``e`` fixed in the
body, with the angular velocity kept on that axis, and choose the per-axis torques so that the
rotation takes the least time (or the least fuel in a given time). This module computes that
manoeuvre exactly and turns it into a time-indexed torque schedule. Pure NumPy/SciPy: no
gymnasium or torch import.

Conventions (used by every function below)
-------------------------------------------
* ``axis`` ``e``: (3,) rotation axis in **body** components (any non-zero vector; it is
  normalised). The body turns about the body-fixed ``e`` by the right-hand rule.
* ``inertia`` ``J``: (3, 3) symmetric positive-definite inertia in body axes [kg m^2], or
  (3,) principal moments, taken as ``diag(J1, J2, J3)``.
* ``max_torque``: (3,) per-body-axis bounds ``|M_i| <= max_torque_i`` [N m] (a scalar is
  broadcast to all three axes).
* ``angle`` ``Phi``: rotation angle [rad], normally in ``[0, pi]`` (the shorter way, as returned
  by :func:`eigenaxis_from_quaternions`). Values up to ``2*pi`` are accepted and mean "turn that
  far about ``+e``" (the long way round); larger or negative values are rejected.
* ``max_rate``: optional bound on the rotation rate ``phidot`` [rad/s]; ``None`` = unlimited.
* Quaternions: scalar first ``(l0, l1, l2, l3)``, Hamilton product, ``q`` is the attitude of
  the body w.r.t. the reference frame (``S(q)`` maps reference to body components), as in
  SPEC section 1.
* Time ``t`` [s] runs from 0 (start of the slew, at rest) to ``T`` (end, at rest).

Physics
-------
With ``w = phidot * e`` (Petrov, Bodner & Alekseev 1970, eq. 5) Euler's equation ``J dw/dt + w x J w = M`` gives the
torque that keeps the rotation on the axis,

    M = c * phiddot + g * phidot**2,   c = J e,   g = e x (J e),

i.e. Petrov, Bodner & Alekseev 1970, eq. (16) ``M_i = J_i e_i phiddot + (J_{i+2} - J_{i+1}) e_{i+1} e_{i+2} phidot^2``
generalised to a full ``J``. The second term compensates the gyroscopic torque. With
``x = phidot**2`` each bound ``|M_i| <= Mmax_i`` (``c_i != 0``) is the band

    -(alpha_i + beta_i x) <= phiddot <= alpha_i - beta_i x,  alpha_i = Mmax_i/|c_i|, beta_i = g_i/c_i,

so the admissible acceleration interval ``[u_lo(x), u_hi(x)]`` is the intersection of straight
lines in ``x`` and does not depend on ``phi``. An axis with ``c_i = 0`` only bounds the rate:
``|g_i| x <= Mmax_i``. The rate can never exceed ``s_lim = sqrt(min_i Mmax_i/|g_i|)`` (the gyroscopic
torque alone saturates an axis there; ``u_hi`` or ``u_lo`` reaches 0) nor ``max_rate``.

Minimum time (Bobrow 1985; Shin & McKay 1985): in the phase plane ``(phi, phidot)`` the optimal
profile is the lower of the maximum-acceleration curve from ``(0, 0)`` and the maximum-braking
curve into ``(Phi, 0)``, capped by ``s_lim``. Because the bounds are piecewise linear in ``x`` and
independent of ``phi``, both curves are solved in closed form piece by piece: on a piece
``phiddot = alpha - beta phidot^2`` is a Riccati equation whose solution is a ``tanh`` law
(``beta > 0``), a ``tan`` law (``beta < 0``) or a parabola (``beta = 0``) (Petrov, Bodner & Alekseev
1970, eqs. 20-22, 27).
The curves are therefore integrated exactly (to rounding), using ``phidot`` as the independent
variable (``dt = dphidot/phiddot``, ``dphi = phidot dphidot/phiddot``) so there is no ``1/phidot``
singularity at the rest end points. The meeting point is found with Brent's method on the
angle travelled while accelerating (not on the rate: a curve that creeps up to the gyroscopic
rate limit is flat in rate to rounding, but its time and rate are well-conditioned in angle).

The closed form of Petrov, Bodner & Alekseev (1970, eqs. 20-29) is the special case where one axis
saturates throughout;
:func:`eigenaxis_closed_form` evaluates it independently and checks its assumption.

Fixed time (Petrov, Bodner & Alekseev 1970, eq. 32): accelerate at the maximum to a coast rate ``s_c``, coast (the
torque then only compensates the gyroscopic term, ``M = g s_c^2``), brake at the maximum; ``s_c``
is chosen so that the slew lasts the requested time. Fuel ``Q = int sum_i |M_i| dt`` (eq. 13).
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from sc_attitude_env.core import validation as V
from sc_attitude_env.core.quaternion import as_quaternion, quat_conj, quat_mul, quat_to_axis_angle
from sc_attitude_env.core.validation import validate_inertia

__all__ = [
    "EigenaxisSchedule",
    "MinTimeResult",
    "Phase",
    "SchedulePiece",
    "eigenaxis_closed_form",
    "eigenaxis_fixed_time",
    "eigenaxis_from_quaternions",
    "eigenaxis_min_time",
    "fuel",
]

_TWO_PI = 2.0 * math.pi
# |c_i| below this fraction of |c| is treated as c_i = 0 (the axis then only limits the rate).
_C_ZERO = 1e-12
# |g_i| below this fraction of ||J|| is rounding noise from e x (J e) and is set to 0.
_G_ZERO = 1e-14
# Relative tolerance of the "one axis binds throughout" check of the closed form.
_BIND_RTOL = 1e-10
# Below this |p| the series of the entire functions below are used (avoids 0/0).
_SERIES = 1e-8


# --------------------------------------------------------------------------------------------
# Input validation
# --------------------------------------------------------------------------------------------


def _as_inertia(inertia: ArrayLike) -> NDArray[np.float64]:
    """(3, 3) SPD, physically realisable inertia [kg m^2] from a (3, 3) matrix or (3,) moments."""
    return validate_inertia(inertia)


def _as_axis(axis: ArrayLike) -> NDArray[np.float64]:
    """Unit (3,) body axis from a finite non-zero 3-vector."""
    try:
        arr = np.asarray(axis, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"axis must be a finite non-zero 3-vector: {exc}") from None
    if arr.shape != (3,):
        raise ValueError(f"axis must have shape (3,) (body frame), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"axis must be finite and non-zero, got {arr.tolist()}")
    norm = float(np.linalg.norm(arr))
    if not norm > 1e-12:
        raise ValueError(f"axis must be a non-zero 3-vector (norm > 1e-12), got {arr.tolist()}")
    return arr / norm


def _as_angle(angle: float) -> float:
    phi = V.in_range(angle, "angle", 0.0, _TWO_PI * (1.0 + 1e-12), unit="rad (2*pi at most, normally [0, pi])")
    return min(phi, _TWO_PI)


def _as_max_torque(max_torque: ArrayLike) -> NDArray[np.float64]:
    try:
        arr = np.asarray(max_torque, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"max_torque must be finite and > 0 N m on every axis: {exc}") from None
    if arr.shape == ():
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise ValueError(f"max_torque must be a scalar or have shape (3,) [N m], got shape {arr.shape}")
    if not (np.all(np.isfinite(arr)) and np.all(arr > 0.0)):
        raise ValueError(f"max_torque must be finite and > 0 N m on every axis, got {arr.tolist()}")
    return arr


def _as_max_rate(max_rate: float | None) -> float:
    """``inf`` for no limit."""
    if max_rate is None:
        return math.inf
    try:
        rate = float(max_rate)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"max_rate must be None or a number > 0 rad/s: {exc}") from None
    if math.isnan(rate) or not rate > 0.0:
        raise ValueError(f"max_rate must be None or > 0 rad/s, got {max_rate!r}")
    return rate


def _axis_coefficients(J: NDArray[np.float64], e: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """``c = J e``, ``g = e x (J e)`` (Petrov, Bodner & Alekseev 1970, eq. 16 generalised), rounding noise zeroed."""
    c = J @ e
    g = np.cross(e, c)
    g[np.abs(g) <= _G_ZERO * np.linalg.norm(J, 2)] = 0.0
    return c, g


# --------------------------------------------------------------------------------------------
# Stable special functions (vectorised). sqrt of a negative argument continues analytically:
# tanh(i y)/(i y) = tan(y)/y, cosh(i y) = cos(y), artanh(i y)/(i y) = arctan(y)/y.
# --------------------------------------------------------------------------------------------


def _tanhc(p: NDArray) -> NDArray:
    """tanh(sqrt p)/sqrt p (tan(sqrt -p)/sqrt -p for p < 0)."""
    p = np.asarray(p, dtype=np.float64)
    out = 1.0 - p / 3.0 + 2.0 * p * p / 15.0
    big = np.abs(p) >= _SERIES
    pos = big & (p > 0)
    neg = big & (p < 0)
    x = np.sqrt(np.abs(np.where(big, p, 1.0)))
    out = np.where(pos, np.tanh(x) / x, out)
    out = np.where(neg, np.tan(x) / x, out)
    return out


def _lncoshc(p: NDArray) -> NDArray:
    """ln cosh(sqrt p)/p (ln cos(sqrt -p)/p for p < 0), = 1/2 at p = 0."""
    p = np.asarray(p, dtype=np.float64)
    out = 0.5 - p / 12.0 + p * p / 45.0
    big = np.abs(p) >= _SERIES
    pos = big & (p > 0)
    neg = big & (p < 0)
    pb = np.where(big, p, 1.0)
    x = np.sqrt(np.abs(pb))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # ln cosh x = log1p(2 sinh^2(x/2)) (accurate for small x), x - ln2 + log1p(e^-2x) (large x)
        lc_pos = np.where(
            x < 20.0,
            np.log1p(2.0 * np.sinh(0.5 * np.minimum(x, 20.0)) ** 2),
            x - math.log(2.0) + np.log1p(np.exp(-2.0 * x)),
        )
        lc_neg = np.log1p(-2.0 * np.sin(0.5 * x) ** 2)  # ln cos x
    out = np.where(pos, lc_pos / pb, out)
    out = np.where(neg, lc_neg / pb, out)
    return out


def _sech2(p: NDArray) -> NDArray:
    """1/cosh^2(sqrt p) (1/cos^2(sqrt -p) for p < 0)."""
    p = np.asarray(p, dtype=np.float64)
    x = np.sqrt(np.abs(p))
    ex = np.exp(-2.0 * x)
    pos = 4.0 * ex / (1.0 + ex) ** 2
    with np.errstate(divide="ignore"):
        neg = 1.0 / np.cos(x) ** 2
    return np.where(p >= 0, pos, neg)


def _atanhc(q: NDArray) -> NDArray:
    """artanh(sqrt q)/sqrt q (arctan(sqrt -q)/sqrt -q for q < 0), = 1 at q = 0."""
    q = np.asarray(q, dtype=np.float64)
    out = 1.0 + q / 3.0 + q * q / 5.0
    big = np.abs(q) >= _SERIES
    pos = big & (q > 0)
    neg = big & (q < 0)
    x = np.sqrt(np.abs(np.where(big, q, 0.25)))
    with np.errstate(divide="ignore"):
        out = np.where(pos, np.arctanh(np.minimum(x, 1.0)) / x, out)
    out = np.where(neg, np.arctan(x) / x, out)
    return out


def _log1pc(z: NDArray) -> NDArray:
    """log1p(z)/z, = 1 at z = 0."""
    z = np.asarray(z, dtype=np.float64)
    small = np.abs(z) < _SERIES
    zs = np.where(small, 1.0, z)
    with np.errstate(divide="ignore"):
        return np.where(small, 1.0 - z / 2.0 + z * z / 3.0, np.log1p(zs) / zs)


# --------------------------------------------------------------------------------------------
# One Riccati piece  d(phidot)/dt = alpha - beta phidot^2  (Petrov, Bodner & Alekseev 1970, eqs. 20-22, 27)
# --------------------------------------------------------------------------------------------


def _piece_time(s0: float, s1: float, alpha: float, beta: float) -> float:
    """Time [s] to go from rate s0 to s1 >= s0: int_{s0}^{s1} ds/(alpha - beta s^2).

    ``artanh``/``arctan`` difference written with the addition theorem so it stays accurate
    for small ``beta``; ``inf`` if s1 reaches the zero of the acceleration.
    """
    den = alpha - beta * s0 * s1
    if den <= 0.0:
        return math.inf
    ds = s1 - s0
    q = alpha * beta * ds * ds / (den * den)
    if q >= 1.0:
        return math.inf
    return float(ds / den * _atanhc(q))


def _piece_dist(s0: float, s1: float, alpha: float, beta: float) -> float:
    """Angle [rad] travelled from rate s0 to s1: int s ds/(alpha - beta s^2)."""
    u0 = alpha - beta * s0 * s0
    dx = s1 * s1 - s0 * s0
    r = -beta * dx / u0
    if r <= -1.0:
        return math.inf
    return float(dx / (2.0 * u0) * _log1pc(r))


def _piece_rate_at(d: float, s0: float, alpha: float, beta: float) -> float:
    """Rate [rad/s] after travelling ``d`` [rad] from rate s0 on a piece.

    ``phiddot`` obeys ``du/dphi = -2 beta u``, so ``u = u0 exp(-2 beta d)`` and
    ``s^2 = s0^2 + 2 u0 d (1 - exp(-2 beta d))/(2 beta d)``; well-conditioned also where the rate
    approaches the zero of the acceleration asymptotically.
    """
    u0 = alpha - beta * s0 * s0
    y = 2.0 * beta * d
    e = 1.0 if y == 0.0 else -math.expm1(-y) / y
    return math.sqrt(s0 * s0 + 2.0 * u0 * d * e)


def _piece_time_at(d: float, s0: float, alpha: float, beta: float) -> float:
    """Time [s] to travel ``d`` [rad] from rate s0 on a piece (well-conditioned in ``d``)."""
    u0 = alpha - beta * s0 * s0
    if beta > 0.0 and 2.0 * beta * d > math.log(2.0 * u0 / alpha):
        # u < alpha/2: near the asymptotic rate sqrt(alpha/beta). With w s = tanh(theta),
        # u = alpha sech^2(theta), so cosh(theta) = sqrt(alpha/u0) exp(beta d).
        k = math.sqrt(alpha * beta)
        theta0 = math.atanh(math.sqrt(beta / alpha) * s0)
        log_x = 0.5 * math.log(alpha / u0) + beta * d  # ln cosh(theta)
        if log_x > 20.0:
            theta = math.log(2.0) + log_x
        else:
            theta = math.acosh(math.exp(log_x))
        return (theta - theta0) / k
    return _piece_time(s0, _piece_rate_at(d, s0, alpha, beta), alpha, beta)


def _piece_state(tau, s0, alpha, beta):
    """State after time ``tau`` on a piece started at rate ``s0`` (all arrays, broadcast).

    Returns ``(dphi, s, u)``: angle travelled [rad], rate [rad/s], acceleration [rad/s^2].
    Closed-form Riccati solution: s = (alpha tau T + s0)/(1 + beta s0 tau T), T = tanhc(alpha beta tau^2).
    """
    p = alpha * beta * tau * tau
    tc = _tanhc(p)
    z = beta * s0 * tau * tc
    den = 1.0 + z
    s = (alpha * tau * tc + s0) / den
    u = (alpha - beta * s0 * s0) * _sech2(p) / (den * den)
    dphi = alpha * tau * tau * _lncoshc(p) + s0 * tau * tc * _log1pc(z)
    return dphi, s, u


class _Curve:
    """Maximum-acceleration curve from rest: phiddot = min_i (alpha_i - beta_i phidot^2).

    Used for acceleration (``beta_i = g_i/c_i``) and, in reversed time from the end, for braking
    (``beta_i = -g_i/c_i``). Stored as pieces in rate ``[s0_j, s1_j]`` on which one line ``j``
    (one body axis) is active, with cumulative time and angle at the start of each piece.
    """

    def __init__(self, alpha: NDArray, beta: NDArray, axes: NDArray, x_end: float):
        # Lower envelope of the lines l_i(x) = alpha_i - beta_i x on [0, x_end], x = phidot^2.
        cuts = {0.0}
        n = len(alpha)
        for i in range(n):
            for j in range(i + 1, n):
                if beta[i] != beta[j]:
                    x = (alpha[i] - alpha[j]) / (beta[i] - beta[j])
                    if 0.0 < x < x_end:
                        cuts.add(float(x))
        xs = sorted(cuts) + [x_end]
        pieces: list[list[float]] = []
        for x0, x1 in zip(xs[:-1], xs[1:]):
            xm = 0.5 * (x0 + x1) if math.isfinite(x1) else 2.0 * x0 + 1.0
            k = int(np.argmin(alpha - beta * xm))
            if pieces and pieces[-1][4] == axes[k]:
                pieces[-1][1] = x1
            else:
                pieces.append([x0, x1, float(alpha[k]), float(beta[k]), int(axes[k])])
        self.s0 = np.sqrt([p[0] for p in pieces])
        self.s1 = np.sqrt([p[1] for p in pieces])
        self.alpha = np.array([p[2] for p in pieces])
        self.beta = np.array([p[3] for p in pieces])
        self.axes = np.array([p[4] for p in pieces], dtype=int)
        t0, phi0 = [0.0], [0.0]
        for j in range(len(pieces) - 1):
            t0.append(t0[-1] + _piece_time(self.s0[j], self.s1[j], self.alpha[j], self.beta[j]))
            phi0.append(phi0[-1] + _piece_dist(self.s0[j], self.s1[j], self.alpha[j], self.beta[j]))
        self.t0 = np.array(t0)
        self.phi0 = np.array(phi0)
        # acceleration left at the end rate; ~0 when the curve only tends to it asymptotically
        self.u_end = float(self.alpha[-1] - self.beta[-1] * x_end) if math.isfinite(x_end) else math.inf
        self.singular_end = self.u_end <= 1e-12 * float(np.max(alpha))

    def _index(self, s: float) -> int:
        return int(np.clip(np.searchsorted(self.s0, s, side="right") - 1, 0, len(self.s0) - 1))

    def time(self, s: float) -> float:
        """Time [s] to accelerate from rest to rate s."""
        j = self._index(s)
        return float(self.t0[j] + _piece_time(self.s0[j], s, self.alpha[j], self.beta[j]))

    def dist(self, s: float) -> float:
        """Angle [rad] needed to accelerate from rest to rate s."""
        j = self._index(s)
        return float(self.phi0[j] + _piece_dist(self.s0[j], s, self.alpha[j], self.beta[j]))

    def _dindex(self, d: float) -> int:
        return int(np.clip(np.searchsorted(self.phi0, d, side="right") - 1, 0, len(self.phi0) - 1))

    def rate_at(self, d: float) -> float:
        """Rate [rad/s] after accelerating from rest over the angle d [rad] (capped at the end)."""
        j = self._dindex(d)
        s = _piece_rate_at(d - self.phi0[j], self.s0[j], self.alpha[j], self.beta[j])
        return min(s, float(self.s1[j]))

    def time_at(self, d: float) -> float:
        """Time [s] to accelerate from rest over the angle d [rad]."""
        j = self._dindex(d)
        return float(self.t0[j] + _piece_time_at(d - self.phi0[j], self.s0[j], self.alpha[j], self.beta[j]))

    def pieces_until(self, t_end: float) -> list[tuple[float, float, int]]:
        """``(t_start, t_end, axis)`` of the pieces traversed during the first ``t_end`` seconds."""
        out = []
        for j in range(len(self.t0)):
            if self.t0[j] >= t_end and j > 0:
                break
            nxt = float(self.t0[j + 1]) if j + 1 < len(self.t0) else math.inf
            out.append((float(self.t0[j]), min(nxt, t_end), int(self.axes[j])))
        return out

    def state(self, tau: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """``(phi, phidot, phiddot)`` at times ``tau`` [s] after leaving rest (any shape)."""
        j = np.clip(np.searchsorted(self.t0, tau, side="right") - 1, 0, len(self.t0) - 1)
        dphi, s, u = _piece_state(tau - self.t0[j], self.s0[j], self.alpha[j], self.beta[j])
        return self.phi0[j] + dphi, s, u


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------


class Phase(enum.Enum):
    """Phase of an eigenaxis slew."""

    ACCELERATE = "accelerate"
    COAST = "coast"
    BRAKE = "brake"


class SchedulePiece(NamedTuple):
    """A time interval on which one phase runs with one binding body axis.

    ``axis`` is the index (0, 1, 2) of the saturated torque axis, ``None`` while coasting.
    """

    t_start: float
    t_end: float
    phase: Phase
    axis: int | None


class EigenaxisSchedule:
    """Time-indexed rest-to-rest slew about a body-fixed axis (phase-plane solution).

    ``EigenaxisSchedule(inertia, axis, angle, max_torque, max_rate=None)`` computes the
    minimum-time profile (module docstring); a ``max_rate`` below the unconstrained peak rate
    gives an accelerate-coast-brake profile. :func:`eigenaxis_fixed_time` returns instances of
    this class whose coast is stretched to the requested duration.

    Parameters: ``inertia`` (3, 3) or (3,) [kg m^2]; ``axis`` (3,) body frame (normalised);
    ``angle`` [rad] in [0, 2*pi]; ``max_torque`` (3,) or scalar [N m]; ``max_rate`` [rad/s] or None.

    Attributes
    ----------
    time : float
        Duration ``T`` [s].
    switch_times : tuple of float
        Phase boundaries [s]: ``(t1,)`` accelerate -> brake, or ``(t1, t2)`` with a coast
        between (rate limit reached); ``()`` for a zero angle.
    axis : (3,) unit axis; ``angle`` : Phi [rad]; ``peak_rate`` : highest rate [rad/s];
    ``pieces`` : tuple of :class:`SchedulePiece` (phases subdivided where the binding axis changes);
    ``c``, ``g`` : (3,) coefficients of ``M = c phiddot + g phidot^2``; ``inertia``, ``max_torque``.

    The evaluation methods take a float or an array ``t`` of shape (...,) [s]. Before 0 they
    return rest at phi = 0, after ``T`` rest at ``phi = Phi`` with zero torque. Phases are closed
    on the left: the value at a switch time belongs to the phase that starts there.
    """

    def __init__(
        self,
        inertia: ArrayLike,
        axis: ArrayLike,
        angle: float,
        max_torque: ArrayLike,
        max_rate: float | None = None,
    ) -> None:
        self.inertia = _as_inertia(inertia)
        self.axis = _as_axis(axis)
        self.angle = _as_angle(angle)
        self.max_torque = _as_max_torque(max_torque)
        self.max_rate = None if max_rate is None else _as_max_rate(max_rate)
        rate_cap = _as_max_rate(max_rate)
        self.c, self.g = _axis_coefficients(self.inertia, self.axis)
        c, g, mmax = self.c, self.g, self.max_torque

        # Rate limit: gyroscopic torque alone saturates an axis (|g_i| x = Mmax_i), or max_rate.
        with np.errstate(divide="ignore"):
            x_gyro = float(np.min(np.where(g != 0.0, mmax / np.abs(g), np.inf)))
        x_lim = min(x_gyro, rate_cap * rate_cap)
        self._s_lim = math.sqrt(x_lim)

        # Acceleration and braking lines of the axes with c_i != 0 (module docstring).
        live = np.flatnonzero(np.abs(c) > _C_ZERO * np.linalg.norm(c))
        alpha = mmax[live] / np.abs(c[live])
        beta = g[live] / c[live]
        self._acc = _Curve(alpha, beta, live, x_lim)
        self._brk = _Curve(alpha, -beta, live, x_lim)  # braking = accelerating in reversed time

        self._solve_phase_plane()

    # ---------------------------------------------------------------- phase-plane solution
    def _solve_phase_plane(self) -> None:
        phi_total = self.angle
        acc, brk, s_lim = self._acc, self._brk, self._s_lim
        if phi_total == 0.0:
            self._set_profile(0.0, 0.0, 0.0, 0.0, 0.0)
            return
        # Angles needed to reach the rate limit (inf if a curve only tends to it asymptotically).
        finite = math.isfinite(s_lim)
        d_acc_lim = acc.dist(s_lim) if finite and not acc.singular_end else math.inf
        d_brk_lim = brk.dist(s_lim) if finite and not brk.singular_end else math.inf
        if d_acc_lim + d_brk_lim <= phi_total:  # rate limit reached: coast at it
            self._set_profile(
                s_lim, d_acc_lim, acc.time(s_lim), brk.time(s_lim), (phi_total - d_acc_lim - d_brk_lim) / s_lim
            )
            return

        # The curves meet: find the angle d travelled while accelerating where the forward
        # curve's rate equals the backward curve's rate. gap(d) increases; on [lo, hi] neither
        # curve is capped. Using angles (not rates) keeps this well-conditioned when a curve
        # creeps up to the gyroscopic rate limit (its rate is then flat in floating point).
        def gap(d: float) -> float:
            return acc.rate_at(d) - brk.rate_at(phi_total - d)

        lo, hi = max(0.0, phi_total - d_brk_lim), min(phi_total, d_acc_lim)
        if gap(lo) >= 0.0:
            d_star = lo
        elif gap(hi) <= 0.0:
            d_star = hi
        else:
            d_star = brentq(gap, lo, hi, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=500)
        s_star = 0.5 * (acc.rate_at(d_star) + brk.rate_at(phi_total - d_star))
        self._set_profile(s_star, d_star, acc.time_at(d_star), brk.time_at(phi_total - d_star), 0.0)

    def _set_profile(self, s_peak: float, d_acc: float, t_acc: float, t_brk: float, coast_time: float) -> None:
        """Store the accelerate-(coast)-brake profile: peak rate ``s_peak`` [rad/s], angle
        ``d_acc`` [rad] and time ``t_acc`` [s] of the acceleration, braking time ``t_brk`` [s],
        coast time [s]."""
        self.peak_rate = s_peak
        self._phi1 = d_acc
        self._t1 = t_acc
        self._tb = t_brk
        self._tc = max(coast_time, 0.0)
        self._t2 = self._t1 + self._tc
        self.time = self._t2 + self._tb
        if s_peak == 0.0:
            self.switch_times: tuple[float, ...] = ()
        elif self._tc > 0.0:
            self.switch_times = (self._t1, self._t2)
        else:
            self.switch_times = (self._t1,)
        pieces = []
        if s_peak > 0.0:
            for a, b, k in self._acc.pieces_until(self._t1):
                pieces.append(SchedulePiece(a, b, Phase.ACCELERATE, k))
            if self._tc > 0.0:
                pieces.append(SchedulePiece(self._t1, self._t2, Phase.COAST, None))
            for a, b, k in reversed(self._brk.pieces_until(self._tb)):
                pieces.append(SchedulePiece(self.time - b, self.time - a, Phase.BRAKE, k))
        self.pieces = tuple(pieces)

    def _stretch_to(self, duration: float) -> None:
        """Hold the end state until ``duration`` (zero angle) or lengthen the coast to it."""
        if self.peak_rate == 0.0:
            self.time = float(duration)
            return
        coast = duration - self._t1 - self._tb
        if coast > 0.0:
            self._set_profile(self.peak_rate, self._phi1, self._t1, self._tb, coast)

    # ---------------------------------------------------------------- evaluation
    def _evaluate(self, t: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
        t = np.asarray(t, dtype=np.float64)
        phi = np.zeros_like(t)
        s = np.zeros_like(t)
        u = np.zeros_like(t)
        if self.peak_rate == 0.0:
            return phi + np.where(t >= self.time, self.angle, 0.0), s, u
        acc = (t >= 0.0) & (t < self._t1)
        cst = (t >= self._t1) & (t < self._t2)
        brk = (t >= self._t2) & (t < self.time)
        end = t >= self.time
        if np.any(acc):
            pa, sa, ua = self._acc.state(t[acc])
            phi[acc], s[acc], u[acc] = pa, sa, ua
        if np.any(cst):
            phi[cst] = self._phi1 + self.peak_rate * (t[cst] - self._t1)
            s[cst] = self.peak_rate
        if np.any(brk):
            pb, sb, ub = self._brk.state(self.time - t[brk])  # reversed time from the end
            phi[brk], s[brk], u[brk] = self.angle - pb, sb, -ub
        phi[end] = self.angle
        return phi, s, u

    def phi(self, t: ArrayLike) -> NDArray[np.float64] | float:
        """Rotation angle phi(t) [rad] about ``axis``; shape of ``t``."""
        return _out(self._evaluate(t)[0], t)

    def rate(self, t: ArrayLike) -> NDArray[np.float64] | float:
        """Rotation rate phidot(t) [rad/s]; body angular velocity is ``rate * axis``."""
        return _out(self._evaluate(t)[1], t)

    def accel(self, t: ArrayLike) -> NDArray[np.float64] | float:
        """Angular acceleration phiddot(t) [rad/s^2]."""
        return _out(self._evaluate(t)[2], t)

    def angular_velocity(self, t: ArrayLike) -> NDArray[np.float64]:
        """Body angular velocity w = phidot e, shape (..., 3) [rad/s]."""
        return np.asarray(self._evaluate(t)[1])[..., None] * self.axis

    def torque(self, t: ArrayLike) -> NDArray[np.float64]:
        """Body control torque M = c phiddot + g phidot^2 (Petrov, Bodner & Alekseev 1970, eq. 16), (..., 3) [N m].

        Clipped to ``+-max_torque`` (removes rounding excess of order 1e-15 relative).
        """
        _, s, u = self._evaluate(t)
        m = u[..., None] * self.c + (s * s)[..., None] * self.g
        return np.clip(m, -self.max_torque, self.max_torque)

    def __repr__(self) -> str:
        return (
            f"EigenaxisSchedule(axis={np.round(self.axis, 6).tolist()}, angle={self.angle:.6g} rad, "
            f"time={self.time:.6g} s, switch_times={tuple(round(x, 6) for x in self.switch_times)})"
        )


def _out(value: NDArray, t: ArrayLike) -> NDArray[np.float64] | float:
    return float(value) if np.ndim(t) == 0 else value


class MinTimeResult(NamedTuple):
    """Minimum-time eigenaxis slew.

    ``time`` [s]; ``switch_times`` [s] (phase boundaries, see :class:`EigenaxisSchedule`);
    ``schedule`` the time-indexed :class:`EigenaxisSchedule`.
    """

    time: float
    switch_times: tuple[float, ...]
    schedule: EigenaxisSchedule


def eigenaxis_min_time(
    inertia: ArrayLike,
    axis: ArrayLike,
    angle: float,
    max_torque: ArrayLike,
    max_rate: float | None = None,
) -> MinTimeResult:
    """Exact minimum time of a rest-to-rest rotation by ``angle`` about the body axis ``axis``.

    Phase-plane method (Bobrow 1985; Shin & McKay 1985) with every per-axis bound
    ``|M_i| <= max_torque_i``, any SPD inertia, and an optional rate bound ``max_rate``
    [rad/s]; see the module docstring. Valid for any number of axes binding in turn, axes with
    ``(J e)_i = 0``, and the gyroscopic rate limit (the profile coasts when it reaches a rate
    limit). Shapes/units as in the module docstring.
    """
    sched = EigenaxisSchedule(inertia, axis, angle, max_torque, max_rate)
    return MinTimeResult(sched.time, sched.switch_times, sched)


def eigenaxis_closed_form(
    inertia: ArrayLike, axis: ArrayLike, angle: float, max_torque: ArrayLike
) -> MinTimeResult | None:
    """Closed-form minimum time of Petrov, Bodner & Alekseev (1970) (eqs. 20-29), or ``None`` if it does not apply.

    Assumption: one body axis ``k`` saturates during the whole slew (acceleration and braking).
    With ``a = |J_k e_k|``, ``b = |(J_{k+2} - J_{k+1}) e_{k+1} e_{k+2}|`` (for a full ``J``:
    ``a = |(J e)_k|``, ``b = |(e x J e)_k|``), ``m = M_k/a``, ``n = sqrt(M_k b)/a``:

        lambda^2 = tanh((b/a) Phi),   T_m = (arctan(lambda) + artanh(lambda)) / n     (eq. 29)

    and ``T = 2 sqrt(Phi a / M_k)`` in the limit ``b -> 0``. The phase in which the gyroscopic
    term takes torque away from the control (``phiddot = m - (b/a) phidot^2``, rate
    ``(m/n) tanh(n t)``, eqs. 21-22) lasts ``artanh(lambda)/n``; the other (``tan`` law, eq. 27)
    lasts ``arctan(lambda)/n``. Which comes first is the sign of ``beta_k = g_k/c_k``:
    ``c_k g_k > 0`` -> tanh while accelerating (the paper's case: a_i, b_i of one sign),
    ``switch_times = (artanh(lambda)/n,)``; ``c_k g_k < 0`` -> tan law first,
    ``switch_times = (arctan(lambda)/n,)``.

    The binding check: the lines of axis ``k`` must be the lowest of all axes at rate 0 and at
    the peak rate ``phidot*^2 = M_k lambda^2 / b`` (they are straight in ``phidot^2``, so then
    everywhere in between), and axes with ``(J e)_i = 0`` must not saturate (``|g_i| phidot*^2 <= M_i``).
    ``schedule`` is the exact phase-plane schedule (identical under the assumption).
    """
    J = _as_inertia(inertia)
    e = _as_axis(axis)
    phi_total = _as_angle(angle)
    mmax = _as_max_torque(max_torque)
    c, g = _axis_coefficients(J, e)
    live = np.abs(c) > _C_ZERO * np.linalg.norm(c)
    alpha = np.where(live, mmax / np.where(live, np.abs(c), 1.0), np.inf)
    beta = np.where(live, g / np.where(live, c, 1.0), 0.0)

    for k in np.flatnonzero(live)[np.argsort(alpha[live])]:
        a, b, m_k = abs(c[k]), abs(g[k]), mmax[k]
        eps = b * phi_total / a  # (n^2/m) Phi, eq. 29
        lam2 = math.tanh(eps)  # lambda^2
        ratio = lam2 / eps if eps > 0.0 else 1.0  # tanh(eps)/eps
        x_peak = (m_k / a) * phi_total * ratio  # phidot*^2 = M_k lambda^2 / b
        lam_over_n = math.sqrt(phi_total * a / m_k * ratio)  # lambda / n
        ok = True
        for x in (0.0, x_peak):
            acc_k = alpha[k] - beta[k] * x
            brk_k = alpha[k] + beta[k] * x
            tol = _BIND_RTOL * alpha[k]
            acc_i = np.where(live, alpha - beta * x, np.inf)
            brk_i = np.where(live, alpha + beta * x, np.inf)
            if np.any(acc_i < acc_k - tol) or np.any(brk_i < brk_k - tol) or acc_k < -tol:
                ok = False
        if np.any(~live & (np.abs(g) * x_peak > mmax * (1.0 + _BIND_RTOL))):
            ok = False
        if not ok:
            continue
        t_tanh = lam_over_n * float(_atanhc(lam2))  # artanh(lambda)/n
        t_tan = lam_over_n * float(_atanhc(-lam2))  # arctan(lambda)/n
        t_total = t_tanh + t_tan  # T_m, eq. 29 (-> 2 sqrt(Phi a/M_k))
        t1 = t_tanh if beta[k] >= 0.0 else t_tan
        sched = EigenaxisSchedule(J, e, phi_total, mmax)
        if phi_total == 0.0:
            return MinTimeResult(0.0, (), sched)
        return MinTimeResult(t_total, (t1,), sched)
    return None


def eigenaxis_fixed_time(
    inertia: ArrayLike,
    axis: ArrayLike,
    angle: float,
    max_torque: ArrayLike,
    duration: float,
    max_rate: float | None = None,
) -> EigenaxisSchedule:
    """Accelerate-coast-brake eigenaxis slew lasting exactly ``duration`` [s] (Petrov, Bodner & Alekseev 1970, eq. 32).

    Maximum acceleration to the coast rate ``s_c``, coast at ``s_c`` (torque ``g s_c^2`` only
    compensates the gyroscopic term), maximum braking; ``s_c`` is found by Brent's method so
    that the total time equals ``duration``. This is the minimum-fuel profile of Petrov, Bodner & Alekseev (1970) for a
    given time (fuel ``Q = int sum_i |M_i| dt``, eq. 13; see :func:`fuel`). ``duration`` equal to
    the minimum time returns the minimum-time schedule. Raises ``ValueError`` if ``duration`` is
    shorter than the minimum time (under ``max_rate`` if given).
    """
    base = EigenaxisSchedule(inertia, axis, angle, max_torque, max_rate)
    dur = V.finite(duration, "duration", unit="[s]")
    t_min = base.time
    if dur < t_min * (1.0 - 1e-12):
        raise ValueError(f"duration must be >= the minimum slew time {t_min:.12g} s, got duration={duration!r} s")
    if base.angle == 0.0:
        base._stretch_to(max(dur, 0.0))
        return base
    if dur <= t_min * (1.0 + 1e-12):
        return base

    # Parametrise by the angle d travelled on one phase-plane curve (the one that may creep up to
    # the gyroscopic rate limit, if any): coast rate s_c = rate reached after d. Total time
    # T(d) = t_lead(d) + t_other(s_c) + (Phi - d - d_other(s_c))/s_c decreases with d.
    phi_total = base.angle
    if base._brk.singular_end and not base._acc.singular_end:
        lead, other = base._brk, base._acc
        d_max = phi_total - base._phi1 - base.peak_rate * base._tc
    else:
        lead, other = base._acc, base._brk
        d_max = base._phi1

    def split(d: float) -> tuple[float, float, float, float]:
        s_c = lead.rate_at(d)
        t_lead, t_other, d_other = lead.time_at(d), other.time(s_c), other.dist(s_c)
        return s_c, t_lead, t_other, t_lead + t_other + (phi_total - d - d_other) / s_c

    lo = d_max
    while split(lo)[3] <= dur:
        lo *= 0.5
    d_c = brentq(lambda d: split(d)[3] - dur, lo, d_max, xtol=1e-300, rtol=4.0 * np.finfo(float).eps)
    s_c, t_lead, t_other, _ = split(d_c)
    if lead is base._acc:
        d_acc, t_acc, t_brk = d_c, t_lead, t_other
    else:
        d_acc, t_acc, t_brk = other.dist(s_c), t_other, t_lead
    sched = EigenaxisSchedule(base.inertia, base.axis, phi_total, base.max_torque, base.max_rate)
    sched._set_profile(s_c, d_acc, t_acc, t_brk, dur - t_acc - t_brk)  # coast makes T == duration
    return sched


def fuel(schedule: EigenaxisSchedule, n: int = 64) -> float:
    """Fuel Q = int_0^T sum_i |M_i(t)| dt [N m s] of a schedule (Petrov, Bodner & Alekseev 1970, eq. 13).

    Quadrature: each :class:`SchedulePiece` is split into ``n`` sub-intervals, the zeros of the
    torque components inside them are located (Brent), and every smooth part is integrated by
    16-point Gauss-Legendre. Accurate to ~1e-12 relative for the default ``n``.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n!r}")
    xg, wg = np.polynomial.legendre.leggauss(16)
    total = 0.0

    def gl(a: float, b: float) -> float:
        t = 0.5 * (a + b) + 0.5 * (b - a) * xg
        return 0.5 * (b - a) * float(np.sum(wg * np.sum(np.abs(schedule.torque(t)), axis=-1)))

    for piece in schedule.pieces:
        edges = np.linspace(piece.t_start, piece.t_end, n + 1)
        # evaluate strictly inside the piece so one phase formula applies on the whole of it
        shrink = 1e-12 * (piece.t_end - piece.t_start)
        probe = np.clip(edges, piece.t_start + shrink, piece.t_end - shrink)
        m = schedule.torque(probe)
        for a, b, ma, mb in zip(edges[:-1], edges[1:], m[:-1], m[1:]):
            cuts = [a]
            for i in np.flatnonzero(ma * mb < 0.0):
                cuts.append(
                    brentq(lambda t, i=i: float(schedule.torque(t)[i]), a + shrink, b - shrink, xtol=1e-300, rtol=1e-15)
                )
            cuts = sorted(cuts) + [b]
            for a2, b2 in zip(cuts[:-1], cuts[1:]):
                total += gl(a2, b2)
    return total


def eigenaxis_from_quaternions(q_current: ArrayLike, q_target: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Body-frame eigenaxis and angle of the rotation from ``q_current`` to ``q_target``.

    ``q_*``: (4,) attitudes (reference -> body, scalar-first Hamilton; normalised here). The
    error quaternion is ``d = conj(q_target) (x) q_current`` and the body-frame rotation from the
    current to the target attitude is ``r = conj(q_current) (x) q_target = conj(d)``, so that
    ``q_target = q_current (x) r``: turning the body about the body-fixed ``axis`` by ``angle``
    (``w = phidot axis``) brings it to the target. The shorter way is taken (``r`` and ``-r`` are
    the same rotation), so ``angle`` is in ``[0, pi]`` [rad] (Petrov, Bodner & Alekseev 1970, eq. 2 from the DCM, here
    from quaternions). Returns ``(axis (3,) unit, angle)``; ``((1, 0, 0), 0.0)`` if the attitudes coincide.
    """
    qc = as_quaternion(q_current, "q_current")
    qt = as_quaternion(q_target, "q_target")
    if qc.shape != (4,) or qt.shape != (4,):
        raise ValueError(f"q_current and q_target must have shape (4,), got {qc.shape} and {qt.shape}")
    axis, angle = quat_to_axis_angle(quat_mul(quat_conj(qc), qt))
    return axis, float(angle)
