"""Single ``env.step`` time against CartPole-v1 and Pendulum-v1, measured in one run.

Every env is made with ``gym.make`` (so with the wrappers a user gets: TimeLimit, OrderEnforcing,
PassiveEnvChecker) and stepped with pre-drawn random actions, resetting on episode end (as
``gymnasium.utils.performance.benchmark_step``). The envs are timed in interleaved rounds and
each ratio is the median over rounds of ``time(env) / time(CartPole-v1)`` in the same round, so
that the load of a shared machine affects both sides alike.

    python benchmarks/bench_step.py            # ~30 s
    python benchmarks/bench_step.py --quick    # ~8 s
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

import sc_attitude_env  # noqa: E402,F401  (registers the ids)

ENVS = (
    ("ScAttitude/Reorient-v0", {}),
    ("ScAttitude/Orbital-v0", {}),
    ("CartPole-v1", {}),
    ("Pendulum-v1", {}),
)


def make_stepper(env_id: str, kwargs: dict, rng: np.random.Generator):
    """``run(n)``: seconds per step over ``n`` steps."""
    run = C.single_runner(env_id, kwargs, rng)
    return lambda n: run(n) / n


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer, shorter rounds")
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 7; --quick 3)")
    p.add_argument("--steps", type=int, default=None, help="steps per env per round (default 50000; --quick 20000)")
    args = p.parse_args(argv)
    rounds = args.rounds or (3 if args.quick else 7)
    steps = args.steps or (20_000 if args.quick else 50_000)
    print(f"# single env.step: {rounds} rounds x {steps} steps per env")
    print(f"# machine: {C.machine()}")
    rng = np.random.default_rng(0)
    steppers = {env_id: make_stepper(env_id, kw, rng) for env_id, kw in ENVS}
    times: dict[str, list[float]] = {env_id: [] for env_id in steppers}
    for _ in range(rounds):
        for env_id, run in steppers.items():
            times[env_id].append(run(steps))
    ref = times["CartPole-v1"]
    rows = []
    for env_id, ts in times.items():
        ratios = [t / r for t, r in zip(ts, ref)]
        rows.append(
            (
                env_id,
                f"{C.median(ts) * 1e6:.2f}",
                f"{min(ts) * 1e6:.2f}",
                C.fmt_rate(1.0 / C.median(ts)),
                f"{C.median(ratios):.2f}x",
                f"{C.median([t / p for t, p in zip(ts, times['Pendulum-v1'])]):.2f}x",
            )
        )
    print(
        C.table(
            ("env (gym.make)", "us/step median", "us/step min", "steps/s", "vs CartPole-v1", "vs Pendulum-v1"), rows
        )
    )
    goal = C.median([t / r for t, r in zip(times["ScAttitude/Reorient-v0"], ref)])
    print(f"\ngoal <= 1.0x CartPole-v1: Reorient-v0 at {goal:.2f}x -> {'met' if goal <= 1.0 else 'NOT met'}")


if __name__ == "__main__":
    main()
