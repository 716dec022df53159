"""Actuator dynamics and faults (``docs/SPEC.md`` section 8.2): lag, pure delay, off/stuck.

Pure compiled functions of scalars and small buffers; random draws (the fault's time and actuator)
are arguments, drawn by the env kernel from the sub-env's own generator (see
:mod:`sc_attitude_env.core.sensors` for why).

The chain from command to body, per actuator (torque axis, or wheel motor):
``command -> delay (k control steps) -> first-order lag (tau) -> fault -> body``. The delay models the
computer and bus (the command acts ``k`` steps after it is issued), the lag the actuator's own
response, and the fault the actuator's output stage, so a failed actuator delivers exactly zero
("off") or exactly its stuck value whatever was commanded.

First-order lag ``dM_a/dt = (M_c - M_a)/tau`` with the command ``M_c`` held over a control step:
``M_a(t) = M_c + (M_a0 - M_c) e^{-t/tau}`` exactly. :func:`lag_update` advances the state over an
interval, :func:`lag_mean` gives the mean torque over one (the exact impulse divided by its length),
:func:`lag_at` the value at a time inside it. ``tau = 0`` is no lag (factor 0: ``M_a = M_c``).
"""

from __future__ import annotations

import math
from enum import IntEnum

import numba as nb

from sc_attitude_env.core import validation as V

__all__ = [
    "FaultMode",
    "lag_factors",
    "lag_update",
    "lag_mean",
    "lag_at",
    "delay_push",
    "fault_value",
    "draw_fault",
    "NO_FAULT",
]

_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")

NO_FAULT = -1
"""Actuator index of an episode without a fault."""


class FaultMode(IntEnum):
    """What a failed actuator delivers (integer codes, as stored in the kernel's parameters)."""

    OFF = 0
    """Exactly zero torque."""
    STUCK = 1
    """Exactly a fixed torque (``stuck_level`` times the actuator's bound)."""


_STUCK = int(FaultMode.STUCK)  # compiled code reads module-level ints (inlined callers see them)


def lag_factors(h: float, tau: float) -> tuple[float, float]:
    """``(alpha, beta)`` of a lag with time constant ``tau`` [s] over an interval ``h`` [s]:
    ``alpha = e^{-h/tau}`` (end value ``M_c + (M_a0 - M_c) alpha``) and
    ``beta = tau/h (1 - e^{-h/tau})`` (mean value ``M_c + (M_a0 - M_c) beta``). ``tau = 0``: (0, 0).
    ``h`` > 0, ``tau`` >= 0 (``ValueError`` naming the argument otherwise)."""
    h = V.divisor(h, "h", "[s]")
    tau = V.positive(tau, "tau", allow_zero=True, unit="[s]")
    if tau == 0.0:
        return 0.0, 0.0
    x = h / tau
    return math.exp(-x), -math.expm1(-x) / x


@_jit_inline
def lag_update(ma, mc, alpha):
    """Lag state after an interval whose factor is ``alpha = e^{-h/tau}`` (exact for a held ``mc``)."""
    return mc + (ma - mc) * alpha


@_jit_inline
def lag_mean(ma, mc, beta):
    """Mean lag output over an interval whose mean factor is ``beta`` (see :func:`lag_factors`)."""
    return mc + (ma - mc) * beta


@_jit_inline
def lag_at(ma, mc, t, tau):
    """Lag output a time ``t`` [s] into an interval that starts at ``ma`` with ``mc`` held."""
    return mc + (ma - mc) * math.exp(-t / tau) if tau > 0.0 else mc


@_jit_inline
def delay_push(buf, off, k, n, cmd, out):
    """Pure delay of ``k >= 1`` steps of an ``n``-vector: ``buf[off : off + k n]`` holds the last
    ``k`` commands, oldest first. Writes the command issued ``k`` steps ago to ``out[:n]``, shifts
    the buffer and appends ``cmd[:n]``. A buffer of zeros means no command before the episode."""
    for j in range(n):
        out[j] = buf[off + j]
    for j in range(n * (k - 1)):
        buf[off + j] = buf[off + n + j]
    last = off + n * (k - 1)
    for j in range(n):
        buf[last + j] = cmd[j]


@_jit_inline
def fault_value(value, failed, mode, stuck):
    """The output of one actuator: ``value`` if it has not ``failed``; else 0 (``mode`` OFF) or
    ``stuck`` (STUCK), exactly."""
    if not failed:
        return value
    return stuck if mode == _STUCK else 0.0


@_jit_inline
def draw_fault(u_occurs, u_which, u_time, probability, n_actuators, fixed_actuator, t_lo, t_hi, dt):
    """The fault of an episode from three uniform [0, 1) draws: ``(actuator, step)``.

    ``probability``: chance of a fault in the episode; ``fixed_actuator``: its index, or
    ``NO_FAULT`` to draw it uniformly among ``n_actuators``; the fault time ``t_f`` is uniform in
    ``[t_lo, t_hi]`` [s] and rounded up to a control step boundary: the failed actuator delivers its
    fault value on every control step from number ``step = ceil(t_f / dt)`` on (0 is the first
    step of the episode), i.e. from the time ``step * dt`` on. No fault: ``(NO_FAULT, inf)``.
    """
    if not (u_occurs < probability):
        return NO_FAULT, math.inf
    a = fixed_actuator
    if a < 0:
        a = min(int(u_which * n_actuators), n_actuators - 1)
    t = t_lo + (t_hi - t_lo) * u_time
    return a, float(math.ceil(t / dt - 1e-9))
