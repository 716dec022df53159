"""SB3 PPO training throughput on the native vector env vs DummyVecEnv / SubprocVecEnv.

Same PPO (``MlpPolicy``, rollout of 2048 steps in total, ``batch_size=256``, ``n_epochs`` 2 by
default, CPU) on ``ScAttitude/Reorient-v0`` with three VecEnvs of ``n_envs`` sub-envs:

* ``native``: :func:`sc_attitude_env.sb3.make_sb3_vec_env` (one batched kernel call per step,
  ``VecMonitor`` on top);
* ``dummy``: SB3's ``make_vec_env`` with ``DummyVecEnv`` (``Monitor``-wrapped single envs);
* ``subproc``: the same with ``SubprocVecEnv`` (one process per sub-env; only up to
  ``--subproc-max`` 8 sub-envs: more processes than that on 2 cores only add contention).

torch runs with one thread by default (``--torch-threads``): on 2 cores shared with other work a
second intra-op thread makes the small MLP's updates stall unpredictably, which would drown the
difference between the VecEnvs. Reported: overall steps/s of ``model.learn`` and steps/s of the
rollout phases alone (env steps plus the policy's forward passes, from SB3's rollout callbacks),
each as the median of the rounds, with ratios to ``dummy`` in the same round.

    python benchmarks/bench_train.py            # ~2 min
    python benchmarks/bench_train.py --quick    # ~40 s
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

ENV_ID = "ScAttitude/Reorient-v0"


def make_env(kind: str, n_envs: int, seed: int):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    import sc_attitude_env  # noqa: F401
    from sc_attitude_env.sb3 import make_sb3_vec_env

    if kind == "native":
        return make_sb3_vec_env(ENV_ID, n_envs, seed)
    cls = DummyVecEnv if kind == "dummy" else SubprocVecEnv
    # "module:id" so that SubprocVecEnv's worker processes import the package (registration)
    return make_vec_env(f"sc_attitude_env:{ENV_ID}", n_envs=n_envs, seed=seed, vec_env_cls=cls)


def run(kind: str, n_envs: int, timesteps: int, n_epochs: int) -> tuple[float, float]:
    """(learn steps/s, rollout steps/s) of one PPO run."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    class RolloutTimer(BaseCallback):
        def __init__(self):
            super().__init__()
            self.seconds = 0.0
            self.steps = 0

        def _on_rollout_start(self) -> None:
            self.t0, self.n0 = time.perf_counter(), self.num_timesteps

        def _on_rollout_end(self) -> None:
            self.seconds += time.perf_counter() - self.t0
            self.steps += self.num_timesteps - self.n0

        def _on_step(self) -> bool:
            return True

    venv = make_env(kind, n_envs, seed=0)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=max(2048 // n_envs, 8),
        batch_size=256,
        n_epochs=n_epochs,
        seed=0,
        device="cpu",
        verbose=0,
    )
    model.learn(2 * n_envs * model.n_steps)  # warm up (compilation, process start, first allocations)
    timer = RolloutTimer()
    t0 = time.perf_counter()
    model.learn(timesteps, callback=timer, reset_num_timesteps=False)
    total = time.perf_counter() - t0
    venv.close()
    return timesteps / total, timer.steps / timer.seconds


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="n_envs 8 only, 1 round, fewer steps")
    p.add_argument("--n-envs", type=int, nargs="*", default=None, help="n_envs values (default 8 32; --quick 8)")
    p.add_argument("--timesteps", type=int, default=None, help="env steps per run (default 16384; --quick 8192)")
    p.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 2; --quick 1)")
    p.add_argument("--n-epochs", type=int, default=2, help="PPO epochs per update (default 2)")
    p.add_argument(
        "--kinds",
        nargs="*",
        default=["native", "dummy", "subproc"],
        help="VecEnvs to time (default native dummy subproc)",
    )
    p.add_argument(
        "--subproc-max",
        type=int,
        default=8,
        help="largest n_envs for SubprocVecEnv (one process per sub-env: pointless beyond a few per core)",
    )
    p.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="torch intra-op threads (default 1: on 2 busy cores a second thread stalls the small MLP)",
    )
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(args.torch_threads)

    sizes = args.n_envs or ([8] if args.quick else [8, 32])
    timesteps = args.timesteps or (8192 if args.quick else 16384)
    rounds = args.rounds or (1 if args.quick else 2)
    print(f"# SB3 PPO throughput: {ENV_ID}, {timesteps} steps per run, n_epochs={args.n_epochs}, {rounds} round(s)")
    print(f"# machine: {C.machine()}; torch {torch.__version__} ({torch.get_num_threads()} threads)")
    rows = []
    for n in sizes:
        kinds = [k for k in args.kinds if k != "subproc" or n <= args.subproc_max]
        res: dict[str, list[tuple[float, float]]] = {k: [] for k in kinds}
        for _ in range(rounds):
            for kind in kinds:
                res[kind].append(run(kind, n, timesteps, args.n_epochs))
        for kind in kinds:
            learn = [r[0] for r in res[kind]]
            roll = [r[1] for r in res[kind]]
            if "dummy" in res:
                rl = C.median([a[0] / b[0] for a, b in zip(res[kind], res["dummy"])])
                rr = C.median([a[1] / b[1] for a, b in zip(res[kind], res["dummy"])])
                ratios = (f"{rl:.2f}x", f"{rr:.2f}x")
            else:
                ratios = ("-", "-")
            rows.append((n, kind, C.fmt_rate(C.median(learn)), C.fmt_rate(C.median(roll))) + ratios)
        for row in rows[-len(kinds) :]:
            print("  " + " | ".join(str(c) for c in row), flush=True)
    print()
    print(C.table(("n_envs", "VecEnv", "learn steps/s", "rollout steps/s", "learn vs dummy", "rollout vs dummy"), rows))


if __name__ == "__main__":
    main()
