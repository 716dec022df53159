"""Cost of the realistic-spacecraft features: ReorientWheels-v0 with every disturbance and all the
uncertainty on, against Reorient-v0, measured side by side in one run (same-run ratios).

* vector: ``gym.make_vec(id, num_envs=N)`` (the native vector env, default next-step autoreset,
  minimal info), env steps per second; goal: feature env >= 0.5x Reorient-v0 at N = 8192;
* single: ``gym.make(id)`` ``env.step`` (with Gymnasium's wrappers), steps per second; goal >= 0.7x.

Rounds are interleaved and each ratio is the median over rounds of the two rates measured in the
same round, so that the load of a shared machine affects both sides alike. Also reported: the
wheels alone (no disturbance, no uncertainty) and, for the vector env, the full-info mode.

    python benchmarks/bench_features.py            # ~1 min (after compilation)
    python benchmarks/bench_features.py --quick
    python benchmarks/bench_features.py --quick --goal   # the goal row and Reorient-v0 only (2 kernels)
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

FEATURES = dict(
    disturbance_body=(0.01, 0.05),
    disturbance_reference=(0.0, 0.02),
    disturbance_periodic_1=(0.005, 0.01),
    disturbance_periodic_2=(0.0, 0.005),
    inertia_uncertainty=0.2,
    inertia_product_uncertainty=0.05,
    torque_authority_min=0.8,
    wheel_capacity_min=0.7,
    misalignment_max=0.01,
)
"""Every disturbance term and every uncertainty draw on (no friction: it is optional in the issue's goal)."""

CASES = (
    ("Reorient-v0", "ScAttitude/Reorient-v0", {}),
    ("ReorientWheels-v0", "ScAttitude/ReorientWheels-v0", {}),
    ("ReorientWheels-v0 + disturbances + uncertainty", "ScAttitude/ReorientWheels-v0", FEATURES),
    ("  ... + wheel friction", "ScAttitude/ReorientWheels-v0", dict(FEATURES, wheel_friction_viscous=2e-5,
                                                                     wheel_friction_coulomb=1e-3)),
)  # fmt: skip
REF, GOAL = CASES[0][0], CASES[2][0]
BANK = 16


def loadavg() -> str:
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


def vector_stepper(env_id: str, kwargs: dict, n: int, rng: np.random.Generator, info_mode: str = "minimal"):
    env = gym.make_vec(env_id, num_envs=n, info_mode=info_mode, **kwargs)
    env.reset(seed=0)
    half = rng.uniform(-1.0, 1.0, (BANK // 2, n, 3))
    actions = np.concatenate([half, -half]).astype(np.float32)
    prev_done = np.zeros(n, dtype=bool)
    k = 0

    def step() -> int:
        nonlocal k, prev_done
        _, _, term, trunc, _ = env.step(actions[k % BANK])
        k += 1
        made = n - int(np.count_nonzero(prev_done))  # next-step autoreset: a reset step is not an env step
        prev_done = term | trunc
        return made

    for _ in range(5):
        step()
    return step


def single_stepper(env_id: str, kwargs: dict, rng: np.random.Generator):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    actions = list(rng.uniform(-1, 1, (1024, 3)).astype(np.float32))
    k = 0

    def step() -> int:
        nonlocal k
        s, r = env.step, env.reset
        for _ in range(200):
            _, _, term, trunc, _ = s(actions[k & 1023])
            k += 1
            if term or trunc:
                r()
        return 200

    for _ in range(10):
        step()
    return step


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer, shorter rounds")
    p.add_argument("--num-envs", type=int, default=8192, help="vector env size (default 8192)")
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 7; --quick 3)")
    p.add_argument("--goal", action="store_true", help="only Reorient-v0 and the goal row, minimal info")
    args = p.parse_args(argv)
    cases = (CASES[0], CASES[2]) if args.goal else CASES
    rounds = args.rounds or (3 if args.quick else 7)
    min_time = 0.5 if args.quick else 1.5
    print(f"# features benchmark: {rounds} interleaved rounds, >= {min_time} s per measurement")
    print(f"# machine: {C.machine()}")
    print(f"# load average at start: {loadavg()}")
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    vec = {name: vector_stepper(i, kw, args.num_envs, rng) for name, i, kw in cases}
    full = () if args.goal else CASES[:1] + CASES[2:3]
    vec_full = {name: vector_stepper(i, kw, args.num_envs, rng, "full") for name, i, kw in full}
    single = {name: single_stepper(i, kw, rng) for name, i, kw in cases}
    print(f"# set-up (compilation on a cold cache) {time.perf_counter() - t0:.1f} s")
    rates: dict[str, dict[str, list[float]]] = {"vector": {}, "vector full info": {}, "single": {}}
    for _ in range(rounds):
        for group, steppers in (("vector", vec), ("vector full info", vec_full), ("single", single)):
            for name, st in steppers.items():
                rates[group].setdefault(name, []).append(C.rate(st, min_time))
    for group, per in rates.items():
        if not per:
            continue
        ref = per[REF]
        rows = []
        for name, rs in per.items():
            ratio = C.median([r / b for r, b in zip(rs, ref)])
            rows.append((name, C.fmt_rate(C.median(rs)), f"{ratio:.2f}x"))
        label = f"N = {args.num_envs}" if group.startswith("vector") else "gym.make, one env"
        print(f"\n## {group} ({label}): env steps/s, ratio to {REF} in the same round (median)")
        print(C.table(("env", "steps/s", f"vs {REF}"), rows))
    print("\n" + C.goal_line("vector", rates["vector"][GOAL], rates["vector"][REF], 0.5))
    print(C.goal_line("single", rates["single"][GOAL], rates["single"][REF], 0.7))
    print(f"# load average at end: {loadavg()}")


if __name__ == "__main__":
    main()
