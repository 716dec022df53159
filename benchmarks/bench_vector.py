"""Vector env steps/s at N = 1 ... 65536 against Gymnasium's CartPoleVectorEnv and SyncVectorEnv.

Measured in one run, in interleaved rounds; each ratio is the median over rounds of the two rates
measured in the same round. Variants of the native env (``ScAttitude/Reorient-v0``, random
actions in [-1, 1], registered episode length 500):

* ``native``: defaults of ``gym.make_vec`` (``info_mode="minimal"``, Gymnasium's next-step
  autoreset, steps counted as ``benchmark_vector_step`` does: not the reset steps); the sub-envs
  start at random points of their 500-step episodes (the steady state of a long run, where N/500
  sub-envs reset per step), and so do SyncVectorEnv's;
* ``same-step``: defaults with ``autoreset_mode="SameStep"`` (what the SB3 adapter uses);
* ``full info``: ``info_mode="full"`` (the single env's info keys, batched);
* ``no resets``: defaults, and ``max_episode_steps=None`` (episodes rarely end: the step alone);
* ``nsub=1``: defaults with ``n_substeps=1`` (one RK4 step per control step; not the default);
* ``kernel serial`` / ``kernel parallel``: ``kernel.step(..., parallel=False / True)`` (its two
  paths) on bare row arrays (no env, no resets).

References: ``CartPoleVectorEnv`` (steps counted as Gymnasium's ``benchmark_vector_step`` does:
not the ignored steps of its next-step autoreset) and ``SyncVectorEnv`` of the single env
(``gym.make_vec(..., vectorization_mode="sync")``). Also the memory per sub-env.

    python benchmarks/bench_vector.py            # ~1 min
    python benchmarks/bench_vector.py --quick    # N <= 8192, ~40 s
    python benchmarks/bench_vector.py --contention   # one busy process started by the script, ~1 min

``--contention`` starts one CPU-bound process of its own (a pure-Python loop, as a learner or
another job would be) for the duration of the measurement and compares, at N = 1024 and 8192
(``--sizes``), the default vector env (``parallel=None``: the serial/parallel chooser) with the
same env forced to the serial kernel path (``parallel=False``) and to the parallel one
(``parallel=True``); each ratio is the median over interleaved rounds of same-round rates (the
parallel-only rounds run after the others: OpenMP's workers spin for a while after a parallel
step and would slow the next measurement). The
target is default >= 0.95x serial-only with one core busy. Without ``--contention`` the same
columns appear in the table as ``native``, ``serial only`` and ``parallel only`` (quiet machine:
the chooser should pick parallel where it is faster).
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import subprocess
import sys
import time
import tracemalloc

import gymnasium as gym
import numba
import numpy as np
from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

import sc_attitude_env  # noqa: E402,F401
from sc_attitude_env.envs import kernel as K  # noqa: E402
from sc_attitude_env.envs.config import AttitudeConfig  # noqa: E402
from sc_attitude_env.envs.vector import ReorientVectorEnv  # noqa: E402

ENV_ID = "ScAttitude/Reorient-v0"
BANK = 16  # pre-drawn action batches, cycled


def action_bank(rng: np.random.Generator, n: int, dtype=np.float32) -> np.ndarray:
    """(BANK, n, 3) uniform random torques in [-1, 1]; the second half negates the first, so that
    cycling through the bank does not drift the rates (a repeated random bank would spin every
    sub-env up to failure within a few hundred steps)."""
    half = rng.uniform(-1.0, 1.0, (BANK // 2, n, 3))
    return np.concatenate([half, -half]).astype(dtype)


def native_stepper(n: int, rng: np.random.Generator, **kwargs):
    env = ReorientVectorEnv(num_envs=n, **kwargs)
    env.reset(seed=0)
    if env.max_episode_steps is not None:  # steady state: sub-envs at random points of their episodes
        env._state[:, K.STEPS] = rng.integers(0, env.max_episode_steps, n)
    actions = action_bank(rng, n)
    stats = {"steps": 0, "ends": 0}
    next_step = env.autoreset_mode is gym.vector.AutoresetMode.NEXT_STEP
    prev_done = np.zeros(n, dtype=bool)

    def step() -> int:
        nonlocal prev_done
        _, _, term, trunc, _ = env.step(actions[stats["steps"] % BANK])
        stats["steps"] += 1
        done = term | trunc
        stats["ends"] += int(np.count_nonzero(done))
        if not next_step:
            return n
        made = n - int(np.count_nonzero(prev_done))  # a next-step reset step is not an env step
        prev_done = done
        return made

    step()
    return step, env, stats


def kernel_stepper(n: int, rng: np.random.Generator, parallel: bool):
    cfg = AttitudeConfig()
    env = ReorientVectorEnv(num_envs=n, max_episode_steps=None)  # for a realistic initial state
    env.reset(seed=0)
    state, episode, p, spec = env._state, env._episode, K.pack_params(cfg), K.physics_spec(cfg)
    obs = np.zeros((n, cfg.obs_dim), np.float32)
    out = (obs, np.zeros(n), np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, np.int8))
    actions = action_bank(rng, n, np.float64)
    k = 0

    def step() -> int:
        nonlocal k
        K.step(state, episode, actions[k % BANK], p, *out, spec, parallel=parallel)
        k += 1
        return n

    step()
    return step


def next_step_stepper(env, actions: np.ndarray):
    """Stepper of a vector env with next-step autoreset; counts steps as Gymnasium's
    ``benchmark_vector_step`` does: not the reset steps of sub-envs that ended on the previous one."""
    n = env.num_envs
    prev_done = np.zeros(n, dtype=bool)
    k = 0

    def step() -> int:
        nonlocal k, prev_done
        _, _, term, trunc, _ = env.step(actions[k % BANK])
        k += 1
        made = n - int(np.count_nonzero(prev_done))
        prev_done = term | trunc
        return made

    step()
    return step


def cartpole_stepper(n: int, rng: np.random.Generator):
    env = CartPoleVectorEnv(num_envs=n)
    env.reset(seed=0)
    return next_step_stepper(env, rng.integers(0, 2, (BANK, n)))


def sync_stepper(n: int, rng: np.random.Generator):
    env = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync")
    env.reset(seed=0)
    for sub in env.envs:  # steady state, as for the native env (the TimeLimit is the outer wrapper)
        sub._elapsed_steps = int(rng.integers(0, sub._max_episode_steps))
    return next_step_stepper(env, action_bank(rng, n))


def _ratio(rates: dict[str, list[float]], a: str, b: str) -> str:
    """Median over rounds of rate a / rate b (same round), or '-'."""
    if a not in rates or b not in rates:
        return "-"
    return f"{C.median([x / y for x, y in zip(rates[a], rates[b])]):.2f}x"


def rss_bytes() -> int:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return 0


def memory(n: int) -> tuple[float, float, float]:
    """Bytes per sub-env: the env's arrays, tracemalloc of construct + reset, RSS growth."""
    rss0 = rss_bytes()
    tracemalloc.start()
    env = ReorientVectorEnv(num_envs=n)
    env.reset(seed=0)
    traced = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    rss = rss_bytes() - rss0
    return env.array_nbytes() / n, traced / n, rss / n


BUSY = "while True: pass"
"""The busy process of ``--contention``: one core's worth of pure-Python work."""


def contention(sizes: list[int], rounds: int, min_time: float) -> None:
    """Default env (chooser) vs forced serial / parallel paths with one busy process of our own."""
    busy = subprocess.Popen([sys.executable, "-c", BUSY])
    try:
        time.sleep(1.0)  # let the busy process take its core
        print(f"# contention: vector env steps/s with one busy process (pid {busy.pid}, `{BUSY}`) running")
        print(f"# {rounds} rounds x >= {min_time} s per measurement, interleaved")
        print(f"# machine: {C.machine()}")
        rng = np.random.default_rng(0)
        rows = []
        for n in sizes:
            default, env, _ = native_stepper(n, rng)
            steppers = {
                "default": default,
                "serial only": native_stepper(n, rng, parallel=False)[0],
                "parallel only": native_stepper(n, rng, parallel=True)[0],
            }
            for k in ("parallel only", "default", "serial only"):  # warm-up: chooser settled, caches hot
                C.rate(steppers[k], min_time)
            rates: dict[str, list[float]] = {k: [] for k in steppers}
            # default and serial only interleaved; parallel only after them: OpenMP's workers spin
            # for a while after a parallel step, which would slow whatever is measured next
            for _ in range(rounds):
                for k in ("default", "serial only"):
                    rates[k].append(C.rate(steppers[k], min_time))
            for _ in range(rounds):
                rates["parallel only"].append(C.rate(steppers["parallel only"], min_time))
            ratio = functools.partial(_ratio, rates)
            rows.append(
                [n]
                + [C.fmt_rate(C.median(rates[k])) for k in steppers]
                + [ratio("default", "serial only"), ratio("parallel only", "serial only")]
            )
            ch = env._chooser
            costs = (
                ""
                if ch is None
                else f"; chooser costs ms/step serial {ch.cost[0] * 1e3:.3g}, parallel {ch.cost[1] * 1e3:.3g}"
            )
            print(f"  N={n}: load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}{costs}", flush=True)
            del steppers, env
        print()
        print(C.table(("N", "default", "serial only", "parallel only", "default / serial", "parallel / serial"), rows))
        print("\ntarget: default >= 0.95x serial only with one core busy")
    finally:
        busy.kill()  # the process this function started, by its handle
        busy.wait()


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="N <= 8192, 3 rounds of >= 0.1 s, SyncVectorEnv up to N = 1024")
    p.add_argument(
        "--sizes",
        type=int,
        nargs="*",
        default=None,
        help="N values (default 1 64 1024 8192 65536; --contention: 1024 8192)",
    )
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 7; --quick 3; --contention 5)")
    p.add_argument(
        "--min-time",
        type=float,
        default=None,
        help="seconds per measurement (default 0.15; --quick 0.1; --contention 0.5)",
    )
    p.add_argument(
        "--sync-max", type=int, default=None, help="largest N for SyncVectorEnv (default 8192; --quick 1024; 0: none)"
    )
    p.add_argument("--contention", action="store_true", help="with one busy process started by the script")
    args = p.parse_args(argv)
    if args.contention:
        contention(args.sizes or [1024, 8192], args.rounds or 5, args.min_time or 0.5)
        return
    sizes = args.sizes or ([1, 64, 1024, 8192] if args.quick else [1, 64, 1024, 8192, 65536])
    rounds = args.rounds or (3 if args.quick else 7)
    min_time = args.min_time or (0.1 if args.quick else 0.15)
    sync_max = args.sync_max if args.sync_max is not None else (1024 if args.quick else 8192)
    print(f"# vector env steps/s: {ENV_ID}, {rounds} rounds x >= {min_time} s per measurement")
    print(f"# machine: {C.machine()}")
    print(f"# kernel: LANES={K.LANES}, PARALLEL_MIN_ROWS={K.PARALLEL_MIN_ROWS}")
    rng = np.random.default_rng(0)
    names = (
        "native",
        "serial only",
        "parallel only",
        "same-step",
        "full info",
        "no resets",
        "nsub=1",
        "kernel serial",
        "kernel parallel",
        "CartPoleVectorEnv",
        "SyncVectorEnv",
    )
    rows, goal = [], {}
    for n in sizes:
        native, native_env, stats = native_stepper(n, rng)
        steppers = {
            "native": native,
            "serial only": native_stepper(n, rng, parallel=False)[0],
            "parallel only": native_stepper(n, rng, parallel=True)[0],
            "same-step": native_stepper(n, rng, autoreset_mode="SameStep")[0],
            "full info": native_stepper(n, rng, info_mode="full")[0],
            "no resets": native_stepper(n, rng, max_episode_steps=None)[0],
            "nsub=1": native_stepper(n, rng, n_substeps=1)[0],
            "kernel serial": kernel_stepper(n, rng, parallel=False),
            "kernel parallel": kernel_stepper(n, rng, parallel=True),
            "CartPoleVectorEnv": cartpole_stepper(n, rng),
        }
        if n <= sync_max:
            steppers["SyncVectorEnv"] = sync_stepper(n, rng)
        for step in steppers.values():  # warm-up: caches hot, the path chooser past its first probes
            C.rate(step, min_time)
        rates: dict[str, list[float]] = {k: [] for k in steppers}
        for _ in range(rounds):
            for k, step in steppers.items():
                rates[k].append(C.rate(step, min_time))
        med = {k: C.median(v) for k, v in rates.items()}

        ratio = functools.partial(_ratio, rates)
        rows.append(
            [n]
            + [C.fmt_rate(med.get(k, math.nan)) for k in names]
            + [
                ratio("native", "serial only"),
                ratio("native", "parallel only"),
                ratio("native", "CartPoleVectorEnv"),
                ratio("full info", "CartPoleVectorEnv"),
                ratio("no resets", "CartPoleVectorEnv"),
                ratio("native", "SyncVectorEnv"),
                ratio("native", "same-step"),
            ]
        )
        goal[n] = ratio("native", "CartPoleVectorEnv"), ratio("full info", "CartPoleVectorEnv")
        chooser = native_env._chooser
        paths = ""
        if chooser is not None:
            serial_ms, parallel_ms = (c * 1e3 for c in chooser.cost)
            paths = f"; measured kernel path ms/step serial {serial_ms:.3g}, parallel {parallel_ms:.3g}"
        print(
            f"  N={n}: native mean episode length {stats['steps'] * n / max(stats['ends'], 1):.0f} steps{paths}",
            flush=True,
        )
        del steppers, native_env
    print()
    print(
        C.table(
            ("N",)
            + names
            + (
                "native / serial only",
                "native / parallel only",
                "native / CartPole",
                "full info / CartPole",
                "no resets / CartPole",
                "native / Sync",
                "native / same-step",
            ),
            rows,
        )
    )
    print(f"\nthreading layer: {numba.threading_layer()}, {numba.get_num_threads()} threads")
    if 8192 in goal:
        print(f"goal >= 1.0x CartPoleVectorEnv at N=8192: native (defaults) {goal[8192][0]}, full info {goal[8192][1]}")
    n_mem = max(sizes)
    arrays, traced, rss = memory(n_mem)
    print(
        f"\nmemory per sub-env at N={n_mem}: arrays {arrays:.0f} B; tracemalloc (construct + reset, incl. the "
        f"per-sub-env generator) {traced:.0f} B; RSS growth {rss:.0f} B"
    )


if __name__ == "__main__":
    main()
