"""RLlib PPO env steps/s: the native vector env vs RLlib's default (SyncVectorEnv of single envs).

One Ray instance, one process run: the four configurations (``vector_entry_point`` and ``sync``
vectorisation, 1 and 2 env runners) are built once, then trained in interleaved rounds (one PPO
iteration each per round, after a warm-up iteration), so every ratio compares iterations run
minutes apart at most. Same settings everywhere: ``ScAttitude/Reorient-v0``, ``num_envs_per_env_runner``
sub-envs per runner, ``train_batch_size_per_learner`` steps per iteration, the multiscale feature
connector and the 128x128 model of ``agents/hyperparams/rllib/ppo.yml``, one learner in the driver,
1 CPU per env runner, one torch thread.

Columns: ``train steps/s`` = env steps per second of ``algo.train()`` (sampling + learning, what a
user sees); ``sample steps/s`` = env steps per second of sampling alone: every remote env runner
collects ``batch / runners`` steps with the current policy (``EnvRunner.sample``, in parallel),
timed in the driver. Ratios: native / sync, medians of same-round ratios. Needs the
``[distributed]`` extra.

    python benchmarks/bench_rllib.py                     # ~3-5 min on 2 cores
    python benchmarks/bench_rllib.py --rounds 2 --batch 1024 --envs 8
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import _common as C  # noqa: E402

os.environ.setdefault("OMP_NUM_THREADS", "1")

ENV_ID = "ScAttitude/Reorient-v0"


def make_algo(vectorize: str, runners: int, envs: int, batch: int):
    from agents import rllib_train as R

    args = R.build_parser().parse_args(
        [
            "--algo", "ppo", "--env", ENV_ID, "--num-env-runners", str(runners),
            "--num-envs-per-env-runner", str(envs), "--vectorize", vectorize,
            "--hyperparams", f"training.train_batch_size_per_learner={batch}", "training.num_epochs=1",
            f"training.minibatch_size={min(batch, 512)}",
        ]
    )  # fmt: skip
    cfg = R.resolve(args)
    return R.build_config(cfg).build_algo()


def _get(d: dict, *keys: str) -> float:
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return float("nan")
        d = d[k]
    try:
        return float(d)
    except (TypeError, ValueError):
        return float("nan")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
    p.add_argument("--envs", type=int, default=8, help="sub-envs per env runner")
    p.add_argument("--batch", type=int, default=2048, help="env steps per training iteration")
    p.add_argument("--runners", type=int, nargs="*", default=[1, 2], help="env runner counts (default 1 2)")
    args = p.parse_args(argv)
    from agents.rllib_policy import require_ray

    ray = require_ray()
    from agents.rllib_train import init_ray

    print(f"# RLlib PPO env steps/s: {ENV_ID}, {args.envs} sub-envs per runner, {args.batch} steps/iteration")
    print(f"# machine: {C.machine()}; ray {ray.__version__}; load average {open('/proc/loadavg').read().split()[:3]}")
    # logical CPUs for every runner of every configuration at once (they sample one at a time)
    init_ray(None, 2 * sum(args.runners) + 1, 0)
    configs = [(v, n) for n in args.runners for v in ("native", "sync")]
    algos = {}
    for v, n in configs:
        algos[(v, n)] = make_algo(v, n, args.envs, args.batch)
        algos[(v, n)].train()  # warm-up: compilation, first episodes
    rates: dict[tuple, dict[str, list[float]]] = {c: {"train": [], "sample": []} for c in configs}
    pending: dict[tuple, int] = {}
    for r in range(args.rounds):
        for c in configs:
            algo = algos[c]
            t0 = time.perf_counter()
            res = algo.train()
            wall = time.perf_counter() - t0
            # the runners report the steps of the previous round's sample() calls with this iteration's
            steps = _get(res, "env_runners", "num_env_steps_sampled") - pending.pop(c, 0)
            rates[c]["train"].append(steps / wall)
            per_runner = args.batch // c[1]
            t0 = time.perf_counter()
            counts = algo.env_runner_group.foreach_env_runner(
                lambda r, k=per_runner: sum(len(e) for e in r.sample(num_timesteps=k)), local_env_runner=False
            )
            rates[c]["sample"].append(sum(counts) / (time.perf_counter() - t0))
            pending[c] = sum(counts)
        print(f"  round {r + 1}/{args.rounds} done; load {open('/proc/loadavg').read().split()[:3]}", flush=True)
    rows = []
    for v, n in configs:
        k, s = (v, n), ("sync", n)
        med = {m: C.median(x) for m, x in rates[k].items()}
        ratio = {m: C.median([a / b for a, b in zip(rates[k][m], rates[s][m])]) for m in ("train", "sample")}
        rows.append(
            [
                n,
                "native (vector_entry_point)" if v == "native" else "sync (RLlib default)",
                C.fmt_rate(med["train"]),
                C.fmt_rate(med["sample"]),
                f"{ratio['train']:.2f}x",
                f"{ratio['sample']:.2f}x",
            ]
        )
    print()
    print(
        C.table(
            ("env runners", "vectorize", "train steps/s", "sample steps/s", "train vs sync", "sample vs sync"),
            rows,
        )
    )
    for a in algos.values():
        a.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
