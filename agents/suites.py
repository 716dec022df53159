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
  2/5/10 % of the bound on every axis (random signs; the env's ``disturbance_body_bias``). The
  env seed of a slew is the same in every severity and
  class, so every policy meets the same conditions (paired).

Suites are registered (:func:`register_suite`) with their size and whether the bare
``python -m agents.evaluate`` runs them (today: all of them; ``--suite all`` runs every registered
suite).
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
    severities: tuple[float, ...],
    labels: tuple[str, ...],
    display: tuple[str, ...],
    perturb: Any,
    n: int | None,
    seed: int | None,
) -> Suite:
    """Scenario ``j`` is slew ``j // S`` at severity ``j % S`` (``S`` severities, so the first
    ``n`` scenarios cover every severity); ``labels`` go into the scenario names, ``display`` into
    ``meta["severity"]``. ``perturb(config, severity, rng) -> config`` gives the true plant; the
    policy's model is the nominal config."""
    base = ROBUST_SEED if seed is None else int(seed)
    size = ROBUST_SLEWS * len(severities)
    n = size if n is None else int(n)
    nominal = {"frame": "inertial", **SPACECRAFT, "hold_time": ROBUST_HOLD}
    scenarios = []
    for j in range(n):
        i, k = divmod(j, len(severities))
        q, target, kind = _robust_slew(base, i)
        rng = np.random.default_rng([base, ROBUST_CLASSES.index(cls) + 1, k, i])
        true = perturb(dict(nominal), severities[k], rng)
        scenarios.append(
            Scenario(
                name=f"{cls}-{labels[k]}-{i:03d}",
                env_id=REORIENT,
                config=true,
                options={"attitude": q, "target": target, "rate": (0.0, 0.0, 0.0)},
                seed=base * 1000 + i,  # the same env seed at every severity and in every class
                max_episode_steps=ROBUST_STEPS,
                rest_to_rest=True,
                eigenaxis_reference=True,
                nominal_config=None if _freeze(true) == _freeze(nominal) else nominal,
                meta=_meta(q, target, kind=kind, perturbation=cls, severity=display[k], level=k),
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


def _perturb_inertia(config: dict, eps: float, rng: np.random.Generator) -> dict:
    return {**config, "inertia": perturbed_inertia(config["inertia"], eps, rng)}


def _perturb_authority(config: dict, a: float, rng: np.random.Generator) -> dict:
    if a == 1.0:
        return config
    return {**config, "max_torque": tuple(a * np.asarray(config["max_torque"], dtype=np.float64))}


def _perturb_disturbance(config: dict, s: float, rng: np.random.Generator) -> dict:
    signs = np.where(rng.random(3) < 0.5, -1.0, 1.0)
    return {**config, "disturbance_body_bias": tuple(s * signs * np.asarray(config["max_torque"], dtype=np.float64))}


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
    """Acquire and hold (30 s) under a constant body-fixed disturbance torque of 2/5/10 % of the
    bound on every axis (the policy's model has none)."""
    return _robustness_suite(
        "disturbance",
        1,
        "acquire and hold 30 s; constant body-fixed disturbance of 2/5/10 % of the bound on every axis, "
        "policy built without it",
        DISTURBANCE_SEVERITIES,
        ("2", "5", "10"),
        ("2%", "5%", "10%"),
        _perturb_disturbance,
        n,
        seed,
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
register_suite("inertia", inertia_suite, None, group="robustness")
register_suite("authority", authority_suite, None, group="robustness")
register_suite("disturbance", disturbance_suite, None, group="robustness")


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
