"""Scenario suites: fixed, deterministic, versioned, and what their documentation says they are."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.suites import (
    DEFAULT_ROBUSTNESS,
    DEFAULT_SUITES,
    NEAR_PI_DEG,
    ORBITAL,
    REORIENT,
    SUITES,
    TUMBLE_RATE,
    get_suite,
    slew_suite,
)
from sc_attitude_env.core.quaternion import error_angle, krylov_to_quat

# Changing a suite must bump its version: update both numbers here together, and the README.
PINNED = {
    "paper": (2, 3, "3ee6bb72929a86ec"),
    "slew": (1, 50, "a7852710f9656750"),
    "tumble": (1, 30, "d32d262375e41c6b"),
    "orbital": (1, 24, "26a454bb1ab27a0d"),
    "inertia": (1, 30, "8e9d9ae0898fb328"),
    "authority": (1, 30, "93cfa87fe3437720"),
    "disturbance": (2, 30, "049572f1a183d36c"),
    "lag": (1, 30, "25a4e6cb07e97d5e"),
    "delay": (1, 30, "fd43afb9877fd09f"),
    "noise": (1, 30, "db2cded54cbc786d"),
    "wheels": (1, 30, "010e3323ee350bdd"),
    "fault": (2, 30, "6ebb53aa56f51adb"),
    "robust": (1, 30, "74b62d13d38cf544"),
}


@pytest.mark.parametrize("name", sorted(PINNED))
def test_suite_is_pinned(name):
    s = get_suite(name)
    version, size, fingerprint = PINNED[name]
    assert (s.version, len(s)) == (version, size)
    assert s.fingerprint() == fingerprint, (
        f"suite {name!r} changed (fingerprint {s.fingerprint()}): bump its version and update PINNED"
    )
    assert s.canonical and s.label == f"{name} v{version}"


def test_default_suites_are_known():
    assert set(SUITES) == set(PINNED)
    nominal = {n for n in SUITES if get_suite(n).group == "nominal"}
    assert set(DEFAULT_SUITES) == nominal | set(DEFAULT_ROBUSTNESS)  # the README states this choice
    assert set(DEFAULT_ROBUSTNESS) < {n for n in SUITES if get_suite(n).group == "robustness"}


@pytest.mark.parametrize("name", sorted(PINNED))
def test_suites_are_deterministic(name):
    assert get_suite(name).to_dict() == get_suite(name).to_dict()


def test_scenarios_depend_only_on_seed_and_index():
    short, full = slew_suite(7), slew_suite()
    assert [sc.to_dict() for sc in short] == [sc.to_dict() for sc in full.scenarios[:7]]
    assert not short.canonical and "7 episodes" in short.label
    other = get_suite("slew", seed=5)
    assert other.scenarios[0].options != full.scenarios[0].options and not other.canonical
    assert get_suite("slew", episodes=3).scenarios == full.scenarios[:3]


def test_bad_suite_names_and_sizes():
    with pytest.raises(ValueError, match="known suites: paper, slew, tumble, orbital"):
        get_suite("nope")
    with pytest.raises(ValueError, match="episodes"):
        get_suite("slew", episodes=0)


def test_slew_suite_content():
    s = get_suite("slew")
    names = [sc.name for sc in s]
    assert len(set(names)) == len(names)
    seeds = [sc.seed for sc in s]
    assert len(set(seeds)) == len(seeds)
    angles = np.array([math.degrees(sc.initial_error_angle()) for sc in s])
    near = np.array([sc.meta["kind"] == "near-180" for sc in s])
    assert near.sum() == 10 and np.all(near[4::5])
    assert np.all((angles[near] >= NEAR_PI_DEG[0] - 1e-9) & (angles[near] <= NEAR_PI_DEG[1] + 1e-9))
    assert angles[~near].min() < 60.0 and angles[~near].max() > 120.0  # uniform on SO(3): a spread
    long_way = [sc.meta["long_way"] for sc in s]
    assert 10 < sum(long_way) < 40  # both signs of L_S . L, so law (14) unwinds on some
    for sc in s:
        assert sc.env_id == REORIENT and sc.rest_to_rest and sc.eigenaxis_reference
        assert sc.options["rate"] == (0.0, 0.0, 0.0)
        assert sc.config["inertia"] == (40.0, 20.0, 30.0) and sc.config["max_torque"] == (1.0, 1.0, 1.0)
        assert sc.max_episode_steps == 600 and sc.config["control_dt"] == 0.2


def test_tumble_and_orbital_suite_content():
    for sc in get_suite("tumble"):
        w = np.array(sc.options["rate"])
        assert np.all(np.abs(w) <= TUMBLE_RATE) and np.linalg.norm(w) < sc.config["max_rate"]
        assert not sc.rest_to_rest
    orb = get_suite("orbital")
    assert {sc.env_id for sc in orb} == {ORBITAL}
    assert orb.scenarios[0].options["target"] == (1.0, 0.0, 0.0, 0.0)  # body on the LVLH frame
    assert all(sc.config["hold_time"] == 10.0 for sc in orb)
    assert sum(sc.rest_to_rest for sc in orb) == len(orb) // 2


def test_paper_suite_matches_spec_section_6():
    p = get_suite("paper")
    e1, e2, e3 = p.scenarios
    s3 = math.sqrt(3.0)
    assert np.allclose(e1.options["attitude"], [-s3 / 2, 0, 0, 0.5]) and e1.options["target"] == (1.0, 0.0, 0.0, 0.0)
    assert math.degrees(e1.initial_error_angle()) == pytest.approx(60.0)
    assert e1.meta["long_way"]  # law (14) turns 300 deg
    assert np.allclose(e2.options["target"], np.array([0, -math.sqrt(2), 2 * math.sqrt(2), math.sqrt(6)]) / 4)
    assert np.allclose(e3.options["attitude"], krylov_to_quat(np.radians([90.0, -90.0, 120.0])))
    assert e3.env_id == ORBITAL and e3.config["orbit_radius"] == 7_070_000.0
    for sc in p:
        assert sc.config["inertia"] == (40.0, 20.0, 40.0) and sc.config["control_dt"] == 0.05
        assert sc.config["n_substeps"] == 1 and min(sc.config["max_torque"]) >= 1e6
    assert e1.policy_kwargs["lyapunov"] == {"alpha": 5.0, "K": 30.0, "rho": 1.0}
    assert e2.policy_kwargs["unwinding"]["alpha"] == 3.0
    assert e3.policy_kwargs["orbital"]["tau"] == 40.0
    assert e3.policies == ("orbital",) and e1.policies == ("lyapunov", "unwinding")


@pytest.mark.parametrize("name", ["slew", "tumble", "orbital", "paper"])
def test_reset_reproduces_the_scenario(name):
    for sc in get_suite(name, episodes=3):
        env = sc.make_env()
        cfg = env.unwrapped.config
        assert env.spec.max_episode_steps == sc.max_episode_steps
        assert cfg.inertia == tuple(sc.config["inertia"]) and cfg.hold_time == sc.config["hold_time"]
        _, info = env.reset(seed=sc.seed, options=sc.reset_options())
        q = np.array(sc.options["attitude"])
        assert np.allclose(info["attitude"], q / np.linalg.norm(q))
        assert info["error_angle"] == pytest.approx(float(error_angle(q, sc.options["target"])), abs=1e-9)
        env.close()


def test_signed_env_kwargs_change_only_the_observation():
    sc = get_suite("paper").scenarios[0]  # E1: d0 = -sqrt(3)/2 < 0
    inv, signed = sc.make_env(), sc.make_env({"obs_mode": "signed"})
    o1, _ = inv.reset(seed=sc.seed, options=sc.reset_options())
    o2, _ = signed.reset(seed=sc.seed, options=sc.reset_options())
    assert o1[0] > 0 and o2[0] < 0 and np.allclose(o1[:4], -o2[:4], atol=1e-6)
    assert inv.unwrapped.config.replace(obs_mode="signed") == signed.unwrapped.config
