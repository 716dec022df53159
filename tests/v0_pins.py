"""Bit-for-bit pins of the v0 envs' trajectories (single env and native vector env).

Each case drives an env for a few thousand control steps with actions from a fixed generator
(a noisy PD law on the observation, so that episodes succeed, fail and truncate), resetting on
every episode end, and hashes every number the env returns: observations, rewards, flags and all
``info`` values. ``tests/test_v0_pins.py`` compares the hashes with ``tests/v0_pins.json``.

The pins are a regression contract: the v0 ids' numbers never change. Regenerate the file only
for a deliberate, versioned change (and bump the ids): ``python tests/v0_pins.py --write``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import sc_attitude_env  # noqa: F401  (registers the ids)

PIN_FILE = Path(__file__).with_name("v0_pins.json")

FULL_INERTIA = ((40.0, 1.5, -2.0), (1.5, 20.0, 0.8), (-2.0, 0.8, 30.0))

# name -> (env id, gym.make keywords)
CASES: dict[str, tuple[str, dict[str, Any]]] = {
    "reorient-diag": ("ScAttitude/Reorient-v0", {}),
    "reorient-full": ("ScAttitude/Reorient-v0", {"inertia": FULL_INERTIA}),
    "reorient-tumble-signed": (
        "ScAttitude/Reorient-v0",
        {"initial_rate": 0.1, "obs_mode": "signed", "initial_angle": (0.2, 2.5)},
    ),
    "orbital-diag": ("ScAttitude/Orbital-v0", {}),
    "orbital-full": ("ScAttitude/Orbital-v0", {"inertia": FULL_INERTIA, "initial_rate": 0.05}),
}

SINGLE_STEPS = 2500
VECTOR_ENVS = 6
VECTOR_STEPS = 600
LARGE_ENVS = 2048
LARGE_STEPS = 320
EPISODE_STEPS = 300  # shorter than the default 500 so that truncations occur too


class _Driver:
    """Actions from a fixed generator: a PD law on the observation with a little noise, clipped
    at 1.2 (outside the action box, to exercise the env's clipping); from a random step of one
    episode in four, full torque about all axes until the rate bound fails the episode; one
    episode in five with no torque at all (so it truncates)."""

    def __init__(self, n: int, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.spin_at = np.zeros(n)
        self.idle = np.zeros(n, dtype=bool)
        self.steps = np.zeros(n)
        self.new_episodes(np.ones(n, dtype=bool))

    def new_episodes(self, mask: np.ndarray) -> None:
        k = int(np.sum(mask))
        spin = self.rng.random(k) < 0.25
        self.spin_at[mask] = np.where(spin, self.rng.integers(0, 150, k), np.inf)
        self.idle[mask] = ~spin & (self.rng.random(k) < 0.25)
        self.steps[mask] = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.atleast_2d(np.asarray(obs, dtype=np.float64))
        u = -4.0 * obs[:, 1:4] - 15.0 * obs[:, 4:7] + self.rng.normal(0.0, 0.02, (obs.shape[0], 3))
        u = np.clip(u, -1.2, 1.2)
        u[self.steps >= self.spin_at] = 1.0
        u[self.idle] = 0.0
        self.steps += 1
        return u.astype(np.float32)


class _Hasher:
    def __init__(self) -> None:
        self.h = hashlib.sha256()
        self.counts = {"steps": 0, "success": 0, "failure": 0, "truncated": 0}

    def add(self, *values: Any) -> None:
        for v in values:
            a = np.asarray(v)
            if a.dtype == object:
                raise TypeError(f"unhashable info value {v!r}")
            self.h.update(str(a.dtype).encode() + str(a.shape).encode())
            self.h.update(np.ascontiguousarray(a).tobytes())

    def add_info(self, info: dict[str, Any]) -> None:
        for key in sorted(info):
            value = info[key]
            self.h.update(key.encode())
            if isinstance(value, dict):
                self.add_info(value)
            else:
                self.add(value)


def single_digest(env_id: str, kwargs: dict[str, Any], seed: int = 7) -> dict[str, Any]:
    env = gym.make(env_id, max_episode_steps=EPISODE_STEPS, **kwargs)
    drive = _Driver(1, 1234)
    out = _Hasher()
    obs, info = env.reset(seed=seed)
    out.add(obs)
    out.add_info(info)
    for _ in range(SINGLE_STEPS):
        obs, reward, term, trunc, info = env.step(drive(obs)[0])
        out.add(obs, reward, term, trunc)
        out.add_info(info)
        out.counts["steps"] += 1
        out.counts["success"] += bool(info["is_success"])
        out.counts["failure"] += bool(info["is_failure"])
        out.counts["truncated"] += bool(trunc)
        if term or trunc:
            drive.new_episodes(np.ones(1, dtype=bool))
            obs, info = env.reset()
            out.add(obs)
            out.add_info(info)
    env.close()
    return {"sha256": out.h.hexdigest(), **out.counts}


def vector_digest(
    env_id: str,
    kwargs: dict[str, Any],
    autoreset_mode: str,
    seed: int = 7,
    n: int = VECTOR_ENVS,
    steps: int = VECTOR_STEPS,
) -> dict[str, Any]:
    env = gym.make_vec(
        env_id,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        max_episode_steps=EPISODE_STEPS,
        autoreset_mode=autoreset_mode,
        info_mode="full",
        **kwargs,
    )
    drive = _Driver(n, 4321)
    out = _Hasher()
    out.counts = {"steps": 0, "terminated": 0, "truncated": 0}
    obs, info = env.reset(seed=seed)
    out.add(obs)
    out.add_info(info)
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(drive(obs))
        drive.new_episodes(term | trunc)
        out.add(obs, reward, term, trunc)
        out.add_info(info)
        out.counts["steps"] += n
        out.counts["terminated"] += int(np.sum(term))
        out.counts["truncated"] += int(np.sum(trunc))
    env.close()
    return {"sha256": out.h.hexdigest(), **out.counts}


def all_digests() -> dict[str, dict[str, Any]]:
    pins: dict[str, dict[str, Any]] = {}
    for name, (env_id, kwargs) in CASES.items():
        pins[f"single/{name}"] = single_digest(env_id, kwargs)
        for mode in ("SameStep", "NextStep"):
            pins[f"vector-{mode}/{name}"] = vector_digest(env_id, kwargs, mode)
    # a batch large enough for the parallel kernel path
    pins["vector-large/orbital-full"] = vector_digest(
        *CASES["orbital-full"], "SameStep", n=LARGE_ENVS, steps=LARGE_STEPS
    )
    return pins


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        print(json.dumps(all_digests(), indent=1))
        print("(pass --write to overwrite", PIN_FILE, ")", file=sys.stderr)
        sys.exit(0)
    PIN_FILE.write_text(json.dumps(all_digests(), indent=1, sort_keys=True) + "\n")
    print("wrote", PIN_FILE)
