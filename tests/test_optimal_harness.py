"""The optimal reference in the scoring harness: ``Settle/opt``, the ``optimal`` policy, and the
leaderboard without CasADi."""

from __future__ import annotations

import json

import pytest

import agents.evaluate as E
import baselines.optimal as optimal
from agents.evaluate import EpisodeStatus, evaluate, evaluate_all, main, optimal_references
from agents.policies import default_policies, resolve_policy
from agents.suites import get_suite
from baselines.optimal import INSTALL_HINT, is_available

needs_casadi = pytest.mark.skipif(not is_available(), reason=INSTALL_HINT)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Solutions go to a cache shared by this module's tests, never to the user's cache."""
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path_factory.getbasetemp() / "optimal-harness-cache"))


@pytest.fixture
def no_casadi(monkeypatch):
    """The harness as it runs where CasADi is not installed."""
    monkeypatch.setattr(optimal, "is_available", lambda: False)


@needs_casadi
def test_settle_opt_column_reference_once_per_scenario(monkeypatch):
    calls = []
    real = optimal.optimal_reference

    def counting(*args, **kwargs):
        calls.append(kwargs.get("n_intervals"))
        return real(*args, **kwargs)

    monkeypatch.setattr(optimal, "optimal_reference", counting)
    E.DEFAULT_CACHE.clear()
    board = evaluate_all(
        ["lyapunov", "eigenaxis", "optimal"], ["slew", "paper"], episodes=2, keep_history=False, progress=False
    )
    assert calls == [E.OPTIMAL_INTERVALS] * 2  # two slews, three policies: solved once per scenario
    refs = board.references["slew"]
    assert set(refs.times) == {"slew-000", "slew-001"} and not refs.errors and "paper" not in board.references
    md = board.markdown()
    assert "Settle/opt [-]" in md and "Skipped" not in md
    for name, t in refs.times.items():
        assert 0.0 < t < refs.eigenaxis[name]  # the optimum is faster than the eigenaxis slew
    res = board.results["slew"]
    for pol in ("lyapunov", "eigenaxis", "optimal"):
        for ep in res[pol].episodes:
            assert ep.status is EpisodeStatus.SUCCESS, (pol, ep.scenario)
            m = ep.metrics
            assert m["settle_ratio_opt"] == pytest.approx(m["settle_time"] / refs.times[ep.scenario], rel=1e-12)
            assert m["settle_ratio_opt"] >= m["settle_ratio"] - 1e-12  # never slower than the eigenaxis time
    for a, b in zip(res["optimal"].episodes, res["eigenaxis"].episodes):
        assert a.metrics["settle_time"] < b.metrics["settle_time"]
        # the policy flies the optimum on the 0.2 s grid: it enters the tolerance at about T*
        assert 0.95 < a.metrics["settle_ratio_opt"] < 1.05
    assert not board.results["paper"]["optimal"].applicable  # the paper's slews name their policies
    data = board.to_dict()
    assert data["suites"]["slew"]["optimal_reference"]["optimal_time_s"] == refs.times
    assert data["meta"]["optimal_reference"]["slew"]["scenarios"] == 2
    assert data["metrics"]["settle_ratio_opt"]["label"] == "Settle/opt"

    # a fresh process (memo cleared) reads the references from the disk cache
    E.DEFAULT_CACHE.clear()
    again = optimal_references(get_suite("slew", episodes=2))
    assert again.solved == 0 and again.times == refs.times and len(calls) == 4


@needs_casadi
def test_optimal_policy_is_registered_rest_to_rest_inertial_only():
    spec = resolve_policy("optimal")
    assert spec.kind == "baseline" and "optimal" in [p.name for p in default_policies()]
    assert spec.is_applicable(get_suite("slew", episodes=1).scenarios[0])
    assert not spec.is_applicable(get_suite("tumble", episodes=1).scenarios[0])  # starts tumbling
    orbital_rest = get_suite("orbital", episodes=1).scenarios[0]
    assert orbital_rest.rest_to_rest and not spec.is_applicable(orbital_rest)  # LVLH frame
    # evaluate() alone: no Settle/opt unless asked for
    res = evaluate("eigenaxis", "slew", episodes=1)
    assert res.episodes[0].metrics["settle_ratio_opt"] is None
    res = evaluate("eigenaxis", "slew", episodes=1, optimal=True)
    assert res.episodes[0].metrics["settle_ratio_opt"] > res.episodes[0].metrics["settle_ratio"]
    assert res.summary()["mean_settle_ratio_opt"] == res.episodes[0].metrics["settle_ratio_opt"]


def test_without_casadi_the_optimal_parts_are_skipped_and_said_so(no_casadi, tmp_path, capsys, monkeypatch):
    def must_not_solve(*args, **kwargs):
        raise AssertionError("optimal_reference called without CasADi")

    monkeypatch.setattr(optimal, "optimal_reference", must_not_solve)
    E.DEFAULT_CACHE.clear()
    out = tmp_path / "res"
    assert main(["--suite", "slew", "--episodes", "2", "--out", str(out), "--no-plots", "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert (
        "Skipped the optimal reference (`Settle/opt` column) and the `optimal` policy: CasADi is not installed"
        in printed
    )
    assert INSTALL_HINT in printed
    assert "Settle/opt [-]" not in printed and "| optimal |" not in printed
    assert "| lyapunov |" in printed and "| eigenaxis |" in printed and "Settle/eig [-]" in printed
    data = json.loads((out / "leaderboard.json").read_text())
    assert "optimal" not in data["policies"] and "optimal_reference" not in data["suites"]["slew"]
    assert data["notes"] and INSTALL_HINT in data["notes"][0]
    assert data["results"]["slew"]["lyapunov"]["aggregates"]["success"]["mean"] == 1.0
    # asking for it by name is an error that says how to install it
    with pytest.raises(ValueError, match="pip install"):
        resolve_policy("optimal")
    assert main(["--policy", "optimal", "--suite", "slew", "--out", str(tmp_path)]) == 2
    assert "CasADi" in capsys.readouterr().err
    assert main(["--list"]) == 0
    assert "unavailable: CasADi is not installed" in capsys.readouterr().out


def test_no_optimal_flag_and_suites_without_rest_to_rest_slews(tmp_path, capsys):
    board = evaluate_all(None, ["tumble"], episodes=1, keep_history=False, progress=False)
    assert not board.references  # no rest-to-rest slew: nothing to compare with
    assert bool(board.notes) == (not is_available())  # without CasADi: only "the optimal policy skipped"
    assert (
        main(
            [
                "--suite",
                "slew",
                "--episodes",
                "1",
                "--out",
                str(tmp_path),
                "--no-plots",
                "--no-progress",
                "--no-optimal",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "Settle/opt [-]" not in printed and "| optimal |" not in printed and "Skipped" not in printed
