"""Trajectory hashes: one sha256 per run of an env config, to check that a change is bit for bit.

A kernel (or env) change that claims the same numbers bit for bit must leave every hash unchanged:
run the script on the base commit and on the change, on the same machine and library versions, and
compare the outputs line by line (``diff``). A changed hash means some observation, reward,
termination, info entry or state value changed in at least one bit.

    python benchmarks/traj_hash.py                        # every config, every run (~2 s once compiled)
    python benchmarks/traj_hash.py robust goal            # the named configs' runs
    python benchmarks/traj_hash.py --runs trajectory robust white sensors goal reorient
    python benchmarks/traj_hash.py --runs saturating robust goal wheels4 slow3 goalslow

Each line: config, run, env id, N (sub-envs or kernel rows; 1 for a single env), steps, and the
sha256 hex digest of the run's arrays, in the order they were made. The runs:

Trajectory runs (configs ``reorient orbital wheels goal robust sensors white hist``):

- ``vector-next``, ``vector-same``: ``gym.make_vec`` with N = 37, 60-step episodes,
  ``autoreset_mode`` NextStep / SameStep, ``info_mode="full"``, ``reset(seed=3)``, then 150 steps of
  float32 actions uniform in [-1.3, 1.3] (generator seeded 1: partly outside the box, so the clip
  acts). Hashed: the reset observation, then per step the observation, reward, terminated,
  truncated, the env's state and episode arrays (C order) and every info array by sorted key (the
  entries of ``final_info``; not ``episode``).
- ``single``: ``gym.make``, ``reset(seed=5)``, 300 steps of float64 actions uniform in [-1, 1]
  (seeded 2), reset at each episode end. Hashed: the reset observation, then per step the
  observation, the reward (float64) and every info array by sorted key.

Saturating runs (configs ``robust wheels goal wheels3 robust3 wheels4 slow3 goalslow``): long
enough that wheels reach their speed limit and the speed clamp acts.

- ``sat-kernel``: the compiled step kernel alone (``kernel.step(..., parallel=False)``, in place,
  as ``bench_terms.py``), N = 500 rows from ``reset(seed=1)``, 400 steps (no autoreset: rows run on
  past their episode end), the actions cycling through 8 float32 draws uniform in [-1.2, 1.2]
  (seeded 0). Hashed per step: the state rows, the rows' PCG64 states, the observation, reward,
  terminated, truncated and status arrays.
- ``sat-single``: ``gym.make``, ``reset(seed=2)``, 1500 steps as in ``single`` (seeded 3); the reset
  observation is not hashed.

``robust``, ``wheels`` and ``goal`` have runs of both kinds. Compare hashes made on one machine with
the same library versions (numba compiles for the host CPU). On a cold numba cache the first run
compiles each config's kernels first (minutes on a loaded 2-core machine).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_features as F  # noqa: E402

import sc_attitude_env  # noqa: E402, F401  (registers the env ids)
from sc_attitude_env.envs import kernel as K  # noqa: E402

TRAJECTORY = ("vector-next", "vector-same", "single")
SATURATING = ("sat-kernel", "sat-single")
KINDS = {"trajectory": TRAJECTORY, "saturating": SATURATING}

CONFIGS: dict[str, tuple[str, dict, tuple[str, ...]]] = {
    "reorient": ("ScAttitude/Reorient-v0", {}, TRAJECTORY),
    "orbital": ("ScAttitude/Orbital-v0", {}, TRAJECTORY),
    "wheels": ("ScAttitude/ReorientWheels-v0", {}, TRAJECTORY + SATURATING),
    "goal": ("ScAttitude/ReorientWheels-v0", F.FEATURES, TRAJECTORY + SATURATING),
    "robust": ("ScAttitude/Robust-v0", {}, TRAJECTORY + SATURATING),
    "sensors": (
        "ScAttitude/Reorient-v0",
        dict(star_tracker_sigma=(10.0, 10.0, 50.0), gyro_arw=1e-4, gyro_rrw=1e-6, gyro_bias_sigma=1e-4),
        TRAJECTORY,
    ),
    "white": ("ScAttitude/Robust-v0", dict(gyro_rrw=0.0, star_tracker_dropout=0.3), TRAJECTORY),
    "hist": ("ScAttitude/Reorient-v0", dict(history_length=2, actuator_delay=2, actuator_lag=0.3), TRAJECTORY),
    "wheels3": ("ScAttitude/ReorientWheels-v0", dict(wheels="orthogonal"), SATURATING),
    "robust3": ("ScAttitude/Robust-v0", dict(wheels="orthogonal"), SATURATING),
    "wheels4": ("ScAttitude/ReorientWheels-v0", dict(wheels="pyramid"), SATURATING),
    "slow3": ("ScAttitude/ReorientWheels-v0", dict(wheel_max_speed=40.0), SATURATING),
    "goalslow": ("ScAttitude/ReorientWheels-v0", {**F.FEATURES, "wheel_max_speed": 40.0}, SATURATING),
}
"""Config name -> (env id, ``gym.make`` keyword arguments, its runs)."""


def _update(h, *arrays) -> None:
    for v in arrays:
        h.update(np.ascontiguousarray(v).tobytes())


def vector_hash(env_id: str, kwargs: dict, autoreset_mode: str, num_envs: int = 37, steps: int = 150,
                action_seed: int = 1) -> str:  # fmt: skip
    """The ``vector-next`` / ``vector-same`` run (``autoreset_mode`` "NextStep" / "SameStep")."""
    env = gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=60, autoreset_mode=autoreset_mode,
                       info_mode="full", **kwargs)  # fmt: skip
    u = env.unwrapped
    obs, info = env.reset(seed=3)
    h = hashlib.sha256(obs.tobytes())
    rng = np.random.default_rng(action_seed)
    for _ in range(steps):
        a = rng.uniform(-1.3, 1.3, env.action_space.shape).astype(np.float32)
        obs, r, te, tr, info = env.step(a)
        _update(h, obs, r, te, tr, u._state, u._episode)
        for k in sorted(info):
            if k == "final_info":
                for k2 in sorted(info[k]):
                    _update(h, info[k][k2])
            elif k != "episode_params":
                _update(h, info[k])
    env.close()
    return h.hexdigest()


def single_hash(env_id: str, kwargs: dict, steps: int = 300, action_seed: int = 2, reset_seed: int = 5,
                hash_reset_obs: bool = True) -> str:  # fmt: skip
    """The ``single`` run (and ``sat-single``: 1500 steps, seeds 3 and 2, reset observation not hashed)."""
    env = gym.make(env_id, **kwargs)
    obs, info = env.reset(seed=reset_seed)
    h = hashlib.sha256(obs.tobytes() if hash_reset_obs else b"")
    rng = np.random.default_rng(action_seed)
    for _ in range(steps):
        obs, r, te, tr, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        h.update(obs.tobytes())
        h.update(np.float64(r).tobytes())
        for k in sorted(info):
            _update(h, info[k])
        if te or tr:
            obs, info = env.reset()
    env.close()
    return h.hexdigest()


def kernel_hash(env_id: str, kwargs: dict, num_envs: int = 500, steps: int = 400, action_seed: int = 0) -> str:
    """The ``sat-kernel`` run: the compiled kernel alone, in place, serial path."""
    n = num_envs
    u = gym.make_vec(env_id, num_envs=n, **kwargs).unwrapped
    u.reset(seed=1)
    acts = np.random.default_rng(action_seed).uniform(-1.2, 1.2, (8, n) + u.single_action_space.shape)
    acts = acts.astype(np.float32)
    state, pcg = u._state.copy(order="K"), u._pcg.copy()  # (K: the env's column-major order)
    out = (np.empty_like(u._obs), np.empty(n), np.empty(n, bool), np.empty(n, bool), np.empty(n, np.int8))
    h = hashlib.sha256()
    for k in range(steps):
        K.step(state, u._episode, acts[k % 8], u._params, *out, u._spec, parallel=False, pcg=pcg)
        _update(h, state, pcg, *out)
    u.close()
    return h.hexdigest()


@dataclass(frozen=True)
class Run:
    """A run's defaults; ``hash(env_id, kwargs, num_envs, steps, action_seed)`` is its digest."""

    num_envs: int
    steps: int
    action_seed: int
    hash: Callable[[str, dict, int, int, int], str]


RUNS = {
    "vector-next": Run(37, 150, 1, lambda e, kw, n, s, a: vector_hash(e, kw, "NextStep", n, s, a)),
    "vector-same": Run(37, 150, 1, lambda e, kw, n, s, a: vector_hash(e, kw, "SameStep", n, s, a)),
    "single": Run(1, 300, 2, lambda e, kw, n, s, a: single_hash(e, kw, s, a)),
    "sat-kernel": Run(500, 400, 0, kernel_hash),
    "sat-single": Run(1, 1500, 3, lambda e, kw, n, s, a: single_hash(e, kw, s, a, reset_seed=2, hash_reset_obs=False)),
}


@dataclass(frozen=True)
class RunHash:
    config: str
    run: str
    env_id: str
    num_envs: int
    steps: int
    digest: str

    def line(self) -> str:
        return f"{self.config} {self.run} {self.env_id} N={self.num_envs} steps={self.steps} {self.digest}"


def run_hash(config: str, run: str, *, num_envs: int | None = None, steps: int | None = None,
             action_seed: int | None = None) -> RunHash:  # fmt: skip
    """The hash of ``run`` (a key of ``RUNS``) on ``config`` (a key of ``CONFIGS``); ``None`` arguments
    take the run's defaults (those of the printed lines). Any run works on any config; the script
    runs only each config's own."""
    env_id, kwargs, _ = CONFIGS[config]
    r = RUNS[run]
    n = r.num_envs if num_envs is None else num_envs
    s = r.steps if steps is None else steps
    digest = r.hash(env_id, kwargs, n, s, r.action_seed if action_seed is None else action_seed)
    return RunHash(config, run, env_id, 1 if run in ("single", "sat-single") else n, s, digest)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("configs", nargs="*", metavar="config", help=f"default: all ({' '.join(CONFIGS)})")
    p.add_argument("--runs", choices=("all", *KINDS), default="all",
                   help="only the trajectory runs or only the saturating runs (default: all)")  # fmt: skip
    args = p.parse_args(argv)
    kinds = tuple(KINDS) if args.runs == "all" else (args.runs,)
    allowed = {run for k in kinds for run in KINDS[k]}
    valid = [name for name, (_, _, runs) in CONFIGS.items() if allowed & set(runs)]
    names = args.configs or valid
    unknown = [name for name in names if name not in CONFIGS]
    if unknown:
        p.error(f"unknown config{'s' * (len(unknown) > 1)} {' '.join(unknown)}; valid: {' '.join(CONFIGS)}")
    idle = [name for name in names if name not in valid]
    if idle:
        p.error(
            f"{' '.join(idle)} {'have' if len(idle) > 1 else 'has'} no {args.runs} runs; "
            f"valid with {args.runs} runs: {' '.join(valid)}"
        )
    for name in names:
        for run in CONFIGS[name][2]:
            if run in allowed:
                print(run_hash(name, run).line(), flush=True)


if __name__ == "__main__":
    main()
