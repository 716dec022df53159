"""The ziggurat tables of ``envs/ziggurat.py`` are NumPy's: every entry checked against NumPy's sampler.

NumPy does not expose its tables, but its ``Generator.standard_normal`` can be driven to any
decision of the ziggurat: a ``PCG64`` state and increment are constructed so that the generator's
next two raw outputs are chosen values (the first picks the layer, the sign and the 52-bit
magnitude, the second the uniform of the rejection test). For every layer, both signs, and the
points where the decisions switch under this package's tables (``rabs`` at ``KI[i] - 1`` / ``KI[i]``,
the uniform just accepted / just rejected under ``FI``), the compiled sampler and NumPy must give
the same number and leave the generator in the same state. A table entry differing from NumPy's
moves one of those switches and fails here (``WI`` to the last bit through ``rabs = 1``, which
returns ``WI[i]`` itself).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sc_attitude_env.envs import rng as R
from sc_attitude_env.envs import ziggurat as Z

M128 = (1 << 128) - 1
M64 = (1 << 64) - 1
MULT = (2549297995355413924 << 64) | 4865540595714422341  # PCG64's 128-bit LCG multiplier
MULT_INV = pow(MULT, -1, 1 << 128)
TOP = (1 << 52) - 1  # largest 52-bit magnitude


def _rotl(x: int, r: int) -> int:
    return ((x << r) | (x >> (64 - r))) & M64 if r else x


def _state_with_output(out: int, hi: int) -> int:
    """A 128-bit PCG64 state whose XSL-RR output is ``out`` (``hi``: its free high word)."""
    lo = _rotl(out, hi >> 58) ^ hi
    return (hi << 64) | lo


def _forced(out1: int, out2: int) -> tuple[int, int]:
    """``(state, inc)`` after which PCG64's next two ``random_raw`` values are ``out1``, ``out2``."""
    s1 = _state_with_output(out1, 0x9E3779B97F4A7C15)
    for flip in (0, 1):  # the increment must be odd: the low bit of hi2 sets its parity
        s2 = _state_with_output(out2, 0xD1B54A32D192ED03 ^ flip)
        inc = (s2 - s1 * MULT) & M128
        if inc & 1:
            return ((s1 - inc) * MULT_INV) & M128, inc
    raise AssertionError("unreachable: one of the two parities is odd")


def _raw(idx: int, rabs: int, sign: int) -> int:
    """A raw output drawing layer ``idx`` with magnitude ``rabs`` and ``sign`` (NumPy's bit layout)."""
    assert 0 <= idx < 256 and 0 <= rabs <= TOP
    return idx | (sign << 8) | (rabs << 9)


def _both(out1: int, out2: int) -> None:
    """NumPy's and the compiled sampler's draw from the same forced state: same value, same state."""
    state, inc = _forced(out1, out2)
    g = np.random.Generator(np.random.PCG64())
    g.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": state, "inc": inc},
        "has_uint32": 0,
        "uinteger": 0,
    }
    assert g.bit_generator.random_raw() == out1 and g.bit_generator.random_raw() == out2  # construction check
    g.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": state, "inc": inc},
        "has_uint32": 0,
        "uinteger": 0,
    }
    row = R.pcg_state(g)[None].copy()
    ours, _ = R._draw(row, 0, 1, 1, 0.0, 1.0)
    theirs = g.standard_normal()
    assert ours[0] == theirs or (math.isnan(ours[0]) and math.isnan(theirs)), (hex(out1), ours[0], theirs)
    np.testing.assert_array_equal(row[0], R.pcg_state(g))  # same number of raw draws consumed


def _uniform_raw(k: int) -> int:
    """A raw output whose ``Generator.random()`` is ``k * 2**-53`` exactly."""
    return k << 11


def _first_rejected(idx: int, x: float) -> int | None:
    """Smallest 53-bit ``k`` whose uniform fails this package's rejection test in layer ``idx``, or None."""
    y = math.exp(-0.5 * x * x)

    def accepted(k: int) -> bool:
        return (Z.FI[idx - 1] - Z.FI[idx]) * (k * 2.0**-53) + Z.FI[idx] < y

    lo, hi = 0, (1 << 53) - 1
    if not accepted(lo) or accepted(hi):
        return None
    while hi - lo > 1:  # accepted(lo), not accepted(hi)
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if accepted(mid) else (lo, mid)
    return hi


def test_table_shapes_and_constants():
    assert len(Z.KI) == len(Z.WI) == len(Z.FI) == 256
    assert all(isinstance(k, int) and 0 <= k <= TOP for k in Z.KI)
    assert Z.NOR_INV_R == 1.0 / Z.NOR_R and Z.WI[255] * 2.0**52 == Z.NOR_R  # the tail starts at layer 255's edge
    assert Z.FI[0] == 1.0 and all(a > b for a, b in zip(Z.FI[1:], Z.FI[2:]))


@pytest.mark.parametrize("sign", [0, 1])
def test_every_layer_matches_numpy_at_its_decision_boundaries(sign):
    for idx in range(256):
        ki = Z.KI[idx]
        cases = [1, TOP, max(ki - 1, 0), ki]  # WI itself; the largest magnitude; the two sides of KI
        for rabs in dict.fromkeys(min(r, TOP) for r in cases):
            _both(_raw(idx, rabs, sign), _uniform_raw(1 << 52))
        if idx == 0:
            continue
        for rabs in dict.fromkeys((ki, TOP)):  # slow path: the FI test at its switch, for two x
            if rabs < ki:
                continue
            k = _first_rejected(idx, rabs * Z.WI[idx])
            if k is not None:
                _both(_raw(idx, rabs, sign), _uniform_raw(k - 1))  # just accepted
                _both(_raw(idx, rabs, sign), _uniform_raw(k))  # just rejected


@pytest.mark.parametrize("tail_sign", [0, 1])
def test_tail_matches_numpy(tail_sign):
    """Layer 0 from ``KI[0]`` up: NumPy's tail sampler beyond ``NOR_R`` (uses ``NOR_R`` and ``NOR_INV_R``).

    The tail's sign is bit 8 of ``rabs``: each magnitude is moved up to the nearest with that bit.
    """
    for base in (Z.KI[0], Z.KI[0] + 12345, TOP - 512):
        rabs = base | 0x100 if tail_sign else (base + 0x100) & ~0x100
        assert Z.KI[0] <= rabs <= TOP
        for k in (0, 1, 1 << 40, 1 << 52, (1 << 53) - 1):
            _both(_raw(0, rabs, 0), _uniform_raw(k))
