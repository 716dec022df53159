"""The one episode runner: deterministic episodes of a policy in a batch of envs, in lockstep.

:func:`run_batch` resets every env with its own ``reset`` kwargs, then calls the policy's
``predict`` once per control step for the whole batch (``(n, obs_dim)`` observations, the
policy's ``state`` and per-env ``episode_start``), steps each env that is still running with its
row of the action, and records each episode's time history from ``info``. An episode that has
ended keeps its last observation in the batch (its rows of the action are ignored), so that the
policy's ``state`` always has one row per env. With ``single=True`` (one env) the observation is
passed as ``(obs_dim,)``, for policies that only speak the one-env protocol.

A policy that raises ends every running episode of the batch as ``error`` (with the reason and
step); a non-finite or wrongly shaped row ends its own episode only.

The scoring harness (:func:`agents.evaluate.evaluate`) and the training callbacks
(:mod:`agents.callbacks`) both run their episodes here, and score them with the same metric
definitions (:func:`agents.metrics.episode_metrics`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.evaluate.results import EpisodeResult, EpisodeStatus
from agents.metrics import History, episode_metrics

__all__ = ["PolicyError", "fault_time", "history_from_infos", "run_batch", "wheel_capacity"]


class PolicyError(Exception):
    """The policy raised, or returned an action that cannot be applied."""


def history_from_infos(infos: Sequence[Mapping[str, Any]], rewards: Sequence[float], cfg: Any) -> History:
    """The :class:`~agents.metrics.History` of one episode from its ``info`` dicts (reset and
    every step) and rewards, with ``cfg`` the env's config (true plant)."""
    from sc_attitude_env.core.quaternion import dcm

    att = np.array([i["attitude"] for i in infos])
    w = np.array([i["rate"] for i in infos])
    w_rel = w - cfg.wstar3 * dcm(att)[..., :, 2]  # w_rel = w - S(L) w*  (SPEC section 2)
    torque = np.array([i["torque"] for i in infos[1:]]).reshape(-1, 3)
    wheels = None
    if "wheel_momentum" in infos[0] and getattr(cfg, "n_wheels", 0):
        wheels = np.array([np.atleast_1d(i["wheel_momentum"]) for i in infos], dtype=np.float64)
    return History(
        time=np.array([i["time"] for i in infos]),
        attitude=att,
        error_angle=np.array([i["error_angle"] for i in infos]),
        rate_rel=w_rel,
        torque=torque,
        reward=np.asarray(rewards, dtype=np.float64),
        dt=float(cfg.control_dt),
        fuel=np.array([i["fuel"] for i in infos]),
        wheel_momentum=wheels,
        wheel_capacity=wheel_capacity(cfg) if wheels is not None else None,
        fault_time=fault_time(infos[0]),
    )


def fault_time(info: Mapping[str, Any]) -> float | None:
    """Onset [s] of the episode's actuator fault from the env's ``info["fault"]`` (failed actuator
    or -1, fault time or inf; drawn at reset, so the reset ``info`` has it), or None: no fault."""
    fault = info.get("fault")
    if fault is None:
        return None
    actuator, t = (float(x) for x in np.asarray(fault, dtype=np.float64).reshape(-1)[:2])
    return t if actuator >= 0.0 and np.isfinite(t) else None


def wheel_capacity(cfg: Any) -> np.ndarray | None:
    """Momentum capacity ``h_max = I_w Omega_max`` per wheel [N m s] of a wheel env's config
    (SPEC 8.1, ``cfg.wheel_capacity``), or None when the config has no wheels."""
    if not getattr(cfg, "n_wheels", 0):
        return None
    return np.full(int(cfg.n_wheels), float(cfg.wheel_capacity))


def _actions(action: Any, n: int, single: bool, step: int) -> np.ndarray:
    """The policy's output as ``(n, 3)`` float64; PolicyError if it is not numeric or has the wrong shape."""
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PolicyError(f"action at step {step} is not numeric: {exc}") from None
    if single and a.shape == (3,):
        a = a[None, :]
    if a.shape != (n, 3):
        expected = "(3,)" if single else f"({n}, 3)"
        raise PolicyError(f"action at step {step} has shape {a.shape}, expected {expected}")
    return a


def run_batch(
    policy: Any,
    envs: Sequence[Any],
    resets: Sequence[Mapping[str, Any]],
    names: Sequence[str],
    *,
    single: bool = False,
    min_times: Sequence[float | None] | None = None,
    optimal_times: Sequence[float | None] | None = None,
    keep_history: bool = True,
    on_done: Any = None,
) -> list[EpisodeResult]:
    """One deterministic episode in each of ``envs`` (see the module docstring).

    ``resets[i]``: ``env.reset`` kwargs (``seed``, ``options``); ``names[i]``: the episode's name
    in the result; ``min_times[i]`` / ``optimal_times[i]`` [s]: the eigenaxis / optimal minimum
    time of the slew (for the settle ratios), or None; ``keep_history``: keep each
    :class:`~agents.metrics.History` in the result; ``on_done(result)``: called as each episode
    ends (e.g. a progress bar). Returns the results in the order of ``envs``.
    """
    n = len(envs)
    if not (len(resets) == len(names) == n):
        raise ValueError(f"envs, resets and names must have the same length, got {n}, {len(resets)}, {len(names)}")
    if single and n != 1:
        raise ValueError(f"single=True runs one env, got {n}")
    min_times = [None] * n if min_times is None else list(min_times)
    optimal_times = [None] * n if optimal_times is None else list(optimal_times)
    cfgs = [env.unwrapped.config for env in envs]
    infos: list[list[dict[str, Any]]] = [[] for _ in range(n)]
    rewards: list[list[float]] = [[] for _ in range(n)]
    first = [env.reset(**dict(kw)) for env, kw in zip(envs, resets)]
    obs = np.stack([np.asarray(o) for o, _ in first])
    for i, (_, info) in enumerate(first):
        infos[i].append(info)
    status: list[EpisodeStatus | None] = [None] * n
    reasons: list[str | None] = [None] * n
    results: list[EpisodeResult | None] = [None] * n
    compute = np.zeros(n)
    asked = np.zeros(n, dtype=int)

    def finish(i: int) -> None:
        cfg = cfgs[i]
        hist = history_from_infos(infos[i], rewards[i], cfg)
        if status[i] is EpisodeStatus.ERROR:
            res = EpisodeResult(
                names[i], EpisodeStatus.ERROR, {"success": 0.0}, reasons[i], hist if keep_history else None
            )
        else:
            metrics = episode_metrics(
                hist,
                success=status[i] is EpisodeStatus.SUCCESS,
                success_angle=cfg.success_angle,
                success_rate=cfg.success_rate,
                max_torque=cfg.max_torque_array,
                min_time=min_times[i],
                optimal_time=optimal_times[i],
                hold_time=cfg.hold_time,
            )
            res = EpisodeResult(names[i], status[i], metrics, None, hist if keep_history else None)
        res.compute_s, res.steps = float(compute[i]), int(asked[i])
        results[i] = res
        if on_done is not None:
            on_done(res)

    state: Any = None
    start = np.ones(n, dtype=bool)
    step = 0
    active = np.ones(n, dtype=bool)
    while active.any():
        try:
            try:
                x = obs[0] if single else obs
                t0 = time.perf_counter()
                action, state = policy.predict(x, state=state, episode_start=start.copy(), deterministic=True)
                rows = np.flatnonzero(active)
                compute[rows] += (time.perf_counter() - t0) / rows.size
                asked[rows] += 1
            except Exception as exc:  # noqa: BLE001  (the policy's fault: a failed episode, not a crash)
                raise PolicyError(f"predict raised at step {step}: {type(exc).__name__}: {exc}") from None
            actions = _actions(action, n, single, step)
        except PolicyError as exc:
            for i in np.flatnonzero(active):
                status[i], reasons[i] = EpisodeStatus.ERROR, str(exc)
                active[i] = False
                finish(i)
            break
        for i in np.flatnonzero(active):
            a = actions[i]
            if not np.all(np.isfinite(a)):
                status[i], reasons[i] = EpisodeStatus.ERROR, f"non-finite action {a.tolist()} at step {step}"
                active[i] = False
                finish(i)
                continue
            o, reward, terminated, truncated, info = envs[i].step(a)
            obs[i] = o
            infos[i].append(info)
            rewards[i].append(float(reward))
            if terminated or truncated:
                if info["is_success"]:
                    status[i] = EpisodeStatus.SUCCESS
                elif info["is_failure"]:
                    status[i] = EpisodeStatus.FAILURE
                else:
                    status[i] = EpisodeStatus.TIMEOUT
                active[i] = False
                finish(i)
        start[:] = False
        step += 1
    return [r for r in results if r is not None]
