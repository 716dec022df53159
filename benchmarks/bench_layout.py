"""What the memory layout of the rows costs: the step kernel's block function on the vector env's
field-major arrays, against the same function on a blocked layout, for Reorient-v0 and Robust-v0.

The vector env keeps its state and episode rows field-major (``kernel.new_rows``: field ``f`` of
every sub-env is one contiguous run), so a block of ``kernel.LANES`` rows reads and writes one short
run per field (Robust-v0's rows have 53 state and 65 episode fields, Reorient-v0's 20 and 21). The blocked layout
keeps each block's fields together instead (``(blocks, fields, LANES)``: one contiguous piece per
block), which the CPU's prefetchers follow as one stream. Both runs call the same compiled
``kernel._step_block`` on the same rows (serial, in place, one step of each layout in turn) and end
with the same numbers, which the script checks (state, observation, reward) and exits 1 if not.

Rows: ns per row and step (median over the steps, thread CPU time) in each layout, the blocked
layout's speed-up, and Robust-v0's throughput against Reorient-v0's in each layout (the ratio
of issue #14's goal, here for the serial kernel alone).

    python benchmarks/bench_layout.py                 # N = 8192, 300 steps (~10 s once compiled)
    python benchmarks/bench_layout.py --num-envs 1024

On a cold numba cache the set-up compiles each env's kernel first (minutes on a 2-core machine) and
prints its time.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numba as nb
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

import sc_attitude_env  # noqa: E402,F401  (registers the ids)
from sc_attitude_env.envs import kernel as K  # noqa: E402

ENVS = ("ScAttitude/Reorient-v0", "ScAttitude/Robust-v0")
L = K.LANES
_step_block = K._step_block


# Not cached on disk: the tests load this file under another module name, which numba's cache would
# record and a later run as a script could not import. It compiles in ~1 s (_step_block is cached).
@nb.njit(nogil=True)
def step_blocked(S, E, action, params, obs, reward, terminated, truncated, status, spec, pcg, x):
    """One step of every row in the blocked layout: ``S[blk]`` (state) and ``E[blk]`` (episode) are
    block ``blk``'s fields-by-lanes arrays, the other arrays row-major as the env's."""
    for blk in range(S.shape[0]):
        r0, r1 = blk * L, (blk + 1) * L
        _step_block(
            S[blk],
            S[blk],
            E[blk],
            action[r0:r1],
            params,
            obs[r0:r1],
            reward[r0:r1],
            terminated[r0:r1],
            truncated[r0:r1],
            status[r0:r1],
            0,
            L,
            x,
            spec,
            pcg[r0:r1],
        )


def blocked(a: np.ndarray) -> np.ndarray:
    """Field-major ``a`` (fields, N) as (N / LANES, fields, LANES), 64-byte aligned."""
    f, n = a.shape
    out = K._zeros_aligned(n // L, f * L).reshape(n // L, f, L)
    out[:] = a.reshape(f, n // L, L).transpose(1, 0, 2)
    return out


def field_major(b: np.ndarray) -> np.ndarray:
    return b.transpose(1, 0, 2).reshape(b.shape[1], -1)


class Pair:
    """An env's rows twice, field-major and blocked, stepped from the same reset."""

    def __init__(self, env_id: str, n: int):
        u = gym.make_vec(env_id, num_envs=n).unwrapped
        u.reset(seed=0)
        self.name, self.n, self.params, self.spec = env_id.split("/")[1], n, u._params, u._spec
        st = u._state.T
        self.state = K._zeros_aligned(*st.shape)
        self.state[:] = st
        self.episode = u._episode.T  # read only: shared
        self.state_b, self.episode_b = blocked(st), blocked(self.episode)
        self.pcg, self.pcg_b = u._pcg.copy(), u._pcg.copy()
        # obs, reward, terminated, truncated, status: one set per layout
        self.out, self.out_b = (
            [np.empty_like(u._obs), np.empty(n), np.empty(n, bool), np.empty(n, bool), np.empty(n, np.int8)]
            for _ in range(2)
        )
        self.x = K._zeros_aligned(1, K._NX * L)[0]  # the block scratch

    def step(self, action: np.ndarray) -> tuple[float, float]:
        """One step in each layout: thread CPU seconds per row (field-major, blocked)."""
        t0 = time.thread_time()
        K.step_serial(self.state, self.state, self.episode, action, self.params, *self.out, self.spec, self.pcg)
        t1 = time.thread_time()
        step_blocked(self.state_b, self.episode_b, action, self.params, *self.out_b, self.spec, self.pcg_b, self.x)
        t2 = time.thread_time()
        return (t1 - t0) / self.n, (t2 - t1) / self.n

    def same(self) -> bool:
        """Both layouts hold the same numbers (state, observation, reward, generators)."""
        return (
            np.array_equal(field_major(self.state_b), self.state, equal_nan=True)
            and np.array_equal(self.out[0], self.out_b[0])
            and np.array_equal(self.out[1], self.out_b[1], equal_nan=True)
            and np.array_equal(self.pcg, self.pcg_b)
        )


def run(env_ids, n: int, steps: int) -> tuple[list[tuple[str, float, float]], bool]:
    """Rows ``(env, field-major ns per row, blocked ns per row)`` and whether all numbers agree."""
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (8, n, 3))
    pairs = []
    for env_id in env_ids:
        t0 = time.perf_counter()
        p = Pair(env_id, n)
        p.step(actions[0])  # compiles on a cold cache
        print(f"# set-up {p.name}: {time.perf_counter() - t0:.0f} s", flush=True)
        pairs.append(p)
    times = [([], []) for _ in pairs]
    for k in range(1, steps + 1):
        for p, (tf, tb) in zip(pairs, times):
            a, b = p.step(actions[k & 7])
            tf.append(a)
            tb.append(b)
    rows = [(p.name, C.median(tf) * 1e9, C.median(tb) * 1e9) for p, (tf, tb) in zip(pairs, times)]
    return rows, all(p.same() for p in pairs)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-envs", type=int, default=8192, help=f"rows, a multiple of {L} (default 8192)")
    ap.add_argument("--steps", type=int, default=300, help="timed steps of each layout (default 300)")
    ap.add_argument("--envs", nargs="+", default=list(ENVS), help="env ids (default: Reorient-v0 Robust-v0)")
    args = ap.parse_args(argv)
    if args.num_envs < L or args.num_envs % L:
        ap.error(f"--num-envs must be a positive multiple of {L}, got {args.num_envs}")
    if args.steps < 1:
        ap.error(f"--steps must be >= 1, got {args.steps}")
    print(f"# step kernel alone (serial), N = {args.num_envs}, {args.steps} steps from one reset")
    print(f"# machine: {C.machine()}", flush=True)
    rows, same = run(args.envs, args.num_envs, args.steps)
    table = [(name, f"{f:.0f}", f"{b:.0f}", f"{f / b:.2f}x") for name, f, b in rows]
    print(C.table(("env", "field-major ns per row", "blocked ns per row", "blocked speed-up"), table))
    names = [r[0] for r in rows]
    if "Reorient-v0" in names and "Robust-v0" in names:
        ref, rob = rows[names.index("Reorient-v0")], rows[names.index("Robust-v0")]
        print(f"Robust-v0 / Reorient-v0 throughput: field-major {ref[1] / rob[1]:.2f}x, blocked {ref[2] / rob[2]:.2f}x")
    print(f"same numbers in both layouts: {'yes' if same else 'NO'}")
    print(f"# load average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
