"""The harness's command line: every bad argument exits 2 naming its flag, before any work;
and the one batched runner (harness and training callbacks) against episode-by-episode runs."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

import agents.evaluate.scoring as scoring
from agents.callbacks import fallback_evaluate, suite_evaluate
from agents.evaluate import evaluate, main, run_batch
from agents.policies import PolicySpec, resolve_policy
from agents.suites import get_suite


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if anything is scored."""

    def boom(*args, **kwargs):
        raise AssertionError("scoring started before the arguments were validated")

    monkeypatch.setattr("agents.evaluate.cli.evaluate_all", boom)


@pytest.mark.parametrize(
    "argv, flag, message",
    [
        (["--seed", "-1"], "--seed", ">= 0"),
        (["--episodes", "0"], "--episodes", ">= 1"),
        (["--suite", "bogus"], "--suite", "known suites: paper, slew, tumble, orbital"),
        (["--describe", "--suite", "bogus"], "--suite", "unknown suite 'bogus'"),
        (["--algo", "dqnx"], "--algo", "ppo, sac"),
    ],
)
def test_bad_arguments_exit_2_naming_the_flag(argv, flag, message, no_work, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path / "res")]) == 2
    err = capsys.readouterr().err
    assert flag in err and message in err, err


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_out_fails_before_scoring(no_work, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert main(["--out", str(ro / "res")]) == 2
        err = capsys.readouterr().err
        assert "--out" in err and "not writable" in err
    finally:
        ro.chmod(0o700)
    assert not (ro / "res").exists()  # nothing created


def test_out_on_a_read_only_filesystem_fails_before_scoring(no_work, capsys):
    assert main(["--out", "/proc/i15-results"]) == 2  # /proc refuses new files, even to root
    err = capsys.readouterr().err
    assert "--out" in err and "not writable" in err


def test_out_that_is_a_file_and_readme_without_markers(no_work, tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err
    readme = tmp_path / "README.md"
    readme.write_text("no markers\n")
    assert main(["--out", str(tmp_path / "res"), "--readme", str(readme)]) == 2
    err = capsys.readouterr().err
    assert "--readme" in err and "leaderboard:start" in err
    assert main(["--out", str(tmp_path / "res"), "--readme", str(tmp_path / "missing.md")]) == 2
    assert "--readme" in capsys.readouterr().err
    assert not (tmp_path / "res").exists()


def test_describe_and_list_need_no_out(tmp_path, capsys):
    assert main(["--describe", "--suite", "slew"]) == 0
    out = capsys.readouterr().out
    assert "| `slew` |" in out and "| `tumble` |" not in out


# --- the runner -----------------------------------------------------------------------------------


def test_batched_run_equals_episode_by_episode_bit_for_bit():
    """A baseline run as one batch and one episode at a time: identical metrics (the runner's
    batching changes nothing for a policy whose rows are independent)."""
    suite = get_suite("slew", episodes=4)
    spec = resolve_policy("lyapunov")
    assert spec.batched
    single = PolicySpec(**{**spec.__dict__, "batched": False})
    a = evaluate(spec, suite, keep_history=False)
    b = evaluate(single, suite, keep_history=False)
    assert json.dumps(a.to_dict()) == json.dumps(b.to_dict())


def test_one_bad_row_fails_only_its_episode():
    class NaNOnFirstRow:
        batched = True

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            act = np.zeros((len(obs), 3))
            act[0] = np.nan
            return act, state

    res = evaluate(NaNOnFirstRow(), "slew", episodes=3, keep_history=False)
    assert [ep.status.value for ep in res.episodes] == ["error", "timeout", "timeout"]
    assert "non-finite action" in res.episodes[0].reason and "step 0" in res.episodes[0].reason


def test_policy_is_built_once_per_model(monkeypatch):
    calls = []
    spec = resolve_policy("lyapunov")
    counting = PolicySpec(**{**spec.__dict__, "build": lambda env, sc: calls.append(sc.name) or spec.build(env, sc)})
    res = evaluate(counting, "slew", episodes=5, keep_history=False)
    assert len(res.episodes) == 5 and calls == ["slew-000"]  # one nominal model and gains: one policy


def test_training_callbacks_use_the_harness_runner():
    """``suite_evaluate`` (the training-time evaluation) scores exactly what the harness scores."""
    from baselines import LyapunovController

    pol = LyapunovController.from_env(get_suite("slew", episodes=1).scenarios[0].make_env())
    cols = suite_evaluate(pol, "slew", n_episodes=3, seed=1)
    ref = evaluate(pol, "slew", episodes=3, seed=1, keep_history=False).summary()
    for k, v in cols.items():
        assert v == ref[k] or (math.isnan(v) and math.isnan(ref[k])), k
    assert cols["success_rate"] == 1.0 and cols["n_episodes"] == 3
    fb = fallback_evaluate(pol, "ScAttitude/Reorient-v0", {}, n_episodes=3, seed=5)
    assert fb["n_episodes"] == 3 and fb["success_rate"] == 1.0 and 1.0 < fb["mean_settle_ratio"] < 2.0


def test_run_batch_checks_its_arguments():
    with pytest.raises(ValueError, match="same length"):
        run_batch(None, [object()], [], ["a"])
    assert scoring.progress_bar(3, False, "x") is None


def test_policy_loaders_are_extensible(tmp_path, monkeypatch):
    import agents.policies as P

    monkeypatch.setattr(P, "POLICY_LOADERS", dict(P.POLICY_LOADERS))
    ckpt = tmp_path / "checkpoint_000010"
    ckpt.mkdir()

    class Zero:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros(3), state

    P.register_loader(
        "folder",
        lambda path: path.is_dir() and path.name.startswith("checkpoint_"),
        lambda path, algo, name: PolicySpec.from_object(Zero(), name or path.name),
    )
    assert list(P.POLICY_LOADERS)[-2:] == ["folder", "sb3"]  # tried before the SB3 zip loader (which is last)
    spec = resolve_policy(str(ckpt))
    assert spec.name == "checkpoint_000010"
    with pytest.raises(ValueError, match="already registered"):
        P.register_loader("folder", lambda p: False, lambda p, a, n: spec)
    with pytest.raises(ValueError, match="unknown policy"):
        resolve_policy(str(tmp_path / "nothing-here"))
