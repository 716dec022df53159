"""Fixed, seeded, versioned scenario suites: the episodes every policy is scored on.

A :class:`Scenario` is one fully specified episode: env id, config (the
:class:`~sc_attitude_env.envs.config.AttitudeConfig` fields that define the task, stated
explicitly so that a change of the env's defaults cannot change a suite), episode length, reset
options (initial attitude, target, initial rate), reset seed. A :class:`Suite` is a named,
versioned tuple of scenarios. Suites are generated in code from fixed seeds (NumPy's ``PCG64``
via ``default_rng([suite_seed, index])``, the same on every machine; the pinned fingerprints in
the tests would catch a change of NumPy's streams) and nothing is stored on disk. Scenario ``i``
depends only on ``(suite_seed, i)``, so the first ``n`` scenarios of a longer suite are those of
a shorter one. Floats are rounded to 12 decimals so that the suite's JSON (and
:meth:`Suite.fingerprint`) is identical everywhere.

**Changing a suite (its scenarios, config or size) requires bumping its version**;
``tests/test_suites.py`` pins each suite's version and fingerprint.

Suites (``python -m agents.evaluate --describe`` prints this as markdown):

* ``paper`` v2: the three numerical experiments of Volosov & Shevchenko (2017) (SPEC section 6) with their gains,
  no torque bound (``max_torque = 1e6`` N m), ``J = diag(40, 20, 40)``, ``control_dt = 0.05`` s,
  one RK4 step per control step.
* ``slew`` v1: 50 rest-to-rest reorientations in the inertial frame, attitude and target uniform
  on SO(3); every fifth scenario (10 of 50) is a slew of 170-179.5 deg. ``J = (40, 20, 30)``
  kg m^2, ``|M_i| <= 1`` N m, tolerance 1 deg and 0.5 deg/s held 2 s, ``control_dt = 0.2`` s,
  600 steps (120 s). Settle times are also compared with the eigenaxis minimum time.
* ``tumble`` v1: 30 episodes starting with body rates uniform per axis in +-0.25 rad/s
  (+-14.3 deg/s), random attitude and target: detumble, then acquire. Same spacecraft, 750 steps.
* ``orbital`` v1: 24 acquisitions of an LVLH-relative attitude (``Orbital-v0``, R = 7070 km,
  gravity gradient): targets cycle through 4 attitudes given by Krylov angles, random initial
  attitude, ``w_rel = 0`` or up to 0.005 rad/s per axis; the hold must last 10 s. 750 steps.
* ``inertia`` v1, ``authority`` v1 and ``disturbance`` v1 (robustness, ``group = "robustness"``): acquire and hold,
  10 rest-to-rest slews (the same in every class and severity, every fifth one of 170-179.5 deg)
  at 3 severities each; success = inside the tolerance for the whole 30 s hold window, 1000
  steps (200 s). The env runs the perturbed plant (``config``), the policy is built from the
  nominal one (``nominal_config``): ``inertia`` moments x U(1 -+ e) with products of inertia
  U(-e/4, e/4) x mean moment, e = 20/35/50 % (SPEC 8.5, redrawn until physical); ``authority``
  torque 1.0/0.5/0.3 of the commanded; ``disturbance`` v1 a constant body-fixed torque of
  2/5/10 % of the bound on every axis (random signs; the env's ``disturbance_body_bias``); v2 adds
  orbit-periodic terms at ``n`` and ``2 n`` of half that magnitude each (the env's
  ``disturbance_periodic_1/2``, random directions and phases drawn from the scenario's seed). The
  env seed of a slew is the same in every severity and class, so every policy meets the same
  conditions (paired): the same plant draws and the same sensor-noise streams.
* ``lag`` v1, ``delay`` v1, ``noise`` v1 (robustness, the same 10 slews and spacecraft):
  first-order actuator lag ``tau`` = 0.5/1/2 s (``actuator_lag``); command delay 1/2/3 control
  steps (``actuator_delay``); star tracker and MEMS gyro at the Robust-v0 numbers times 1/10/50
  (``star_tracker_sigma``, ``gyro_*``; success judged on the true state).
* ``wheels`` v1: ``ScAttitude/ReorientWheels-v0`` (3 orthogonal wheels of 8 N m s): 10 slews of
  120-179.5 deg whose bang-bang eigenaxis slew needs at least 1.1 times a wheel's capacity, from
  wheels at rest or with one wheel at 50 / 90 % of capacity.
* ``fault`` v1: a wheel fails at 30-60 % of the slew (estimated eigenaxis time): on the 4-wheel
  pyramid one wheel off or (v2) stuck at 0.2 of its torque bound (v1: 0.5, which defeated every
  policy: the stuck wheel saturates and locks the others at capacity); the hardest severity is 3 orthogonal
  wheels with one off (underactuated, ``meta["underactuated"]``).
* ``robust`` v1: ``ScAttitude/Robust-v0`` with every range of its defaults times 0.5/1/1.5 (the
  plant is drawn by the env from the scenario's seed); the policy's model is the pyramid
  spacecraft without the effects.

``inertia``, ``authority``, ``disturbance`` and ``noise`` compare the settle time with the true
plant's minimum time (a rigid body with torque bounds; for ``disturbance`` without the disturbance);
on the others the true plant (actuator dynamics, wheel capacity, faults, drawn parameters) has no
known optimum, and the report gives the settle time in seconds.

Suites are registered (:func:`register_suite`) with their size and whether the bare
``python -m agents.evaluate`` runs them (:data:`DEFAULT_SUITES`: the four nominal suites and
:data:`DEFAULT_ROBUSTNESS`, chosen to keep the main job under 2 minutes; ``--suite all`` runs every
registered suite).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sc_attitude_env.core.quaternion import (
    IDENTITY,
    axis_angle_to_quat,
    error_angle,
    krylov_to_quat,
    quat_mul,
    random_quaternion,
)
from sc_attitude_env.envs.config import Frame
from sc_attitude_env.plain import to_plain

__all__ = [
    "REORIENT",
    "ORBITAL",
    "Scenario",
    "Suite",
    "SUITES",
    "DEFAULT_SUITES",
    "DEFAULT_ROBUSTNESS",
    "SUITE_SEEDS",
    "get_suite",
    "suite_names",
    "describe_suites",
    "paper_suite",
    "slew_suite",
    "tumble_suite",
    "orbital_suite",
]

REORIENT = "ScAttitude/Reorient-v0"
ORBITAL = "ScAttitude/Orbital-v0"

_DECIMALS = 12


class FrozenDict(dict):
    """A read-only dict (hashable, picklable): the mappings of a frozen :class:`Scenario`."""

    def _readonly(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("scenario mappings are read-only; build a new Scenario instead")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _readonly  # type: ignore[assignment]

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(tuple(sorted(self.items())))

    def __reduce__(self):
        return (FrozenDict, (dict(self),))


def _freeze(value: Any) -> Any:
    """Plain, immutable, JSON-able values: arrays/lists -> tuples of floats, dicts -> read-only."""
    if isinstance(value, Mapping):
        return FrozenDict({str(k): _freeze(v) for k, v in value.items()})
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_freeze(v) for v in value)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return round(float(value), _DECIMALS)
    if hasattr(value, "value") and isinstance(value.value, str):  # enums
        return value.value
    return value


@functools.lru_cache(maxsize=256)
def _resolved_config(env_id: str, config: FrozenDict) -> Any:
    import gymnasium as gym

    import sc_attitude_env  # noqa: F401  (registers the ids)

    env = gym.make(env_id, config=to_plain(config))
    try:
        return env.unwrapped.config
    finally:
        env.close()


@dataclass(frozen=True)
class Scenario:
    """One fully specified episode.

    ``config``: :class:`AttitudeConfig` overrides of the env's default config (every field that
    defines the task is given). ``max_episode_steps``: truncation (a ``gym.make`` argument, not a
    config field). ``options``: ``env.reset(options=...)``: ``attitude`` and
    ``target`` (quaternions (4,), scalar first), ``rate`` (inertial body rate (3,) [rad/s]) or
    ``relative_rate`` (relative to the reference frame). ``seed``: ``env.reset(seed=...)``.
    ``policy_kwargs``: per-policy gain overrides (``{"lyapunov": {"alpha": 5.0}}``) that the
    baseline factories pass to ``from_env``. ``policies``: if not None, only these registered
    policy names are scored on this scenario (others are "n/a"). ``rest_to_rest``: starts at rest
    relative to the reference frame. ``eigenaxis_reference``: the settle time is compared with
    the minimum time of the shortest eigenaxis slew (bounded-torque rest-to-rest slews only).
    ``meta``: descriptive numbers (not used by the harness).
    """

    name: str
    env_id: str
    config: Mapping[str, Any]
    options: Mapping[str, Any]
    seed: int
    max_episode_steps: int = 500
    policy_kwargs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    policies: tuple[str, ...] | None = None
    rest_to_rest: bool = False
    eigenaxis_reference: bool = False
    meta: Mapping[str, Any] = field(default_factory=dict)
    nominal_config: Mapping[str, Any] | None = None
    """The config the policy is built from (what the controller believes), when it differs from
    the env's ``config`` (the true, perturbed plant); None: the same as ``config``."""

    def __post_init__(self) -> None:
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731  (frozen dataclass)
        for name in ("config", "options", "policy_kwargs", "meta"):
            put(name, _freeze(getattr(self, name)))
        if self.nominal_config is not None:
            put("nominal_config", _freeze(self.nominal_config))
        if self.policies is not None:
            put("policies", tuple(str(p) for p in self.policies))
        put("seed", int(self.seed))
        put("max_episode_steps", int(self.max_episode_steps))
        if self.max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {self.max_episode_steps}")

    @property
    def frame(self) -> Frame:
        """The reference frame of the task (:class:`~sc_attitude_env.envs.config.Frame`)."""
        return Frame.ORBITAL if self.env_id == ORBITAL else Frame(self.config.get("frame", Frame.INERTIAL.value))

    @property
    def perturbed(self) -> bool:
        """True if the env's plant differs from the model the policy is built from."""
        return self.nominal_config is not None

    def env_kwargs(self, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Config overrides for ``gym.make(env_id, config=...)``, updated by ``extra``
        (a policy's ``required_env_kwargs``, e.g. ``{"obs_mode": "signed"}``)."""
        kw = to_plain(self.config)
        kw.update(extra or {})
        return kw

    def reset_options(self) -> dict[str, Any]:
        """``options`` for ``env.reset`` as NumPy arrays."""
        return {k: np.asarray(v, dtype=np.float64) for k, v in self.options.items()}

    def make_env(self, extra: Mapping[str, Any] | None = None):
        """A fresh env for this scenario (config updated by ``extra``), not yet reset."""
        import gymnasium as gym

        import sc_attitude_env  # noqa: F401  (registers the ids)

        return gym.make(self.env_id, config=self.env_kwargs(extra), max_episode_steps=self.max_episode_steps)

    def nominal_env_kwargs(self, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Config overrides of the nominal model (what the policy is built from), updated by ``extra``."""
        kw = to_plain(self.config if self.nominal_config is None else self.nominal_config)
        kw.update(extra or {})
        return kw

    def make_nominal_env(self, extra: Mapping[str, Any] | None = None):
        """An env with the nominal config: what a policy is built from (``from_env``); never stepped."""
        import gymnasium as gym

        import sc_attitude_env  # noqa: F401  (registers the ids)

        return gym.make(self.env_id, config=self.nominal_env_kwargs(extra), max_episode_steps=self.max_episode_steps)

    def true_config(self) -> Any:
        """The env's resolved config (the true plant), as ``env.unwrapped.config``."""
        return _resolved_config(self.env_id, FrozenDict(self.config))

    def initial_error_angle(self) -> float:
        """Initial error angle [rad] in [0, pi] (the shortest rotation to the target)."""
        return float(error_angle(self.options["attitude"], self.options["target"]))

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "env_id": self.env_id,
            "config": to_plain(self.config),
            "options": to_plain(self.options),
            "seed": self.seed,
            "max_episode_steps": self.max_episode_steps,
            "policy_kwargs": to_plain(self.policy_kwargs),
            "policies": None if self.policies is None else list(self.policies),
            "rest_to_rest": self.rest_to_rest,
            "eigenaxis_reference": self.eigenaxis_reference,
            "meta": to_plain(self.meta),
            **({} if self.nominal_config is None else {"nominal_config": to_plain(self.nominal_config)}),
        }


@dataclass(frozen=True)
class Suite:
    """A named, versioned list of scenarios. ``showcase``: the scenario(s) drawn in the plots."""

    name: str
    version: int
    description: str
    scenarios: tuple[Scenario, ...]
    showcase: str | tuple[str, ...]
    seed: int | None = None
    canonical: bool = True
    """False when built with a non-default seed or size (results then carry that in the label)."""
    group: str = "nominal"
    """``"nominal"`` or ``"robustness"`` (perturbed plants, acquire and hold: reported per severity)."""

    def __len__(self) -> int:
        return len(self.scenarios)

    def __iter__(self):
        return iter(self.scenarios)

    @property
    def label(self) -> str:
        """``"slew v1"``, or ``"slew v1 (seed 7, 5 episodes)"`` for a non-canonical build."""
        base = f"{self.name} v{self.version}"
        return base if self.canonical else f"{base} (seed {self.seed}, {len(self)} episodes)"

    def scenario(self, name: str) -> Scenario:
        for sc in self.scenarios:
            if sc.name == name:
                return sc
        raise KeyError(f"suite {self.name!r} has no scenario {name!r}")

    def severities(self) -> list[str]:
        """The severity labels of a robustness suite in increasing order (``meta["level"]``); empty otherwise."""
        levels = {sc.meta["level"]: sc.meta["severity"] for sc in self.scenarios if "level" in sc.meta}
        return [levels[k] for k in sorted(levels)]

    def showcase_scenarios(self) -> list[Scenario]:
        """The showcase scenarios present in the suite, or the first scenario if a truncated suite lost them."""
        wanted = (self.showcase,) if isinstance(self.showcase, str) else tuple(self.showcase)
        found = [sc for sc in self.scenarios if sc.name in wanted]
        return found or list(self.scenarios[:1])

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "version": self.version,
            "seed": self.seed,
            "canonical": self.canonical,
            "description": self.description,
            "showcase": self.showcase if isinstance(self.showcase, str) else list(self.showcase),
            "scenarios": [sc.to_dict() for sc in self.scenarios],
            **({} if self.group == "nominal" else {"group": self.group}),
        }

    def fingerprint(self) -> str:
        """SHA-256 (first 16 hex digits) of the suite's canonical JSON: equal on every machine."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


# --- the spacecraft and task the suites share -------------------------------------------------

SPACECRAFT = {
    "inertia": (40.0, 20.0, 30.0),  # kg m^2, principal axes
    "max_torque": (1.0, 1.0, 1.0),  # N m per axis
    "control_dt": 0.2,  # s
    "n_substeps": 2,
    "max_rate": 1.0,  # rad/s (failure bound, observation scale)
    "success_angle": math.radians(1.0),
    "success_rate": math.radians(0.5),
    "hold_time": 2.0,  # s
}
"""Realistic defaults of the ``slew``, ``tumble`` and ``orbital`` suites (Reorient-v0 defaults)."""

SUITE_SEEDS = {"slew": 1001, "tumble": 2002, "orbital": 3003, "paper": 0}
"""Canonical generation seeds (``paper`` has no random draw)."""

SLEW_SIZE, TUMBLE_SIZE, ORBITAL_SIZE = 50, 30, 24
TUMBLE_RATE = 0.25  # rad/s, per-axis bound of the initial rate (max |w| = 0.43 < max_rate)
NEAR_PI_EVERY = 5  # every 5th slew is near 180 deg
NEAR_PI_DEG = (170.0, 179.5)
ORBITAL_TARGETS_DEG = ((0.0, 0.0, 0.0), (90.0, 0.0, 0.0), (0.0, 30.0, 0.0), (45.0, -20.0, 60.0))
"""LVLH-relative targets (Krylov angles v, g, p [deg]); the first is the body on the orbital frame."""
ORBITAL_RATE = 0.005  # rad/s, per-axis bound of the initial w_rel on odd scenarios


def _unit_s3(rng: np.random.Generator) -> np.ndarray:
    """Uniform on S^3 (both signs of the quaternion, so ``d0 = L_S . L`` has either sign)."""
    q = rng.standard_normal(4)
    return q / np.linalg.norm(q)


def _unit_vector(rng: np.random.Generator) -> np.ndarray:
    v = rng.standard_normal(3)
    return v / np.linalg.norm(v)


def _meta(q: np.ndarray, target: np.ndarray, **more: Any) -> dict[str, Any]:
    return {
        "initial_error_deg": math.degrees(float(error_angle(q, target))),
        "long_way": bool(np.dot(q, target) < 0.0),  # the unwinding law (14) turns 2 pi - angle
        **more,
    }


def slew_suite(n: int = SLEW_SIZE, seed: int | None = None) -> Suite:
    """Rest-to-rest slews: attitude and target uniform on SO(3), every 5th one of 170-179.5 deg."""
    base = SUITE_SEEDS["slew"] if seed is None else int(seed)
    config = {"frame": "inertial", **SPACECRAFT}
    scenarios = []
    for i in range(n):
        rng = np.random.default_rng([base, i])
        target = random_quaternion(rng)
        if i % NEAR_PI_EVERY == NEAR_PI_EVERY - 1:
            angle = math.radians(rng.uniform(*NEAR_PI_DEG))
            q = quat_mul(target, axis_angle_to_quat(_unit_vector(rng), angle))  # L = L_S (x) d
            if rng.random() < 0.5:
                q = -q
            kind = "near-180"
        else:
            q = _unit_s3(rng)
            kind = "uniform"
        scenarios.append(
            Scenario(
                name=f"slew-{i:03d}",
                env_id=REORIENT,
                config=config,
                options={"attitude": q, "target": target, "rate": (0.0, 0.0, 0.0)},
                seed=base * 1000 + i,
                max_episode_steps=600,
                rest_to_rest=True,
                eigenaxis_reference=True,
                meta=_meta(q, target, kind=kind),
            )
        )
    canonical = seed is None and n == SLEW_SIZE
    showcase = f"slew-{NEAR_PI_EVERY - 1:03d}"  # the first near-180 deg slew
    return Suite(
        "slew",
        1,
        "rest-to-rest slews to targets uniform on SO(3) (1 in 5 of 170-179.5 deg)",
        tuple(scenarios),
        showcase,
        base,
        canonical,
    )


def tumble_suite(n: int = TUMBLE_SIZE, seed: int | None = None) -> Suite:
    """Detumble and acquire: initial rates uniform per axis in +-0.25 rad/s, random attitude/target."""
    base = SUITE_SEEDS["tumble"] if seed is None else int(seed)
    config = {"frame": "inertial", **SPACECRAFT}
    scenarios = []
    for i in range(n):
        rng = np.random.default_rng([base, i])
        target = random_quaternion(rng)
        q = _unit_s3(rng)
        w = rng.uniform(-TUMBLE_RATE, TUMBLE_RATE, 3)
        scenarios.append(
            Scenario(
                name=f"tumble-{i:03d}",
                env_id=REORIENT,
                config=config,
                options={"attitude": q, "target": target, "rate": w},
                seed=base * 1000 + i,
                max_episode_steps=750,
                meta=_meta(q, target, initial_rate_deg_s=math.degrees(float(np.linalg.norm(w)))),
            )
        )
    canonical = seed is None and n == TUMBLE_SIZE
    return Suite(
        "tumble",
        1,
        "detumble from rates up to 0.25 rad/s per axis, then acquire a random target",
        tuple(scenarios),
        "tumble-000",
        base,
        canonical,
    )


def orbital_suite(n: int = ORBITAL_SIZE, seed: int | None = None) -> Suite:
    """Acquire and hold LVLH-relative targets (gravity gradient on), random initial attitude."""
    base = SUITE_SEEDS["orbital"] if seed is None else int(seed)
    config = {
        "frame": "orbital",
        **SPACECRAFT,
        "hold_time": 10.0,
        "orbit_radius": 7_070_000.0,
        "gravity_gradient": True,
    }
    scenarios = []
    for i in range(n):
        rng = np.random.default_rng([base, i])
        target_deg = ORBITAL_TARGETS_DEG[i % len(ORBITAL_TARGETS_DEG)]
        target = krylov_to_quat(np.radians(target_deg))
        q = _unit_s3(rng)
        w_rel = rng.uniform(-ORBITAL_RATE, ORBITAL_RATE, 3) if i % 2 else np.zeros(3)
        scenarios.append(
            Scenario(
                name=f"orbital-{i:03d}",
                env_id=ORBITAL,
                config=config,
                options={"attitude": q, "target": target, "relative_rate": w_rel},
                seed=base * 1000 + i,
                max_episode_steps=750,
                rest_to_rest=not i % 2,
                meta=_meta(q, target, target_krylov_deg=target_deg),
            )
        )
    canonical = seed is None and n == ORBITAL_SIZE
    return Suite(
        "orbital",
        1,
        "acquire and hold (10 s) an LVLH-relative attitude with gravity gradient",
        tuple(scenarios),
        "orbital-000",
        base,
        canonical,
    )


PAPER_CONFIG = {
    "inertia": (40.0, 20.0, 40.0),  # Volosov & Shevchenko 2017, section 6
    "max_torque": (1.0e6, 1.0e6, 1.0e6),  # "no torque bound"
    "control_dt": 0.05,  # the paper's RK4 step
    "n_substeps": 1,
    "max_rate": 1.0,
    "success_angle": math.radians(1.0),
    "success_rate": math.radians(0.5),
    "hold_time": 2.0,
}
PAPER_LYAPUNOV = ("lyapunov", "unwinding")


def paper_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """The experiments E1-E3 of Volosov & Shevchenko (2017) (SPEC section 6) with the paper's gains.

    ``n`` keeps the first ``n`` experiments; ``seed`` is accepted for symmetry and ignored (the
    experiments have no random draw).
    """
    s3 = math.sqrt(3.0)
    e1_q = np.array([-s3 / 2.0, 0.0, 0.0, 0.5])  # 300 deg about z
    e2_target = krylov_to_quat(np.radians([90.0, 60.0, 120.0]))  # = (0, -sqrt2, 2 sqrt2, sqrt6)/4
    e3_q = krylov_to_quat(np.radians([90.0, -90.0, 120.0]))
    gains_e1 = {"alpha": 5.0, "K": 30.0, "rho": 1.0}
    gains_e2 = {"alpha": 3.0, "K": 30.0, "rho": 1.0}
    inertial = {"frame": "inertial", **PAPER_CONFIG}
    orbital = {"frame": "orbital", **PAPER_CONFIG, "orbit_radius": 7_070_000.0, "gravity_gradient": True}
    scenarios = (
        Scenario(
            "E1",
            REORIENT,
            inertial,
            {"attitude": e1_q, "target": IDENTITY, "rate": (0.0, 0.0, 0.0)},
            1,
            4000,  # 200 s
            policy_kwargs={p: gains_e1 for p in PAPER_LYAPUNOV},
            policies=PAPER_LYAPUNOV,
            rest_to_rest=True,
            meta=_meta(e1_q, IDENTITY, experiment="Volosov & Shevchenko 2017, E1: 300 deg about z"),
        ),
        Scenario(
            "E2",
            REORIENT,
            inertial,
            {"attitude": IDENTITY, "target": e2_target, "rate": (0.0, 0.0, 0.0)},
            2,
            4000,
            policy_kwargs={p: gains_e2 for p in PAPER_LYAPUNOV},
            policies=PAPER_LYAPUNOV,
            rest_to_rest=True,
            meta=_meta(IDENTITY, e2_target, experiment="Volosov & Shevchenko 2017, E2: Krylov (90, 60, 120) deg"),
        ),
        Scenario(
            "E3",
            ORBITAL,
            orbital,
            {"attitude": e3_q, "target": IDENTITY, "rate": (0.0, 0.0, 0.0)},
            3,
            8000,  # 400 s
            policy_kwargs={"orbital": {"tau": 40.0, "gain": 1.0}},
            policies=("orbital",),
            meta=_meta(
                e3_q,
                IDENTITY,
                experiment="Volosov & Shevchenko 2017, E3: orbital, Krylov (90, -90, 120) deg, w0 = 0",
            ),
        ),
    )
    canonical = n is None or n >= len(scenarios)
    if n is not None:
        scenarios = scenarios[: max(0, int(n))]
    return Suite(
        "paper",
        2,
        "the experiments E1-E3 of Volosov & Shevchenko (2017): no torque bound, the paper's gains",
        scenarios,
        ("E1", "E3"),
        SUITE_SEEDS["paper"],
        canonical,
    )


# --- robustness suites: acquire and hold on a perturbed plant --------------------------------

ROBUST_HOLD = 30.0
"""Hold window of the robustness suites [s]: success = inside the tolerance for 30 s without a break."""
ROBUST_STEPS = 1000
"""Episode length of the robustness suites (200 s at 0.2 s): slow enough laws on a weak actuator finish."""
ROBUST_SLEWS = 10
"""Slews per severity (the same attitudes and targets at every severity and in every class)."""
ROBUST_SEED = 4004
ROBUST_CLASSES = ("inertia", "authority", "disturbance", "lag", "delay", "noise", "wheels", "fault", "robust")
"""Perturbation classes in report order; the index seeds each class's draws (stable as classes are added)."""
INERTIA_SEVERITIES = (0.20, 0.35, 0.50)
"""Inertia class: principal moments scaled by U(1-e, 1+e) per axis, products of inertia U(-e/4, e/4)
times the mean moment (SPEC 8.5), redrawn until physical."""
DISTURBANCE_SEVERITIES = (0.02, 0.05, 0.10)
"""Disturbance class: a constant body-fixed torque of this fraction of the bound on every axis
(random signs per slew, ``|M_d| = s sqrt(3) M_max``), the env's ``disturbance_body_bias``."""
AUTHORITY_SEVERITIES = (1.0, 0.5, 0.3)
"""Authority class: every axis delivers this fraction of the commanded torque (``max_torque``)."""


def _physical_inertia(J: np.ndarray) -> bool:
    """Positive definite with principal moments satisfying the triangle inequalities."""
    if not np.allclose(J, J.T):
        return False
    ev = np.linalg.eigvalsh(J)
    return bool(ev[0] > 0.0 and ev[2] <= ev[0] + ev[1])


def perturbed_inertia(nominal: Any, eps: float, rng: np.random.Generator) -> np.ndarray:
    """A (3, 3) inertia drawn around the principal ``nominal`` moments (SPEC 8.5): moments scaled
    by ``U(1 - eps, 1 + eps)``, products of inertia ``U(-eps/4, eps/4) * mean moment``; redrawn
    until positive definite and triangle-satisfying."""
    j = np.asarray(nominal, dtype=np.float64)
    p = eps / 4.0
    for _ in range(1000):
        J = np.diag(j * rng.uniform(1.0 - eps, 1.0 + eps, 3))
        off = rng.uniform(-p, p, 3) * float(np.mean(j))
        J[0, 1] = J[1, 0] = off[0]
        J[0, 2] = J[2, 0] = off[1]
        J[1, 2] = J[2, 1] = off[2]
        if _physical_inertia(J):
            return J
    raise RuntimeError(f"no physical inertia drawn around {nominal} with eps = {eps}")  # pragma: no cover


def _robust_slew(base: int, i: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Attitude, target and kind of robustness slew ``i`` (every 5th one of 170-179.5 deg)."""
    rng = np.random.default_rng([base, i])
    target = random_quaternion(rng)
    if i % NEAR_PI_EVERY == NEAR_PI_EVERY - 1:
        angle = math.radians(rng.uniform(*NEAR_PI_DEG))
        q = quat_mul(target, axis_angle_to_quat(_unit_vector(rng), angle))
        return (-q if rng.random() < 0.5 else q), target, "near-180"
    return _unit_s3(rng), target, "uniform"


def _robustness_suite(
    cls: str,
    version: int,
    description: str,
    severities: tuple[Any, ...],
    labels: tuple[str, ...],
    display: tuple[str, ...],
    perturb: Any,
    n: int | None,
    seed: int | None,
    *,
    env_id: str = REORIENT,
    base_config: Mapping[str, Any] | None = None,
    slew: Any = None,
    reference: bool = True,
    meta: Any = None,
) -> Suite:
    """Scenario ``j`` is slew ``j // S`` at severity ``j % S`` (``S`` severities, so the first
    ``n`` scenarios cover every severity); ``labels`` go into the scenario names, ``display`` into
    ``meta["severity"]``. ``perturb(config, severity, rng, q, target)`` gives the true plant, or
    ``(true, nominal)`` when the policy's model differs from ``base_config`` (default: the
    ``SPACECRAFT`` with a 30 s hold); the policy's model is the nominal config. ``slew(base, i)``
    gives slew ``i`` (default: :func:`_robust_slew`, the same in every class); ``reference``: the
    settle time is compared with the true plant's minimum time (only where the true plant is a
    rigid body with torque bounds); ``meta(k)``: more per-severity ``meta``."""
    base = ROBUST_SEED if seed is None else int(seed)
    size = ROBUST_SLEWS * len(severities)
    n = size if n is None else int(n)
    nominal = (
        dict(base_config) if base_config is not None else {"frame": "inertial", **SPACECRAFT, "hold_time": ROBUST_HOLD}
    )
    slew = _robust_slew if slew is None else slew
    scenarios = []
    for j in range(n):
        i, k = divmod(j, len(severities))
        q, target, kind = slew(base, i)
        rng = np.random.default_rng([base, ROBUST_CLASSES.index(cls) + 1, k, i])
        out = perturb(dict(nominal), severities[k], rng, q, target)
        true, model = out if isinstance(out, tuple) else (out, nominal)
        scenarios.append(
            Scenario(
                name=f"{cls}-{labels[k]}-{i:03d}",
                env_id=env_id,
                config=true,
                options={"attitude": q, "target": target, "rate": (0.0, 0.0, 0.0)},
                seed=base * 1000 + i,  # the same env seed at every severity and in every class
                max_episode_steps=ROBUST_STEPS,
                rest_to_rest=True,
                eigenaxis_reference=reference,
                nominal_config=None if _freeze(true) == _freeze(model) else model,
                meta=_meta(
                    q,
                    target,
                    kind=kind,
                    perturbation=cls,
                    severity=display[k],
                    level=k,
                    **({} if meta is None else meta(k)),
                ),
            )
        )
    return Suite(
        cls,
        version,
        description,
        tuple(scenarios),
        f"{cls}-{labels[-1]}-004",  # the first near-180 deg slew at the worst severity
        base,
        seed is None and n == size,
        "robustness",
    )


def _perturb_inertia(config: dict, eps: float, rng: np.random.Generator, *slew: Any) -> dict:
    return {**config, "inertia": perturbed_inertia(config["inertia"], eps, rng)}


def _perturb_authority(config: dict, a: float, rng: np.random.Generator, *slew: Any) -> dict:
    if a == 1.0:
        return config
    return {**config, "max_torque": tuple(a * np.asarray(config["max_torque"], dtype=np.float64))}


def _perturb_disturbance(config: dict, s: float, rng: np.random.Generator, *slew: Any) -> dict:
    signs = np.where(rng.random(3) < 0.5, -1.0, 1.0)
    bound = float(np.max(config["max_torque"]))
    return {
        **config,
        "disturbance_body_bias": tuple(s * signs * np.asarray(config["max_torque"], dtype=np.float64)),
        # orbit-periodic part (SPEC 8.3): c_1 sin(n t + phi_1) + c_2 sin(2 n t + phi_2), |c_k| = s/2
        # of the bound each, random directions and phases drawn by the env from the scenario's seed
        "disturbance_periodic_1": (0.5 * s * bound, 0.5 * s * bound),
        "disturbance_periodic_2": (0.5 * s * bound, 0.5 * s * bound),
    }


def inertia_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) with the inertia off by +-20/35/50 % and products of inertia; the
    policy is built from the nominal inertia."""
    return _robustness_suite(
        "inertia",
        1,
        "acquire and hold 30 s; true inertia +-20/35/50 % per moment with products of inertia, policy "
        "built from the nominal one",
        INERTIA_SEVERITIES,
        ("20", "35", "50"),
        ("±20%", "±35%", "±50%"),
        _perturb_inertia,
        n,
        seed,
    )


def authority_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) with the actuator delivering 1.0/0.5/0.3 of the commanded torque."""
    return _robustness_suite(
        "authority",
        1,
        "acquire and hold 30 s; actuator torque 1.0/0.5/0.3 of the command, policy built from the nominal bound",
        AUTHORITY_SEVERITIES,
        ("1.0", "0.5", "0.3"),
        ("×1.0", "×0.5", "×0.3"),
        _perturb_authority,
        n,
        seed,
    )


def disturbance_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) under a constant body-fixed torque of 2/5/10 % of the bound on every
    axis plus orbit-periodic terms at ``n`` and ``2 n`` of half that each (the policy's model has none)."""
    return _robustness_suite(
        "disturbance",
        2,
        "acquire and hold 30 s; constant body-fixed disturbance of 2/5/10 % of the bound on every axis "
        "plus orbit-periodic terms (orbit rate n and 2n, each half that, random directions and phases), "
        "policy built without them",
        DISTURBANCE_SEVERITIES,
        ("2", "5", "10"),
        ("2%", "5%", "10%"),
        _perturb_disturbance,
        n,
        seed,
    )


# --- actuator dynamics and sensors (the Reorient-v0 spacecraft, torquers) ---------------------------

LAG_SEVERITIES = (0.5, 1.0, 2.0)
"""Lag class: first-order actuator lag ``tau`` [s] (the env's ``actuator_lag``) on every axis."""
DELAY_SEVERITIES = (1, 2, 3)
"""Delay class: pure command delay [control steps of 0.2 s] (the env's ``actuator_delay``)."""
NOISE_SEVERITIES = (1.0, 10.0, 50.0)
"""Noise class: the Robust-v0 sensors (MEMS grade, :data:`MEMS_SENSORS`) times 1, 10 and 50."""
MEMS_SENSORS = {
    "star_tracker_sigma": (10.0, 10.0, 50.0),  # arcsec: cross-boresight x, y; boresight z
    "gyro_arw": 1e-4,  # rad/s^(1/2)
    "gyro_rrw": 1e-6,  # rad/s^(3/2)
    "gyro_bias_sigma": 1e-4,  # rad/s (about 20 deg/h)
}
"""The sensor numbers of ``ScAttitude/Robust-v0`` (SPEC 8.4), stated here so that a change of the
env's defaults cannot change the suite (``tests/test_suites.py`` checks they agree)."""


def _perturb_lag(config: dict, tau: float, rng: np.random.Generator, *slew: Any) -> dict:
    return {**config, "actuator_lag": float(tau)}


def _perturb_delay(config: dict, k: int, rng: np.random.Generator, *slew: Any) -> dict:
    return {**config, "actuator_delay": int(k)}


def _perturb_noise(config: dict, m: float, rng: np.random.Generator, *slew: Any) -> dict:
    return {
        **config,
        "star_tracker_sigma": tuple(m * np.asarray(MEMS_SENSORS["star_tracker_sigma"])),
        **{k: m * MEMS_SENSORS[k] for k in ("gyro_arw", "gyro_rrw", "gyro_bias_sigma")},
    }


def lag_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) with a first-order actuator lag of 0.5/1/2 s the policy does not model."""
    return _robustness_suite(
        "lag",
        1,
        "acquire and hold 30 s; first-order actuator lag tau = 0.5/1/2 s on every axis, policy built without it",
        LAG_SEVERITIES,
        ("0.5", "1", "2"),
        ("τ 0.5 s", "τ 1 s", "τ 2 s"),
        _perturb_lag,
        n,
        seed,
        reference=False,  # the actuator is no longer a torque source: no rigid-body optimum applies
    )


def delay_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) with the command delayed 1/2/3 control steps (0.2-0.6 s)."""
    return _robustness_suite(
        "delay",
        1,
        "acquire and hold 30 s; command delayed 1/2/3 control steps (0.2/0.4/0.6 s), policy built without it",
        DELAY_SEVERITIES,
        ("1", "2", "3"),
        ("1 step", "2 steps", "3 steps"),
        _perturb_delay,
        n,
        seed,
        reference=False,
    )


def noise_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) from a star tracker and a MEMS gyro (the Robust-v0 numbers) times 1/10/50;
    success is judged on the true attitude and rate."""
    return _robustness_suite(
        "noise",
        1,
        "acquire and hold 30 s measured by a star tracker (10, 10, 50 arcsec) and a MEMS gyro (ARW 1e-4 "
        "rad/s^1/2, RRW 1e-6 rad/s^3/2, bias 1e-4 rad/s: the Robust-v0 sensors) times 1/10/50; success on "
        "the true state",
        NOISE_SEVERITIES,
        ("1x", "10x", "50x"),
        ("MEMS ×1", "MEMS ×10", "MEMS ×50"),
        _perturb_noise,
        n,
        seed,
    )


# --- reaction wheels and their faults ----------------------------------------------------------------

REORIENT_WHEELS = "ScAttitude/ReorientWheels-v0"
ROBUST = "ScAttitude/Robust-v0"
WHEELS = {"wheel_inertia": 0.02, "wheel_max_speed": 400.0, "wheel_max_torque": 1.0}
"""The wheels of ReorientWheels-v0 and Robust-v0: ``I_w`` [kg m^2], ``Omega_max`` [rad/s], ``u_max``
[N m]: a capacity of 8 N m s each."""
WHEEL_CAPACITY = WHEELS["wheel_inertia"] * WHEELS["wheel_max_speed"]
WHEELS_SEVERITIES = (0.0, 0.5, 0.9)
"""Wheels class: slews that need more than a wheel's capacity, starting with one wheel (random
wheel and sign) at this fraction of its capacity and the others at rest (so that the total momentum
fits every attitude at rest)."""
WHEELS_BINDING = 1.1
"""A wheels-class slew needs at least this many times a wheel's capacity (the estimate below)."""
WHEELS_ANGLE_DEG = (120.0, 179.5)
FAULT_SEVERITIES = ("off", "stuck", "underactuated")
"""Fault class: one wheel of the 4-wheel pyramid off (zero torque) or stuck (0.2 of its torque bound)
mid-slew; the hardest: three orthogonal wheels with one off (underactuated about that axis)."""
FAULT_STUCK_LEVEL = 0.2
"""Torque of the stuck wheel over its bound. v1 had 0.5: the wheel saturates within the episode and
with it the other three (the pyramid's null-space state at capacity), so no policy recovered (0 %
for all, measured): a class whose middle severity nobody can pass grades nothing. At 0.2 the
measured spread is wide (ppo-reorient-fast 70 %, the classical laws 0 %)."""
FAULT_WINDOW = (0.3, 0.6)
"""The fault strikes at this fraction (uniform) of the slew's time estimate (mid-slew)."""
ROBUST_SEVERITIES = (0.5, 1.0, 1.5)
"""Robust class: every range of the Robust-v0 defaults (:data:`ROBUST_DEFAULTS`) times 0.5/1/1.5."""
ROBUST_DEFAULTS = {
    "star_tracker_sigma": (10.0, 10.0, 50.0),
    "gyro_arw": 1e-4,
    "gyro_rrw": 1e-6,
    "gyro_bias_sigma": 1e-4,
    "actuator_lag": 0.2,
    "disturbance_body": (0.0, 0.02),
    "disturbance_reference": (0.0, 0.02),
    "disturbance_periodic_1": (0.0, 0.005),
    "disturbance_periodic_2": (0.0, 0.005),
    "inertia_uncertainty": 0.2,
    "inertia_product_uncertainty": 0.05,
    "torque_authority_min": 0.7,
    "misalignment_max": math.radians(0.5),
    "fault_probability": 0.1,
    "fault_mode": "off",
    "fault_time": (0.0, 50.0),
}
"""The effects of ``ScAttitude/Robust-v0`` (its default config, stated here so that a change of the
env's defaults cannot change the suite; ``tests/test_suites.py`` checks they agree)."""
EFFECTS_OFF = {
    "star_tracker_sigma": (0.0, 0.0, 0.0),
    "gyro_arw": 0.0,
    "gyro_rrw": 0.0,
    "gyro_bias_sigma": 0.0,
    "actuator_lag": 0.0,
    "disturbance_body": (0.0, 0.0),
    "disturbance_reference": (0.0, 0.0),
    "disturbance_periodic_1": (0.0, 0.0),
    "disturbance_periodic_2": (0.0, 0.0),
    "inertia_uncertainty": 0.0,
    "inertia_product_uncertainty": 0.0,
    "torque_authority_min": 1.0,
    "misalignment_max": 0.0,
    "fault_probability": 0.0,
}
"""Every effect of :data:`ROBUST_DEFAULTS` off: the nominal model on the Robust-v0 id."""


def _accel_estimate(axis: np.ndarray) -> tuple[np.ndarray, float]:
    """``(|J_i e_i|, phi''_max)`` of an eigenaxis slew about body ``axis`` at the SPACECRAFT torque
    bound, without the gyroscopic term: the most constraining axis saturates."""
    jn = np.asarray(SPACECRAFT["inertia"]) * np.abs(axis)
    mt = np.asarray(SPACECRAFT["max_torque"])
    return jn, float(np.min(mt[jn > 0] / jn[jn > 0]))


def wheel_need(q: Any, target: Any) -> float:
    """Peak momentum [N m s] one body-axis wheel must store on the bang-bang eigenaxis slew
    ``q -> target`` at the torque bound, without the gyroscopic term (Petrov, Bodner & Alekseev
    1970, its classical limit): ``max_i |J_i e_i| sqrt(phi phi''_max)``."""
    d = quat_mul(np.array([q[0], -q[1], -q[2], -q[3]]), np.asarray(target, dtype=np.float64))
    v = np.asarray(d[1:], dtype=np.float64)
    s = float(np.linalg.norm(v))
    if s == 0.0:
        return 0.0
    angle = float(error_angle(q, target))
    jn, acc = _accel_estimate(v / s)
    return float(np.max(jn) * math.sqrt(angle * acc))


def slew_time_estimate(q: Any, target: Any) -> float:
    """Rest-to-rest eigenaxis slew time [s] ``2 sqrt(phi / phi''_max)`` (no gyroscopic term)."""
    d = quat_mul(np.array([q[0], -q[1], -q[2], -q[3]]), np.asarray(target, dtype=np.float64))
    v = np.asarray(d[1:], dtype=np.float64)
    s = float(np.linalg.norm(v))
    if s == 0.0:
        return 0.0
    _, acc = _accel_estimate(v / s)
    return 2.0 * math.sqrt(float(error_angle(q, target)) / acc)


def _binding_slew(base: int, i: int) -> tuple[np.ndarray, np.ndarray, str]:
    """Slew ``i`` of the wheels class: 120-179.5 deg about a random axis, redrawn until one
    body-axis wheel must store at least 1.1 times its capacity (:func:`wheel_need`)."""
    rng = np.random.default_rng([base, ROBUST_CLASSES.index("wheels") + 1, 99, i])
    for _ in range(10_000):
        target = random_quaternion(rng)
        angle = math.radians(rng.uniform(*WHEELS_ANGLE_DEG))
        q = quat_mul(target, axis_angle_to_quat(_unit_vector(rng), angle))
        q = -q if rng.random() < 0.5 else q
        if wheel_need(q, target) >= WHEELS_BINDING * WHEEL_CAPACITY:
            return q, target, "capacity-binding"
    raise RuntimeError("no capacity-binding slew drawn")  # pragma: no cover


def _wheel_config(layout: str) -> dict[str, Any]:
    """The SPACECRAFT with a 30 s hold on ``layout`` wheels (``wheel_axes`` None: the layout's own,
    not the env default's)."""
    return {
        "frame": "inertial",
        **SPACECRAFT,
        "hold_time": ROBUST_HOLD,
        "wheels": layout,
        "wheel_axes": None,
        "wheel_initial_momentum": 0.0,
        **WHEELS,
    }


def _perturb_wheels(config: dict, f: float, rng: np.random.Generator, *slew: Any) -> dict:
    h0 = np.zeros(3)
    k = int(rng.integers(3))
    h0[k] = (1.0 if rng.random() < 0.5 else -1.0) * f * WHEEL_CAPACITY
    return config if f == 0.0 else {**config, "wheel_initial_momentum": tuple(h0)}


def _perturb_fault(config: dict, mode: str, rng: np.random.Generator, q: Any, target: Any) -> Any:
    t_f = rng.uniform(*FAULT_WINDOW) * slew_time_estimate(q, target)
    t_f = math.ceil(t_f / SPACECRAFT["control_dt"] - 1e-9) * SPACECRAFT["control_dt"]
    nominal = config
    if mode == "underactuated":
        nominal = {**config, "wheels": "orthogonal"}
    n_wheels = 3 if mode == "underactuated" else 4
    fault = {
        "fault_probability": 1.0,
        "fault_actuator": int(rng.integers(n_wheels)),
        "fault_time": float(t_f),
        "fault_mode": "stuck" if mode == "stuck" else "off",
        **({"fault_stuck_level": FAULT_STUCK_LEVEL} if mode == "stuck" else {}),
    }
    return {**nominal, **fault}, nominal


def _perturb_robust(config: dict, s: float, rng: np.random.Generator, *slew: Any) -> dict:
    d = ROBUST_DEFAULTS
    out = {**config, "fault_mode": d["fault_mode"], "fault_time": d["fault_time"]}
    out["star_tracker_sigma"] = tuple(s * np.asarray(d["star_tracker_sigma"]))
    for k in (
        "gyro_arw",
        "gyro_rrw",
        "gyro_bias_sigma",
        "actuator_lag",
        "inertia_uncertainty",
        "inertia_product_uncertainty",
        "misalignment_max",
    ):
        out[k] = s * d[k]
    for k in ("disturbance_body", "disturbance_reference", "disturbance_periodic_1", "disturbance_periodic_2"):
        out[k] = tuple(s * np.asarray(d[k]))
    out["torque_authority_min"] = 1.0 - s * (1.0 - d["torque_authority_min"])
    out["fault_probability"] = min(1.0, s * d["fault_probability"])
    return out


def wheels_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) on ReorientWheels-v0 (3 orthogonal wheels of 8 N m s): slews that need
    more momentum than a wheel holds, from wheels at rest, or one wheel at 50 / 90 % of capacity."""
    return _robustness_suite(
        "wheels",
        1,
        "acquire and hold 30 s on 3 orthogonal wheels of 8 N m s (ReorientWheels-v0): 120-179.5 deg slews "
        "whose bang-bang eigenaxis slew needs >= 1.1x a wheel's capacity, wheels at rest or one wheel at "
        "50/90 % of capacity at the start",
        WHEELS_SEVERITIES,
        ("rest", "50", "90"),
        ("h0 0", "h0 50%", "h0 90%"),
        _perturb_wheels,
        n,
        seed,
        env_id=REORIENT_WHEELS,
        base_config=_wheel_config("orthogonal"),
        slew=_binding_slew,
        reference=False,  # the wheel capacity is not in the rigid-body optimum
    )


def fault_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) through a wheel failure mid-slew on the 4-wheel pyramid (one wheel off,
    or stuck at 0.2 of its torque), and on 3 orthogonal wheels with one off (underactuated)."""
    return _robustness_suite(
        "fault",
        2,
        "acquire and hold 30 s through a wheel failure at 30-60 % of the slew on the 4-wheel pyramid "
        "(ReorientWheels-v0 wheels): one wheel off, one stuck at 0.2 of its torque bound; hardest severity "
        "(underactuated): 3 orthogonal wheels, one off",
        FAULT_SEVERITIES,
        ("off", "stuck", "under"),
        ("pyramid, 1 off", "pyramid, 1 stuck", "3 orth., 1 off (underactuated)"),
        _perturb_fault,
        n,
        seed,
        env_id=REORIENT_WHEELS,
        base_config=_wheel_config("pyramid"),
        reference=False,
        meta=lambda k: {"underactuated": FAULT_SEVERITIES[k] == "underactuated"},
    )


def robust_suite(n: int | None = None, seed: int | None = None) -> Suite:
    """Acquire and hold (30 s) on ScAttitude/Robust-v0 with every range of its defaults times 0.5/1/1.5
    (per-episode draws from the scenario's seed: the same plant for every policy)."""
    return _robustness_suite(
        "robust",
        1,
        "acquire and hold 30 s on Robust-v0 (4-wheel pyramid, star tracker and MEMS gyro, 0.2 s motor lag, "
        "disturbances, inertia, authority and misalignment draws, 10 % wheel failures) with every range "
        "of its defaults times 0.5/1/1.5; policy built from the pyramid spacecraft without the effects",
        ROBUST_SEVERITIES,
        ("0.5x", "1x", "1.5x"),
        ("×0.5", "×1 (Robust-v0)", "×1.5"),
        _perturb_robust,
        n,
        seed,
        env_id=ROBUST,
        base_config={**_wheel_config("pyramid"), **EFFECTS_OFF},
        reference=False,  # the plant is drawn inside the env: no known true-plant optimum
    )


@dataclass(frozen=True)
class SuiteEntry:
    """A registered suite: ``build(n, seed) -> Suite`` with ``size`` scenarios by default (None:
    the builder's own, fixed list); ``default``: run by ``python -m agents.evaluate`` without
    ``--suite``; ``group``: ``"nominal"`` or ``"robustness"`` (how the leaderboard reports it)."""

    name: str
    build: Any
    size: int | None
    default: bool = True
    group: str = "nominal"


SUITE_REGISTRY: dict[str, SuiteEntry] = {}
"""Every known suite by name, in leaderboard order (:func:`register_suite`)."""


def register_suite(
    name: str, build: Any, size: int | None, *, default: bool = True, group: str = "nominal"
) -> SuiteEntry:
    """Add a suite to :data:`SUITE_REGISTRY` (and :data:`SUITES`); ``ValueError`` for a taken name."""
    if name in SUITE_REGISTRY:
        raise ValueError(f"suite {name!r} is already registered")
    if group not in ("nominal", "robustness"):
        raise ValueError(f"group must be 'nominal' or 'robustness', got {group!r}")
    entry = SuiteEntry(name, build, size, default, group)
    SUITE_REGISTRY[name] = entry
    SUITES[name] = build
    return entry


SUITES: dict[str, Any] = {}
"""Suite builders by name: ``builder(n=None, seed=None) -> Suite`` (filled by :func:`register_suite`)."""

register_suite("paper", paper_suite, None)
register_suite("slew", slew_suite, SLEW_SIZE)
register_suite("tumble", tumble_suite, TUMBLE_SIZE)
register_suite("orbital", orbital_suite, ORBITAL_SIZE)
DEFAULT_ROBUSTNESS = ("disturbance", "delay")
"""The robustness classes the bare ``python -m agents.evaluate`` runs: the classical laws' weakness
(constant and orbit-periodic torques) and the learned agents' (command delay). With ``fault`` too
the default run took 131 s wall, 120 s CPU on 2 shared cores (load 2.4-4.4), over the 2-minute
budget; ``--suite all`` runs all nine classes."""

for _name, _build in (
    ("inertia", inertia_suite),
    ("authority", authority_suite),
    ("disturbance", disturbance_suite),
    ("lag", lag_suite),
    ("delay", delay_suite),
    ("noise", noise_suite),
    ("wheels", wheels_suite),
    ("fault", fault_suite),
    ("robust", robust_suite),
):
    register_suite(_name, _build, None, default=_name in DEFAULT_ROBUSTNESS, group="robustness")


def default_suites() -> tuple[str, ...]:
    """What ``python -m agents.evaluate`` runs without ``--suite`` (the entries with ``default``),
    nominal suites first in the order of :data:`DEFAULT_ORDER`."""
    names = [n for n, e in SUITE_REGISTRY.items() if e.default]
    order = {n: i for i, n in enumerate(DEFAULT_ORDER)}
    return tuple(sorted(names, key=lambda n: order.get(n, len(order))))


DEFAULT_ORDER = ("slew", "tumble", "orbital", "paper")
DEFAULT_SUITES = default_suites()
"""What ``python -m agents.evaluate`` runs without ``--suite``."""


def suite_names() -> tuple[str, ...]:
    return tuple(SUITE_REGISTRY)


def get_suite(suite: str | Suite, episodes: int | None = None, seed: int | None = None) -> Suite:
    """The suite ``suite`` (a name or a :class:`Suite`), optionally with ``episodes`` scenarios
    (the first ones of the same sequence) or regenerated from another ``seed``.

    Raises ``ValueError`` listing the known suites for an unknown name.
    """
    if isinstance(suite, Suite):
        if episodes is None or episodes >= len(suite):
            return suite
        return dataclasses.replace(suite, scenarios=suite.scenarios[:episodes], canonical=False)
    if suite not in SUITE_REGISTRY:
        raise ValueError(f"unknown suite {suite!r}; known suites: {', '.join(SUITE_REGISTRY)}")
    if episodes is not None and (
        isinstance(episodes, (bool, np.bool_)) or not isinstance(episodes, (int, np.integer)) or episodes < 1
    ):
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    if seed is not None and (isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    entry = SUITE_REGISTRY[suite]
    n = entry.size if episodes is None else int(episodes)
    return entry.build(n, seed)


def describe_suites(names: tuple[str, ...] = DEFAULT_SUITES) -> str:
    """Markdown description of the suites (versions, sizes, fingerprints, defaults) for the README."""
    lines = ["| suite | version | episodes | env | fingerprint | description |", "|---|---|---|---|---|---|"]
    for name in names:
        s = get_suite(name)
        envs = sorted({sc.env_id for sc in s})
        lines.append(
            f"| `{name}` | {s.version} | {len(s)} | {', '.join(envs)} | `{s.fingerprint()}` | {s.description} |"
        )
    sp = SPACECRAFT
    lines += [
        "",
        f"Spacecraft of `slew`, `tumble`, `orbital`: J = diag{sp['inertia']} kg m^2, |M_i| <= "
        f"{sp['max_torque'][0]:g} N m per axis, control_dt = {sp['control_dt']} s ({sp['n_substeps']} RK4 substeps), "
        f"tolerance {math.degrees(sp['success_angle']):g} deg and {math.degrees(sp['success_rate']):g} deg/s held "
        f"{sp['hold_time']:g} s (10 s in `orbital`), failure above {sp['max_rate']} rad/s. "
        f"`paper`: J = diag{PAPER_CONFIG['inertia']}, no torque bound (1e6 N m), control_dt = 0.05 s, 1 substep.",
    ]
    return "\n".join(lines)
