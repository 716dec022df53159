"""Provenance of generated files (command and revision) and the one JSON/YAML conversion."""

from __future__ import annotations

import json
import math
import shlex

import numpy as np
import yaml

from agents.provenance import command_line, describe_revision, git_revision, is_dirty
from agents.suites import FrozenDict
from sc_attitude_env.envs.config import Frame
from sc_attitude_env.plain import to_plain


def test_command_line_round_trips_through_the_shell():
    argv = ["--out", "a dir/with space", "--note", "it's"]
    cmd = command_line("agents.trained_report", argv)
    assert cmd.startswith("python -m agents.trained_report ")
    assert shlex.split(cmd)[3:] == argv


def test_dirty_and_unknown_revisions_are_marked():
    assert describe_revision("934f5e002430") == "git 934f5e002430"
    assert is_dirty("934f5e0-dirty") and not is_dirty("934f5e0")
    assert "uncommitted changes" in describe_revision("934f5e0-dirty")
    assert "unknown" in describe_revision("unknown")


def test_git_revision_of_this_checkout():
    rev = git_revision()
    assert rev == "unknown" or len(rev.removesuffix("-dirty")) >= 7


def test_to_plain_gives_builtins_for_json_and_yaml():
    value = {
        "a": np.float32(0.5),
        "b": np.arange(3),
        "c": (np.int64(2), np.bool_(True)),
        "frame": Frame.ORBITAL,  # a str enum: YAML's safe dumper refuses the enum itself
        "nested": FrozenDict({"x": np.array([[1.0, 2.0]])}),
        "scalar_array": np.array(3.0),
        1: "int key",
    }
    plain = to_plain(value)
    assert plain == {
        "a": 0.5,
        "b": [0, 1, 2],
        "c": [2, True],
        "frame": "orbital",
        "nested": {"x": [[1.0, 2.0]]},
        "scalar_array": 3.0,
        "1": "int key",
    }
    assert type(plain["c"][0]) is int and type(plain["c"][1]) is bool and type(plain["frame"]) is str
    yaml.safe_dump(plain)
    json.dumps(plain)


def test_to_plain_finite_makes_strict_json():
    data = {"nan": math.nan, "inf": np.float64(np.inf), "ok": [1.5, -np.inf]}
    assert to_plain(data)["nan"] != to_plain(data)["nan"]  # kept as NaN by default
    strict = to_plain(data, finite=True)
    assert strict == {"nan": None, "inf": None, "ok": [1.5, None]}
    json.dumps(strict, allow_nan=False)
