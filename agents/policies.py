"""Policy registry: names -> factories that build a ``predict``-speaking policy for one scenario.

Every policy the harness scores is a :class:`PolicySpec`: a name, a ``build(env, scenario)``
factory returning an object with SB3's ``predict(obs, state, episode_start, deterministic) ->
(action, state)``, the env kwargs it needs (``required_env_kwargs``: the harness makes each
scenario's env with the scenario's config updated by them; dynamics are never changed, only
e.g. the observation's quaternion sign) and an applicability rule ``applies(scenario)``
(the leaderboard shows "n/a" where it is False).

Sources of policies (:func:`resolve_policy`):

* baseline names: ``lyapunov`` (Volosov & Shevchenko 2017, law 12), ``unwinding`` (law 14, signed quaternion),
  ``orbital`` (laws 18/22/26), ``eigenaxis`` (Petrov, Bodner & Alekseev 1970, eigenaxis slew; rest-to-rest only),
  ``optimal`` (the minimum-time slew with per-axis torque bounds played on the env's grid,
  :class:`baselines.optimal.OptimalSlewController`; rest-to-rest only; needs CasADi, see
  :func:`casadi_missing`), built per scenario with ``Cls.from_env(env,
  **scenario.policy_kwargs[name])``; each applies to the frames its class lists in ``frames``;
* shipped trained agents: every ``agents/trained/<name>/model.zip`` (with ``config.yml`` giving
  ``algo``, ``env_id``, ``env_kwargs``, and an optional ``vecnormalize.pkl``), by folder name.
  A network is scored on the env ids of its training task (:data:`TASKS`: a Reorient-v0 agent
  also on ReorientWheels-v0, Robust-v0 and Reorient-v0 configs with wheels, sensors, lag or an
  observation history), in its training frame, and is fed the entries of its training
  observation by name (:meth:`SB3Policy.for_env`): the 7 of Reorient-v0 out of a wheel env's 10
  or a history observation. A network trained with an observation history (``history_length``
  k) is scored on envs made with the same history (``required_env_kwargs``), each past
  observation mapped like the current one; one trained with wheels gets zero wheel momenta on
  ideal torquers (:data:`ZERO_FILLED`), and on other wheels their momenta through the body
  momentum (:class:`WheelMix`). A different frame, or an observation without a training
  field, is "n/a" (and :meth:`SB3Policy.for_env` refuses it with the reason);
* a path to an SB3 model zip (algorithm from ``--algo``, a ``config.yml`` next to it, or the
  zip's own data); a ``vecnormalize.pkl`` next to the zip is applied to the observations;
* a path to an RLlib checkpoint folder (or a run folder of ``agents.train --engine rllib`` holding
  ``checkpoint/``): :func:`load_rllib`, through :class:`agents.rllib_policy.RLlibPolicy`;
* any object with ``predict`` (used as is on every scenario; honours an optional
  ``required_env_kwargs`` attribute and an optional ``applies_to(scenario) -> bool`` method).
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import pickle
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.suites import Scenario
from sc_attitude_env.envs.config import AttitudeConfig, Frame
from sc_attitude_env.envs.layout import Layout, core_observation_layout, observation_layout

__all__ = [
    "BASELINES",
    "TRAINED_DIR",
    "SB3_ALGOS",
    "PolicySpec",
    "SB3Policy",
    "SlicedPolicy",
    "TASKS",
    "ZERO_FILLED",
    "WheelMix",
    "needs_wheel_mix",
    "training_wheels",
    "wheel_mixes",
    "history_length",
    "observation_indices",
    "training_layout",
    "NEEDS_CASADI",
    "baseline_spec",
    "casadi_missing",
    "trained_agents",
    "load_sb3",
    "load_rllib",
    "detect_algo",
    "resolve_policy",
    "PolicyLoader",
    "POLICY_LOADERS",
    "register_loader",
    "default_policies",
    "available_names",
]

TRAINED_DIR = Path(__file__).resolve().parent / "trained"
"""Shipped trained agents: ``agents/trained/<name>/{model.zip, config.yml, vecnormalize.pkl}``."""

SB3_ALGOS = ("ppo", "sac", "td3", "a2c", "ddpg", "recurrentppo")


@dataclass(frozen=True)
class PolicySpec:
    """A named policy factory (see the module docstring).

    ``build(env, scenario)`` returns an object with ``predict`` (or raises: the episode is then
    reported as failed with the reason). ``kind``: ``"baseline"``, ``"trained"``, ``"sb3"`` or
    ``"object"``; ``source``: a file path or import path, for the record.
    """

    name: str
    build: Callable[[Any, Scenario], Any]
    description: str = ""
    required_env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    applies: Callable[[Scenario], bool] = lambda scenario: True
    kind: str = "object"
    source: str | None = None
    batched: bool = False
    """True if the policy's ``predict`` takes a batch ``(n, obs_dim)`` (with per-env ``state`` and
    ``episode_start``): the harness then runs a suite's episodes in lockstep, one call per step."""
    why_not: Callable[[Scenario], str | None] | None = None
    """Why ``applies(scenario)`` is False, in words (for the report's "n/a"), or None."""

    def is_applicable(self, scenario: Scenario) -> bool:
        """False if the scenario names the policies it is for and this is not one of them, or if
        the policy's own rule rejects it."""
        if scenario.policies is not None and self.name not in scenario.policies:
            return False
        return bool(self.applies(scenario))

    def na_reason(self, scenario: Scenario) -> str | None:
        """Why the policy is not scored on ``scenario`` (None if it is)."""
        if scenario.policies is not None and self.name not in scenario.policies:
            return f"the scenario is for {', '.join(scenario.policies)} only"
        if self.applies(scenario):
            return None
        reason = self.why_not(scenario) if self.why_not is not None else None
        return reason or "the policy's applicability rule rejects the scenario"

    @classmethod
    def from_object(cls, policy: Any, name: str | None = None) -> PolicySpec:
        """Wrap an object with ``predict`` (used as is for every scenario)."""
        if not callable(getattr(policy, "predict", None)):
            raise ValueError(
                f"policy must have a predict(obs, state, episode_start, deterministic) method, "
                f"got {type(policy).__name__}"
            )
        applies_to = getattr(policy, "applies_to", None)
        return cls(
            name=name or getattr(policy, "name", None) or type(policy).__name__,
            build=lambda env, scenario: policy,
            description=f"{type(policy).__name__} object",
            required_env_kwargs=dict(getattr(policy, "required_env_kwargs", None) or {}),
            applies=applies_to if callable(applies_to) else (lambda scenario: True),
            kind="object",
            batched=bool(getattr(policy, "batched", False)),
        )


# --- baselines -----------------------------------------------------------------------------------

BASELINES: dict[str, tuple[str, str]] = {
    "lyapunov": (
        "baselines.lyapunov:LyapunovController",
        "Volosov & Shevchenko 2017, law (12): nearer of +-L_S, no unwinding",
    ),
    "unwinding": (
        "baselines.lyapunov:UnwindingController",
        "Volosov & Shevchenko 2017, law (14): signed quaternion, unwinds",
    ),
    "orbital": (
        "baselines.orbital:OrbitalController",
        "Volosov & Shevchenko 2017, laws (18)/(22)/(26): rate command + tau loop",
    ),
    "eigenaxis": (
        "baselines.slew:EigenaxisSlewController",
        "Petrov, Bodner & Alekseev 1970: minimum-time eigenaxis slew (rest-to-rest only)",
    ),
    "optimal": (
        "baselines.optimal:OptimalSlewController",
        "minimum-time slew with per-axis torque bounds (CasADi/IPOPT), rest-to-rest only",
    ),
    "mpc": (
        "baselines.mpc:MPCController",
        "nonlinear MPC on the nominal model (CasADi/IPOPT, receding horizon, warm start; stated subset)",
    ),
    "pid": (
        "baselines.pid:QuaternionPIDController",
        "law (12) of Volosov & Shevchenko 2017 + integral action with anti-windup (rejects constant disturbances)",
    ),
}
"""Baseline name -> (``module:Class``, description)."""

ON_REQUEST = frozenset({"mpc"})
"""Baselines too slow for the bare command: scored with ``--policy all`` (or by name)."""


def _mpc_subset(scenario: Scenario) -> bool:
    from baselines.mpc import MPC_ROBUST_SUBSET, MPC_SUBSET

    tail = scenario.name.rsplit("-", 1)[-1]
    limit = MPC_SUBSET if scenario.meta.get("perturbation") is None else MPC_ROBUST_SUBSET
    return tail.isdigit() and int(tail) < limit


SUBSETS: dict[str, Callable[[Scenario], bool]] = {"mpc": _mpc_subset}
"""Baselines scored on a stated subset of each suite (the rest is "n/a")."""
NEEDS_CASADI = frozenset({"optimal", "mpc"})
"""Baselines that need the optional CasADi solver (skipped by :func:`default_policies` without it)."""


def casadi_missing() -> str | None:
    """None if the minimum-time optimiser can solve (CasADi with IPOPT importable), else the
    reason with the install hint (:data:`baselines.optimal.INSTALL_HINT`)."""
    try:
        import baselines.optimal as optimal
    except ImportError as exc:  # the module itself imports without CasADi
        return f"baselines.optimal cannot be imported: {exc}"
    return None if optimal.is_available() else f"CasADi is not installed; {optimal.INSTALL_HINT}"


def _import_class(path: str) -> type:
    """``module:Class``; tries ``from baselines import Class`` first (the package's public API)."""
    module, cls_name = path.split(":")
    try:
        pkg = importlib.import_module(module.split(".")[0])
        if hasattr(pkg, cls_name):
            return getattr(pkg, cls_name)
    except ImportError:
        pass
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise ValueError(f"cannot import {module} for {cls_name}: {exc}") from exc
    if not hasattr(mod, cls_name):
        raise ValueError(f"{module} has no {cls_name}")
    return getattr(mod, cls_name)


def _frame_values(cls: type) -> tuple[Frame, ...]:
    frames = getattr(cls, "frames", None)
    if frames is None:
        return (Frame.INERTIAL,)
    return tuple(Frame(f) for f in frames)


def baseline_spec(name: str) -> PolicySpec:
    """The registered baseline ``name``; ``ValueError`` if it is unknown or cannot be imported."""
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}; baselines: {', '.join(BASELINES)}")
    path, description = BASELINES[name]
    if name in NEEDS_CASADI:
        missing = casadi_missing()
        if missing is not None:
            raise ValueError(f"baseline {name!r} is not available: {missing}")
    cls = _import_class(path)
    frames = _frame_values(cls)
    rest_only = bool(getattr(cls, "rest_to_rest_only", False))

    subset = SUBSETS.get(name, lambda scenario: True)

    def applies(scenario: Scenario) -> bool:
        return scenario.frame in frames and (scenario.rest_to_rest or not rest_only) and subset(scenario)

    def why_not(scenario: Scenario) -> str | None:
        if scenario.frame not in frames:
            return f"defined for the {'/'.join(f.value for f in frames)} frame only"
        if rest_only and not scenario.rest_to_rest:
            return "rest-to-rest slews only"
        if not subset(scenario):
            return "scored on a stated subset of each suite"
        return None

    def build(env: Any, scenario: Scenario) -> Any:
        gains = dict(scenario.policy_kwargs.get(name, {}))
        return cls.from_env(env, **gains)

    return PolicySpec(
        name,
        build,
        description,
        dict(getattr(cls, "required_env_kwargs", None) or {}),
        applies,
        "baseline",
        path,
        batched=True,  # AttitudePolicy.predict takes (n_envs, obs_dim) batches
        why_not=why_not,
    )


# --- SB3 models ----------------------------------------------------------------------------------


TASKS: dict[str, str] = {
    "ScAttitude/Reorient-v0": "reorient",
    "ScAttitude/ReorientWheels-v0": "reorient",
    "ScAttitude/Robust-v0": "reorient",
    "ScAttitude/Orbital-v0": "orbital",
}
"""Env id -> task. A network trained on one id is scored on every id of the same task (the
realistic ids are Reorient-v0's task on another spacecraft), fed the slice of the observation it
was trained on (:func:`observation_indices`); other ids are "n/a"."""


ZERO_FILLED = frozenset({"wheel_momentum"})
"""Training-observation fields that :func:`observation_indices` fills with zeros when the env's
observation has no such field at all: a network trained with reaction wheels, flown on ideal
torquers, sees wheels that store no momentum (its action is the body torque command in both). A
field the env has with another size (3 wheels instead of 4) is refused by the layouts alone, and
mapped through the body momentum when the training wheels are known (:class:`WheelMix`)."""

HISTORY_FIELDS = ("past_observations", "past_actions")
"""The fields an observation history appends (:func:`sc_attitude_env.envs.layout.observation_layout`)."""


def _split_history(lay: Layout) -> tuple[Layout, int]:
    """``(one-frame layout, history length k)`` of an observation layout (``k = 0``: no history)."""
    if "past_actions" not in lay:
        return lay, 0
    return Layout(f for f in lay.fields if f.name not in HISTORY_FIELDS), lay.size("past_actions") // 3


def _frame_indices(trained: Layout, env: Layout, remap_wheels: bool = False) -> list[int]:
    idx: list[int] = []
    for f in trained.fields:
        if f.name not in env and f.name in ZERO_FILLED:
            idx.extend([-1] * f.size)
            continue
        if remap_wheels and f.name == "wheel_momentum" and f.name in env:
            idx.extend([-1] * f.size)  # filled by a WheelMix (SlicedPolicy)
            continue
        if f.name not in env or env.size(f.name) != f.size:
            have = f"{env.size(f.name)} entries" if f.name in env else "no such field"
            raise ValueError(
                f"the policy was trained on an observation with {f.name!r} ({f.size} entries); the env's "
                f"observation layout has {have} ({env!r})"
            )
        sl = env.slice(f.name)
        idx.extend(range(sl.start, sl.stop))
    return idx


def observation_indices(trained: Layout, env: Layout, remap_wheels: bool = False) -> np.ndarray:
    """Indices into an observation of layout ``env`` that give the observation of layout
    ``trained`` (field by field, by name: e.g. the 7 entries of Reorient-v0 out of a wheel env's
    10 or a history observation); ``-1`` marks an entry to fill with zero (a :data:`ZERO_FILLED`
    field the env lacks). A training observation with a history of ``k`` steps needs the env's
    history of ``k`` steps: each past observation is mapped like the current one, the past
    actions are copied. ``ValueError`` naming the field if ``env`` lacks one of ``trained``'s
    fields (not zero-fillable) or has it with another size, or has another history length.
    ``remap_wheels``: the wheel momenta are given through the body momentum (:class:`WheelMix`),
    whatever the two wheel counts: their entries are ``-1`` here."""
    t_frame, k = _split_history(trained)
    e_frame, ke = _split_history(env)
    if k == 0:
        return np.asarray(_frame_indices(t_frame, env, remap_wheels), dtype=np.intp)
    if ke != k:
        raise ValueError(
            f"the policy was trained with an observation history of {k} steps; the env's observation has "
            f"{ke} (make it with history_length={k})"
        )
    frame = np.asarray(_frame_indices(t_frame, e_frame, remap_wheels), dtype=np.intp)
    parts = [frame]
    past = env.offset("past_observations")
    for j in range(k):
        parts.append(np.where(frame >= 0, frame + past + j * e_frame.dim, -1))
    acts = env.slice("past_actions")
    parts.append(np.arange(acts.start, acts.stop, dtype=np.intp))
    return np.concatenate(parts).astype(np.intp)


@dataclasses.dataclass(frozen=True)
class WheelMix:
    """The wheel momenta of a network trained on one wheel layout, from an env with another.

    Both observations hold ``Omega_k / Omega_max`` (= ``I_w Omega_k / capacity``) per wheel. The
    env's wheels store the body-axes momentum ``m = cap_e A_e obs_e`` relative to the body [N m s];
    the network is given the minimum-norm momenta of its own wheels that store the same ``m``:
    ``obs_t = A_t+ m / cap_t``, i.e. ``obs_t = M obs_e`` with ``M = cap_e / cap_t A_t+ A_e``
    (``A`` the nominal spin-axis matrices (3, N), ``+`` the pseudo-inverse). What it cannot carry:
    the network's sense of headroom (a saturated orthogonal wheel shows as 0.43 of capacity on
    each pyramid wheel); the env still cuts any torque past a wheel's speed limit.

    ``dst`` (Nt,), ``src`` (Ne,): positions of the wheel entries in the fed and in the env's
    observation (one mix per observed frame); ``matrix`` (Nt, Ne)."""

    dst: np.ndarray
    src: np.ndarray
    matrix: np.ndarray

    @staticmethod
    def matrix_for(trained_axes: np.ndarray, trained_capacity: float, env_axes: np.ndarray, env_capacity: float):
        """``M = cap_e / cap_t A_t+ A_e`` (Nt, Ne) from the spin axes (3, Nt), (3, Ne) and capacities [N m s]."""
        At, Ae = np.asarray(trained_axes, np.float64), np.asarray(env_axes, np.float64)
        return np.linalg.pinv(At) @ Ae * (float(env_capacity) / float(trained_capacity))


def needs_wheel_mix(trained_wheels: tuple[np.ndarray, float] | None, cfg: AttitudeConfig) -> bool:
    """Whether a network trained on the wheels ``(axes (3, N), capacity)`` needs a :class:`WheelMix`
    on an env of nominal config ``cfg``: both have wheels, and other axes or another capacity."""
    if trained_wheels is None or not cfg.n_wheels:
        return False
    axes, cap = trained_wheels
    A = cfg.wheel_axes_matrix
    return not (np.shape(axes) == A.shape and np.allclose(axes, A, atol=1e-12) and cap == cfg.wheel_capacity)


def wheel_mixes(trained: Layout, env: Layout, trained_wheels: tuple[np.ndarray, float], cfg: AttitudeConfig):
    """The :class:`WheelMix` of each observed frame (the current one, then the history's)."""
    t_frame, k = _split_history(trained)
    e_frame, _ = _split_history(env)
    M = WheelMix.matrix_for(trained_wheels[0], trained_wheels[1], cfg.wheel_axes_matrix, cfg.wheel_capacity)
    ts, es = t_frame.slice("wheel_momentum"), e_frame.slice("wheel_momentum")
    out = []
    for j in range(k + 1):
        t0 = 0 if j == 0 else trained.offset("past_observations") + (j - 1) * t_frame.dim
        e0 = 0 if j == 0 else env.offset("past_observations") + (j - 1) * e_frame.dim
        out.append(WheelMix(np.arange(t0 + ts.start, t0 + ts.stop), np.arange(e0 + es.start, e0 + es.stop), M))
    return tuple(out)


def _training_config(env_id: str | None, env_kwargs: dict[str, Any] | None) -> Any:
    """The nominal config of the env a network was trained on (``config.yml``'s env id and
    kwargs), or None (no id, or an id or kwargs this version does not know)."""
    if env_id is None:
        return None
    try:
        import gymnasium as gym

        import sc_attitude_env  # noqa: F401  (registers the ids)

        env = gym.make(env_id, **(env_kwargs or {}))
        try:
            return env.unwrapped.config
        finally:
            env.close()
    except Exception:  # noqa: BLE001 -- an id or kwargs this version does not know
        return None


def training_wheels(env_id: str | None, env_kwargs: dict[str, Any] | None) -> tuple[np.ndarray, float] | None:
    """``(spin axes (3, N), capacity [N m s])`` of the nominal wheels a network was trained on
    (``config.yml``'s env id and kwargs), or None (no wheels, or unknown)."""
    cfg = _training_config(env_id, env_kwargs)
    if not isinstance(cfg, AttitudeConfig) or not cfg.n_wheels:
        return None
    return cfg.wheel_axes_matrix, float(cfg.wheel_capacity)


def history_length(layout: Layout | None) -> int:
    """The observation history length ``k`` of a layout (0: none, or no layout)."""
    return 0 if layout is None else _split_history(layout)[1]


def training_layout(env_id: str | None, env_kwargs: dict[str, Any] | None, obs_shape: tuple[int, ...]):
    """``(frame, layout)`` of the observation a network was trained on: from its env id and
    kwargs (``config.yml``), else from its observation size (7: Reorient-v0's, 13: Orbital-v0's);
    ``(None, None)`` if neither tells."""
    cfg = _training_config(env_id, env_kwargs)
    if isinstance(cfg, AttitudeConfig) and (observation_layout(cfg).dim,) == tuple(obs_shape):
        return cfg.frame, observation_layout(cfg)
    for frame in (Frame.INERTIAL, Frame.ORBITAL):
        lay = core_observation_layout(frame is Frame.ORBITAL)
        if (lay.dim,) == tuple(obs_shape):
            return frame, lay
    return None, None


def sliced_observation(obs: np.ndarray, indices: np.ndarray, mixes: tuple[WheelMix, ...] = ()) -> np.ndarray:
    """The entries ``indices`` of ``obs`` (``(..., obs_dim)``; see :func:`observation_indices`): index
    ``-1`` gives a zero, or the wheel momenta of a :class:`WheelMix` of ``mixes`` (through the body
    momentum). A new array of ``obs``'s dtype."""
    fed = obs[..., np.maximum(indices, 0)]
    zero = indices < 0
    if zero.any():
        fed[..., zero] = 0.0
    for mix in mixes:
        fed[..., mix.dst] = (obs[..., mix.src].astype(np.float64) @ mix.matrix.T).astype(fed.dtype)
    return fed


class SlicedPolicy:
    """A trained policy fed the entries of its training observation out of another one (see
    :func:`observation_indices`; index ``-1``: a zero, or the wheel momenta of a :class:`WheelMix`
    of ``mixes``); ``predict`` as the wrapped policy's."""

    def __init__(self, policy: Any, indices: np.ndarray, obs_dim: int, mixes: tuple[WheelMix, ...] = ()):
        self.policy = policy
        self.indices = np.asarray(indices, dtype=np.intp)
        self.obs_dim = int(obs_dim)
        self.mixes = tuple(mixes)
        self.name = getattr(policy, "name", type(policy).__name__)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation)
        if obs.shape[-1:] != (self.obs_dim,):
            raise ValueError(f"observation must have {self.obs_dim} entries per env, got shape {obs.shape}")
        fed = sliced_observation(obs, self.indices, self.mixes)
        return self.policy.predict(fed, state, episode_start, deterministic)


class SB3Policy:
    """An SB3 model behind the ``predict`` protocol, observations normalised by frozen
    ``VecNormalize`` statistics when given (``(obs - mean)/sqrt(var + eps)`` clipped to ``clip_obs``)."""

    def __init__(self, model: Any, vec_normalize: Any | None = None, name: str = "sb3"):
        self.model = model
        self.name = name
        self._norm = None
        if vec_normalize is not None and getattr(vec_normalize, "norm_obs", False):
            rms = vec_normalize.obs_rms
            self._norm = (
                np.asarray(rms.mean, np.float64),
                np.asarray(rms.var, np.float64),
                float(vec_normalize.epsilon),
                float(vec_normalize.clip_obs),
            )

    @property
    def observation_shape(self) -> tuple[int, ...]:
        return tuple(self.model.observation_space.shape)

    def for_env(
        self,
        env: Any,
        frame: Frame | None = None,
        layout: Layout | None = None,
        wheels: tuple[np.ndarray, float] | None = None,
    ) -> Any:
        """This policy on ``env`` (any env exposing ``unwrapped.config``): itself if the env's
        observation is the training one, else a :class:`SlicedPolicy` fed the training entries.
        ``frame``/``layout``: the training observation's (:func:`training_layout`; default: the
        core layout of the model's size). ``wheels``: the training wheels ``(axes (3, N), capacity)``
        (:func:`training_wheels`); on an env with other wheels their momenta are mapped through the
        body momentum (:class:`WheelMix`). ``ValueError`` if the env's frame differs (the same
        entries would mean other things) or its observation lacks a training field."""
        from baselines.policy import env_config

        cfg = env_config(env)
        if layout is None:
            frame, layout = training_layout(None, None, self.observation_shape)
        env_layout = observation_layout(cfg)
        if layout is None:  # unknown training layout: only the exact size is accepted
            if (env_layout.dim,) != self.observation_shape:
                raise ValueError(
                    f"{self.name} takes {self.observation_shape} observations of an unknown layout; the env's have "
                    f"{env_layout.dim} entries"
                )
            return self
        if frame is not None and cfg.frame is not frame:
            raise ValueError(
                f"{self.name} was trained in the {frame.value} frame; the env's frame is {cfg.frame.value!r} "
                "(its observation entries mean other things there)"
            )
        remap = needs_wheel_mix(wheels, cfg)
        if env_layout == layout and not remap:
            return self
        mixes = wheel_mixes(layout, env_layout, wheels, cfg) if remap else ()
        return SlicedPolicy(self, observation_indices(layout, env_layout, remap), env_layout.dim, mixes)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if self._norm is None:
            return obs
        mean, var, eps, clip = self._norm
        return np.clip((obs - mean) / np.sqrt(var + eps), -clip, clip).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        return self.model.predict(
            self.normalize_obs(observation), state=state, episode_start=episode_start, deterministic=deterministic
        )


def _read_yaml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        return {}
    import yaml

    try:
        data = yaml.safe_load(path.read_text())
    except Exception as exc:  # noqa: BLE001
        raise ValueError(f"cannot read {path}: {exc}") from exc
    return data if isinstance(data, dict) else {}


def detect_algo(zip_path: str | Path) -> str:
    """The SB3 algorithm of a saved model, from the zip's ``data`` (policy class module and the
    algorithm-specific hyperparameters it stores). ``ValueError`` if it cannot be told."""
    path = Path(zip_path)
    try:
        with zipfile.ZipFile(path) as zf:
            data = json.loads(zf.read("data"))
    except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not a stable-baselines3 model zip (no readable 'data' entry: {exc})") from exc
    module = str(data.get("policy_class", {}).get("__module__", ""))
    if "sb3_contrib.common.recurrent." in module or module == "agents.recurrent":  # RecurrentPPO's LSTM policies
        return "recurrentppo"
    for algo in ("sac", "td3", "ddpg", "dqn"):
        if f"stable_baselines3.{algo}." in module:
            return "td3" if algo == "ddpg" else algo  # DDPG models load as TD3 policies
    if "clip_range" in data:
        return "ppo"
    if "gae_lambda" in data:
        return "a2c"
    if "target_entropy" in data:
        return "sac"
    if "policy_delay" in data:
        return "td3"
    raise ValueError(f"cannot tell the algorithm of {path} from its data; pass --algo ({', '.join(SB3_ALGOS)})")


def _algo_class(algo: str) -> type:
    algo = algo.lower()
    if algo not in SB3_ALGOS:
        raise ValueError(f"algo must be one of {', '.join(SB3_ALGOS)}, got {algo!r}")
    if algo == "recurrentppo":
        try:
            from sb3_contrib import RecurrentPPO
        except ImportError:
            raise ValueError(
                "a RecurrentPPO model needs sb3-contrib: pip install -e '.[recurrent]' "
                "(or pip install 'sb3-contrib>=2.9,<3')"
            ) from None
        return RecurrentPPO
    import stable_baselines3 as sb3

    return getattr(sb3, algo.upper())


def _obs_dim(scenario: Scenario) -> int:
    """The observation size of the scenario's env (its config's exported observation layout)."""
    return int(scenario.true_config().obs_dim)


def load_sb3(path: str | Path, algo: str | None = None, name: str | None = None, kind: str = "sb3") -> PolicySpec:
    """A :class:`PolicySpec` for an SB3 model zip (loaded once, shared by all scenarios).

    ``algo``: explicit, else ``config.yml`` next to the zip (key ``algo``), else
    :func:`detect_algo`. ``vecnormalize.pkl`` (or ``<stem>_vecnormalize.pkl``,
    ``best_vecnormalize.pkl`` for ``best_model.zip``) next to the zip is applied. The policy
    applies to scenarios of its training task whose observation gives its training one
    (:func:`observation_indices`); ``config.yml``'s ``env_kwargs.obs_mode`` and
    ``history_length`` become ``required_env_kwargs``.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no model file {str(path)!r}; {available_names()}")
    folder = path.parent
    cfg = _read_yaml(folder / "config.yml")
    algo = algo or cfg.get("algo") or detect_algo(path)
    algo_cls = _algo_class(str(algo))
    try:
        model = algo_cls.load(str(path), device="cpu")
    except Exception as exc:  # noqa: BLE001  (anything torch/zip/pickle raises)
        raise ValueError(
            f"cannot load {path} as an SB3 {str(algo).upper()} model: {type(exc).__name__}: {exc}; {available_names()}"
        ) from exc
    vn = None
    stem = path.stem
    candidates = [
        folder / f"{stem.replace('model', 'vecnormalize')}.pkl",
        folder / f"{stem}_vecnormalize.pkl",
        folder / "vecnormalize.pkl",
    ]
    for cand in candidates:
        if cand.is_file():
            try:
                with cand.open("rb") as f:
                    vn = pickle.load(f)
            except Exception as exc:  # noqa: BLE001
                raise ValueError(f"cannot read VecNormalize statistics {cand}: {exc}") from exc
            break
    label = name or (folder.name if stem in ("model", "best_model") else stem)
    policy = SB3Policy(model, vn, label)
    obs_shape = policy.observation_shape
    env_kwargs = cfg.get("env_kwargs") or {}
    required = {"obs_mode": env_kwargs["obs_mode"]} if "obs_mode" in env_kwargs else {}
    env_id = cfg.get("env_id")
    from agents.residual import BASE_DIM, ResidualAgent, residual_of

    residual = residual_of(model)
    if residual is not None:  # the network reads [core obs, u_eig]: the core obs is the training layout
        obs_shape = (obs_shape[0] - BASE_DIM,)
    frame, layout = training_layout(env_id, env_kwargs, obs_shape)
    wheels = training_wheels(env_id, env_kwargs) if layout is not None else None
    k = history_length(layout)
    if k:  # a network with an observation history is scored on envs made with the same history
        required["history_length"] = k

    def why_not(scenario: Scenario) -> str | None:
        """Why the model is not scored on ``scenario`` (another task, frame or observation), or None."""
        if env_id is not None and TASKS.get(env_id, env_id) != TASKS.get(scenario.env_id, scenario.env_id):
            return f"trained on {env_id}, another task than {scenario.env_id}'s"
        if layout is None:
            dim = _obs_dim(scenario)
            return None if obs_shape == (dim,) else f"the model reads {obs_shape} observations, the env gives {dim}"
        true = scenario.true_config()
        if k and true.history_length != k:
            true = dataclasses.replace(true, history_length=k)
        try:
            observation_indices(layout, observation_layout(true), needs_wheel_mix(wheels, true))
        except ValueError as exc:
            return str(exc)
        if frame is not None and true.frame is not frame:
            return f"trained in the {frame.value} frame, the env's is {true.frame.value}"
        return None

    def applies(scenario: Scenario) -> bool:
        return why_not(scenario) is None

    if residual is not None:
        agent = ResidualAgent(policy, residual["scale"], layout, label, residual.get("base_kwargs"), wheels)
        own = agent.spec().why_not

        def residual_why_not(scenario: Scenario) -> str | None:
            return why_not(scenario) or own(scenario)

        return agent.spec(
            description=f"{str(algo).upper()} model {path}, {agent.spec().description}"
            + (" + VecNormalize" if vn is not None else ""),
            required_env_kwargs=required,
            applies=lambda scenario: residual_why_not(scenario) is None,
            kind=kind,
            source=str(path),
            why_not=residual_why_not,
        )
    return PolicySpec(
        label,
        lambda env, scenario: policy.for_env(env, frame, layout, wheels),
        f"{str(algo).upper()} model {path}" + (" + VecNormalize" if vn is not None else ""),
        required,
        applies,
        kind,
        str(path),
        batched=True,  # SB3's predict takes (n_envs, obs_dim) batches
        why_not=why_not,
    )


def load_rllib(path: str | Path, name: str | None = None, kind: str = "rllib") -> PolicySpec:
    """A :class:`PolicySpec` for an RLlib checkpoint (see :mod:`agents.rllib_policy`; needs the
    ``[distributed]`` extra). Applies to scenarios of the checkpoint's env id and observation size;
    the training ``env_kwargs.obs_mode`` becomes ``required_env_kwargs``."""
    from agents.rllib_policy import RLlibMissing, RLlibPolicy

    try:
        policy = RLlibPolicy.from_checkpoint(path, name=name)
    except RLlibMissing as exc:
        raise ValueError(f"cannot score the RLlib checkpoint {path}: {exc}") from None
    except Exception as exc:  # noqa: BLE001  (anything torch/ray/pickle raises)
        raise ValueError(f"cannot load {path} as an RLlib checkpoint: {type(exc).__name__}: {exc}") from exc
    obs_shape = policy.observation_shape
    env_kwargs = policy.meta.get("env_kwargs") or {}
    required = {"obs_mode": env_kwargs["obs_mode"]} if "obs_mode" in env_kwargs else {}
    env_id = policy.meta.get("env_id")

    def why_not(scenario: Scenario) -> str | None:
        dim = _obs_dim(scenario)
        if obs_shape != (dim,):
            return f"the checkpoint reads {obs_shape} observations, the env gives {dim}"
        if env_id is not None and env_id != scenario.env_id:
            return f"trained on {env_id}, the scenario runs {scenario.env_id}"
        return None

    def applies(scenario: Scenario) -> bool:
        return why_not(scenario) is None

    algo = str(policy.meta.get("algo", "rllib")).upper()
    return PolicySpec(
        policy.name,
        lambda env, scenario: policy,
        f"RLlib {algo} checkpoint {policy.checkpoint}",
        required,
        applies,
        kind,
        str(policy.checkpoint),
        why_not=why_not,
    )


def trained_agents(root: str | Path | None = None) -> dict[str, Path]:
    """Shipped trained agents: folder name -> ``model.zip`` under ``root`` (default
    :data:`TRAINED_DIR`; empty if none)."""
    root = Path(TRAINED_DIR if root is None else root)
    if not root.is_dir():
        return {}
    return {p.parent.name: p for p in sorted(root.glob("*/model.zip"))}


def available_names() -> str:
    """One sentence listing what can be asked for (for error messages)."""
    trained = ", ".join(trained_agents()) or "none shipped"
    return (
        f"known policies: baselines {', '.join(BASELINES)}; trained agents (agents/trained/): {trained}; "
        "or a path to an SB3 model .zip or an RLlib checkpoint folder"
    )


@dataclass(frozen=True)
class PolicyLoader:
    """How a saved policy on disk becomes a :class:`PolicySpec` (``--policy <path>``).

    ``matches(path)``: True if this loader reads ``path`` (a file or a folder);
    ``load(path, algo, name)``: the spec, or ``ValueError`` saying what is wrong with the file.
    """

    name: str
    matches: Callable[[Path], bool]
    load: Callable[[Path, str | None, str | None], PolicySpec]


POLICY_LOADERS: dict[str, PolicyLoader] = {}
"""Loaders of saved policies, tried in order (:func:`register_loader`); the SB3 zip loader last."""


def register_loader(
    name: str, matches: Callable[[Path], bool], load: Callable[[Path, str | None, str | None], PolicySpec]
) -> PolicyLoader:
    """Add a loader of saved policies (e.g. another framework's checkpoints), tried before the SB3
    zip loader; ``ValueError`` if ``name`` is taken."""
    if name in POLICY_LOADERS:
        raise ValueError(f"a policy loader named {name!r} is already registered")
    loader = PolicyLoader(name, matches, load)
    others = dict(POLICY_LOADERS)
    sb3 = others.pop("sb3", None)
    POLICY_LOADERS.clear()
    POLICY_LOADERS.update(others)
    POLICY_LOADERS[name] = loader
    if sb3 is not None:
        POLICY_LOADERS["sb3"] = sb3
    return loader


POLICY_LOADERS["sb3"] = PolicyLoader(
    "sb3",
    lambda path: str(path).endswith(".zip") or path.is_file(),
    lambda path, algo, name: load_sb3(path, algo, name=name),
)


def _is_rllib_checkpoint(path: Path) -> bool:
    from agents.rllib_policy import is_rllib_checkpoint  # no Ray import: only looks for the files

    return path.is_dir() and is_rllib_checkpoint(path)


register_loader("rllib", _is_rllib_checkpoint, lambda path, algo, name: load_rllib(path, name=name))


def resolve_policy(policy: Any, algo: str | None = None, name: str | None = None) -> PolicySpec:
    """A :class:`PolicySpec` from a baseline name, a trained agent's name, a path to a zip, a
    :class:`PolicySpec`, or any object with ``predict``. ``ValueError`` listing what exists otherwise."""
    if isinstance(policy, PolicySpec):
        return policy
    if isinstance(policy, (str, Path)):
        key = str(policy)
        if key in BASELINES:
            return baseline_spec(key)
        trained = trained_agents()
        if key in trained:
            return load_sb3(trained[key], algo, name=key, kind="trained")
        for loader in POLICY_LOADERS.values():
            if loader.matches(Path(key)):
                return loader.load(Path(key), algo, name)
        raise ValueError(f"unknown policy {key!r}; {available_names()}")
    return PolicySpec.from_object(policy, name)


def default_policies(optimal: bool = True, on_request: bool = False) -> list[PolicySpec]:
    """Every importable baseline and every shipped trained agent (what the bare command scores;
    with ``on_request`` also the slow baselines of :data:`ON_REQUEST`, as ``--policy all``).

    A baseline that cannot be imported is skipped with a warning; those of
    :data:`NEEDS_CASADI` are skipped silently when CasADi is missing (the leaderboard says so) or
    when ``optimal`` is False.
    """
    import warnings

    specs = []
    skip_optional = not optimal or casadi_missing() is not None
    for name in BASELINES:
        if (name in NEEDS_CASADI and skip_optional) or (name in ON_REQUEST and not on_request):
            continue
        try:
            specs.append(baseline_spec(name))
        except ValueError as exc:
            warnings.warn(f"skipping baseline {name!r}: {exc}", stacklevel=2)
    for name, path in trained_agents().items():
        try:
            specs.append(load_sb3(path, name=name, kind="trained"))
        except ValueError as exc:
            warnings.warn(f"skipping trained agent {name!r}: {exc}", stacklevel=2)
    return specs
