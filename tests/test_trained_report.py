"""agents.trained_report: the targets table (met/missed from measured numbers), the seeds count and
the README section it regenerates."""

from __future__ import annotations

import csv
import math
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("yaml")

from agents import trained_report as tr  # noqa: E402
from agents.callbacks import EVAL_COLUMNS  # noqa: E402


def _res(**means):
    return SimpleNamespace(aggregates={k: SimpleNamespace(mean=v) for k, v in means.items()})


def _seeds(folder, finals):
    for k, success in enumerate(finals):
        d = folder / "seeds" / f"s{k}"
        d.mkdir(parents=True)
        with (d / "evaluations.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(EVAL_COLUMNS)
            w.writerow([100, 1, "x", 32, 0.0, 90, "nan", "nan", 20, -10])
            w.writerow([200, 2, "x", 32, success, 0.2, 20, 1.1, 25, -5])


def test_target_rows_slew_met_and_missed(tmp_path):
    budget = {"wall": "1500.0", "cpu": "400.0", "n_envs": 32}
    _seeds(tmp_path, [1.0, 1.0, 0.97, 1.0, 0.5])
    res = _res(success=1.0, settle_ratio_opt=1.149, settle_ratio=1.0, fuel=30.0)
    rows = tr.target_rows(res, "slew", budget, tmp_path, 1.17, 27.1, 42.8, 22.4)
    met = [ok for _, _, ok in rows]
    assert met == [True, True, None, False, True]  # success, Settle/opt, fuel (reported), seeds, wall
    assert "4 of 5" in rows[3][1] and "s4 50%" in rows[3][1]
    assert "25.0 min wall" in rows[4][1]
    slow = tr.target_rows(
        _res(success=0.94, settle_ratio_opt=1.151, settle_ratio=1.0, fuel=30.0),
        "slew",
        {"wall": "1801", "cpu": "1", "n_envs": 1},
        tmp_path / "none",
        1.17,
        27.1,
        42.8,
        22.4,
    )
    assert [ok for _, _, ok in slow] == [False, False, None, False]  # no seeds/: no seeds row


def test_residual_agent_must_also_beat_its_base_law_alone(tmp_path):
    """A residual agent's Settle/opt target can be met by its base law's own schedule: the extra row
    says whether what was learnt is faster than that law alone."""
    budget = {"wall": "600", "cpu": "300", "n_envs": 32}
    agent = _res(success=1.0, settle_ratio_opt=1.139, settle_ratio=0.99, fuel=27.8)
    rows = tr.target_rows(agent, "slew", budget, tmp_path, 1.165, 27.1, 42.8, 22.4, _res(settle_ratio_opt=1.137))
    assert [ok for _, _, ok in rows] == [True, True, False, None, True]  # Settle/opt met, not by learning
    assert "1.137" in rows[2][0] and rows[2][1] == "1.139"
    rows = tr.target_rows(agent, "slew", budget, tmp_path, 1.165, 27.1, 42.8, 22.4, _res(settle_ratio_opt=1.165))
    assert rows[2][2] is True


def test_base_law_spec_is_the_eigenaxis_law_with_the_agents_options():
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401

    assert tr.base_law_spec({"hyperparams": {"gamma": 0.99}}) is None
    cfg = {"hyperparams": {"residual": {"base": "eigenaxis", "scale": 1.0, "base_kwargs": {"torque_margin": 1.0}}}}
    spec = tr.base_law_spec(cfg)
    assert spec.name == "eigenaxis-torque_margin1-alone"
    law = spec.build(gym.make("ScAttitude/Reorient-v0"), None)
    assert type(law).__name__ == "EigenaxisSlewController" and law.torque_margin == 1.0
    plain = tr.base_law_spec({"hyperparams": {"residual": {"base": "eigenaxis", "scale": 1.0}}})
    assert plain.name == "eigenaxis-alone"
    assert plain.build(gym.make("ScAttitude/Reorient-v0"), None).torque_margin == 0.95
    # with the base's loops on (agents.residual.BaseLoops): the residual policy on a zero network
    kw = {"torque_margin": 0.6, "integral_gain": 0.03, "wheel_loop_gain": 0.3}
    looped = tr.base_law_spec({"hyperparams": {"residual": {"base": "eigenaxis", "scale": 0.2, "base_kwargs": kw}}})
    assert looped.kind == "baseline" and looped.name.endswith("-alone")
    env = gym.make("ScAttitude/ReorientWheels-v0", wheels="pyramid")
    policy = looped.build(env, None)
    assert policy.base.loops.wheel_loop and policy.base.controller.torque_margin == 0.6
    obs, _ = env.reset(seed=0)
    a, state = policy.predict(obs)
    assert a.shape == (3,) and np.all(np.abs(a) <= 1.0)


def test_target_rows_orbital_and_nan_is_missed(tmp_path):
    budget = {"wall": "600", "cpu": "300", "n_envs": 32}
    rows = tr.target_rows(_res(success=1.0, settle_time=20.0), "orbital", budget, tmp_path, 1.17, 1, 1, 22.4)
    assert [ok for _, _, ok in rows] == [True, True, True]
    rows = tr.target_rows(_res(success=0.0, settle_time=math.nan), "orbital", budget, tmp_path, 1.17, 1, 1, 22.4)
    assert [ok for _, _, ok in rows] == [False, False, True]  # no successful episode: settle target missed


def test_seed_finals_reads_last_rows(tmp_path):
    _seeds(tmp_path, [0.9, 1.0])
    assert tr.seed_finals(tmp_path) == [("s0", 0.9, 200), ("s1", 1.0, 200)]


def test_replace_section():
    text = f"a\n{tr.README_START}\nold\n{tr.README_END}\nb\n"
    assert tr.replace_section(text, "new") == f"a\n{tr.README_START}\nnew\n{tr.README_END}\nb\n"
    with pytest.raises(ValueError, match="markers"):
        tr.replace_section("no markers", "x")


def test_readme_flag_checks_markers_before_evaluating(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("no markers here\n")
    with pytest.raises(SystemExit) as exc:
        tr.main(["--readme", str(readme), "--out", str(tmp_path)])
    assert exc.value.code == 2 and "markers" in capsys.readouterr().err


def test_robust_rows_middle_severity_and_worst_class_against_the_baselines():
    from agents.evaluate.results import EpisodeResult, EpisodeStatus, SuiteResult
    from agents.suites import authority_suite, inertia_suite

    suites = {"inertia": inertia_suite(6), "authority": authority_suite(6)}

    def result(suite, policy, success_by_level):
        eps = [
            EpisodeResult(
                sc.name, EpisodeStatus.TIMEOUT, {"success": float(success_by_level[sc.meta["level"]][i // 3])}
            )
            for i, sc in enumerate(suite)
        ]
        return SuiteResult(suite, policy, eps)

    # 6 scenarios: slews 0, 1 at levels 0, 1, 2 (scenario j: slew j // 3, level j % 3)
    agent = {"inertia": [(1, 1), (1, 1), (1, 0)], "authority": [(1, 1), (1, 1), (0, 0)]}  # worst 4/6
    pid = {"inertia": [(1, 1), (1, 0), (0, 0)], "authority": [(1, 1), (1, 1), (1, 0)]}  # worst 3/6
    results = {
        name: {"ppo-robust": result(s, "ppo-robust", agent[name]), "pid": result(s, "pid", pid[name])}
        for name, s in suites.items()
    }
    board = SimpleNamespace(suites=suites, results=results)
    specs = [SimpleNamespace(name="pid", kind="baseline"), SimpleNamespace(name="ppo-robust", kind="trained")]
    rows = tr.robust_rows(board, "ppo-robust", specs)
    assert [ok for _, _, ok in rows] == [True, True, True]
    assert rows[0][0].startswith("`inertia` success at the middle severity (") and rows[0][1].startswith("100 %")
    assert "67 % (`authority`)" in rows[2][1] and "best: pid 50 % (`inertia`)" in rows[2][0]
    # a middle severity at 50 %, and a baseline as good as the agent: both missed
    agent["inertia"][1] = (1, 0)
    pid["inertia"] = [(1, 1), (1, 1), (1, 1)]
    pid["authority"] = [(1, 1), (1, 1), (0, 0)]
    results = {
        name: {"ppo-robust": result(s, "ppo-robust", agent[name]), "pid": result(s, "pid", pid[name])}
        for name, s in suites.items()
    }
    rows = tr.robust_rows(SimpleNamespace(suites=suites, results=results), "ppo-robust", specs)
    assert [ok for _, _, ok in rows] == [False, True, False]
    assert rows[0][1].startswith("50 %")
    # a class the agent cannot fly counts as missed
    results["authority"]["ppo-robust"] = SuiteResult(suites["authority"], "ppo-robust", [], ["x"])
    rows = tr.robust_rows(SimpleNamespace(suites=suites, results=results), "ppo-robust", specs)
    assert rows[1][1].startswith("n/a") and rows[1][2] is False
    assert "scored on 1 of 2 classes" in rows[2][1] and rows[2][2] is False


def test_report_scores_every_robustness_class_when_a_robust_agent_is_shipped():
    """The robust target names every robustness class: with a Robust-v0 agent the report scores all
    of them (not only the default ones), without one only the default suites."""
    from agents.suites import DEFAULT_SUITES, SUITE_REGISTRY

    robustness = {n for n, e in SUITE_REGISTRY.items() if e.group == "robustness"}
    assert len(robustness) == 9 and not robustness <= set(DEFAULT_SUITES)
    nominal = tr.report_suites(["ScAttitude/Reorient-v0", "ScAttitude/Orbital-v0"])
    assert nominal == tuple(DEFAULT_SUITES)
    with_robust = tr.report_suites(["ScAttitude/Reorient-v0", "ScAttitude/Robust-v0"])
    assert with_robust[: len(DEFAULT_SUITES)] == tuple(DEFAULT_SUITES)
    assert set(with_robust) == set(DEFAULT_SUITES) | robustness and len(set(with_robust)) == len(with_robust)


def test_budget_rows_carry_the_env_id(tmp_path):
    folder = tmp_path / "ppo-x"
    folder.mkdir()
    (folder / "model.zip").write_bytes(b"")
    (folder / "config.yml").write_text("algo: ppo\nenv_id: ScAttitude/Robust-v0\nn_timesteps: 10\nn_envs: 2\nseed: 0\n")
    (row,) = tr.budget_rows(tmp_path)
    assert row["env_id"] == "ScAttitude/Robust-v0" and row["name"] == "ppo-x"


def test_training_budget_names_the_env_groups():
    """A run trained in env groups lists them next to its env kwargs (RESULTS.md, the agent's README)."""
    assert tr._groups(None) == "" and tr._groups([]) == ""
    assert tr._groups([{}, {"actuator_lag": 2.0}]) == " in env groups `[{}, {'actuator_lag': 2.0}]`"
