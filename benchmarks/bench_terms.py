"""Where the feature envs' steps spend their time: the compiled step kernel alone (serial path, no
Python, no autoreset), per row and step, for configs that add one effect at a time.

Rows: Reorient-v0; ReorientWheels-v0; + disturbances; + uncertainty; + both (the
``bench_features.py`` goal row); Robust-v0 without its sensors, lag and faults; without its
sensors; Robust-v0. The differences between rows are the per-term costs. Each config runs N
rows of ``kernel.step(..., parallel=False)`` from fresh episodes, 20 steps per round; a round's
figure is its fastest step, the table the median over rounds (ratios: of the same round).

    python benchmarks/bench_terms.py             # 5 rounds, N = 8192 (~1 min once compiled)
    python benchmarks/bench_terms.py --quick     # the goal rows only: Reorient-v0, ReorientWheels-v0
                                                 # + disturbances + uncertainty, Robust-v0
    python benchmarks/bench_terms.py --quick --steady   # steady state, not fresh episodes

``--steady`` measures the rows far from reset, where the wheels saturate and the speed clamp acts
(Robust-v0 has a wheel at its limit in ~40 % of row-steps there): each row is stepped ``--warm``
steps from one reset (250 by default), then ``--steps`` more are timed (300), one step of each
row in turn so that every row sees the same machine; a step's figure is its thread CPU time per
row, a row's the median over its timed steps (ratios: of the medians).

Each row is its own compiled kernel: on a cold numba cache the script compiles them first (minutes
per row on a loaded 2-core machine) and prints each row's set-up time.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402
import bench_features as F  # noqa: E402

from sc_attitude_env.envs import kernel as K  # noqa: E402

DIST = {k: v for k, v in F.FEATURES.items() if k.startswith("disturbance")}
UNCERTAINTY = {k: v for k, v in F.FEATURES.items() if not k.startswith("disturbance")}
NO_SENSORS = dict(star_tracker_sigma=(0.0, 0.0, 0.0), gyro_arw=0.0, gyro_rrw=0.0, gyro_bias_sigma=0.0)
NO_ACTUATOR_DYNAMICS = dict(actuator_lag=0.0, fault_probability=0.0)
CASES = (
    ("Reorient-v0", "ScAttitude/Reorient-v0", {}),
    ("ReorientWheels-v0", "ScAttitude/ReorientWheels-v0", {}),
    ("ReorientWheels-v0 + disturbances", "ScAttitude/ReorientWheels-v0", DIST),
    ("ReorientWheels-v0 + uncertainty", "ScAttitude/ReorientWheels-v0", UNCERTAINTY),
    ("ReorientWheels-v0 + disturbances + uncertainty", "ScAttitude/ReorientWheels-v0", F.FEATURES),
    ("Robust-v0 without sensors, lag, faults", "ScAttitude/Robust-v0", {**NO_SENSORS, **NO_ACTUATOR_DYNAMICS}),
    ("Robust-v0 without sensors", "ScAttitude/Robust-v0", NO_SENSORS),
    ("Robust-v0", "ScAttitude/Robust-v0", {}),
)

QUICK = (0, 4, 7)
"""The rows of the goals of issues #13 and #14 (``--quick``)."""


class KernelRows:
    """The rows and buffers of a native vector env of ``env_id``, stepped by the kernel directly."""

    def __init__(self, env_id: str, kwargs: dict, n: int):
        self.env = gym.make_vec(env_id, num_envs=n, **kwargs).unwrapped
        self.n = n

    def run(self, seed: int, actions: np.ndarray, steps: int) -> float:
        """Fastest of ``steps`` kernel steps from fresh episodes (``reset(seed)``), seconds per row."""
        u, n = self.env, self.n
        u.reset(seed=seed)
        state, pcg = u._state.copy(order="K"), u._pcg.copy()  # (K: the env's column-major order)
        out = (np.empty_like(u._obs), np.empty(n), np.empty(n, bool), np.empty(n, bool), np.empty(n, np.int8))
        best = float("inf")
        for k in range(steps):
            t0 = time.perf_counter()
            K.step(state, u._episode, actions[k % len(actions)], u._params, *out, u._spec, parallel=False, pcg=pcg)
            best = min(best, time.perf_counter() - t0)
        return best / n

    def stepper(self, seed: int, actions: np.ndarray) -> Callable[[int], float]:
        """One kernel step per call, from one ``reset(seed)`` on: step ``k``'s thread CPU time per
        row, seconds (``--steady``)."""
        u, n = self.env, self.n
        u.reset(seed=seed)
        state, pcg = u._state.copy(order="K"), u._pcg.copy()
        out = (np.empty_like(u._obs), np.empty(n), np.empty(n, bool), np.empty(n, bool), np.empty(n, np.int8))

        def step(k: int) -> float:
            t0 = time.thread_time()
            K.step(state, u._episode, actions[k % len(actions)], u._params, *out, u._spec, parallel=False, pcg=pcg)
            return (time.thread_time() - t0) / n

        return step


def steady(rows: dict[str, KernelRows], actions: np.ndarray, warm: int, steps: int) -> None:
    """The ``--steady`` table: rows stepped in turn, ``warm`` steps untimed, then ``steps`` timed."""
    steppers = {name: kr.stepper(0, actions) for name, kr in rows.items()}
    for k in range(warm):
        for step in steppers.values():
            step(k)
    times = {name: [] for name in rows}
    for k in range(warm, warm + steps):
        for name, step in steppers.items():
            times[name].append(step(k))
    ref = C.median(times[CASES[0][0]])
    out = []
    for name, ts in times.items():
        p10 = float(np.percentile(ts, 10))
        out.append((name, f"{C.median(ts) * 1e9:.0f}", f"{p10 * 1e9:.0f}", f"{ref / C.median(ts):.2f}x"))
    print(f"# steady state: steps {warm}-{warm + steps - 1} from one reset, thread CPU time")
    print(C.table(("config", "median ns per row and step", "p10", "Reorient-v0 / config"), out))


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=5, help="rounds of 20 steps (default 5)")
    p.add_argument("--num-envs", type=int, default=8192, help="rows (default 8192)")
    p.add_argument("--quick", action="store_true", help="only the rows of the issues' goals (3 kernels to compile)")
    p.add_argument("--steady", action="store_true", help="time steps --warm.. from one reset, not fresh episodes")
    p.add_argument("--warm", type=int, default=250, help="--steady: untimed steps first (default 250)")
    p.add_argument("--steps", type=int, default=300, help="--steady: timed steps (default 300)")
    args = p.parse_args(argv)
    if args.rounds < 1 or args.num_envs < 1 or args.steps < 1:
        p.error("--rounds, --num-envs and --steps must be >= 1")
    if args.warm < 0:
        p.error("--warm must be >= 0")
    print(f"# kernel alone (serial path), N = {args.num_envs}, {args.rounds} rounds of 20 steps")
    print(f"# machine: {C.machine()}", flush=True)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (8, args.num_envs, 3))
    rows = {}
    for name, env_id, kw in [CASES[i] for i in QUICK] if args.quick else CASES:
        t0 = time.perf_counter()
        rows[name] = KernelRows(env_id, kw, args.num_envs)
        rows[name].run(0, actions, 1)  # compiles on a cold cache
        print(f"# set-up {name}: {time.perf_counter() - t0:.0f} s", flush=True)
    if args.steady:
        steady(rows, actions, args.warm, args.steps)
        print(f"# load average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        return
    per_row = {name: [] for name in rows}
    for r in range(args.rounds):
        for name, kr in rows.items():
            per_row[name].append(kr.run(r, actions, 20))
    ref = per_row[CASES[0][0]]
    out = []
    for name, ts in per_row.items():
        out.append((name, f"{C.median(ts) * 1e9:.0f}", f"{C.median([a / t for a, t in zip(ref, ts)]):.2f}x"))
    print(C.table(("config", "ns per row and step", "Reorient-v0 / config"), out))
    print(f"# load average at end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
