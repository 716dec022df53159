"""The scoring harness: baselines on the suites (with numbers), bad input, SB3 zips, the command."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from agents.evaluate import EpisodeStatus, evaluate, evaluate_all, main
from agents.metrics import fuel
from agents.policies import PolicySpec, detect_algo, resolve_policy
from agents.suites import get_suite
from baselines.optimal import is_available

HAS_CASADI = is_available()

LYAPUNOV_SLEW_SUCCESS = 1.0
"""Stated success rate of the Lyapunov baseline (default gains) on ``slew`` v1: all 50 episodes."""


class Zero:
    """No torque at all."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(3, dtype=np.float32), state


class NaNAfter:
    def __init__(self, step):
        self.step = step

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        k = 0 if state is None or episode_start[0] else state + 1
        return (np.full(3, np.nan) if k >= self.step else np.zeros(3)), k


class WrongShape:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(4), None


class Raises:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        raise RuntimeError("boom")


class SeesSign:
    """Records the first observation; asks for the signed quaternion."""

    required_env_kwargs = {"obs_mode": "signed"}

    def __init__(self):
        self.first = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        if episode_start is not None and episode_start[0]:
            self.first.append(np.array(obs))
        return np.zeros(3), None


@pytest.fixture(autouse=True)
def _private_cache(tmp_path_factory, monkeypatch):
    """Optimal solutions (reference, ``optimal`` policy) go to a per-session cache, not the user's."""
    monkeypatch.setenv("SC_ATTITUDE_CACHE", str(tmp_path_factory.getbasetemp() / "optimal-cache"))


# --- the baselines on the suites -----------------------------------------------------------------


@pytest.fixture(scope="module")
def slew_results():
    return evaluate("lyapunov", "slew"), evaluate("unwinding", "slew")


def test_lyapunov_solves_the_slew_suite(slew_results):
    lyap, _ = slew_results
    agg = lyap.aggregates
    assert len(lyap.episodes) == 50 and not lyap.errors
    assert agg["success"].mean == LYAPUNOV_SLEW_SUCCESS
    assert agg["success"].lo > 0.9  # Wilson lower bound at 50/50
    assert 15.0 < agg["settle_time"].mean < 35.0  # a 1 N m slew of ~120 deg on average takes 20-30 s
    assert 1.0 < agg["settle_ratio"].mean < 2.0  # slower than the eigenaxis minimum time, but not much
    assert agg["final_error"].mean < 3600.0  # inside the 1 deg tolerance [arcsec]
    assert agg["unwinding_index"].mean < 1.1  # law (12) takes the shorter way


def test_unwinding_law_turns_the_long_way_where_it_should(slew_results):
    lyap, unw = slew_results
    for sc, a, b in zip(get_suite("slew"), lyap.episodes, unw.episodes):
        assert a.scenario == b.scenario == sc.name and b.status is EpisodeStatus.SUCCESS
        theta = math.radians(sc.meta["initial_error_deg"])
        if sc.meta["long_way"]:  # L_S . L < 0: law (14) turns 2 pi - theta
            assert b.metrics["unwinding_index"] >= 0.97 * (2 * math.pi - theta) / theta
            assert b.metrics["unwinding_index"] > a.metrics["unwinding_index"]
        else:  # the laws coincide for d0 >= 0
            assert b.metrics["unwinding_index"] == pytest.approx(a.metrics["unwinding_index"], abs=1e-9)
    assert unw.aggregates["unwinding_index"].mean > lyap.aggregates["unwinding_index"].mean + 0.3


def test_paper_e1_unwinding_index_is_five():
    e1 = get_suite("paper", episodes=1)
    lyap, unw = evaluate("lyapunov", e1), evaluate("unwinding", e1)
    assert lyap.episodes[0].status is unw.episodes[0].status is EpisodeStatus.SUCCESS
    assert lyap.episodes[0].metrics["unwinding_index"] == pytest.approx(1.0, abs=0.03)  # 60 deg
    assert unw.episodes[0].metrics["unwinding_index"] == pytest.approx(5.0, abs=0.05)  # 300 deg
    # the env's running fuel and the metric from the torque history agree
    h = unw.episodes[0].history
    assert fuel(h.torque, h.dt) == pytest.approx(h.fuel[-1], rel=1e-9)


def test_applicability_and_na():
    tumble = get_suite("tumble", episodes=2)
    res = evaluate("eigenaxis", tumble)
    assert not res.applicable and res.not_applicable == ["tumble-000", "tumble-001"]
    assert not evaluate("lyapunov", get_suite("orbital", episodes=1)).applicable
    paper = evaluate("orbital", "paper")
    assert [ep.scenario for ep in paper.episodes] == ["E3"] and paper.not_applicable == ["E1", "E2"]


def test_results_are_deterministic():
    a = evaluate_all(["lyapunov", "eigenaxis"], ["slew", "paper"], episodes=2, keep_history=False, progress=False)
    b = evaluate_all(["lyapunov", "eigenaxis"], ["slew", "paper"], episodes=2, keep_history=False, progress=False)
    assert json.dumps(a.to_dict(include_meta=False)) == json.dumps(b.to_dict(include_meta=False))


# --- any object with predict ---------------------------------------------------------------------


def test_object_policy_and_summary():
    res = evaluate(Zero(), "slew", n_episodes=2)
    assert [ep.status for ep in res.episodes] == [EpisodeStatus.TIMEOUT] * 2
    s = res.summary()
    assert s["success_rate"] == 0.0 and s["n_episodes"] == 2 and math.isnan(s["mean_settle_time_s"])
    assert s["mean_fuel"] == 0.0 and s["mean_final_error_deg"] > 1.0
    assert {"mean_settle_ratio", "mean_return"} <= set(s)


def test_required_env_kwargs_of_an_object_are_honoured():
    pol = SeesSign()
    evaluate(pol, get_suite("paper", episodes=1))  # not applicable: paper E1 is for named baselines
    assert pol.first == []
    res = evaluate(pol, get_suite("slew", episodes=1))
    assert res.applicable
    sc = get_suite("slew", episodes=1).scenarios[0]
    assert sc.meta["long_way"] and pol.first[0][0] < 0.0  # the signed quaternion, d0 < 0


@pytest.mark.parametrize(
    "policy, reason",
    [(NaNAfter(3), "non-finite action"), (WrongShape(), "shape (4,)"), (Raises(), "RuntimeError: boom")],
)
def test_bad_policies_are_failed_episodes_not_crashes(policy, reason):
    res = evaluate(policy, "slew", episodes=2)
    assert len(res.errors) == 2 and all(reason in ep.reason for ep in res.errors)
    assert res.aggregates["success"].mean == 0.0 and res.summary()["n_errors"] == 2
    if isinstance(policy, NaNAfter):
        assert "step 3" in res.errors[0].reason and res.errors[0].history.steps == 3


def test_unknown_names_list_what_exists(tmp_path):
    with pytest.raises(ValueError, match="baselines lyapunov, unwinding, orbital, eigenaxis, optimal"):
        resolve_policy("lqr")
    with pytest.raises(ValueError, match="known suites"):
        evaluate("lyapunov", "slow")
    with pytest.raises(ValueError, match="no model file"):
        resolve_policy(str(tmp_path / "missing.zip"))
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a stable-baselines3 model zip"):
        resolve_policy(str(bad))
    with pytest.raises(ValueError, match="predict"):
        PolicySpec.from_object(object())


# --- SB3 models ----------------------------------------------------------------------------------


def test_sb3_zip_with_vecnormalize(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import sc_attitude_env  # noqa: F401

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("ScAttitude/Reorient-v0")]))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, seed=0, device="cpu", policy_kwargs={"net_arch": [8]})
    venv.reset()
    venv.obs_rms.mean[:] = 0.1  # non-trivial statistics, to see them applied
    folder = tmp_path / "trained" / "ppo-test"
    folder.mkdir(parents=True)
    model.save(folder / "model.zip")
    venv.save(str(folder / "vecnormalize.pkl"))
    (folder / "config.yml").write_text("algo: ppo\nenv_id: ScAttitude/Reorient-v0\nenv_kwargs: {}\n")
    assert detect_algo(folder / "model.zip") == "ppo"

    spec = resolve_policy(str(folder / "model.zip"))
    assert spec.kind == "sb3" and spec.name == "ppo-test" and "VecNormalize" in spec.description
    pol = spec.build(gym.make("ScAttitude/Reorient-v0"), None)  # its training env: the model itself
    obs = np.zeros(7, dtype=np.float32)
    with open(folder / "vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)
    assert np.allclose(pol.normalize_obs(obs), vn.normalize_obs(obs))
    res = evaluate(spec, "slew", episodes=2)
    assert len(res.episodes) == 2 and not res.errors
    assert not evaluate(spec, get_suite("orbital", episodes=1)).applicable  # 7-dim model, 13-dim env

    # shipped agents are discovered under agents/trained/<name>/ and scored by default
    import agents.policies as P

    monkeypatch.setattr(P, "TRAINED_DIR", tmp_path / "trained")
    assert P.trained_agents() == {"ppo-test": folder / "model.zip"}
    assert resolve_policy("ppo-test").kind == "trained"
    assert "ppo-test" in [p.name for p in P.default_policies()]
    assert "ppo-test" in P.available_names()


# --- the command ---------------------------------------------------------------------------------


def test_command_end_to_end(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["--suite", "slew", "paper", "--episodes", "2", "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    for name in ("lyapunov", "unwinding", "orbital", "eigenaxis") + (("optimal",) if HAS_CASADI else ()):
        assert f"| {name} |" in printed
    assert ("Settle/opt [-]" in printed) == HAS_CASADI
    for f in (
        "leaderboard.md",
        "leaderboard.csv",
        "leaderboard.json",
        "showcase_slew.png",
        "metrics_slew.png",
        "showcase_paper.png",
    ):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    data = json.loads((out / "leaderboard.json").read_text())
    assert data["suites"]["slew"]["version"] == 1 and data["suites"]["slew"]["episodes"] == 2
    assert data["results"]["slew"]["lyapunov"]["aggregates"]["success"]["mean"] == 1.0
    assert not data["results"]["paper"]["eigenaxis"]["applicable"]
    assert {"timestamp", "git_revision", "package_version"} <= set(data["meta"])
    md = (out / "leaderboard.md").read_text()
    assert "n/a" in md and "## slew v1 (seed 1001, 2 episodes)" in md
    csv_text = (out / "leaderboard.csv").read_text()
    assert csv_text.startswith("suite,suite_version,suite_fingerprint,policy") and "eigenaxis" in csv_text


def test_command_bad_input(tmp_path, capsys):
    assert main(["--suite", "nope", "--out", str(tmp_path)]) == 2
    assert "known suites: paper, slew, tumble, orbital" in capsys.readouterr().err
    assert main(["--policy", "lqr", "--out", str(tmp_path)]) == 2
    assert "lyapunov" in capsys.readouterr().err
    assert main(["--list"]) == 0
    assert "slew" in capsys.readouterr().out


def test_update_readme_replaces_only_the_marked_section(tmp_path):
    from agents.evaluate import README_END, README_START, update_readme

    readme = tmp_path / "README.md"
    readme.write_text(f"# Title\n\nbefore\n{README_START}\nold table\n{README_END}\nafter\n")
    update_readme(readme, "# Leaderboard\n\n## slew v1\n\n| a | b |\n|---|---|\n| 1 | 2 |\n")
    text = readme.read_text()
    assert "old table" not in text
    assert text.startswith("# Title\n\nbefore\n")
    assert text.endswith(f"{README_END}\nafter\n")
    assert "### Leaderboard" in text and "#### slew v1" in text and "| 1 | 2 |" in text
    readme.write_text("no markers here\n")
    with pytest.raises(ValueError, match="leaderboard:start"):
        update_readme(readme, "# x")
