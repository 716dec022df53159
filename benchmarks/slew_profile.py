"""Diagnostic (not a throughput benchmark): where a policy loses time on the canonical `slew` suite.

Usage::

    python benchmarks/slew_profile.py [--policy ppo-reorient-fast] [--episodes 50] [--trajectory slew-000]

Per episode (harness histories, the optimal reference of each scenario): initial angle, settle
time, the eigenaxis and optimal minimum times, ``Settle/opt``, the first times the error falls to
10, 3 and 1 deg, the rate when it first reaches 1 deg and the largest error after that, the
fraction of steps with some axis / all three axes saturated, fuel; then the means, and the mean
``t_10 / T_opt``, ``t_1 / T_opt`` and ``settle - t_1``. ``--trajectory NAME`` also prints that
episode's error angle, rate and torque every 4 steps.
"""

from __future__ import annotations

import argparse

import numpy as np


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python benchmarks/slew_profile.py", description=__doc__.splitlines()[0])
    p.add_argument("--policy", default="ppo-reorient-fast", help="policy name or model zip (default ppo-reorient-fast)")
    p.add_argument("--episodes", type=int, default=None, help="first N slews of the suite (default: all 50)")
    p.add_argument("--trajectory", default=None, help="scenario name, e.g. slew-000")
    a = p.parse_args(argv)
    if a.episodes is not None and a.episodes < 1:
        p.error(f"--episodes must be >= 1, got {a.episodes}")
    from agents.evaluate import evaluate

    res = evaluate(a.policy, "slew", episodes=a.episodes, optimal=True, keep_history=True)
    cols = "ang0 settle T_eig T_opt S/opt t10 t3 t1 rate@1 over satAny satAll fuel".split()
    print("| scenario | " + " | ".join(cols) + " |\n|---" * (len(cols) + 1) + "|")
    rows = []
    for ep in res.episodes:
        m, h = ep.metrics, ep.history
        ang, t = np.degrees(h.error_angle), h.time
        rate = np.degrees(np.linalg.norm(h.rate_rel, axis=1))
        st = m["settle_time"] or np.nan
        t_eig = st / m["settle_ratio"] if m.get("settle_ratio") else np.nan
        t_opt = st / m["settle_ratio_opt"] if m.get("settle_ratio_opt") else np.nan

        def first(th, ang=ang, t=t):
            i = np.flatnonzero(ang <= th)
            return t[i[0]] if i.size else np.nan

        i1 = np.flatnonzero(ang <= 1.0)
        u = np.abs(h.torque)
        row = [
            ang[0],
            st,
            t_eig,
            t_opt,
            st / t_opt,
            first(10.0),
            first(3.0),
            first(1.0),
            rate[i1[0]] if i1.size else np.nan,
            ang[i1[0] :].max() if i1.size else np.nan,
            np.mean(np.any(u >= 0.999, axis=1)),
            np.mean(np.all(u >= 0.999, axis=1)),
            m["fuel"],
        ]
        rows.append(row)
        print(f"| {ep.scenario} | " + " | ".join(f"{x:.2f}" for x in row) + " |")
    r = np.array(rows, dtype=float)
    print("| mean | " + " | ".join(f"{x:.2f}" for x in np.nanmean(r, axis=0)) + " |")
    print(
        f"\nmean t10/T_opt {np.nanmean(r[:, 5] / r[:, 3]):.3f}, t1/T_opt {np.nanmean(r[:, 7] / r[:, 3]):.3f}, "
        f"settle - t1 {np.nanmean(r[:, 1] - r[:, 7]):.2f} s"
    )
    if a.trajectory:
        ep = next((e for e in res.episodes if e.scenario == a.trajectory), None)
        if ep is None:
            p.error(f"--trajectory {a.trajectory!r}: not among the scored scenarios")
        h = ep.history
        ang, w = np.degrees(h.error_angle), np.degrees(h.rate_rel)
        print(f"\n{a.trajectory}: t [s], error [deg], w_rel [deg/s], torque [N m]")
        for k in range(0, len(h.torque), 4):
            rates = " ".join(f"{x:6.2f}" for x in w[k])
            torques = " ".join(f"{x:5.2f}" for x in h.torque[k])
            print(f"{h.time[k]:5.1f} {ang[k]:7.2f}  {rates}  {torques}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
