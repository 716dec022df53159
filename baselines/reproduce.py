"""Reproduce the papers' numerical experiments through the env: ``python -m baselines.reproduce``.

Experiments (SPEC section 6; Volosov & Shevchenko (2017) "Computational experiments"; all with
``J = diag(40, 20, 40)`` kg m^2, RK4 step 0.05 s, no torque bound):

* **E1** law (12) vs law (14), ``alpha = 5``, ``K = 30 I``, ``rho = 1``, ``w0 = 0``,
  ``L0 = (-sqrt(3)/2, 0, 0, 1/2)`` (300 deg about z), target identity: law (12) turns 60 deg to
  ``L = (-1, 0, 0, 0)``, law (14) turns 300 deg to ``(1, 0, 0, 0)`` (paper figs. 1-2);
* **E2** law (12), ``alpha = 3``, ``K = 30 I``, target from Krylov angles (90, 60, 120) deg
  (``L_S = 1/4 (0, -sqrt 2, 2 sqrt 2, sqrt 6)``), ``L0 = (1, 0, 0, 0)``: ``L -> L_S``, ``w -> 0``
  (figs. 3-4);
* **E3** orbital law (22)/(26), ``tau = 40 s``, ``R = 7070 km``, target ``S(L_S) = I``,
  initial Krylov angles (90, -90, 120) deg, ``w0 = 0`` (inertial): ``l0 -> 1``, ``l1..3 -> 0``,
  ``w -> (0, 0, w*3)``, ``w*3 = -sqrt(mu/R^3) ~ -0.061 deg/s`` (figs. 5-6);
* **S** one eigenaxis slew of Petrov, Bodner & Alekseev (1970) (the paper has no numerical example) through
  ``ScAttitude/Reorient-v0`` with its torque bounds: exact minimum time, closed form (29),
  measured arrival, pointing, bounds, and the fixed-time (minimum-fuel) mode.

How the env stands in for the paper's integrator: ``max_torque = 1e6 N m`` (never binds),
``control_dt = 0.05 s``, ``n_substeps = 1`` (one RK4 step per control step, as the paper), the
success hold switched off (``hold_time = 1e9``) so that episodes run the full time. The env holds
the torque over a control step (zero-order hold), whereas the paper evaluates the law inside each
RK4 stage; every experiment E1-E3 is therefore also integrated with the law evaluated in the
stages (:func:`simulate_in_stage`), and the largest difference of the quaternions is reported (it is
of order 1e-3, first order in the step: the hold acts like a delay of half a step).

Output: a table on stdout (paper's value vs measured), ``reproduce.json`` with those numbers and
PNG figures in ``--out`` (default ``results/reproduce``). Runs in well under a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

import sc_attitude_env  # noqa: F401  (registers the env ids)
from baselines.eigenaxis import eigenaxis_closed_form, eigenaxis_from_quaternions, eigenaxis_min_time, fuel
from baselines.lyapunov import LyapunovController, UnwindingController
from baselines.orbital import OrbitalController
from baselines.policy import AttitudePolicy, cross, qmul
from baselines.slew import EigenaxisSlewController
from sc_attitude_env.core import validation as V
from sc_attitude_env.core.quaternion import (
    axis_angle_to_quat,
    dcm,
    error_angle,
    krylov_to_quat,
    quat_canonical,
    quat_conj,
    quat_mul,
    quat_normalize,
)
from sc_attitude_env.envs.attitude import observe
from sc_attitude_env.envs.config import AttitudeConfig, Frame, ObsMode, make_config
from sc_attitude_env.plain import to_plain

__all__ = [
    "PAPER_INERTIA",
    "Trajectory",
    "Experiment",
    "paper_config",
    "run_env",
    "simulate_in_stage",
    "observe",
    "experiment_e1",
    "experiment_e2",
    "experiment_e3",
    "experiment_slew",
    "run_all",
    "format_table",
    "write_outputs",
    "main",
]

PAPER_INERTIA = (40.0, 20.0, 40.0)
"""The inertia ``diag(40, 20, 40)`` [kg m^2] of Volosov & Shevchenko (2017)."""
PAPER_DT = 0.05
"""The RK4 step [s] of Volosov & Shevchenko (2017)."""
_ZOH_KEY = "max_abs_quaternion_diff_zoh_vs_in_stage"
UNBOUNDED = 1.0e6
"""Torque bound [N m] standing in for "no bound" (the laws never come near it)."""


# ------------------------------------------------------------------------------------------------
# Running a policy
# ------------------------------------------------------------------------------------------------


@dataclass
class Trajectory:
    """Sampled run: ``t`` (n,) [s], ``q`` (n, 4) attitude (propagated sign), ``w`` (n, 3) inertial
    rate [rad/s], ``torque`` (n, 3) [N m] applied over ``[t_k, t_k+1)`` (last row zero),
    ``target`` (4,), ``fuel`` [N m s]."""

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    w: NDArray[np.float64]
    torque: NDArray[np.float64]
    target: NDArray[np.float64]
    fuel: float = 0.0


def paper_config(frame: Frame = Frame.INERTIAL, **overrides: Any) -> AttitudeConfig:
    """The env configured as the simulation of Volosov & Shevchenko (2017): ``J = diag(40, 20, 40)``, RK4 0.05 s."""
    base = dict(
        frame=frame,
        inertia=PAPER_INERTIA,
        max_torque=(UNBOUNDED,) * 3,
        control_dt=PAPER_DT,
        n_substeps=1,
        orbit_radius=7_070_000.0,
        max_rate=1.0,
        hold_time=1.0e9,
    )
    base.update(overrides)
    return make_config(None, **base)


def run_env(
    config: AttitudeConfig,
    policy: AttitudePolicy,
    options: dict[str, Any],
    duration: float | None = None,
    *,
    before_step: Callable[[NDArray, Any, NDArray], None] | None = None,
    after_step: Callable[[dict[str, Any]], None] | None = None,
) -> Trajectory:
    """Run one episode of ``config`` with ``policy`` through the env (``gym.make``), reset with ``options``.

    The episode lasts ``duration`` [s] (``max_episode_steps = duration / control_dt``; None: the
    registered limit) unless it terminates first. ``before_step(obs, state, episode_start)`` is
    called before each ``predict``, ``after_step(info)`` after each step.
    """
    env_id = "ScAttitude/Orbital-v0" if config.orbital else "ScAttitude/Reorient-v0"
    limit = {} if duration is None else {"max_episode_steps": int(round(duration / config.control_dt))}
    env = gym.make(env_id, config=config, **limit)
    obs, info = env.reset(seed=0, options=options)
    ts, qs, ws, ms = [info["time"]], [info["attitude"]], [info["rate"]], []
    state, start = None, True
    while True:
        starts = np.array([start])
        if before_step is not None:
            before_step(obs, state, starts)
        action, state = policy.predict(obs, state, starts)
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        ts.append(info["time"])
        qs.append(info["attitude"])
        ws.append(info["rate"])
        ms.append(info["torque"])
        if after_step is not None:
            after_step(info)
        if terminated or truncated:
            break
    env.close()
    ms.append(np.zeros(3))
    return Trajectory(np.array(ts), np.array(qs), np.array(ws), np.array(ms), np.array(info["target"]), info["fuel"])


def simulate_in_stage(
    config: AttitudeConfig,
    policy: AttitudePolicy,
    q0: NDArray,
    w0: NDArray,
    target: NDArray,
    duration: float,
) -> Trajectory:
    """Classical RK4 (step ``config.control_dt``) with the law evaluated in each stage, as the paper.

    The policy must be memoryless (its torque depends on the observation only). No torque clipping
    beyond the policy's own saturation.
    """
    J = config.inertia_matrix
    J_inv = np.linalg.inv(J)
    h = config.control_dt
    ws3, ggc = config.wstar3, config.gg_coefficient
    mt = config.max_torque_array

    def f(q: NDArray, w: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        # SPEC section 2, written out independently of the env's numba kernel
        u, _ = policy.predict(observe(config, q, w, target, np.float64))
        m = np.asarray(u, dtype=np.float64) * mt
        S = dcm(q)  # S(L): s2, s3 its second and third columns (SPEC section 1)
        s2, s3 = S[:, 1], S[:, 2]
        w_rel = w - ws3 * s3
        dq = 0.5 * qmul(q[None], np.concatenate([[0.0], w_rel])[None])[0]
        torque = m - cross(w[None], (J @ w)[None])[0] + ggc * cross(s2[None], (J @ s2)[None])[0]
        return dq, J_inv @ torque, m

    n = int(round(duration / h))
    q, w = np.array(q0, dtype=np.float64), np.array(w0, dtype=np.float64)
    ts, qs, ws, ms = [0.0], [q.copy()], [w.copy()], []
    for k in range(n):
        a_q, a_w, m1 = f(q, w)
        b_q, b_w, _ = f(q + 0.5 * h * a_q, w + 0.5 * h * a_w)
        c_q, c_w, _ = f(q + 0.5 * h * b_q, w + 0.5 * h * b_w)
        d_q, d_w, _ = f(q + h * c_q, w + h * c_w)
        q = quat_normalize(q + h / 6.0 * (a_q + 2.0 * (b_q + c_q) + d_q))
        w = w + h / 6.0 * (a_w + 2.0 * (b_w + c_w) + d_w)
        ts.append((k + 1) * h)
        qs.append(q.copy())
        ws.append(w.copy())
        ms.append(m1)
    ms.append(np.zeros(3))
    return Trajectory(np.array(ts), np.array(qs), np.array(ws), np.array(ms), np.asarray(target, dtype=np.float64))


# ------------------------------------------------------------------------------------------------
# Experiments
# ------------------------------------------------------------------------------------------------


@dataclass
class Experiment:
    """One experiment: table rows ``(quantity, paper, measured, unit)``, JSON numbers, trajectories."""

    name: str
    title: str
    rows: list[tuple[str, str, str, str]] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)
    traj: dict[str, Trajectory] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)


def _fmt_q(q: NDArray) -> str:
    return "(" + ", ".join(f"{x:+.4f}" for x in q) + ")"


def _fmt_v(v: NDArray, digits: int = 4) -> str:
    return "(" + ", ".join(f"{x:+.{digits}f}" for x in v) + ")"


def _z_angle_deg(q: NDArray) -> NDArray:
    """Volosov & Shevchenko (2017) fig. 1: theta from l0 = cos(theta/2), l3 = sin(theta/2), continuous in time [deg]."""
    return np.degrees(2.0 * np.unwrap(np.arctan2(q[:, 3], q[:, 0])))


def _path_angle_deg(tr: Trajectory) -> float:
    """Angle turned, integral of |w_rel| dt [deg] (trapezoid; w_rel = w in the inertial frame)."""
    rate = np.linalg.norm(tr.w, axis=1)
    return float(np.degrees(np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(tr.t))))


def _zoh_vs_stage(env_tr: Trajectory, stage_tr: Trajectory) -> float:
    n = min(len(env_tr.t), len(stage_tr.t))
    return float(np.max(np.abs(env_tr.q[:n] - stage_tr.q[:n])))


def experiment_e1(duration: float = 120.0) -> Experiment:
    """Volosov & Shevchenko 2017, E1: law (12) turns 60 deg to (-1,0,0,0); law (14) turns 300 deg to (1,0,0,0)."""
    cfg = paper_config(Frame.INERTIAL, obs_mode=ObsMode.SIGNED)
    q0 = np.array([-math.sqrt(3.0) / 2.0, 0.0, 0.0, 0.5])
    target = np.array([1.0, 0.0, 0.0, 0.0])
    options = {"attitude": q0, "target": target, "rate": np.zeros(3)}
    gains = dict(alpha=5.0, K=30.0, rho=1.0)
    exp = Experiment("E1", "Volosov & Shevchenko 2017, E1: law (12) vs law (14), 300 deg about z")
    for key, cls, paper_turn, paper_q in (
        ("law12", LyapunovController, 60.0, (-1.0, 0.0, 0.0, 0.0)),
        ("law14", UnwindingController, 300.0, (1.0, 0.0, 0.0, 0.0)),
    ):
        pol = cls.from_env(cfg, **gains)
        tr = run_env(cfg, pol, options, duration)
        st = simulate_in_stage(cfg, pol, q0, np.zeros(3), target, duration)
        theta = _z_angle_deg(tr.q)
        turned = float(abs(theta[-1] - theta[0]))
        law = "(12)" if key == "law12" else "(14)"
        exp.traj[key] = tr
        exp.traj[key + "_stage"] = st
        exp.rows += [
            (
                f"law {law} angle travelled",
                f"{paper_turn:.0f}",
                f"{turned:.3f} (path {_path_angle_deg(tr):.3f})",
                "deg",
            ),
            (f"law {law} final attitude", _fmt_q(np.array(paper_q)), _fmt_q(tr.q[-1]), ""),
            (f"law {law} final rate", "0", f"{np.degrees(np.linalg.norm(tr.w[-1])):.2e}", "deg/s"),
        ]
        exp.numbers[key] = {
            "paper": {"angle_travelled_deg": paper_turn, "final_attitude": list(paper_q), "final_rate_deg_s": 0.0},
            "measured": {
                "angle_travelled_deg": turned,
                "path_angle_deg": _path_angle_deg(tr),
                "initial_theta_deg": float(theta[0]),
                "final_theta_deg": float(theta[-1]),
                "final_attitude": tr.q[-1].tolist(),
                "final_rate_deg_s": float(np.degrees(np.linalg.norm(tr.w[-1]))),
                "final_error_angle_deg": float(np.degrees(error_angle(tr.q[-1], target))),
                _ZOH_KEY: _zoh_vs_stage(tr, st),
            },
        }
    exp.rows.append(
        (
            "ZOH vs in-stage law, max |dq|",
            "-",
            f"{max(exp.numbers[k]['measured'][_ZOH_KEY] for k in ('law12', 'law14')):.1e}",
            "",
        )
    )
    exp.extra["duration"] = duration
    return exp


def experiment_e2(duration: float = 200.0) -> Experiment:
    """Volosov & Shevchenko 2017, E2: law (12), alpha = 3, target Krylov (90, 60, 120) deg, from identity."""
    cfg = paper_config(Frame.INERTIAL, obs_mode=ObsMode.SIGNED)
    target = krylov_to_quat(np.radians([90.0, 60.0, 120.0]))
    paper_target = np.array([0.0, -math.sqrt(2.0), 2.0 * math.sqrt(2.0), math.sqrt(6.0)]) / 4.0
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    options = {"attitude": q0, "target": target, "rate": np.zeros(3)}
    pol = LyapunovController.from_env(cfg, alpha=3.0, K=30.0, rho=1.0)
    tr = run_env(cfg, pol, options, duration)
    st = simulate_in_stage(cfg, pol, q0, np.zeros(3), target, duration)
    err = np.degrees(error_angle(tr.q, target))
    t_1deg = float(tr.t[np.flatnonzero(err > 1.0)[-1] + 1]) if np.any(err > 1.0) else 0.0
    exp = Experiment("E2", "Volosov & Shevchenko 2017, E2: law (12), target Krylov (90, 60, 120) deg")
    exp.traj["law12"] = tr
    exp.traj["law12_stage"] = st
    exp.rows += [
        ("target L_S from Krylov (27)", _fmt_q(paper_target), _fmt_q(target), ""),
        ("final attitude", _fmt_q(paper_target) + " (L_S)", _fmt_q(tr.q[-1]), ""),
        ("final error angle", "0", f"{err[-1]:.2e}", "deg"),
        ("final rate", "0", f"{np.degrees(np.linalg.norm(tr.w[-1])):.2e}", "deg/s"),
        ("time to stay within 1 deg", "-", f"{t_1deg:.2f}", "s"),
        ("ZOH vs in-stage law, max |dq|", "-", f"{_zoh_vs_stage(tr, st):.1e}", ""),
    ]
    exp.numbers = {
        "paper": {"target": paper_target.tolist(), "final_attitude": paper_target.tolist(), "final_rate_deg_s": 0.0},
        "measured": {
            "target": target.tolist(),
            "final_attitude": tr.q[-1].tolist(),
            "final_error_angle_deg": float(err[-1]),
            "final_rate_deg_s": float(np.degrees(np.linalg.norm(tr.w[-1]))),
            "time_within_1deg_s": t_1deg,
            "angle_travelled_deg": _path_angle_deg(tr),
            "initial_error_angle_deg": float(err[0]),
            _ZOH_KEY: _zoh_vs_stage(tr, st),
        },
    }
    exp.extra["duration"] = duration
    return exp


def experiment_e3(duration: float = 400.0) -> Experiment:
    """Volosov & Shevchenko 2017, E3: orbital law (22)/(26), tau = 40 s, R = 7070 km, Krylov (90, -90, 120) deg."""
    cfg = paper_config(Frame.ORBITAL, gravity_gradient=True)
    target = np.array([1.0, 0.0, 0.0, 0.0])
    q0 = krylov_to_quat(np.radians([90.0, -90.0, 120.0]))
    options = {"attitude": q0, "target": target, "rate": np.zeros(3)}
    pol = OrbitalController.from_env(cfg, tau=40.0, gain=1.0)
    tr = run_env(cfg, pol, options, duration)
    st = simulate_in_stage(cfg, pol, q0, np.zeros(3), target, duration)
    ws3 = cfg.wstar3
    err = np.degrees(error_angle(tr.q, target))
    t_1deg = float(tr.t[np.flatnonzero(err > 1.0)[-1] + 1]) if np.any(err > 1.0) else 0.0
    w_final = np.degrees(tr.w[-1])
    exp = Experiment("E3", "Volosov & Shevchenko 2017, E3: orbital law (22)/(26), tau = 40 s, R = 7070 km")
    exp.traj["orbital"] = tr
    exp.traj["orbital_stage"] = st
    exp.rows += [
        ("orbital rate w*3", "-0.061", f"{math.degrees(ws3):+.5f}", "deg/s"),
        ("final attitude", _fmt_q(target), _fmt_q(tr.q[-1]), ""),
        ("final error angle", "0", f"{err[-1]:.2e}", "deg"),
        ("final rate w (inertial)", f"(0, 0, {math.degrees(ws3):+.5f})", _fmt_v(w_final, 5), "deg/s"),
        ("time to stay within 1 deg", "-", f"{t_1deg:.1f}", "s"),
        ("ZOH vs in-stage law, max |dq|", "-", f"{_zoh_vs_stage(tr, st):.1e}", ""),
    ]
    exp.numbers = {
        "paper": {"final_attitude": target.tolist(), "final_rate_deg_s": [0.0, 0.0, -0.061], "wstar3_deg_s": -0.061},
        "measured": {
            "wstar3_deg_s": math.degrees(ws3),
            "initial_attitude": q0.tolist(),
            "final_attitude": tr.q[-1].tolist(),
            "final_error_angle_deg": float(err[-1]),
            "final_rate_deg_s": w_final.tolist(),
            "time_within_1deg_s": t_1deg,
            _ZOH_KEY: _zoh_vs_stage(tr, st),
        },
    }
    exp.extra["duration"] = duration
    return exp


SLEW_INERTIA = (40.0, 20.0, 30.0)
"""Inertia of the slew case [kg m^2] (``ScAttitude/Reorient-v0``'s default)."""
SLEW_AXIS = np.array([1.0, 0.4, 0.6])
"""Body axis of the slew case: not principal (the gyroscopic torque must be compensated), and one
axis (x) binds throughout, so that the closed form (29) applies and can be checked."""
SLEW_ANGLE = math.radians(150.0)
"""Angle of the slew case [rad]."""


def experiment_slew(fixed_time_factor: float = 1.5) -> Experiment:
    """Petrov, Bodner & Alekseev (1970) eigenaxis slew through ``ScAttitude/Reorient-v0`` (1 N m per axis, 0.2 s steps).

    Minimum-time mode, then the fixed-time mode with ``duration = fixed_time_factor * T_min``.
    """
    cfg = make_config(None, inertia=SLEW_INERTIA, max_torque=(1.0, 1.0, 1.0), hold_time=2.0)
    axis = SLEW_AXIS / np.linalg.norm(SLEW_AXIS)
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    target = quat_mul(q0, axis_angle_to_quat(axis, SLEW_ANGLE))  # L_S = L0 (x) r, r about the body axis
    ax, ang = eigenaxis_from_quaternions(q0, target)
    J, mt = cfg.inertia_matrix, cfg.max_torque_array
    exact = eigenaxis_min_time(J, ax, ang, mt, max_rate=cfg.max_rate)
    closed = eigenaxis_closed_form(J, ax, ang, mt)
    options = {"attitude": q0, "target": target, "rate": np.zeros(3)}
    exp = Experiment(
        "S", "Petrov, Bodner & Alekseev 1970: eigenaxis slew, Reorient-v0 (J = diag(40, 20, 30), 1 N m, 0.2 s)"
    )
    results = {}
    for key, kw in (("min_time", {}), ("fixed_time", {"duration": fixed_time_factor * exact.time})):
        pol = EigenaxisSlewController.from_env(cfg, **kw)
        plan = pol.plan(np.concatenate([quat_canonical(quat_mul(quat_conj(target), q0)), np.zeros(3)]))
        raw, arrivals, infos = [], [], []

        def demand(obs, state, starts, pol=pol, raw=raw):  # the law's torque before saturation
            raw.append(pol.torque(np.asarray(obs, dtype=np.float64)[None], state, starts)[0][0])

        def arrival(info, arrivals=arrivals, infos=infos):
            infos[:] = [info]
            if info["error_angle"] <= cfg.success_angle and info["relative_rate_norm"] <= cfg.success_rate:
                arrivals.append(info["time"])

        tr = run_env(cfg, pol, options, before_step=demand, after_step=arrival)
        info, t_arrive = infos[0], (arrivals[0] if arrivals else None)
        exp.traj[key] = tr
        k_end = int(np.argmin(np.abs(tr.t - plan.duration)))
        results[key] = {
            "planned_time_s": plan.duration,
            "arrival_time_s": t_arrive,
            "success": bool(info["is_success"]),
            "success_time_s": info["time"],
            "error_at_planned_end_deg": float(np.degrees(error_angle(tr.q[k_end], target))),
            "max_torque_fraction": float(np.max(np.abs(tr.torque) / mt)),
            "max_demand_fraction": float(np.max(np.abs(np.array(raw)) / mt)),
            "fuel_env_Nms": float(info["fuel"]),
            "fuel_until_planned_end_Nms": float(np.sum(np.abs(tr.torque[:k_end]) * cfg.control_dt)),
            "fuel_schedule_Nms": float(fuel(plan.schedule)),
            "switch_times_s": list(plan.schedule.switch_times),
        }
        exp.extra[key + "_plan"] = plan
    exp.numbers = {
        "case": {
            "inertia": list(SLEW_INERTIA),
            "axis": ax.tolist(),
            "angle_deg": math.degrees(ang),
            "max_torque": mt.tolist(),
            "control_dt": cfg.control_dt,
            "torque_margin": 0.95,
        },
        "min_time_exact_s": exact.time,
        "switch_times_exact_s": list(exact.switch_times),
        "min_time_closed_form_s": None if closed is None else closed.time,
        **results,
    }
    mn, fx = results["min_time"], results["fixed_time"]
    exp.rows += [
        (
            "min time, exact phase plane",
            "-",
            f"{exact.time:.4f} (switch {', '.join(f'{s:.3f}' for s in exact.switch_times)})",
            "s",
        ),
        (
            "min time, closed form (29)",
            "eq. (29)",
            "n/a (several axes bind)" if closed is None else f"{closed.time:.4f}",
            "s",
        ),
        ("planned (95 % torque)", "-", f"{mn['planned_time_s']:.4f}", "s"),
        ("arrival within 1 deg, 0.5 deg/s", f"T_m = {exact.time:.2f}", f"{mn['arrival_time_s']:.2f}", "s"),
        ("pointing error at planned end", "0", f"{mn['error_at_planned_end_deg']:.3f}", "deg"),
        (
            "max |M_i| / M_max,i",
            "<= 1",
            f"{mn['max_torque_fraction']:.4f} (demand {mn['max_demand_fraction']:.4f})",
            "",
        ),
        (
            f"fixed time {fixed_time_factor:g} T_m: arrival",
            f"T3 = {fx['planned_time_s']:.2f}",
            f"{fx['arrival_time_s']:.2f}",
            "s",
        ),
        (
            "fuel min-time vs fixed-time (to planned end)",
            "Q_fixed < Q_min",
            f"{mn['fuel_until_planned_end_Nms']:.3f} vs {fx['fuel_until_planned_end_Nms']:.3f}",
            "N m s",
        ),
    ]
    return exp


# ------------------------------------------------------------------------------------------------
# Figures
# ------------------------------------------------------------------------------------------------


def _figures(exps: dict[str, Experiment], out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []

    def save(fig, name):
        path = out / name
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(str(path))

    e1 = exps["E1"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for key, style, label in (("law12", "-", "law (12)"), ("law14", "--", "law (14)")):
        tr = e1.traj[key]
        ax[0].plot(tr.t, _z_angle_deg(tr.q), "k" + style, label=label)
        for i, c in enumerate("rgb"):
            ax[1].plot(tr.t, np.degrees(tr.w[:, i]), c + style, label=f"w{i + 1} {label}")
    ax[0].set(xlabel="t [s]", ylabel="theta [deg]", title="E1 (fig. 1): angle about z")
    ax[1].set(xlabel="t [s]", ylabel="w [deg/s]", title="E1 (fig. 2): body rates")
    ax[0].legend()
    ax[1].legend(fontsize=7, ncol=2)
    for a in ax:
        a.grid(alpha=0.3)
    save(fig, "e1_law12_vs_law14.png")

    for name, key, title in (
        ("E2", "law12", "E2 (figs. 3-4): law (12)"),
        ("E3", "orbital", "E3 (figs. 5-6): law (22)/(26)"),
    ):
        tr = exps[name].traj[key]
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for j in range(4):
            ax[0].plot(tr.t, tr.q[:, j], label=f"l{j}")
        for i in range(3):
            ax[1].plot(tr.t, np.degrees(tr.w[:, i]), label=f"w{i + 1}")
        ax[0].set(xlabel="t [s]", ylabel="quaternion", title=f"{title}: attitude")
        ax[1].set(xlabel="t [s]", ylabel="w [deg/s]", title=f"{title}: inertial body rates")
        for a in ax:
            a.grid(alpha=0.3)
            a.legend()
        save(fig, f"{name.lower()}_quaternion_rates.png")

    sl = exps["S"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for key, color in (("min_time", "C0"), ("fixed_time", "C1")):
        plan = sl.extra[key + "_plan"]
        tr = sl.traj[key]
        tt = np.linspace(0.0, plan.duration, 400)
        ax[0].plot(
            np.degrees(plan.schedule.phi(tt)), np.degrees(plan.schedule.rate(tt)), color, label=f"{key} schedule"
        )
        # measured: rotation from the start about the axis, and the rate along it
        r = quat_mul(quat_conj(tr.q[0]), tr.q)
        phi = 2.0 * np.arctan2(r[:, 1:] @ plan.axis, r[:, 0])
        ax[0].plot(np.degrees(phi), np.degrees(tr.w @ plan.axis), color + ".", ms=3, label=f"{key} env")
        ax[1].step(tr.t, np.linalg.norm(tr.torque, axis=1), color, where="post", label=f"|M| {key}")
        ax[1].plot(tt, np.linalg.norm(plan.schedule.torque(tt), axis=1), color + ":", lw=1)
    ax[0].set(xlabel="phi [deg]", ylabel="phidot [deg/s]", title="Eigenaxis slew: phase plane")
    ax[1].set(xlabel="t [s]", ylabel="|M| [N m]", title="torque magnitude (steps: applied, dotted: schedule)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    save(fig, "slew_phase_plane_torque.png")
    return files


# ------------------------------------------------------------------------------------------------
# Entry point
# ------------------------------------------------------------------------------------------------


def run_all() -> dict[str, Experiment]:
    """Run E1, E2, E3 and the slew case."""
    return {"E1": experiment_e1(), "E2": experiment_e2(), "E3": experiment_e3(), "S": experiment_slew()}


def format_table(exps: dict[str, Experiment]) -> str:
    lines = []
    w0 = max(len(r[0]) for e in exps.values() for r in e.rows)
    w1 = max(len(r[1]) for e in exps.values() for r in e.rows)
    for e in exps.values():
        lines.append(f"\n{e.name}: {e.title}")
        lines.append(f"  {'quantity':<{w0}}  {'paper':<{w1}}  measured")
        for q, p, m, u in e.rows:
            lines.append(f"  {q:<{w0}}  {p:<{w1}}  {m} {u}".rstrip())
    return "\n".join(lines)


def write_outputs(
    exps: dict[str, Experiment], out: Path, plots: bool = True, wall_time: float | None = None
) -> list[Path]:
    """Write ``reproduce.json`` (and the PNG figures) into ``out``; return the files written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [Path(f) for f in _figures(exps, out)] if plots else []
    payload = {e.name: to_plain(e.numbers) for e in exps.values()}
    payload["notes"] = {
        "env": "paper runs: max_torque 1e6 N m, control_dt 0.05 s, n_substeps 1 (RK4 0.05 s), zero-order hold; "
        "'max_abs_quaternion_diff_zoh_vs_in_stage' compares with the law evaluated in every RK4 stage",
        "durations_s": {k: e.extra.get("duration") for k, e in exps.items() if "duration" in e.extra},
        "wall_time_s": wall_time,
    }
    path = out / "reproduce.json"
    path.write_text(json.dumps(payload, indent=2))
    return [path, *files]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m baselines.reproduce",
        description=(
            "Reproduce the experiments E1-E3 of Volosov & Shevchenko (2017) and one eigenaxis slew of "
            "Petrov, Bodner & Alekseev (1970) through the env."
        ),
    )
    parser.add_argument("--out", type=Path, default=Path("results/reproduce"), help="output directory (JSON, PNG)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    args = parser.parse_args(argv)
    try:  # every flag before the run (which takes a while): exit 2 naming it
        V.writable_dir(args.out, "--out")
    except ValueError as exc:
        parser.error(str(exc))
    if not args.no_plots:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            parser.error("the figures need matplotlib (pip install matplotlib), or pass --no-plots")
    t0 = time.perf_counter()
    exps = run_all()
    print(format_table(exps))
    new_dir = not Path(args.out).exists()
    try:
        files = write_outputs(exps, args.out, plots=not args.no_plots, wall_time=time.perf_counter() - t0)
    except BaseException:
        if new_dir:  # no partial output folder left behind
            shutil.rmtree(args.out, ignore_errors=True)
        raise
    print(f"\nwrote {', '.join(str(f) for f in files)}")
    print(f"wall time {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
