"""Smoke tests of the benchmark scripts' own logic (benchmarks/ is not a package: loaded by path)."""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"_bench_{name}", ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # (dataclasses look their module up)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def traj_hash():
    return _load("traj_hash")


@pytest.mark.parametrize(
    "config, run, num_envs, steps",
    [("reorient", "vector-next", 5, 70), ("reorient", "single", None, 40), ("wheels", "sat-kernel", 16, 30)],
)
def test_traj_hash_deterministic_and_sensitive(traj_hash, config, run, num_envs, steps):
    """Same run twice: same digest; other actions (generator seed): another digest, so the check can fail.
    The vector run's 70 steps cross its 60-step episode end (autoreset, final_info)."""
    a = traj_hash.run_hash(config, run, num_envs=num_envs, steps=steps)
    b = traj_hash.run_hash(config, run, num_envs=num_envs, steps=steps)
    c = traj_hash.run_hash(config, run, num_envs=num_envs, steps=steps, action_seed=12345)
    assert a == b
    assert len(a.digest) == 64 and c.digest != a.digest
    assert a.line().split() == [config, run, a.env_id, f"N={a.num_envs}", f"steps={steps}", a.digest]


def test_traj_hash_unknown_config_exits_2(traj_hash, capsys):
    with pytest.raises(SystemExit) as e:
        traj_hash.main(["robust", "nope"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "nope" in err and all(name in err for name in traj_hash.CONFIGS)
    with pytest.raises(SystemExit) as e:  # a config without runs of the selected kind
        traj_hash.main(["--runs", "saturating", "white"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "white has no saturating runs" in err
    valid = err.split("valid with saturating runs:")[1].split()
    assert "white" not in valid and "goalslow" in valid


def test_goal_line_median_range_and_verdict():
    """The goal line of bench_robust/bench_features: the median of the same-round ratios, their
    range, and the verdict against the goal (met exactly at the goal, not below it)."""
    common = _load("_common")
    line = common.goal_line("vector", [2.0, 3.0, 5.0], [10.0, 10.0, 10.0], 0.3)
    assert line == "goal vector >= 0.3x: 0.30x (rounds 0.20-0.50x) -> met"
    # ratios per round, not the ratio of medians: rounds (4/10, 1/2, 6/20) have median 0.4
    line = common.goal_line("single", [4.0, 1.0, 6.0], [10.0, 2.0, 20.0], 0.41)
    assert line == "goal single >= 0.41x: 0.40x (rounds 0.30-0.50x) -> NOT met"


def test_bench_layout_same_numbers_and_check_can_fail(capsys):
    """bench_layout: the blocked layout's steps give the field-major ones' numbers (state,
    observation, reward, generators), and its check notices a changed entry."""
    bench = _load("bench_layout")
    assert bench.main(["--num-envs", "32", "--steps", "3", "--envs", "ScAttitude/Reorient-v0"]) == 0
    out = capsys.readouterr().out
    assert "same numbers in both layouts: yes" in out and "| Reorient-v0 |" in out
    pair = bench.Pair("ScAttitude/Reorient-v0", 32)
    action = np.random.default_rng(1).uniform(-1.0, 1.0, (32, 3))
    pair.step(action)
    assert pair.same()
    pair.state_b[1, 0, 3] += 1e-12  # attitude entry of row 19
    assert not pair.same()
    with pytest.raises(SystemExit) as e:
        bench.main(["--num-envs", "40"])
    assert e.value.code == 2 and "multiple of 16" in capsys.readouterr().err
