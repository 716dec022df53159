"""Cost of the sensors, actuator dynamics, faults and history: a config with everything on against
``ScAttitude/Reorient-v0``, single step and vector env, measured in one run.

Rows: ``Reorient-v0`` (the reference), each effect alone, and everything on (``--everything``:
``Robust-v0`` when it is registered, else Reorient-v0 with the sensors, lag, delay, faults and a
history). Ratios are medians over interleaved rounds of ``throughput(row) / throughput(Reorient-v0)``
in the same round (goals of issue #14: >= 0.6x single step, >= 0.4x vector at N = 8192).

    python benchmarks/bench_robust.py            # ~60 s once compiled
    python benchmarks/bench_robust.py --quick    # ~15 s once compiled: Reorient-v0 and Robust-v0 only

The times are those of a warm numba cache. Each row is its own compiled kernel (three of them: the
single env's, the vector env's serial and parallel paths), and the cache is keyed by the sources
(``sc_attitude_env/_jit_cache.py``), so the first run after any change of the compiled sources
compiles every row first: about 5 min per row on a 2-core machine at load 6-8 (Robust-v0: 150 s
for the single env, 150 s for the vector env), i.e. up to half an hour for the default rows. The
script prints each row as soon as it is compiled, and the compilation time.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

import sc_attitude_env  # noqa: E402,F401  (registers the ids)

REORIENT = "ScAttitude/Reorient-v0"
ROBUST = "ScAttitude/Robust-v0"
SENSORS = dict(star_tracker_sigma=(10.0, 10.0, 50.0), gyro_arw=1e-4, gyro_rrw=1e-6, gyro_bias_sigma=1e-4)
ACTUATORS = dict(actuator_lag=0.2, actuator_delay=1, fault_probability=0.1)
HISTORY = dict(history_length=2)
ROWS = (
    ("Reorient-v0", REORIENT, {}),
    ("+ sensors", REORIENT, SENSORS),
    ("+ lag, delay, faults", REORIENT, ACTUATORS),
    ("+ history k=2", REORIENT, HISTORY),
    ("+ all of these", REORIENT, {**SENSORS, **ACTUATORS, **HISTORY}),
)


def rows(quick: bool = False) -> list[tuple[str, str, dict]]:
    out = list(ROWS[:1] if quick else ROWS)
    if ROBUST in gym.registry:
        out.append(("Robust-v0", ROBUST, {}))
    return out


def single_stepper(env_id: str, kwargs: dict):
    """``run(n)``: steps per second over ``n`` steps (reset on episode end)."""
    run = C.single_runner(env_id, kwargs, np.random.default_rng(0))
    return lambda n: n / run(n)


def vector_stepper(env_id: str, kwargs: dict, n: int):
    env = gym.make_vec(env_id, num_envs=n, **kwargs)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (8, n, 3)).astype(np.float32)
    k = 0

    def run(min_time: float) -> float:
        nonlocal k

        def one() -> int:
            nonlocal k
            env.step(actions[k & 7])
            k += 1
            return n

        return C.rate(one, min_time)

    for _ in range(8):  # compiles both kernel paths (the path chooser tries serial, then parallel)
        env.step(actions[k & 7])
        k += 1
    run(0.2)
    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--quick", action="store_true", help="fewer rounds, shorter timings, only Reorient-v0 and Robust-v0"
    )
    ap.add_argument("--num-envs", type=int, default=8192, help="vector env size (default 8192)")
    args = ap.parse_args()
    if args.num_envs < 1:
        ap.error("--num-envs must be >= 1")
    rounds, steps, min_time = (3, 5000, 0.1) if args.quick else (7, 20000, 0.3)
    print(C.machine(), flush=True)
    table_rows = rows(args.quick)
    singles, vectors = [], []
    for name, eid, kw in table_rows:  # compiles on a cold cache: say so as it goes
        t0 = time.perf_counter()
        singles.append(single_stepper(eid, kw))
        t1 = time.perf_counter()
        vectors.append(vector_stepper(eid, kw, args.num_envs))
        t2 = time.perf_counter()
        print(
            f"# set-up {name}: single {t1 - t0:.1f} s, vector {t2 - t1:.1f} s (compiling on a cold cache)", flush=True
        )
    s_rates = [[] for _ in table_rows]
    v_rates = [[] for _ in table_rows]
    for _ in range(rounds):
        for j, fn in enumerate(singles):
            s_rates[j].append(fn(steps))
        for j, fn in enumerate(vectors):
            v_rates[j].append(fn(min_time))
    out = []
    for j, (name, _, _) in enumerate(table_rows):
        s_ratio = C.median([a / b for a, b in zip(s_rates[j], s_rates[0])])
        v_ratio = C.median([a / b for a, b in zip(v_rates[j], v_rates[0])])
        out.append(
            (
                name,
                C.fmt_rate(C.median(s_rates[j])),
                f"{s_ratio:.2f}x",
                C.fmt_rate(C.median(v_rates[j])),
                f"{v_ratio:.2f}x",
            )
        )
    header = ("env", "single steps/s", "vs Reorient-v0", f"vector steps/s (N={args.num_envs})", "vs Reorient-v0")
    print(C.table(header, out))
    if table_rows[-1][1] == ROBUST:
        print(C.goal_line("vector", v_rates[-1], v_rates[0], 0.4))
        print(C.goal_line("single", s_rates[-1], s_rates[0], 0.6))
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
