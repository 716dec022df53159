"""Episode metrics and their aggregates (pure NumPy; SciPy only for the t quantile).

An episode is a :class:`History`: samples at the control instants ``t_0 = 0, t_1, ..., t_T``
(after reset and after every step) and the torque held over each step. Every metric is a small
function of arrays, testable on hand-made trajectories:

* ``success`` [0/1]: the env's success: within tolerance (angle and rate) and held ``hold_time``;
* ``settle_time`` [s]: first sample time after which the error angle and rate stay within
  tolerance to the end (successful episodes only; None otherwise);
* ``settle_ratio`` [-]: ``settle_time`` / minimum time of the shortest eigenaxis slew
  (rest-to-rest slews with bounded torque);
* ``settle_ratio_opt`` [-]: ``settle_time`` / true minimum time of the rest-to-rest slew with
  per-axis torque bounds (trajectory optimisation, :func:`baselines.optimal.optimal_reference`;
  needs CasADi). The optimum is never slower than the eigenaxis slew, so
  ``settle_ratio_opt >= settle_ratio`` for the same episode;
* ``final_error`` [arcsec]: error angle at the last sample;
* ``final_rate`` [deg/s]: ``|w_rel|`` at the last sample;
* ``unwinding_index`` [-]: angle travelled (sum of the rotation angles between consecutive
  samples) / initial error angle (the shortest rotation, <= 180 deg): about 1 for a direct slew
  (slightly less, as the episode ends inside the tolerance), ``(2 pi - a)/a`` for the long way;
* ``fuel`` [N m s]: ``Q = int sum_i |M_i| dt`` (Petrov, Bodner & Alekseev 1970, eq. 13), torque held over each step;
* ``peak_torque`` [N m]: ``max_t max_i |M_i|``; ``peak_torque_ratio`` [-]: of ``|M_i| / M_max,i``;
* ``saturation`` [0-1]: fraction of steps with some ``|M_i| >= 0.999 M_max,i``;
* ``episode_return`` [-]: sum of the env's rewards; ``duration`` [s]: episode length;
* acquire and hold (successful episodes; the hold window is the last ``hold_time`` seconds, all
  inside the tolerance): ``hold_error_rms`` and ``hold_error_peak`` [arcsec], RMS and peak
  pointing error over the window; ``rate_jitter`` [deg/s], RMS of ``|w_rel|`` over the window;
* reaction wheels (when the env reports ``wheel_momentum``): ``peak_momentum`` [-], ``max_t max_k
  |h_k| / h_max,k``; ``momentum_saturation`` [0-1], fraction of samples with some
  ``|h_k| >= 0.999 h_max,k``;
* faults (when the env reports one): ``recovery_time`` [s], from the fault onset to the first
  sample after which the error angle and rate stay within tolerance to the end (None if never).

Aggregates over a suite: mean with a 95% Student-t interval over the episodes where the metric is
defined (``settle_time`` and the ratios: successful episodes only), and the success rate
with a 95% Wilson score interval over all episodes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ARCSEC_PER_RAD",
    "SATURATION_THRESHOLD",
    "Better",
    "MetricInfo",
    "METRICS",
    "METRIC_KEYS",
    "History",
    "Aggregate",
    "settle_time",
    "path_angle",
    "unwinding_index",
    "fuel",
    "peak_torque",
    "saturation_fraction",
    "episode_metrics",
    "hold_window",
    "hold_metrics",
    "rms",
    "peak_momentum",
    "momentum_saturation",
    "recovery_time",
    "mean_interval",
    "wilson_interval",
    "aggregate",
]

ARCSEC_PER_RAD = 180.0 * 3600.0 / math.pi
SATURATION_THRESHOLD = 0.999
"""A torque component counts as saturated at ``|M_i| >= 0.999 M_max,i``."""


class Better(str, Enum):
    """Which direction of a metric is better (for the leaderboard's emphasis and the plots)."""

    HIGHER = "higher"
    LOWER = "lower"
    NEUTRAL = "neutral"


@dataclass(frozen=True)
class MetricInfo:
    key: str
    label: str
    unit: str
    better: Better
    fmt: str = ".3g"
    description: str = ""


METRICS: tuple[MetricInfo, ...] = (
    MetricInfo("success", "Success", "%", Better.HIGHER, ".0f", "within tolerance and held"),
    MetricInfo("settle_time", "Settle", "s", Better.LOWER, ".1f", "enters and stays within tolerance (successes)"),
    MetricInfo(
        "settle_ratio",
        "Settle/eig",
        "-",
        Better.LOWER,
        ".2f",
        "settle time / eigenaxis minimum time (rest-to-rest slews, successes)",
    ),
    MetricInfo(
        "settle_ratio_opt",
        "Settle/opt",
        "-",
        Better.LOWER,
        ".2f",
        "settle time / minimum time with per-axis torque bounds (optimiser; rest-to-rest slews, successes)",
    ),
    MetricInfo("final_error", "Final err", "arcsec", Better.LOWER, ".0f", "final pointing error"),
    MetricInfo("final_rate", "Final rate", "deg/s", Better.LOWER, ".3f", "final |w_rel|"),
    MetricInfo("unwinding_index", "Unwind", "-", Better.LOWER, ".2f", "angle travelled / shortest rotation"),
    MetricInfo("fuel", "Fuel Q", "N m s", Better.LOWER, ".1f", "int sum|M_i| dt"),
    MetricInfo("peak_torque", "Peak torque", "N m", Better.NEUTRAL, ".3g", "max |M_i|"),
    MetricInfo("peak_torque_ratio", "Peak/Mmax", "-", Better.NEUTRAL, ".2f", "max |M_i| / M_max,i"),
    MetricInfo("saturation", "Saturated", "%", Better.NEUTRAL, ".0f", "fraction of steps with an axis at its bound"),
    MetricInfo("episode_return", "Return", "-", Better.HIGHER, ".1f", "sum of rewards"),
    MetricInfo("duration", "Duration", "s", Better.NEUTRAL, ".1f", "episode length"),
    MetricInfo("hold_error_rms", "Hold RMS", "arcsec", Better.LOWER, ".0f", "RMS pointing error over the hold window"),
    MetricInfo("hold_error_peak", "Hold peak", "arcsec", Better.LOWER, ".0f", "peak pointing error over the hold"),
    MetricInfo("rate_jitter", "Jitter", "deg/s", Better.LOWER, ".4f", "RMS |w_rel| over the hold window"),
    MetricInfo("peak_momentum", "Peak h/h_max", "-", Better.LOWER, ".2f", "max |h_k| / h_max,k (wheels)"),
    MetricInfo(
        "momentum_saturation", "h saturated", "%", Better.LOWER, ".0f", "fraction of samples with a wheel at capacity"
    ),
    MetricInfo("recovery_time", "Recovery", "s", Better.LOWER, ".1f", "fault onset to back within tolerance for good"),
)
METRIC_KEYS = tuple(m.key for m in METRICS)
PERCENT_METRICS = frozenset({"success", "saturation", "momentum_saturation"})
"""Stored as fractions in [0, 1], shown as percent."""


@dataclass
class History:
    """Time history of one episode (``T`` control steps, ``T + 1`` samples).

    time: (T+1,) [s]; attitude: (T+1, 4) quaternions; error_angle: (T+1,) [rad];
    rate_rel: (T+1, 3) ``w_rel`` [rad/s] body components; torque: (T, 3) applied torque held
    over step k [N m]; reward: (T,); dt: control step [s]; fuel: (T+1,) the env's running
    ``Q`` [N m s] (optional, for cross-checks).
    """

    time: NDArray[np.float64]
    attitude: NDArray[np.float64]
    error_angle: NDArray[np.float64]
    rate_rel: NDArray[np.float64]
    torque: NDArray[np.float64]
    reward: NDArray[np.float64]
    dt: float
    fuel: NDArray[np.float64] | None = None
    wheel_momentum: NDArray[np.float64] | None = None
    """(T+1, N) wheel momenta [N m s] (wheel envs only)."""
    wheel_capacity: NDArray[np.float64] | None = None
    """(N,) momentum capacity ``h_max,k`` [N m s] (wheel envs only)."""
    fault_time: float | None = None
    """Onset of the episode's actuator fault [s] (None: no fault)."""

    @property
    def steps(self) -> int:
        return int(self.torque.shape[0])

    @property
    def rate_norm(self) -> NDArray[np.float64]:
        return np.linalg.norm(self.rate_rel, axis=-1)

    def to_dict(self) -> dict[str, Any]:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in vars(self).items()}


# --- metrics of one trajectory -------------------------------------------------------------------


def settle_time(
    time: ArrayLike, angle: ArrayLike, rate: ArrayLike | None, angle_tol: float, rate_tol: float | None = None
) -> float | None:
    """First sample time after which ``angle <= angle_tol`` (and ``rate <= rate_tol``) holds at
    every later sample; None if the last sample is outside the tolerance.

    time, angle, rate: (N,) [s], [rad], [rad/s].
    """
    time = np.asarray(time, dtype=np.float64)
    inside = np.asarray(angle, dtype=np.float64) <= angle_tol
    if rate is not None and rate_tol is not None:
        inside &= np.asarray(rate, dtype=np.float64) <= rate_tol
    if inside.size == 0 or not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    first = 0 if outside.size == 0 else int(outside[-1]) + 1
    return float(time[first])


def path_angle(attitude: ArrayLike) -> float:
    """Total angle travelled [rad]: sum of the rotation angles between consecutive attitudes.

    attitude: (N, 4) quaternions (sign-insensitive); each step is the shortest rotation, exact
    for steps below 180 deg (a chord of the path, so a lower bound of its length).
    """
    q = np.asarray(attitude, dtype=np.float64)
    if q.shape[0] < 2:
        return 0.0
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    p, r = q[:-1], q[1:]
    c = np.abs(np.sum(p * r, axis=-1))
    # |vec(conj(p) (x) r)| = |p0 r_v - r0 p_v - p_v x r_v|; 2 atan2(s, c) is accurate at small angles
    v = p[:, :1] * r[:, 1:] - r[:, :1] * p[:, 1:] - np.cross(p[:, 1:], r[:, 1:])
    s = np.linalg.norm(v, axis=-1)
    return float(np.sum(2.0 * np.arctan2(s, c)))


def unwinding_index(attitude: ArrayLike, initial_angle: float, min_angle: float = 1e-6) -> float | None:
    """Angle travelled / initial shortest error angle (1 for a straight eigenaxis slew; about
    ``(2 pi - a)/a`` for a law that turns the long way). None if ``initial_angle < min_angle`` [rad]."""
    if not initial_angle >= min_angle:
        return None
    return path_angle(attitude) / float(initial_angle)


def fuel(torque: ArrayLike, dt: float) -> float:
    """``Q = sum_k sum_i |M_ik| dt`` [N m s] for torques (T, 3) held over steps of ``dt`` [s]."""
    m = np.asarray(torque, dtype=np.float64)
    return float(np.sum(np.abs(m)) * dt)


def peak_torque(torque: ArrayLike, max_torque: ArrayLike | None = None) -> float:
    """``max_k max_i |M_ik|`` [N m], or of ``|M_ik| / max_torque_i`` if ``max_torque`` (3,) is given."""
    m = np.abs(np.asarray(torque, dtype=np.float64))
    if m.size == 0:
        return 0.0
    if max_torque is not None:
        m = m / np.asarray(max_torque, dtype=np.float64)
    return float(np.max(m))


def saturation_fraction(torque: ArrayLike, max_torque: ArrayLike, threshold: float = SATURATION_THRESHOLD) -> float:
    """Fraction of steps with some ``|M_i| >= threshold * max_torque_i``; torque (T, 3)."""
    m = np.abs(np.asarray(torque, dtype=np.float64))
    if m.shape[0] == 0:
        return 0.0
    sat = np.any(m >= threshold * np.asarray(max_torque, dtype=np.float64), axis=-1)
    return float(np.mean(sat))


def hold_window(time: ArrayLike, hold_time: float) -> NDArray[np.bool_]:
    """Mask of the samples in the last ``hold_time`` seconds of the episode (the hold of a success)."""
    t = np.asarray(time, dtype=np.float64)
    return t >= t[-1] - float(hold_time) - 1e-9


def rms(x: ArrayLike) -> float:
    """Root mean square of the values (norms already taken)."""
    a = np.asarray(x, dtype=np.float64)
    return float(np.sqrt(np.mean(a * a))) if a.size else 0.0


def hold_metrics(hist: History, hold_time: float) -> dict[str, float]:
    """``hold_error_rms``, ``hold_error_peak`` [arcsec] and ``rate_jitter`` [deg/s] over the last
    ``hold_time`` seconds."""
    m = hold_window(hist.time, hold_time)
    err = hist.error_angle[m]
    return {
        "hold_error_rms": rms(err) * ARCSEC_PER_RAD,
        "hold_error_peak": float(np.max(err)) * ARCSEC_PER_RAD,
        "rate_jitter": math.degrees(rms(hist.rate_norm[m])),
    }


def peak_momentum(momentum: ArrayLike, capacity: ArrayLike) -> float:
    """``max_t max_k |h_k| / h_max,k`` for momenta (T+1, N) [N m s] and capacities (N,) or a scalar."""
    h = np.abs(np.asarray(momentum, dtype=np.float64))
    return float(np.max(h / np.asarray(capacity, dtype=np.float64))) if h.size else 0.0


def momentum_saturation(momentum: ArrayLike, capacity: ArrayLike, threshold: float = SATURATION_THRESHOLD) -> float:
    """Fraction of samples with some wheel at ``|h_k| >= threshold * h_max,k``; momenta (T+1, N)."""
    h = np.abs(np.asarray(momentum, dtype=np.float64))
    if h.shape[0] == 0:
        return 0.0
    return float(np.mean(np.any(h >= threshold * np.asarray(capacity, dtype=np.float64), axis=-1)))


def recovery_time(
    time: ArrayLike,
    angle: ArrayLike,
    rate: ArrayLike,
    angle_tol: float,
    rate_tol: float,
    fault_time: float | None,
) -> float | None:
    """Time [s] from the fault onset ``fault_time`` to the first sample at or after it from which
    the error angle and rate stay within tolerance to the end; None without a fault, or if the
    episode ends outside the tolerance."""
    if fault_time is None:
        return None
    t = np.asarray(time, dtype=np.float64)
    after = t >= fault_time - 1e-9
    if not after.any():
        return None
    settle = settle_time(t[after], np.asarray(angle)[after], np.asarray(rate)[after], angle_tol, rate_tol)
    return None if settle is None else round(settle - float(fault_time), 9)


def _ratio(settle: float | None, reference: float | None) -> float | None:
    return settle / reference if settle is not None and reference and reference > 0.0 else None


def episode_metrics(
    hist: History,
    *,
    success: bool,
    success_angle: float,
    success_rate: float,
    max_torque: ArrayLike,
    min_time: float | None = None,
    optimal_time: float | None = None,
    hold_time: float | None = None,
) -> dict[str, float | None]:
    """All metrics of one episode (see the module table); ``min_time`` [s]: eigenaxis minimum
    time, ``optimal_time`` [s]: minimum time with per-axis torque bounds (None: no ratio);
    ``hold_time`` [s]: the env's hold (None: no hold metrics)."""
    settle = settle_time(hist.time, hist.error_angle, hist.rate_norm, success_angle, success_rate)
    settle = settle if success else None  # "enters and stays": only a completed hold counts
    settle = None if settle is None else round(settle, 9)  # the env's clock sums dt: 11.99999999999999
    out: dict[str, float | None] = {
        "success": float(bool(success)),
        "settle_time": settle,
        "settle_ratio": _ratio(settle, min_time),
        "settle_ratio_opt": _ratio(settle, optimal_time),
        "final_error": float(hist.error_angle[-1]) * ARCSEC_PER_RAD,
        "final_rate": math.degrees(float(hist.rate_norm[-1])),
        "unwinding_index": unwinding_index(hist.attitude, float(hist.error_angle[0])),
        "fuel": fuel(hist.torque, hist.dt),
        "peak_torque": peak_torque(hist.torque),
        "peak_torque_ratio": peak_torque(hist.torque, max_torque),
        "saturation": saturation_fraction(hist.torque, max_torque),
        "episode_return": float(np.sum(hist.reward)),
        "duration": round(float(hist.time[-1] - hist.time[0]), 9),
        "hold_error_rms": None,
        "hold_error_peak": None,
        "rate_jitter": None,
        "peak_momentum": None,
        "momentum_saturation": None,
        "recovery_time": recovery_time(
            hist.time, hist.error_angle, hist.rate_norm, success_angle, success_rate, hist.fault_time
        ),
    }
    if success and hold_time is not None:
        out.update(hold_metrics(hist, hold_time))
    if hist.wheel_momentum is not None and hist.wheel_capacity is not None:
        out["peak_momentum"] = peak_momentum(hist.wheel_momentum, hist.wheel_capacity)
        out["momentum_saturation"] = momentum_saturation(hist.wheel_momentum, hist.wheel_capacity)
    return out


# --- aggregates ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Aggregate:
    """Mean and 95% interval ``[lo, hi]`` over ``n`` defined values (of ``total`` episodes)."""

    mean: float | None
    lo: float | None
    hi: float | None
    n: int
    total: int

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "lo": self.lo, "hi": self.hi, "n": self.n, "total": self.total}


def _t_quantile(p: float, dof: int) -> float:
    from scipy.stats import t

    return float(t.ppf(p, dof))


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> tuple[float | None, float | None, float | None]:
    """Mean and Student-t interval of finite ``values``; (None, None, None) if empty, interval
    collapsed to the mean for a single value or zero spread."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=np.float64)
    if x.size == 0:
        return None, None, None
    m = float(np.mean(x))
    if x.size == 1:
        return m, m, m
    half = _t_quantile(0.5 + confidence / 2.0, x.size - 1) * float(np.std(x, ddof=1)) / math.sqrt(x.size)
    return m, m - half, m + half


def wilson_interval(
    successes: int, n: int, confidence: float = 0.95
) -> tuple[float | None, float | None, float | None]:
    """Rate ``k/n`` and its Wilson score interval (Wilson 1927); (None, None, None) if ``n = 0``."""
    if n <= 0:
        return None, None, None
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)  # exact at the ends (no rounding)
    return p, lo, hi


def aggregate(
    per_episode: Iterable[dict[str, float | None]], keys: Sequence[str] = METRIC_KEYS
) -> dict[str, Aggregate]:
    """Aggregate episode metric dicts: Wilson interval for ``success``, t-interval otherwise.

    An episode whose dict lacks a key (e.g. an episode that failed with an error) counts as a
    failure for ``success`` and is left out of the other means.
    """
    rows = list(per_episode)
    total = len(rows)
    out: dict[str, Aggregate] = {}
    for key in keys:
        if key == "success":
            k = sum(1 for r in rows if r.get("success"))
            out[key] = Aggregate(*wilson_interval(k, total), n=total, total=total)
            continue
        vals = [r.get(key) for r in rows]
        vals = [float(v) for v in vals if v is not None and math.isfinite(v)]
        out[key] = Aggregate(*mean_interval(vals), n=len(vals), total=total)
    return out
