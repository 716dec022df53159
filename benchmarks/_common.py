"""Shared helpers of the benchmark scripts: machine description, timing, table printing."""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence


def machine() -> str:
    """One line: CPU model, cores, load average, Python and library versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import gymnasium
    import numba
    import numpy

    load = "n/a"
    if hasattr(os, "getloadavg"):
        load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return (
        f"{cpu}, {os.cpu_count()} logical CPUs, load average {load}; Python {platform.python_version()}, "
        f"numpy {numpy.__version__}, numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} threads), "
        f"gymnasium {gymnasium.__version__}"
    )


def best_of(fn: Callable[[], float], rounds: int) -> list[float]:
    """Run ``fn`` (returns a rate) ``rounds`` times; the list of results."""
    return [fn() for _ in range(rounds)]


def rate(step: Callable[[], int], min_time: float) -> float:
    """Calls of ``step`` (each returns the number of env steps it made) per second, over >= ``min_time`` s."""
    steps = 0
    t0 = time.perf_counter()
    while True:
        steps += step()
        dt = time.perf_counter() - t0
        if dt >= min_time:
            return steps / dt


def single_runner(env_id: str, kwargs: dict, rng) -> Callable[[int], float]:
    """``run(n)``: seconds taken by ``n`` steps of ``gym.make(env_id, **kwargs)`` with pre-drawn random
    actions from ``rng``, resetting on episode end (as ``gymnasium.utils.performance.benchmark_step``);
    made, reset and warmed up (numba kernels compile on first use) here."""
    import gymnasium as gym

    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        actions = [int(a) for a in rng.integers(0, space.n, 1024)]
    else:
        actions = list(rng.uniform(space.low, space.high, (1024,) + space.shape).astype(space.dtype))
    k = 0

    def run(n: int) -> float:
        nonlocal k
        step, reset = env.step, env.reset
        t0 = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = step(actions[k & 1023])
            k += 1
            if term or trunc:
                reset()
        return time.perf_counter() - t0

    run(2000)
    return run


def median(values: Sequence[float]) -> float:
    return statistics.median(values)


def goal_line(kind: str, rates: Sequence[float], reference: Sequence[float], goal: float) -> str:
    """``goal <kind> >= <goal>x: <median>x (rounds <min>-<max>x) -> met / NOT met`` for the rates of
    a row and of its reference measured in the same rounds (one ratio per round)."""
    ratios = [a / b for a, b in zip(rates, reference)]
    r = median(ratios)
    verdict = "met" if r >= goal else "NOT met"
    return f"goal {kind} >= {goal}x: {r:.2f}x (rounds {min(ratios):.2f}-{max(ratios):.2f}x) -> {verdict}"


def fmt_rate(x: float) -> str:
    if x != x:  # NaN: not measured
        return "-"
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if x >= scale:
            return f"{x / scale:.3g}{unit}"
    return f"{x:.3g}"


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A Markdown table."""
    cells = [[str(c) for c in header]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [
        "| " + " | ".join(c.ljust(w) for c, w in zip(cells[0], widths)) + " |",
        "|" + "|".join("-" * (w + 2) for w in widths) + "|",
    ]
    lines += ["| " + " | ".join(c.rjust(w) for c, w in zip(r, widths)) + " |" for r in cells[1:]]
    return "\n".join(lines)
