"""``python -m baselines.optimal``: every flag checked before any work, exit 2 naming the flag."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from baselines.optimal import INSTALL_HINT, cli, is_available

BAD = [
    (["--angle", "0"], "--angle"),
    (["--angle", "720"], "--angle"),
    (["--angle", "-90"], "--angle"),
    (["--angle", "nan"], "--angle"),
    (["--angle", "ninety"], "--angle"),
    (["--axis", "0", "0", "0"], "--axis"),
    (["--axis", "nan", "0", "1"], "--axis"),
    (["--axis", "1", "inf", "0"], "--axis"),
    (["--axis", "1", "2"], "--axis"),
    (["--inertia", "1", "1", "-1"], "--inertia"),
    (["--inertia", "1", "1", "5"], "--inertia"),  # violates J1 + J2 >= J3
    (["--inertia", "inf", "1", "1"], "--inertia"),
    (["--inertia", "0", "0", "0"], "--inertia"),
    (["--max-torque", "0", "1", "1"], "--max-torque"),
    (["--max-torque", "1", "nan", "1"], "--max-torque"),
    (["--max-torque", "1", "1", "-inf"], "--max-torque"),
    (["--intervals", "1"], "--intervals"),
    (["--intervals", "40", "0"], "--intervals"),
    (["--intervals", "100000"], "--intervals"),
    (["--intervals", "2.5"], "--intervals"),
    (["--substeps", "0"], "--substeps"),
    (["--substeps", "1000"], "--substeps"),
    (["--substeps", "x"], "--substeps"),
]


@pytest.mark.parametrize(("argv", "flag"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_flag_exits_2_naming_it_before_any_work(argv, flag, monkeypatch, capsys):
    def no_work(*args, **kwargs):
        raise AssertionError("work started before the flags were checked")

    monkeypatch.setattr(cli, "optimal_min_time", no_work)
    monkeypatch.setattr(cli, "is_available", no_work)
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}" in err and "Traceback" not in err


def test_the_accepted_range_is_in_the_message(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--angle", "720"])
    assert "(0, 180]" in capsys.readouterr().err


def test_module_entry_point_exits_2_without_traceback():
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, "-m", "baselines.optimal", "--angle", "0"],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2, out.stderr
    assert "argument --angle" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.skipif(not is_available(), reason=INSTALL_HINT)
def test_valid_flags_solve_and_print_the_ratio(capsys):
    assert cli.main(["--angle", "90", "--intervals", "12", "--substeps", "1"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("N=  12") and "ratio=" in line
    ratio = float(line.split("ratio=")[1].split()[0])
    assert 0.9 < ratio <= 1.0  # J = I, 90 deg about z: the optimum is a few percent faster than the eigenaxis slew
