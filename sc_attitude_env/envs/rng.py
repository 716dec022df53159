"""NumPy's default random stream (``PCG64`` with ``Generator.standard_normal`` / ``uniform``) in compiled code.

The initial states of the envs are drawn inside compiled kernels (so that the vector env resets
sub-envs without a Python call per sub-env), yet they must be, number for number, what
``np.random.default_rng(seed)`` gives: ``reset(seed=s)`` of a single env uses Gymnasium's
``np_random`` (a ``Generator(PCG64)``), and sub-env ``i`` of the vector env must equal that env
reset with ``seed + i``. This module holds the PCG64 states of many generators as rows of a
``(N, 4)`` uint64 array (``PCG_DIM`` words: the 128-bit state and increment, high word first) and
reimplements, on a row, NumPy's

* ``PCG64.random_raw`` (``pcg_setseq_128_xsl_rr_64``: ``state = state * M + inc``, output
  ``rotr64(hi ^ lo, hi >> 58)``), with 128-bit arithmetic emitted as LLVM ``i128``;
* ``Generator.random`` (``(u64 >> 11) * 2**-53``) and ``Generator.uniform(low, high)``
  (``low + (high - low) * random()``);
* ``Generator.standard_normal`` (NumPy's 256-layer ziggurat, with NumPy's tables, which this
  package holds in :mod:`sc_attitude_env.envs.ziggurat`).

``tests/test_kernel.py`` checks long streams of draws bitwise against NumPy and
``tests/test_rng.py`` every ziggurat table entry at its decision boundaries. :func:`pcg_state` /
:func:`set_pcg_state` move a state between a ``Generator`` and a row.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.cpython.unsafe.numbers import trailing_zeros
from numba.extending import intrinsic

from sc_attitude_env.envs import ziggurat

__all__ = ["PCG_DIM", "pcg_state", "set_pcg_state", "pcg_rows"]

PCG_DIM = 4
"""uint64 words per generator: state (high, low), increment (high, low)."""

_MULT = (2549297995355413924 << 64) | 4865540595714422341  # PCG_DEFAULT_MULTIPLIER_128
_MASK64 = (1 << 64) - 1

_KI = np.asarray(ziggurat.KI, dtype=np.uint64)
_WI = np.asarray(ziggurat.WI, dtype=np.float64)
_FI = np.asarray(ziggurat.FI, dtype=np.float64)
_NOR_R = float(ziggurat.NOR_R)
_NOR_INV_R = float(ziggurat.NOR_INV_R)
_TWO_M53 = 1.0 / 9007199254740992.0
_M_HI, _M_LO = np.uint64(_MULT >> 64), np.uint64(_MULT & _MASK64)
_LO32 = np.uint64(0xFFFFFFFF)
_M_LO0, _M_LO1 = np.uint64((_MULT & _MASK64) & 0xFFFFFFFF), np.uint64((_MULT & _MASK64) >> 32)

_jit = nb.njit(cache=True, nogil=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")


def pcg_state(rng: np.random.Generator) -> np.ndarray:
    """The (4,) uint64 row of a ``Generator`` whose bit generator is ``PCG64`` (a copy)."""
    bg = rng.bit_generator
    if not isinstance(bg, np.random.PCG64):
        raise ValueError(
            f"np_random must be a numpy Generator on the PCG64 bit generator (Gymnasium's default, "
            f"np.random.default_rng), got {type(bg).__name__}"
        )
    st = bg.state["state"]
    s, inc = int(st["state"]), int(st["inc"])
    return np.array([s >> 64, s & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)


def set_pcg_state(rng: np.random.Generator, row: np.ndarray) -> None:
    """Write a (4,) uint64 row back into ``rng`` (PCG64), so that it continues from there."""
    hi, lo, ihi, ilo = (int(x) for x in row)
    rng.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": (hi << 64) | lo, "inc": (ihi << 64) | ilo},
        "has_uint32": 0,
        "uinteger": 0,
    }


def pcg_rows(rngs) -> np.ndarray:
    """(N, 4) uint64 rows of a sequence of PCG64 ``Generator`` s."""
    out = np.empty((len(rngs), PCG_DIM), dtype=np.uint64)
    for i, rng in enumerate(rngs):
        out[i] = pcg_state(rng)
    return out


@intrinsic
def _pcg_advance(typingctx, s_hi, s_lo, i_hi, i_lo):
    """``state * M + inc`` (mod 2**128) and the XSL-RR output of the new state: (hi, lo, out)."""
    sig = types.UniTuple(types.uint64, 3)(types.uint64, types.uint64, types.uint64, types.uint64)

    def codegen(context, builder, signature, args):
        i64, i128 = ir.IntType(64), ir.IntType(128)
        c64 = ir.Constant(i128, 64)

        def join(hi, lo):
            return builder.or_(builder.shl(builder.zext(hi, i128), c64), builder.zext(lo, i128))

        state = builder.add(builder.mul(join(args[0], args[1]), ir.Constant(i128, _MULT)), join(args[2], args[3]))
        hi = builder.trunc(builder.lshr(state, c64), i64)
        lo = builder.trunc(state, i64)
        x = builder.xor(hi, lo)
        rot = builder.lshr(hi, ir.Constant(i64, 58))
        left = builder.and_(builder.sub(ir.Constant(i64, 0), rot), ir.Constant(i64, 63))
        out = builder.or_(builder.lshr(x, rot), builder.shl(x, left))
        return context.make_tuple(builder, signature.return_type, [hi, lo, out])

    return sig, codegen


@intrinsic
def _bits(typingctx, x):
    """The bit pattern of a float64 as a uint64 (a ``bitcast``): to keep generator words in the
    float64 scratch of the step."""
    if x != types.float64:
        return None

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.uint64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, u):
    """The float64 whose bit pattern is the uint64 ``u`` (the inverse of :func:`_bits`)."""
    if u != types.uint64:
        return None

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.uint64), codegen


@_jit_inline
def _advance64(hi, lo, ihi, ilo):
    """:func:`_pcg_advance` in 64-bit operations only, the high word of ``lo * M_lo`` from 32-bit
    halves: the same numbers (mod 2**128), and a lane loop of it vectorises (SIMD has 32 x 32 -> 64
    and 64 x 64 -> low 64 bit products, no 128-bit ones)."""
    a0, a1 = lo & _LO32, lo >> np.uint64(32)
    p00, p01, p10, p11 = a0 * _M_LO0, a0 * _M_LO1, a1 * _M_LO0, a1 * _M_LO1
    mid = (p00 >> np.uint64(32)) + (p01 & _LO32) + (p10 & _LO32)
    carry_hi = p11 + (p01 >> np.uint64(32)) + (p10 >> np.uint64(32)) + (mid >> np.uint64(32))
    nlo = lo * _M_LO + ilo
    nhi = carry_hi + lo * _M_HI + hi * _M_LO + ihi + np.uint64(nlo < ilo)
    return nhi, nlo, _output(nhi, nlo)


@_jit_inline
def _output(hi, lo):
    """PCG64's XSL-RR output of the state ``(hi, lo)``: ``rotr64(hi ^ lo, hi >> 58)``."""
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(0) - rot) & np.uint64(63)))


@_jit_inline
def next_uint64(pcg, i):
    """``PCG64.random_raw()`` of row ``i`` of ``pcg`` (advances it)."""
    hi, lo, out = _pcg_advance(pcg[i, 0], pcg[i, 1], pcg[i, 2], pcg[i, 3])
    pcg[i, 0] = hi
    pcg[i, 1] = lo
    return out


@_jit_inline
def next_double(pcg, i):
    """``Generator.random()``: uniform on [0, 1) with 53 random bits."""
    return float(next_uint64(pcg, i) >> np.uint64(11)) * _TWO_M53


@_jit_inline
def uniform(pcg, i, low, high):
    """``Generator.uniform(low, high)``."""
    return low + (high - low) * next_double(pcg, i)


@_jit
def standard_normal(pcg, i):
    """``Generator.standard_normal()`` (NumPy's ziggurat, ``random_standard_normal``)."""
    while True:
        r = next_uint64(pcg, i)
        idx = np.intp(r & np.uint64(0xFF))
        r >>= np.uint64(8)
        sign = r & np.uint64(1)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        x = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(sign))  # -x when sign: exact, and no branch
        if rabs < _KI[idx]:
            return x  # 99.3% of the draws
        if idx == 0:
            while True:
                xx = -_NOR_INV_R * math.log1p(-next_double(pcg, i))
                yy = -math.log1p(-next_double(pcg, i))
                if yy + yy > xx * xx:
                    return -(_NOR_R + xx) if (rabs >> np.uint64(8)) & np.uint64(1) else _NOR_R + xx
        elif (_FI[idx - 1] - _FI[idx]) * next_double(pcg, i) + _FI[idx] < math.exp(-0.5 * x * x):
            return x


@_jit
def _draw(pcg, row, kind, n, low, high):
    """Test hook: ``n`` draws of row ``row`` (kind 0: ``random_raw``, 1: normal, 2: uniform)."""
    out = np.empty(n)
    raw = np.empty(n, dtype=np.uint64)
    for k in range(n):
        if kind == 0:
            raw[k] = next_uint64(pcg, row)
        elif kind == 1:
            out[k] = standard_normal(pcg, row)
        else:
            out[k] = uniform(pcg, row, low, high)
    return out, raw


@_jit
def _normal_slow(pcg, i, idx, rabs, x):
    """The rare branches of :func:`standard_normal` for a first draw ``(idx, rabs, x)`` that
    missed the ziggurat's rectangle: ``(accepted, value)`` (not accepted: draw again)."""
    if idx == 0:
        while True:
            xx = -_NOR_INV_R * math.log1p(-next_double(pcg, i))
            yy = -math.log1p(-next_double(pcg, i))
            if yy + yy > xx * xx:
                return True, (-(_NOR_R + xx) if (rabs >> np.uint64(8)) & np.uint64(1) else _NOR_R + xx)
    if (_FI[idx - 1] - _FI[idx]) * next_double(pcg, i) + _FI[idx] < math.exp(-0.5 * x * x):
        return True, x
    return False, 0.0


@_jit_inline
def standard_normals(pcg, i, out, n):
    """``n`` successive :func:`standard_normal` draws of row ``i`` into ``out[:n]`` (the same
    numbers), with the generator's state held in registers between draws: for the few draws per
    row and step of the sensor models, where loading and storing the state per draw dominates."""
    standard_normals_at(pcg, i, out, 0, 1, n, 0, 1, 0)


@_jit_inline
def standard_normals_at(pcg, i, out, o1, s1, n1, o2, s2, n2):
    """:func:`standard_normals` into fixed entries of ``out``: the first ``n1`` draws into
    ``out[o1 + k * s1]``, the next ``n2`` into ``out[o2 + k * s2]`` (``k = 0, 1, ...``): e.g. the
    fields of one lane of the step's lane-major scratch."""
    hi, lo, ihi, ilo = pcg[i, 0], pcg[i, 1], pcg[i, 2], pcg[i, 3]
    n = n1 + n2
    k = 0
    while k < n:
        hi, lo, r = _pcg_advance(hi, lo, ihi, ilo)
        idx = np.intp(r & np.uint64(0xFF))
        r >>= np.uint64(8)
        sign = r & np.uint64(1)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        x = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(sign))  # -x when sign: exact, and no branch
        if rabs < _KI[idx]:
            t = int(k >= n1)  # the entry by integer arithmetic (no branch)
            out[o1 + k * s1 + t * ((o2 - o1) + (k - n1) * s2 - k * s1)] = x
            k += 1
        else:  # 0.7 % of the draws: the state goes through memory
            pcg[i, 0], pcg[i, 1] = hi, lo
            ok, v = _normal_slow(pcg, i, idx, rabs, x)
            hi, lo = pcg[i, 0], pcg[i, 1]
            if ok:
                t = int(k >= n1)
                out[o1 + k * s1 + t * ((o2 - o1) + (k - n1) * s2 - k * s1)] = v
                k += 1
    pcg[i, 0], pcg[i, 1] = hi, lo


@_jit_inline
def standard_normals_try(pcg, i, out, o1, s1, n1, o2, s2, n2):
    """:func:`standard_normals_at` when every draw falls in the ziggurat's rectangles (its fast
    path; about 86 % of 9 draws), branch-free: returns True with the same entries written and the
    generator advanced; else False with the generator untouched and the entries garbage (redo them
    with :func:`standard_normals_at`). The draws of consecutive rows then overlap in the CPU,
    which the exact loop's data-dependent branches keep from happening."""
    hi, lo, ihi, ilo = pcg[i, 0], pcg[i, 1], pcg[i, 2], pcg[i, 3]
    ok = True
    for k in range(n1):
        hi, lo, r = _pcg_advance(hi, lo, ihi, ilo)
        idx = np.intp(r & np.uint64(0xFF))
        r >>= np.uint64(8)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        out[o1 + k * s1] = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(r & np.uint64(1)))
        ok &= rabs < _KI[idx]
    for k in range(n2):
        hi, lo, r = _pcg_advance(hi, lo, ihi, ilo)
        idx = np.intp(r & np.uint64(0xFF))
        r >>= np.uint64(8)
        rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
        out[o2 + k * s2] = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(r & np.uint64(1)))
        ok &= rabs < _KI[idx]
    keep = np.uint64(0) - np.uint64(ok)  # all ones when ok: the new state, else the old one (no branch)
    pcg[i, 0] = (hi & keep) | (pcg[i, 0] & ~keep)
    pcg[i, 1] = (lo & keep) | (pcg[i, 1] & ~keep)
    return ok


@_jit_inline
def standard_normals_lanes(pcg, i0, nrows, x, lanes, so, fo, o1, s1, n1, o2, s2, n2):
    """:func:`standard_normals_at` of the rows ``i0 .. i0 + nrows - 1`` (``nrows <= 64``) together,
    lane ``b`` being row ``i0 + b`` of a lane-major scratch ``x`` (field ``f`` of lane ``b`` at
    ``x[f * lanes + b]``): the same numbers, with the draws' loop outside and the lanes' loop inside,
    so that the lanes' generators advance together (SIMD). Row ``i0 + b`` draws when
    ``x[fo + b] != 0.0`` (else nothing); its ``k``-th normal goes to ``x[o + b]``, ``o = o1 + k * s1``
    for ``k < n1``, else ``o2 + (k - n1) * s2``. The scratch fields ``so .. so + 3 * lanes`` hold the
    rows' generator words meanwhile (bit patterns). A draw that misses the ziggurat's rectangles (1.5 %)
    is finished at once by the exact branches, for its lane alone."""
    L = lanes
    for b in range(nrows):
        i = np.uint64(i0 + b)
        x[np.uint64(so + b)] = _from_bits(pcg[i, 0])
        x[np.uint64(so + L + b)] = _from_bits(pcg[i, 1])
        x[np.uint64(so + 2 * L + b)] = _from_bits(pcg[i, 2])
        x[np.uint64(so + 3 * L + b)] = _from_bits(pcg[i, 3])
    for k in range(n1 + n2):
        o = o1 + k * s1 + int(k >= n1) * ((o2 - o1) + (k - n1) * s2 - k * s1)  # (no branch)
        bad = np.uint64(0)
        for b in range(nrows):
            hi0, lo0 = _bits(x[np.uint64(so + b)]), _bits(x[np.uint64(so + L + b)])
            hi, lo, r = _advance64(hi0, lo0, _bits(x[np.uint64(so + 2 * L + b)]), _bits(x[np.uint64(so + 3 * L + b)]))
            on = x[np.uint64(fo + b)] != 0.0
            keep = np.uint64(0) - np.uint64(on)  # all ones when the row draws (no branch)
            x[np.uint64(so + b)] = _from_bits((hi & keep) | (hi0 & ~keep))
            x[np.uint64(so + L + b)] = _from_bits((lo & keep) | (lo0 & ~keep))
            idx = np.intp(r & np.uint64(0xFF))
            r >>= np.uint64(8)
            rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
            x[np.uint64(o + b)] = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(r & np.uint64(1)))
            bad |= np.uint64(on & (rabs >= _KI[idx])) << np.uint64(b)
        while bad != np.uint64(0):  # the lanes whose draw missed the rectangles: exactly, one by one
            b = np.intp(trailing_zeros(bad))
            bad &= bad - np.uint64(1)
            i = np.uint64(i0 + b)
            hi, lo = _bits(x[np.uint64(so + b)]), _bits(x[np.uint64(so + L + b)])
            r = _output(hi, lo)
            idx = np.intp(r & np.uint64(0xFF))
            r >>= np.uint64(8)
            rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
            v = float(rabs) * _WI[idx] * (1.0 - 2.0 * float(r & np.uint64(1)))
            pcg[i, 0], pcg[i, 1] = hi, lo
            ok, v = _normal_slow(pcg, i, idx, rabs, v)
            if not ok:  # rejected: a fresh draw
                v = standard_normal(pcg, i)
            x[np.uint64(o + b)] = v
            x[np.uint64(so + b)], x[np.uint64(so + L + b)] = _from_bits(pcg[i, 0]), _from_bits(pcg[i, 1])
    for b in range(nrows):
        i = np.uint64(i0 + b)
        pcg[i, 0], pcg[i, 1] = _bits(x[np.uint64(so + b)]), _bits(x[np.uint64(so + L + b)])


@_jit
def _normals(pcg, row, n, chunk):
    """Test hook: ``n`` draws of row ``row`` by :func:`standard_normals` in chunks of ``chunk``."""
    out = np.empty(n)
    buf = np.empty(chunk)
    for k0 in range(0, n, chunk):
        m = min(chunk, n - k0)
        standard_normals(pcg, row, buf, m)
        out[k0 : k0 + m] = buf[:m]
    return out


@_jit
def _normals_lanes(pcg, on, reps, n1, n2):
    """Test hook: ``reps`` rounds of ``n1 + n2`` draws of every row of ``pcg`` by
    :func:`standard_normals_lanes` (one block of all rows; row ``b`` draws when ``on[b]``):
    draws ``(reps, rows, n1 + n2)``; draw ``k`` into the entry ``n1 - 1 - k`` (a negative stride)
    for the first ``n1``, into ``2 n1 + 2 (k - n1)`` for the rest (a stride of 2 fields)."""
    nrows = pcg.shape[0]
    n = n1 + n2
    x = np.zeros((2 * n + 6) * nrows)
    out = np.zeros((reps, nrows, n))
    so, fo = (2 * n + 2) * nrows, (2 * n + 1) * nrows  # generator words, the rows that draw
    o1, o2 = (n1 - 1) * nrows, 2 * n1 * nrows  # the first entries of the two runs
    for b in range(nrows):
        x[fo + b] = 1.0 if on[b] else 0.0
    for r in range(reps):
        standard_normals_lanes(pcg, 0, nrows, x, nrows, so, fo, o1, -nrows, n1, o2, 2 * nrows, n2)
        for b in range(nrows):
            for k in range(n1):
                out[r, b, k] = x[(n1 - 1 - k) * nrows + b]
            for k in range(n2):
                out[r, b, n1 + k] = x[(2 * n1 + 2 * k) * nrows + b]
    return out


@_jit
def _normals_try(pcg, row, reps, n1, n2):
    """Test hook: ``reps`` rounds of ``n1 + n2`` draws of row ``row`` by :func:`standard_normals_try`,
    redone by :func:`standard_normals_at` when it fails; ``(draws (reps, n1 + n2), fast rounds)``."""
    out = np.empty((reps, n1 + n2))
    buf = np.empty(n1 + n2)
    fast = 0
    for r in range(reps):
        if standard_normals_try(pcg, row, buf, 0, 1, n1, n1, 1, n2):
            fast += 1
        else:
            standard_normals_at(pcg, row, buf, 0, 1, n1, n1, 1, n2)
        out[r] = buf
    return out, fast
