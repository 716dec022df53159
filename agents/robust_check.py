"""Success of policies on ``ScAttitude/Robust-v0`` episodes, with all effects and with each effect alone.

Usage::

    python -m agents.robust_check [--policy ppo-robust pid lyapunov eigenaxis] [--episodes 100]
        [--seed 7000] [--hold-time 2] [--steps 500] [--classes all nominal inertia ...]

Each class is ``Robust-v0`` with a set of its effects (see :data:`CLASSES`): ``all`` = the env's
defaults (every effect on, faults in 10 % of episodes), ``nominal`` = every effect off (the wheel
pyramid only), and one class per effect with only that effect at its Robust-v0 default (``fault``:
one wheel off in every episode). Episode ``i`` of every class and policy is ``reset(seed=seed+i)``
(paired: the same attitude, target and draws). Every policy is built from the nominal config
(``env.unwrapped.config``); a trained agent's observation options (``history_length``) come from
its ``config.yml``. This is a check on the training env, not the scoring harness: the canonical
robustness scores are the suites of ``python -m agents.evaluate``.
"""

from __future__ import annotations

import argparse
import sys
import time
from types import SimpleNamespace
from typing import Any

import gymnasium as gym

OFF: dict[str, dict[str, Any]] = {
    "inertia": {"inertia_uncertainty": 0.0, "inertia_product_uncertainty": 0.0},
    "authority": {"torque_authority_min": 1.0},
    "misalignment": {"misalignment_max": 0.0},
    "disturbance": {
        "disturbance_body": (0.0, 0.0),
        "disturbance_reference": (0.0, 0.0),
        "disturbance_periodic_1": (0.0, 0.0),
        "disturbance_periodic_2": (0.0, 0.0),
    },
    "noise": {"star_tracker_sigma": (0.0, 0.0, 0.0), "gyro_arw": 0.0, "gyro_rrw": 0.0, "gyro_bias_sigma": 0.0},
    "lag": {"actuator_lag": 0.0},
    "fault": {"fault_probability": 0.0},
}
"""Robust-v0 config fields that switch each effect off."""

ALL_OFF = {k: v for fields in OFF.values() for k, v in fields.items()}


def class_kwargs(name: str) -> dict[str, Any]:
    """``gym.make`` overrides of Robust-v0 for class ``name``."""
    if name == "all":
        return {}
    if name == "nominal":
        return dict(ALL_OFF)
    if name not in OFF:
        raise ValueError(f"unknown class {name!r}; valid: {', '.join(CLASSES)}")
    on = {k: v for k, v in ALL_OFF.items() if k not in OFF[name]}
    return {**on, "fault_probability": 1.0} if name == "fault" else on


CLASSES = ("all", "nominal", *OFF)


def _required(spec: Any) -> dict[str, Any]:
    """Observation options the policy needs (its spec's, plus a trained agent's history length)."""
    req = dict(spec.required_env_kwargs)
    if spec.kind == "trained" and spec.source:
        from pathlib import Path

        import yaml

        cfg = yaml.safe_load((Path(spec.source).parent / "config.yml").read_text()) or {}
        hist = (cfg.get("env_kwargs") or {}).get("history_length")
        if hist:
            req.setdefault("history_length", hist)
    return req


def run_class(spec: Any, name: str, episodes: int, seed: int, hold_time: float, steps: int) -> dict[str, float]:
    """Success rate and mean settle time of ``spec`` on ``episodes`` episodes of class ``name``."""
    import numpy as np

    from agents.evaluate import run_batch

    kwargs = {**class_kwargs(name), **_required(spec), "hold_time": hold_time}
    envs = [gym.make("ScAttitude/Robust-v0", max_episode_steps=steps, **kwargs) for _ in range(episodes)]
    try:
        scenario = SimpleNamespace(policy_kwargs={}, name=f"robust-{name}")
        policy = spec.build(envs[0], scenario)
        t0 = time.perf_counter()
        eps = (
            run_batch(
                policy,
                envs,
                [{"seed": seed + i} for i in range(episodes)],
                [f"{name}#{seed + i}" for i in range(episodes)],
                single=not spec.batched,
                keep_history=False,
            )
            if spec.batched
            else [
                run_batch(policy, [env], [{"seed": seed + i}], [f"{name}#{seed + i}"], single=True, keep_history=False)[
                    0
                ]
                for i, env in enumerate(envs)
            ]
        )
        wall = time.perf_counter() - t0
    finally:
        for env in envs:
            env.close()
    ok = [e for e in eps if e.metrics.get("success")]
    settle = [e.metrics.get("settle_time") for e in ok]
    settle = [s for s in settle if s is not None]
    return {
        "success": len(ok) / len(eps),
        "settle_s": float(np.mean(settle)) if settle else float("nan"),
        "wall_s": wall,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.robust_check", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--policy",
        nargs="+",
        default=["ppo-robust", "pid", "lyapunov", "eigenaxis"],
        help="baseline names, shipped agents or paths to SB3 model zips (default: ppo-robust pid lyapunov eigenaxis)",
    )
    p.add_argument("--episodes", type=int, default=100, help="episodes per class (default 100)")
    p.add_argument("--seed", type=int, default=7000, help="env seed of episode 0, episode i: seed + i (default 7000)")
    p.add_argument("--hold-time", type=float, default=2.0, help="success hold [s] (Robust-v0: 2)")
    p.add_argument("--steps", type=int, default=500, help="episode length [steps] (Robust-v0: 500)")
    p.add_argument(
        "--classes",
        nargs="+",
        default=list(CLASSES),
        choices=CLASSES,
        help="all: every effect on; nominal: none; any other: that effect alone at its Robust-v0 default "
        "(fault: in every episode) (default: every class)",
    )
    args = p.parse_args(argv)
    from sc_attitude_env.core import validation as V

    try:  # every value checked before any work, with the config's own rules
        V.integer(args.episodes, "--episodes", lo=1)
        V.integer(args.steps, "--steps", lo=1)
        V.integer(args.seed, "--seed", lo=0)
        V.positive(args.hold_time, "--hold-time", allow_zero=True, unit="[s]")
    except ValueError as exc:
        p.error(str(exc))
    import os

    from agents.policies import resolve_policy

    try:
        specs = [resolve_policy(name) for name in args.policy]
    except ValueError as exc:
        p.error(f"--policy: {exc}")
    load = os.getloadavg()
    print(
        f"# Robust-v0 classes, {args.episodes} episodes (seeds {args.seed}..), hold {args.hold_time:g} s, "
        f"{args.steps} steps; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )
    print("| policy | " + " | ".join(args.classes) + " | worst |")
    print("|---" * (len(args.classes) + 2) + "|")
    for spec in specs:
        cells, worst = [], 1.0
        for name in args.classes:
            r = run_class(spec, name, args.episodes, args.seed, args.hold_time, args.steps)
            worst = min(worst, r["success"]) if name != "nominal" else worst
            cells.append(f"{100 * r['success']:.0f} % ({r['settle_s']:.1f} s)")
        print(f"| {spec.name} | " + " | ".join(cells) + f" | {100 * worst:.0f} % |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
