"""The documentation's mechanical claims against the code: the README's defaults, env table and
commands, and the Robust-v0 docstring's numbers. Fast (no kernel is compiled): a change of a
default, a layout or CI's commands fails here until the docs say the same."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

import sc_attitude_env
from sc_attitude_env.envs.attitude import REORIENT_WHEELS_CONFIG, ROBUST_CONFIG, RobustEnv, observation_space
from sc_attitude_env.envs.config import AttitudeConfig, Frame

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
CI = (ROOT / ".ci" / "run").read_text()


def _one(pattern: str, text: str = README) -> re.Match:
    found = list(re.finditer(pattern, text))
    assert len(found) == 1, f"expected one match of {pattern!r} in the README, got {len(found)}"
    return found[0]


def test_readme_defaults_paragraph_matches_the_config():
    cfg = AttitudeConfig()
    m = _one(r"inertia `diag\((\d+), (\d+), (\d+)\)` kg·m²")
    assert tuple(float(x) for x in m.groups()) == cfg.inertia
    assert cfg.max_torque == (float(_one(r"per-axis torque bound (\d+) N·m").group(1)),) * 3
    m = _one(r"control step ([\d.]+) s with (\d+) RK4 sub-steps")
    assert (float(m.group(1)), int(m.group(2))) == (cfg.control_dt, cfg.n_substeps)
    assert float(_one(r"orbit radius (\d+) km").group(1)) * 1e3 == cfg.orbit_radius
    assert float(_one(r"`max_rate` ([\d.]+) rad/s").group(1)) == cfg.max_rate
    assert cfg.target is None and cfg.initial_attitude is None and cfg.initial_angle is None  # uniform on SO(3)
    assert cfg.initial_rate == 0.0  # at rest in the reference frame


def test_readme_env_table_matches_the_envs():
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `(ScAttitude/[\w-]+)` \|(.*)$", README, re.M)}
    assert set(rows) == set(sc_attitude_env.ENV_IDS)
    configs = {
        "ScAttitude/Reorient-v0": AttitudeConfig(),
        "ScAttitude/Orbital-v0": AttitudeConfig(frame=Frame.ORBITAL),
        "ScAttitude/ReorientWheels-v0": REORIENT_WHEELS_CONFIG,
    }
    for env_id, cfg in configs.items():
        assert f"`Box(-1, 1, ({observation_space(cfg).shape[0]},))`" in rows[env_id], env_id
    assert ROBUST_CONFIG.n_wheels == 4 and observation_space(ROBUST_CONFIG).shape == (7 + 4,)
    assert "as ReorientWheels-v0 (4 wheels)" in rows["ScAttitude/Robust-v0"]
    assert REORIENT_WHEELS_CONFIG.wheel_capacity == float(re.search(r"\((\d+) N·m·s each\)", README).group(1))

    cfg = AttitudeConfig()
    row = rows["ScAttitude/Reorient-v0"]
    a, b, c = cfg.reward_angle, cfg.reward_rate, cfg.reward_torque
    assert a == 1.0 and f"{b}·min(" in row and f"{c}·Σ" in row
    assert f"+{cfg.reward_success:g} on success, −{cfg.reward_failure:g} on failure" in row
    lo, hi = (float(x) for x in re.search(r"bounds `\[(-?[\d.]+), (-?[\d.]+)\]`", row).groups())
    assert lo == pytest.approx(-(a + b + c) - cfg.reward_failure) and hi == cfg.reward_success
    m = re.search(r"success \((\d+)°, ([\d.]+)°/s held (\d+) s\)", row)
    assert math.radians(float(m.group(1))) == cfg.success_angle
    assert math.radians(float(m.group(2))) == cfg.success_rate and float(m.group(3)) == cfg.hold_time
    m = re.search(r"(\d+) control steps \((\d+) s\)", row)
    assert int(m.group(1)) == sc_attitude_env.DEFAULT_MAX_EPISODE_STEPS
    assert float(m.group(2)) == pytest.approx(sc_attitude_env.DEFAULT_MAX_EPISODE_STEPS * cfg.control_dt)


def _ci_command(prefix: str) -> str:
    lines = [line.strip() for line in CI.splitlines() if line.strip().startswith(prefix)]
    assert lines, f"no {prefix!r} line in .ci/run"
    return lines[0]


def test_readme_commands_are_ci_commands():
    """The README's opening commands install as .ci/run installs and run the test command it runs."""
    test_cmd = _ci_command('python -m pytest -m "not slow"')
    torch = _ci_command("pip install -q torch").replace(" -q", "")
    project = _ci_command('pip install -q -e ".[all]"').replace(" -q", "")
    main = _one(r"```bash\n(python3 -m venv \.venv .*agents\.evaluate)\n```").group(1)
    tests = _one(r"```bash\n(python3 -m venv \.venv .*pytest.*)\n```").group(1)
    for line in (main, tests):
        assert f"&& {torch} && {project} &&" in line
    assert tests.endswith(f"&& {test_cmd}")
    assert _ci_command("python -m pytest -m slow") == "python -m pytest -m slow -q"
    assert "`python -m pytest -m slow -q`" in " ".join(README.split())  # the README's slow command, reflowed


def test_readme_python_snippets_run_from_a_checkout():
    """A snippet that makes an env names the module prefix (or imports the package) and gymnasium."""
    blocks = re.findall(r"```python\n(.*?)```", README, re.S)
    assert blocks
    for block in blocks:
        if "gym.make" not in block:
            continue
        assert "import gymnasium as gym" in block, block
        ids = re.findall(r"gym\.make(?:_vec)?\(\s*\"([^\"]+)\"", block)
        assert ids, block
        for env_id in ids:
            assert env_id.startswith("sc_attitude_env:") or "import sc_attitude_env" in block, env_id


def _e(x: float) -> str:
    """``1e-4`` as the docstring writes it."""
    return f"{x:.0e}".replace("e-0", "e-")


def test_robust_docstring_numbers_are_its_config():
    doc, cfg = RobustEnv.__doc__, ROBUST_CONFIG
    assert f"``I_w = {cfg.wheel_inertia:g}`` kg m^2" in doc and f"``u_max = {cfg.wheel_max_torque:g}`` N m" in doc
    assert f"{cfg.wheel_max_speed:g} rad/s ({cfg.wheel_capacity:g} N m s each)" in doc
    assert f"{math.degrees(cfg.wheel_pyramid_angle):.2f} deg" in doc
    sx, sy, sz = cfg.star_tracker_sigma
    assert sx == sy and f"{sx:g} arcsec per cross-boresight axis" in doc and f"{sz:g} arcsec about the boresight" in doc
    assert f"``{_e(cfg.gyro_arw)}`` rad/s^1/2" in doc and f"``{_e(cfg.gyro_rrw)}`` rad/s^3/2" in doc
    assert f"``N(0, ({_e(cfg.gyro_bias_sigma)} rad/s)^2)``" in doc
    assert f"lag ``tau = {cfg.actuator_lag:g}`` s" in doc and cfg.actuator_delay == 0
    assert cfg.disturbance_body == cfg.disturbance_reference == (0.0, 0.02)
    assert cfg.disturbance_periodic_1 == cfg.disturbance_periodic_2 == (0.0, 0.005)
    assert "biases each ``U(0, 0.02)`` N m" in doc and "``2n`` each ``U(0, 0.005)`` N m" in doc
    eps, p = cfg.inertia_uncertainty, cfg.inertia_product_uncertainty
    assert f"``U({1 - eps:g}, {1 + eps:g})``" in doc and f"``U(-{p:g}, {p:g})``" in doc
    assert f"``U({cfg.torque_authority_min:g}, 1)`` per wheel motor" in doc and cfg.wheel_capacity_min == 1.0
    assert f"up to {math.degrees(cfg.misalignment_max):g} deg" in doc
    lo, hi = cfg.fault_time
    assert f"in {cfg.fault_probability:.0%} of episodes".replace("%", " %") in doc
    assert cfg.fault_mode.value == "off" and cfg.fault_actuator is None and f"``t_f ~ U({lo:g}, {hi:g})`` s" in doc
