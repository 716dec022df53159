"""Sensor models: star tracker and rate-integrating gyro (``docs/SPEC.md`` section 8.4).

Pure compiled functions of scalars. They take the standard normal draws as arguments rather than
drawing them: this module knows nothing about generators (``core`` imports no env code), the env
kernel draws from each sub-env's own PCG64 row (:mod:`sc_attitude_env.envs.rng`) in one fixed
order, and the tests feed NumPy draws directly and compare with the model's formulas.

Conventions as in :mod:`sc_attitude_env.core.quaternion` (scalar first, Hamilton product, ``L``
reference -> body).

Star tracker
    ``L_m = L (x) dq(eta)``, ``eta ~ N(0, diag(s_x^2, s_y^2, s_z^2))`` a small rotation vector in
    body axes [rad], ``dq(eta) = (1, eta/2) / |(1, eta/2)|``: the rotation ``L^-1 (x) L_m`` has
    Gibbs vector ``eta/2`` exactly, so ``eta`` is recovered as ``2 vec(dq) / dq0``. For
    ``|eta| <= 1e-3`` rad the rotation angle differs from ``|eta|`` by less than ``1e-10`` rad.

Gyro (Farrenkopf model, Crassidis & Junkins 2012; Markley & Crassidis 2014 section 4.7)
    Bias ``b`` with ``db/dt = eta_u`` (rate random walk ``s_u`` [rad/s^(3/2)]), measured rate
    ``w_m = w + b + eta_v`` (angle random walk ``s_v`` [rad/s^(1/2)]). The output over a sample
    interval ``dt`` is the average of the continuous output over it, which in distribution is
    exactly the discrete form

    ``b_{k+1} = b_k + s_u sqrt(dt) N1``,
    ``w_m,k = w_k + (b_{k+1} + b_k)/2 + sqrt(s_v^2/dt + s_u^2 dt/12) N2``

    (the mean of a Brownian path over an interval is the mean of its end points plus an independent
    bridge term of variance ``s_u^2 dt / 12``). Its Allan variance at ``tau = m dt`` is therefore
    exactly ``s_v^2/tau + s_u^2 tau/3`` (IEEE Std 952-1997, Annex C), which the tests check.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sc_attitude_env.core import validation as V

__all__ = [
    "ARCSEC",
    "gyro_coefficients",
    "star_tracker_quaternion",
    "gyro_axis",
    "star_tracker_batch",
    "gyro_batch",
    "allan_deviation",
]

ARCSEC = math.pi / (180.0 * 3600.0)
"""One arcsecond [rad]."""

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")


def gyro_coefficients(sigma_v: float, sigma_u: float, dt: float) -> tuple[float, float]:
    """``(c_u, c_v)`` of the discrete gyro model over a sample interval ``dt`` [s]:
    ``c_u = s_u sqrt(dt)`` (bias step per normal draw) and ``c_v = sqrt(s_v^2/dt + s_u^2 dt/12)``
    (white-noise standard deviation of a sample) [rad/s]. ``sigma_v``, ``sigma_u`` >= 0, ``dt`` > 0
    (``ValueError`` naming the argument otherwise)."""
    sigma_v = V.positive(sigma_v, "sigma_v", allow_zero=True, unit="[rad/s^(1/2)]")
    sigma_u = V.positive(sigma_u, "sigma_u", allow_zero=True, unit="[rad/s^(3/2)]")
    dt = V.divisor(dt, "dt", "[s]")
    return sigma_u * math.sqrt(dt), math.sqrt(sigma_v * sigma_v / dt + sigma_u * sigma_u * dt / 12.0)


@_jit_inline
def star_tracker_quaternion(q0, q1, q2, q3, e0, e1, e2):
    """``L (x) dq(eta)`` for the rotation vector ``eta = (e0, e1, e2)`` [rad] in body axes.

    ``eta = 0`` returns ``L`` bit for bit (``dq = (1, 0, 0, 0)`` exactly)."""
    h0, h1, h2 = 0.5 * e0, 0.5 * e1, 0.5 * e2
    f = 1.0 / math.sqrt(1.0 + (h0 * h0 + h1 * h1 + h2 * h2))
    d0, d1, d2, d3 = f, h0 * f, h1 * f, h2 * f
    return (
        q0 * d0 - (q1 * d1 + q2 * d2 + q3 * d3),
        q0 * d1 + q1 * d0 + (q2 * d3 - q3 * d2),
        q0 * d2 + q2 * d0 + (q3 * d1 - q1 * d3),
        q0 * d3 + q3 * d0 + (q1 * d2 - q2 * d1),
    )


@_jit_inline
def gyro_axis(w, b, n1, n2, c_u, c_v):
    """One gyro sample of one axis: ``(w_m, b_next)`` from the true rate ``w`` [rad/s], the bias
    ``b`` at the start of the interval [rad/s] and two standard normal draws (see the module doc;
    ``c_u, c_v`` from :func:`gyro_coefficients`)."""
    b1 = b + c_u * n1
    return w + 0.5 * (b + b1) + c_v * n2, b1


# --- batch forms (tests, reference computations) --------------------------------------------------
@_jit
def star_tracker_batch(q, sigma, normals):
    """Measured attitudes ``(N, 4)`` of attitudes ``q (N, 4)`` with per-axis ``sigma (3,)`` [rad] and
    standard normal draws ``normals (N, 3)``."""
    out = np.empty_like(q)
    for i in range(q.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = star_tracker_quaternion(
            q[i, 0],
            q[i, 1],
            q[i, 2],
            q[i, 3],
            sigma[0] * normals[i, 0],
            sigma[1] * normals[i, 1],
            sigma[2] * normals[i, 2],
        )
    return out


@_jit
def gyro_batch(w, b0, normals, c_u, c_v):
    """A gyro record: ``w (K,)`` true rates, initial bias ``b0``, ``normals (K, 2)`` (N1, N2 per
    sample). Returns ``(w_m (K,), b (K + 1,))``: the measurements and the bias at every sample edge."""
    k = w.shape[0]
    wm = np.empty(k)
    b = np.empty(k + 1)
    b[0] = b0
    for j in range(k):
        wm[j], b[j + 1] = gyro_axis(w[j], b[j], normals[j, 0], normals[j, 1], c_u, c_v)
    return wm, b


def allan_deviation(rate: np.ndarray, dt: float, m: np.ndarray) -> np.ndarray:
    """Overlapping Allan deviation [rad/s] of a rate record sampled every ``dt`` [s] at cluster
    sizes ``m`` (``tau = m dt``), from the integrated angle (IEEE Std 952-1997, eq. C.2).

    ``rate`` (n,) finite, ``dt`` > 0, ``m`` integers in ``[1, n // 2]`` (``ValueError`` naming the
    argument otherwise)."""
    rate = V.float_array(rate, "rate", "a 1-D array of finite rates [rad/s]")
    if rate.ndim != 1 or rate.size < 2 or not np.all(np.isfinite(rate)):
        raise ValueError(f"rate must be a 1-D array of at least 2 finite rates [rad/s], got shape {rate.shape}")
    dt = V.divisor(dt, "dt", "[s]")
    sizes = [V.integer(mj, "m", 1, rate.size // 2) for mj in np.atleast_1d(np.asarray(m, dtype=object)).tolist()]
    theta = np.concatenate([[0.0], np.cumsum(rate) * dt])
    out = np.empty(len(sizes))
    for j, mj in enumerate(sizes):
        d = theta[2 * mj :] - 2.0 * theta[mj:-mj] + theta[: -2 * mj]
        out[j] = math.sqrt(np.mean(d * d) / (2.0 * (mj * dt) ** 2))
    return out
