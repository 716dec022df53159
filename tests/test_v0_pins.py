"""The v0 ids' trajectories are pinned bit for bit (see ``tests/v0_pins.py``)."""

from __future__ import annotations

import json

import pytest
import v0_pins

PINS = json.loads(v0_pins.PIN_FILE.read_text())


@pytest.mark.parametrize("name", sorted(v0_pins.CASES))
def test_single_env_trajectory_pinned(name):
    env_id, kwargs = v0_pins.CASES[name]
    assert v0_pins.single_digest(env_id, kwargs) == PINS[f"single/{name}"]


@pytest.mark.parametrize("mode", ["SameStep", "NextStep"])
@pytest.mark.parametrize("name", sorted(v0_pins.CASES))
def test_vector_env_trajectory_pinned(name, mode):
    env_id, kwargs = v0_pins.CASES[name]
    assert v0_pins.vector_digest(env_id, kwargs, mode) == PINS[f"vector-{mode}/{name}"]


def test_large_vector_env_trajectory_pinned():
    got = v0_pins.vector_digest(
        *v0_pins.CASES["orbital-full"], "SameStep", n=v0_pins.LARGE_ENVS, steps=v0_pins.LARGE_STEPS
    )
    assert got == PINS["vector-large/orbital-full"]


def test_pins_cover_every_episode_end():
    """The pinned runs exercise success, failure and truncation in every single-env case."""
    for name in v0_pins.CASES:
        pin = PINS[f"single/{name}"]
        assert pin["success"] > 0 and pin["failure"] > 0 and pin["truncated"] > 0, (name, pin)
