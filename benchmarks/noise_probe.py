"""Diagnostic (not a throughput benchmark): a policy's `slew` scores with Gaussian noise on its actions.

Usage::

    python benchmarks/noise_probe.py [--policy eigenaxis] [--sigma 0 0.05 0.1 0.25] [--episodes 20]

Each action of the policy (a baseline name, a shipped agent or a model zip, as for
``python -m agents.evaluate --policy``) gets ``N(0, sigma^2)`` noise per axis (generator seeded 0),
then the clip to the env's torque box, which is what a PPO policy with ``exp(log_std) = sigma``
does while it trains. Prints success, ``Settle/eig``, ``Settle/opt`` and fuel per ``sigma`` on the
first ``--episodes`` scenarios of the canonical ``slew`` suite. Why: a bang-bang slew is slowed
down by noise that a PPO policy meets in training (``agents/hyperparams/ppo_gain_v2.yml``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np


class NoisyPolicy:
    """``policy``'s action plus ``N(0, sigma^2)`` per entry, clipped to [-1, 1]."""

    def __init__(self, policy, sigma: float, seed: int = 0):
        self.policy, self.sigma = policy, float(sigma)
        self.rng = np.random.default_rng(seed)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        action, state = self.policy.predict(obs, state, episode_start, deterministic)
        action = np.asarray(action, dtype=np.float64)
        return np.clip(action + self.sigma * self.rng.standard_normal(action.shape), -1.0, 1.0), state

    def __getattr__(self, name):
        return getattr(self.policy, name)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python benchmarks/noise_probe.py", description=__doc__.splitlines()[0])
    p.add_argument("--policy", default="eigenaxis", help="policy name or model zip (default eigenaxis)")
    p.add_argument(
        "--sigma",
        type=float,
        nargs="+",
        default=[0.0, 0.05, 0.1, 0.25],
        help="standard deviations of the action noise (default 0 0.05 0.1 0.25)",
    )
    p.add_argument("--episodes", type=int, default=20, help="first N slews of the suite (default 20)")
    a = p.parse_args(argv)
    if any(not math.isfinite(s) or s < 0.0 for s in a.sigma):
        p.error(f"--sigma: finite values >= 0, got {a.sigma}")
    if a.episodes < 1:
        p.error(f"--episodes must be >= 1, got {a.episodes}")
    from agents.evaluate import evaluate
    from agents.evaluate.results import summarize
    from agents.policies import resolve_policy

    spec = resolve_policy(a.policy)
    print("| policy | sigma | success | Settle/eig | Settle/opt | fuel [N m s] |\n|---|---|---|---|---|---|")
    for sigma in a.sigma:
        noisy = dataclasses.replace(
            spec, name=f"{spec.name}+noise", build=lambda env, sc, s=sigma: NoisyPolicy(spec.build(env, sc), s)
        )
        m = summarize(evaluate(noisy, "slew", episodes=a.episodes, optimal=True, keep_history=False).episodes)
        print(
            f"| {spec.name} | {sigma:g} | {m['success_rate']:.0%} | {m['mean_settle_ratio']:.3f} "
            f"| {m['mean_settle_ratio_opt']:.3f} | {m['mean_fuel']:.2f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
