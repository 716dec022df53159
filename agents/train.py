"""Train a PPO or SAC agent on an attitude env (stable-baselines3, torch on CPU).

Usage::

    python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --seed 0 \\
        [--n-timesteps 2e6] [--n-envs 16] [--hyperparams gamma=0.995 n_steps=256] \\
        [--env-kwargs reward_torque=0.02 initial_angle=[0,1.0]] [--output-dir runs] [--run-name NAME] \\
        [--eval-freq 50000] [--eval-episodes 32] [--checkpoint-freq 200000] [--resume CKPT.zip]

Hyperparameters live in ``agents/hyperparams/<algo>.yml``, keyed by env id, with a ``default``
entry (rl-baselines3-zoo style); the env's entry is merged over ``default`` and ``--hyperparams``
over both. Override values are parsed as YAML (``net_arch=[64,64]``, ``gamma=0.995``,
``learning_rate=lin_3e-4``). Special keys (not SB3 arguments): ``n_timesteps``, ``n_envs``,
``normalize`` (bool or ``VecNormalize`` kwargs), ``env_kwargs``, ``policy``, ``features`` (name of a
feature extractor, see :data:`FEATURES`) and ``features_kwargs``; ``policy_kwargs.activation_fn`` is a
name (``tanh``, ``relu``, ``elu``). ``action_gain`` (PPO, a number in [1, 100]) multiplies the
policy's Gaussian mean before SB3 clips it to the action box
(:class:`agents.action_gain.GainActorCriticPolicy`; saved in the model, so the harness scores it as is).
``residual: {base: eigenaxis, scale: s, base_kwargs: {...}}`` (PPO) trains a residual on the
eigenaxis slew law (``base_kwargs``: its options, :data:`agents.residual.BASE_KWARGS`):
the env's action is ``clip(u_eig + s * clip(r, -1, 1), -1, 1)``, ``r`` the network's action, and
the network sees the observation followed by ``u_eig`` (:mod:`agents.residual`; saved in the
model, so the harness scores it as is).
``pretrain: {expert: optimal, n_slews, noise, epochs, loss, freeze_actor_steps, dagger_rounds, ...}``
(PPO, a pure policy on raw observations; :data:`agents.pretrain.PRETRAIN_KEYS`) fits the actor's
Gaussian mean to the ``optimal`` baseline's actions on training-env slews (behaviour cloning,
:mod:`agents.pretrain`; needs CasADi) before PPO starts, saves that clone as
``pretrained_model.zip`` and records the data set in ``config.yml``; ``freeze_actor_steps`` keeps
the actor fixed while the critic warms up (:class:`agents.callbacks.FreezeActor`).
``log_std_ceiling: [start, end]`` (PPO) caps the Gaussian's ``log_std`` before each rollout at a
ceiling falling linearly from ``start`` to ``end`` over ``n_timesteps`` (:class:`agents.callbacks.LogStdCeiling`).

``reward_shaping`` (``{time_cost, angle_potential, rate_potential, time_to_go_potential,
wheel_momentum_cost, wheel_momentum_margin, action_rate_cost}``, :mod:`agents.shaping`) wraps the training envs in
:class:`agents.shaping.ShapedRewardVecEnv`: a per-step time cost and potential-based shaping on top
of the env's own reward (training only; the evaluation scores the env's suites).

``env_groups`` is a list of env kwargs mappings: the ``n_envs`` training envs are split evenly
among them, each group's config its mapping merged over ``env_kwargs`` (e.g. one actuator lag or
delay per group, fields that are fixed per config), run side by side in one
:class:`agents.mixture.ConcatVecEnv`. With ``residual`` every group (and curriculum stage) must
give the same base law as ``env_kwargs`` (:func:`check_residual_groups`: groups may change the
sensors, lag, delay, authority, faults and disturbances, not the nominal model the law is built on).

``curriculum`` is a list of ``{at: <env steps>, env_kwargs: {...}, env_groups: [...]}`` stages
(``env_kwargs``, ``env_groups`` or both): at each ``at`` the training envs are rebuilt with those
env kwargs (reward weights and curriculum fields only, see
:data:`agents.callbacks.TRAINING_ONLY_FIELDS`) and, with ``env_groups``, that list of groups
from then on (e.g. a motor lag falling stage by stage; a stage without it keeps the groups);
VecNormalize statistics kept.

Outputs in ``<output-dir>/<run-name>/``: ``model.zip`` (final), ``vecnormalize.pkl`` (if used),
``config.yml`` (resolved: algo, env_id, env_kwargs, hyperparams, seed, timesteps, steps reached,
times, ...), ``command.txt``, ``git_revision.txt``, ``train_time_s.txt`` (wall) and
``train_cpu_s.txt`` (process CPU), ``evaluations.csv`` and ``best_model.zip`` (+
``best_vecnormalize.pkl``) from :class:`agents.callbacks.HarnessEvalCallback`, ``checkpoints/``
(every ``--checkpoint-freq`` steps, with VecNormalize statistics; ``--resume`` continues from one)
and ``tb/`` (TensorBoard, when installed). ``--time-budget MINUTES`` stops training early (the
steps reached are recorded). Bad input (unknown algo, env id, hyperparameter or env kwarg, an
override without ``=``) exits with status 2 and a message listing the valid choices.
"""

from __future__ import annotations

import argparse
import inspect
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from agents.provenance import command_line, describe_revision, git_revision, is_dirty
from sc_attitude_env.plain import to_plain

ALGOS = ("ppo", "sac", "recurrentppo")
"""``recurrentppo``: sb3-contrib's ``RecurrentPPO`` (an LSTM policy, ``MlpLstmPolicy``; the
``recurrent`` extra)."""
RECURRENT_POLICIES = ("SkipLstmPolicy",)
"""Policy names of :mod:`agents.recurrent` (``--algo recurrentppo``), beyond sb3-contrib's aliases."""
RECURRENT_HINT = "RecurrentPPO needs sb3-contrib: pip install -e '.[recurrent]' (or pip install 'sb3-contrib>=2.9,<3')"
HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams"
SPECIAL_KEYS = (
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_kwargs",
    "policy",
    "features",
    "features_kwargs",
    "curriculum",
    "reward_shaping",
    "action_gain",
    "env_groups",
    "log_std_ceiling",
    "residual",
    "pretrain",
)
ACTIVATIONS = ("tanh", "relu", "elu", "leaky_relu", "silu")
FEATURES = ("multiscale",)
"""Named feature extractors: ``multiscale`` = :class:`agents.features.MultiScaleExtractor`."""
VEC_ENVS = ("auto", "native", "dummy", "subproc")
ENGINES = ("sb3", "rllib")


class ConfigError(ValueError):
    """Bad command line or hyperparameter file (message names the offending input and the valid choices)."""


# -- parsing ----------------------------------------------------------------------------------------
def parse_overrides(items: list[str] | None, what: str) -> dict[str, Any]:
    """``["a=1", "b=[1,2]"]`` -> ``{"a": 1, "b": [1, 2]}`` (values parsed as YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"{what}: expected key=value, got {item!r} (e.g. {what} gamma=0.99)")
        key, _, raw = item.partition("=")
        key = key.strip()
        if not key:
            raise ConfigError(f"{what}: empty key in {item!r}")
        try:
            out[key] = yaml.safe_load(raw) if raw.strip() else None
        except yaml.YAMLError as exc:
            raise ConfigError(f"{what}: cannot parse value of {key!r}: {raw!r} ({exc})") from None
    return out


def _algo_class(algo: str):
    if algo == "recurrentppo":
        try:
            from sb3_contrib import RecurrentPPO
        except ImportError:
            raise ConfigError(RECURRENT_HINT) from None
        return RecurrentPPO
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


def valid_hyperparams(algo: str) -> list[str]:
    params = inspect.signature(_algo_class(algo).__init__).parameters
    skip = {"self", "env", "policy", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model"}
    return sorted([p for p in params if p not in skip] + list(SPECIAL_KEYS))


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any], path: Path | None = None) -> dict[str, Any]:
    """``default`` entry, then the env's entry, then ``overrides`` (``env_kwargs`` dicts are merged)."""
    flag = "--hyperparams-file" if path is not None else "hyperparameter file"
    path = path or HYPERPARAMS_DIR / f"{algo}.yml"
    try:
        table = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f"{flag} {path}: cannot read ({exc.strerror or exc})") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{flag} {path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(table, dict):
        raise ConfigError(f"{flag} {path}: must be a mapping of env ids to hyperparameters, got {type(table).__name__}")
    if "default" not in table:
        raise ConfigError(f"{flag} {path}: missing 'default' entry")
    for key in ("default", env_id):
        if table.get(key) is not None and not isinstance(table[key], dict):
            raise ConfigError(f"{flag} {path}: entry {key!r} must be a mapping of hyperparameters, got {table[key]!r}")
    hp: dict[str, Any] = {}
    for layer in (table["default"] or {}, table.get(env_id) or {}, overrides):
        for k, v in layer.items():
            if k in ("env_kwargs", "policy_kwargs", "features_kwargs") and isinstance(v, dict):
                hp[k] = {**hp.get(k, {}), **v}
            else:
                hp[k] = v
    valid = valid_hyperparams(algo)
    unknown = sorted(set(hp) - set(valid))
    if unknown:
        raise ConfigError(f"unknown {algo} hyperparameter(s) {unknown}; valid: {', '.join(valid)}")
    return check_hyperparam_values(hp)


def _hp_checks() -> dict[str, Any]:
    """Validators of hyperparameter values: ``name -> f(value, name) -> value`` (raise ValueError)."""
    from sc_attitude_env.core import validation as V

    def num(value: Any, name: str) -> Any:  # YAML reads 3e-4 (no dot) as a string
        if isinstance(value, str):
            try:
                return float(value)
            except ValueError:
                pass
        return value

    def pos(value, name):
        return V.positive(num(value, name), name)

    def nonneg(value, name):
        return V.positive(num(value, name), name, allow_zero=True)

    def unit(value, name):
        return V.in_range(num(value, name), name, 0.0, 1.0)

    def unit_open(value, name):
        return V.in_range(num(value, name), name, 0.0, 1.0, lo_open=True)

    def count(lo):
        return lambda value, name: V.integer(num(value, name), name, lo=lo)

    def schedule(value, name):  # a number > 0 or lin_<number > 0>
        if isinstance(value, str) and value.startswith("lin_"):
            V.positive(num(value[4:], name), f"{name} (lin_<initial value>)")
            return value
        return pos(value, name)

    def optional(check):
        return lambda value, name: None if value is None else check(value, name)

    def flag(value, name):
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be true or false, got {value!r}")
        return value

    def ent_coef(value, name):  # SAC: auto, auto_<init>
        if isinstance(value, str) and (value == "auto" or value.startswith("auto_")):
            if value != "auto":
                V.positive(num(value[5:], name), f"{name} (auto_<initial value>)")
            return value
        return nonneg(value, name)

    def target_entropy(value, name):
        return value if value == "auto" else V.finite(num(value, name), name)

    def train_freq(value, name):
        if isinstance(value, (list, tuple)):
            if len(value) != 2 or value[1] not in ("step", "episode"):
                raise ValueError(f"{name} must be an integer >= 1 or [n, 'step' | 'episode'], got {value!r}")
            return [V.integer(num(value[0], name), name, lo=1), value[1]]
        return V.integer(num(value, name), name, lo=1)

    def gradient_steps(value, name):
        v = V.integer(num(value, name), name, lo=-1)
        if v == 0:
            raise ValueError(f"{name} must be an integer >= 1 or -1 (as many as env steps), got {value!r}")
        return v

    def mapping(value, name):
        if value is not None and not isinstance(value, dict):
            raise ValueError(f"{name} must be a mapping, got {value!r}")
        return value

    def normalize(value, name):
        if not isinstance(value, (bool, dict)):
            raise ValueError(f"{name} must be true, false or a mapping of VecNormalize arguments, got {value!r}")
        return value

    def policy(value, name):
        if not isinstance(value, str) or not value:
            raise ValueError(f"{name} must be a policy name such as MlpPolicy, got {value!r}")
        return value

    def action_gain(value, name):
        from agents.action_gain import check_action_gain

        return check_action_gain(num(value, name), name)

    def log_std_ceiling(value, name):
        if value is None:
            return None
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise ValueError(f"{name} must be [start, end] (log std, end <= start), got {value!r}")
        start, end = (V.finite(num(v, name), name) for v in value)
        if end > start:
            raise ValueError(f"{name} must be [start, end] with end <= start, got {value!r}")
        return [start, end]

    def residual(value, name):
        from agents.residual import check_residual

        return check_residual(value, name)

    def pretrain(value, name):
        from agents.pretrain import check_pretrain

        return check_pretrain(value, name)

    return {
        "action_gain": action_gain,
        "residual": residual,
        "pretrain": pretrain,
        "log_std_ceiling": log_std_ceiling,
        "n_timesteps": pos,
        "n_envs": count(1),
        "learning_rate": schedule,
        "clip_range": schedule,
        "clip_range_vf": optional(schedule),
        "n_steps": count(1),
        "batch_size": count(1),
        "n_epochs": count(1),
        "gamma": unit_open,
        "gae_lambda": unit,
        "ent_coef": ent_coef,
        "vf_coef": nonneg,
        "max_grad_norm": pos,
        "target_kl": optional(pos),
        "normalize_advantage": flag,
        "use_sde": flag,
        "sde_sample_freq": count(-1),
        "stats_window_size": count(1),
        "buffer_size": count(1),
        "learning_starts": count(0),
        "tau": unit_open,
        "train_freq": train_freq,
        "gradient_steps": gradient_steps,
        "target_update_interval": count(1),
        "target_entropy": target_entropy,
        "optimize_memory_usage": flag,
        "use_sde_at_warmup": flag,
        "normalize": normalize,
        "policy": policy,
        "policy_kwargs": mapping,
        "env_kwargs": mapping,
        "features_kwargs": mapping,
    }


def check_hyperparam_values(hp: dict[str, Any]) -> dict[str, Any]:
    """Each known hyperparameter's value in its range (``learning_rate=abc``, ``n_steps=0``,
    ``gamma=2`` raise :class:`ConfigError` naming it); numeric strings (YAML's ``3e-4``) become numbers."""
    checks = _hp_checks()
    out = dict(hp)
    for key, value in hp.items():
        if key in checks:
            try:
                out[key] = checks[key](value, key)
            except ValueError as exc:
                raise ConfigError(f"hyperparameter {exc}") from None
    return out


def check_env_id(env_id: str) -> None:
    import sc_attitude_env

    if env_id not in sc_attitude_env.ENV_IDS:
        raise ConfigError(f"unknown env id {env_id!r}; valid: {', '.join(sc_attitude_env.ENV_IDS)}")


def check_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> None:
    """Build one env so that unknown or invalid kwargs fail before training starts."""
    import gymnasium as gym

    try:
        gym.make(env_id, **env_kwargs).close()
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"env kwargs: {exc}") from None


def check_env_groups(env_id: str, env_kwargs: dict[str, Any], groups: Any, n_envs: int) -> list[dict[str, Any]]:
    """``env_groups``: a non-empty list of env kwargs mappings (each merged over ``env_kwargs`` for
    its share of the ``n_envs`` training envs); each merged config must make the env and give the
    same observation size (the same ``history_length``)."""
    if not isinstance(groups, list) or not groups or not all(isinstance(g, dict) for g in groups):
        raise ConfigError(f"env_groups must be a non-empty list of env kwargs mappings, got {groups!r}")
    if len(groups) > n_envs:
        raise ConfigError(f"env_groups: {len(groups)} groups need n_envs >= {len(groups)}, got {n_envs}")
    for i, g in enumerate(groups):
        try:
            check_env_kwargs(env_id, {**env_kwargs, **g})
        except ConfigError as exc:
            raise ConfigError(f"env_groups[{i}]: {exc}") from None
        if "history_length" in g:  # the observation size: the same for every group
            raise ConfigError(f"env_groups[{i}]: history_length must be the same in every group (set it in env_kwargs)")
    return [dict(g) for g in groups]


def check_curriculum(
    env_id: str,
    env_kwargs: dict[str, Any],
    stages: Any,
    n_timesteps: int,
    n_envs: int | None = None,
) -> list[dict[str, Any]]:
    """``curriculum``: a list of ``{at: <env steps>, env_kwargs: {...}, env_groups: [...]}`` stages
    (``env_kwargs``, ``env_groups`` or both), applied in order of ``at``: the envs are rebuilt with
    ``env_kwargs`` updated (only training-only fields, reward weights and curriculum fields; see
    :data:`agents.callbacks.TRAINING_ONLY_FIELDS`) and, with ``env_groups``, that list of groups from
    then on (each group merged over the updated ``env_kwargs``, as the ``env_groups``
    hyperparameter; any field but ``history_length``); VecNormalize statistics kept. ``n_envs``:
    the number of training envs the groups split (None: stage ``env_groups`` are refused, e.g. by
    an engine without groups)."""
    from agents.callbacks import TRAINING_ONLY_FIELDS

    if not stages:
        return []
    keys = ("at", "env_kwargs", "env_groups")
    if not isinstance(stages, list) or not all(
        isinstance(st, dict) and "at" in st and set(st) <= set(keys) and len(st) > 1 for st in stages
    ):
        raise ConfigError(
            f"curriculum must be a list of {{at: steps, env_kwargs: {{...}}, env_groups: [...]}} stages "
            f"(env_kwargs, env_groups or both), got {stages!r}"
        )
    for st in stages:
        if isinstance(st["at"], bool) or not isinstance(st["at"], (int, float)) or not math.isfinite(st["at"]):
            raise ConfigError(f"curriculum stage 'at' must be a number of env steps > 0, got {st['at']!r}")
        if not isinstance(st.get("env_kwargs", {}), dict):
            raise ConfigError(f"curriculum stage env_kwargs must be a mapping, got {st['env_kwargs']!r}")
        if "env_groups" in st and n_envs is None:
            raise ConfigError("curriculum stages with env_groups are not supported here (SB3 engine only)")
    out, kw = [], dict(env_kwargs)
    for st in sorted(stages, key=lambda st: float(st["at"])):
        at = int(float(st["at"]))
        if at <= 0:
            raise ConfigError(f"curriculum stage at {at} must be > 0 env steps")
        if at >= n_timesteps:  # never reached (e.g. a short smoke run): dropped
            print(f"note: curriculum stage at {at} >= n_timesteps {n_timesteps} is dropped", file=sys.stderr)
            continue
        stage_kw = dict(st.get("env_kwargs", {}))
        bad = sorted(set(stage_kw) - TRAINING_ONLY_FIELDS)
        if bad:
            raise ConfigError(f"curriculum may only change {sorted(TRAINING_ONLY_FIELDS)}, got {bad}")
        kw = {**kw, **stage_kw}
        check_env_kwargs(env_id, kw)
        stage: dict[str, Any] = {"at": at, "env_kwargs": stage_kw}
        if "env_groups" in st:
            try:
                stage["env_groups"] = check_env_groups(env_id, kw, st["env_groups"], int(n_envs))
            except ConfigError as exc:
                raise ConfigError(f"curriculum stage at {at}: {exc}") from None
        out.append(stage)
    return out


def curriculum_stages(cfg: dict[str, Any]) -> list[tuple[int, dict[str, Any], list[dict[str, Any]] | None]]:
    """``(end step, env kwargs, env groups or None)`` of each stage of a resolved run config: the
    stage before the first ``at`` has the run's own ``env_kwargs`` and ``env_groups``; each
    curriculum stage updates the kwargs and, with ``env_groups``, replaces the groups."""
    hp = cfg["hyperparams"]
    stages, kw, groups = [], dict(cfg["env_kwargs"]), hp.get("env_groups")
    for st in hp.get("curriculum") or []:
        stages.append((st["at"], dict(kw), groups))
        kw = {**kw, **st["env_kwargs"]}
        groups = st.get("env_groups", groups)
    stages.append((cfg["n_timesteps"], kw, groups))
    return stages


# -- building -----------------------------------------------------------------------------------------
def _schedule(value: Any) -> Any:
    """``"lin_3e-4"`` -> linear schedule from 3e-4 to 0 (zoo convention)."""
    if isinstance(value, str) and value.startswith("lin_"):
        v0 = float(value[4:])
        return lambda progress: progress * v0
    return value


def sb3_kwargs(algo: str, hp: dict[str, Any]) -> dict[str, Any]:
    """Hyperparameters -> SB3 constructor kwargs (names resolved to objects)."""
    import torch.nn as nn

    kw = {k: v for k, v in hp.items() if k not in SPECIAL_KEYS}
    for k in ("learning_rate", "clip_range"):
        if k in kw:
            kw[k] = _schedule(kw[k])
    for k in ("batch_size", "n_steps", "n_epochs", "buffer_size", "learning_starts", "gradient_steps"):
        if k in kw and isinstance(kw[k], float):
            kw[k] = int(kw[k])
    if isinstance(kw.get("train_freq"), list):
        kw["train_freq"] = tuple(kw["train_freq"])
    pk = dict(kw.get("policy_kwargs") or {})
    if "activation_fn" in pk:
        acts = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU, "silu": nn.SiLU}
        if pk["activation_fn"] not in acts:
            raise ConfigError(f"policy_kwargs.activation_fn must be one of {ACTIVATIONS}, got {pk['activation_fn']!r}")
        pk["activation_fn"] = acts[pk["activation_fn"]]
    feats = hp.get("features")
    if feats:
        if feats not in FEATURES:
            raise ConfigError(f"features must be one of {FEATURES} or null, got {feats!r}")
        from agents.features import MultiScaleExtractor

        pk["features_extractor_class"] = MultiScaleExtractor
        pk["features_extractor_kwargs"] = dict(hp.get("features_kwargs") or {})
    gain = hp.get("action_gain")
    if gain is not None and float(gain) != 1.0:
        if algo != "ppo":
            raise ConfigError(f"action_gain is for PPO (SAC squashes its actions with tanh), got algo {algo!r}")
        pk["action_gain"] = float(gain)
    res = hp.get("residual")
    if res is not None:
        if algo != "ppo" or hp.get("use_sde"):
            raise ConfigError("residual is for PPO with a diagonal Gaussian (use_sde false)")
        pk["residual_base"], pk["residual_scale"] = res["base"], float(res["scale"])
        if res.get("base_kwargs"):
            pk["residual_base_kwargs"] = dict(res["base_kwargs"])
    if hp.get("log_std_ceiling") is not None and (algo != "ppo" or hp.get("use_sde")):
        raise ConfigError("log_std_ceiling is for PPO with a diagonal Gaussian (use_sde false)")
    if pk:
        kw["policy_kwargs"] = pk
    return kw


def policy_class(hp: dict[str, Any]) -> Any:
    """The policy argument of the SB3 constructor: ``hp["policy"]`` (default ``MlpPolicy``), or
    :class:`agents.action_gain.GainActorCriticPolicy` when ``action_gain`` is set and not 1,
    :class:`agents.residual.ResidualActorCriticPolicy` when ``residual`` is set."""
    if hp.get("residual") is not None:
        if hp.get("policy", "MlpPolicy") != "MlpPolicy":
            raise ConfigError(f"residual needs policy MlpPolicy, got {hp.get('policy')!r}")
        from agents.residual import ResidualActorCriticPolicy

        return ResidualActorCriticPolicy
    gain = hp.get("action_gain")
    if gain is not None and float(gain) != 1.0:
        if hp.get("policy", "MlpPolicy") != "MlpPolicy":
            raise ConfigError(f"action_gain needs policy MlpPolicy, got {hp.get('policy')!r}")
        from agents.action_gain import GainActorCriticPolicy

        return GainActorCriticPolicy
    name = hp.get("policy", "MlpPolicy")
    if name in RECURRENT_POLICIES:  # agents.recurrent's classes (RecurrentPPO)
        from agents.recurrent import POLICIES

        return POLICIES[name]
    return name


def make_vec_env(
    env_id: str,
    n_envs: int,
    seed: int,
    env_kwargs: dict[str, Any],
    kind: str = "auto",
    groups: list[dict[str, Any]] | None = None,
):
    """The training VecEnv: the native vector env adapter when available (``auto``/``native``),
    else SB3's ``DummyVecEnv`` of Monitor-wrapped single envs. Returns ``(venv, kind_used)``.

    ``groups`` (the ``env_groups`` hyperparameter): a list of env kwargs overrides; ``n_envs`` is
    split evenly among them (:func:`agents.mixture.split_envs`) and the groups run side by side
    in one :class:`agents.mixture.ConcatVecEnv` (sub-env ``i`` seeded ``seed + i``)."""
    if groups:
        from agents.mixture import ConcatVecEnv, split_envs

        parts, used, start = [], kind, 0
        for count, over in zip(split_envs(n_envs, len(groups)), groups):
            venv, used = make_vec_env(env_id, count, seed + start, {**env_kwargs, **over}, kind)
            parts.append(venv)
            start += count
        return ConcatVecEnv(parts), used
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if kind in ("auto", "native"):
        try:
            from sc_attitude_env.sb3 import make_sb3_vec_env

            return make_sb3_vec_env(env_id, n_envs, seed, **env_kwargs), "native"
        except ImportError:
            if kind == "native":
                raise ConfigError("--vec-env native: sc_attitude_env.sb3 is not available") from None
    cls = SubprocVecEnv if kind == "subproc" else DummyVecEnv
    return sb3_make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs, vec_env_cls=cls), (
        "subproc" if kind == "subproc" else "dummy"
    )


def shape_rewards(venv, hp: dict[str, Any]):
    """``venv`` wrapped in :class:`agents.shaping.ShapedRewardVecEnv` when ``hp`` has ``reward_shaping``."""
    spec = hp.get("reward_shaping")
    if not spec:
        return venv
    from agents.shaping import ShapedRewardVecEnv

    return ShapedRewardVecEnv(venv, gamma=float(hp.get("gamma", 0.99)), **spec)


def check_residual_base(env_id: str, env_kwargs: dict[str, Any], spec: dict[str, Any]) -> Any:
    """The base law of ``residual`` built from one env of the training config
    (:class:`agents.residual.EigenaxisBase`); :class:`ConfigError` if the env does not suit it
    (e.g. the orbital frame)."""
    import gymnasium as gym

    from agents.residual import EigenaxisBase

    env = gym.make(env_id, **env_kwargs)
    try:
        return EigenaxisBase.from_env(env, **spec.get("base_kwargs", {}))
    except ValueError as exc:
        raise ConfigError(f"residual: the eigenaxis law does not suit {env_id}: {exc}") from None
    finally:
        env.close()


def check_residual_groups(env_id: str, env_kwargs: dict[str, Any], hp: dict[str, Any], n_timesteps: int) -> None:
    """A residual run has one base law, built from ``env_kwargs`` (:func:`residual_env`): every
    training config of the run (each ``env_groups`` entry and each curriculum stage's kwargs and
    groups) must give the same base (:func:`agents.residual.base_model_mismatch`: the same nominal
    plant, wheels and success angle). Groups may differ in what the law cannot see: sensors, lag,
    delay, authority, faults, disturbances, the true plant's draws. :class:`ConfigError` names the
    group and the field otherwise."""
    import gymnasium as gym

    from agents.residual import base_model_mismatch
    from baselines.policy import env_config

    def config(kw: dict[str, Any]) -> Any:
        env = gym.make(env_id, **kw)
        try:
            return env_config(env)
        finally:
            env.close()

    ref = config(env_kwargs)
    run = {"hyperparams": hp, "env_kwargs": env_kwargs, "n_timesteps": n_timesteps}
    for k, (_, kw, groups) in enumerate(curriculum_stages(run)):
        where = "" if k == 0 else f"curriculum stage {k} (at {hp['curriculum'][k - 1]['at']}): "
        for j, over in enumerate(groups or [{}]):
            field = base_model_mismatch(ref, config({**kw, **over}))
            if field is not None:
                what = f"env_groups[{j}]" if groups else "env_kwargs"
                raise ConfigError(
                    f"residual: {where}{what} changes the base law's model ({field}); a residual run has "
                    "one base law, so its training configs may differ only in what the law cannot see "
                    "(sensors, lag, delay, authority, faults, disturbances, the true plant's draws)"
                )


def check_pretrain_config(
    algo: str, env_id: str, env_kwargs: dict[str, Any], hp: dict[str, Any], staged_groups: bool = False
) -> None:
    """:class:`ConfigError` unless ``pretrain`` (:mod:`agents.pretrain`) suits the run: PPO with a
    diagonal Gaussian, a pure policy (no ``residual``, one env config: no ``env_groups``), raw
    observations (``norm_obs`` off: the clone is fitted on the env's observation), a rest-to-rest
    inertial env the expert applies to, and CasADi installed."""
    if algo not in ("ppo", "recurrentppo") or hp.get("use_sde"):
        raise ConfigError("pretrain is for PPO or RecurrentPPO with a diagonal Gaussian (use_sde false)")
    if algo == "recurrentppo" and (hp["pretrain"]["expert"] != "eigenaxis" or hp["pretrain"]["dagger_rounds"]):
        raise ConfigError(
            "pretrain for recurrentppo needs expert eigenaxis and dagger_rounds 0 (episodes are cloned whole)"
        )
    if hp.get("residual") is not None:
        raise ConfigError(
            "hyperparameters pretrain and residual cannot be combined (the expert is cloned as a pure policy)"
        )
    if hp.get("env_groups") or staged_groups:
        raise ConfigError("hyperparameters pretrain and env_groups cannot be combined (one expert data set per run)")
    norm = hp.get("normalize", False)
    if norm is True or (isinstance(norm, dict) and norm.get("norm_obs", True)):
        raise ConfigError("pretrain needs normalize.norm_obs false (the clone is fitted on the raw observation)")
    if hp["pretrain"]["expert"] == "eigenaxis":  # the batched eigenaxis law (agents.residual), no CasADi
        check_residual_base(env_id, env_kwargs, {"base_kwargs": hp["pretrain"]["expert_kwargs"]})
        for i, over in enumerate(hp["pretrain"]["groups"]):
            try:
                check_env_kwargs(env_id, {**env_kwargs, **over})
            except ConfigError as exc:
                raise ConfigError(f"pretrain.groups[{i}]: {exc}") from None
            check_residual_base(env_id, {**env_kwargs, **over}, {"base_kwargs": hp["pretrain"]["expert_kwargs"]})
        return
    from baselines.optimal import INSTALL_HINT, is_available

    if not is_available():
        raise ConfigError(f"pretrain (expert optimal) needs CasADi: {INSTALL_HINT}")
    import gymnasium as gym

    from baselines.optimal import OptimalSlewController

    env = gym.make(env_id, **env_kwargs)
    try:
        OptimalSlewController.from_env(env)
    except ValueError as exc:
        raise ConfigError(f"pretrain: the optimal expert does not suit {env_id}: {exc}") from None
    finally:
        env.close()


def residual_env(venv, env_id: str, env_kwargs: dict[str, Any], hp: dict[str, Any]):
    """``venv`` wrapped in :class:`agents.residual.ResidualVecEnv` (the base law built from one env of
    the training config) when ``hp`` has ``residual``; outside the reward shaping, which sees the
    env's own observation and action."""
    spec = hp.get("residual")
    if spec is None:
        return venv
    from agents.residual import ResidualVecEnv

    return ResidualVecEnv(venv, check_residual_base(env_id, env_kwargs, spec), spec["scale"])


# -- CLI ----------------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m agents.train",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--engine",
        default="sb3",
        choices=ENGINES,
        help="sb3 (default: stable-baselines3, this module) or rllib (Ray RLlib, agents.rllib_train; "
        "its options: python -m agents.train --engine rllib --help)",
    )
    p.add_argument("--algo", required=True, help=f"one of {', '.join(ALGOS)}")
    p.add_argument("--env", required=True, help="env id, e.g. ScAttitude/Reorient-v0")
    p.add_argument("--seed", type=int, default=0, help="seed of the run: training sub-env i gets seed + i (default 0)")
    p.add_argument("--n-timesteps", type=float, default=None, help="total env steps (overrides the YAML)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs (overrides the YAML)")
    p.add_argument(
        "--hyperparams", nargs="*", default=[], metavar="KEY=VALUE", help="hyperparameter overrides (YAML values)"
    )
    p.add_argument(
        "--env-kwargs",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="env kwargs overrides (AttitudeConfig fields, YAML values)",
    )
    p.add_argument(
        "--hyperparams-file", type=Path, default=None, help="YAML file instead of agents/hyperparams/<algo>.yml"
    )
    p.add_argument("--output-dir", type=Path, default=Path("runs"), help="parent of the run folder (default: runs)")
    p.add_argument("--run-name", default=None, help="default: <algo>-<env>-s<seed>")
    p.add_argument("--eval-freq", type=float, default=50_000, help="env steps between evaluations (0: none)")
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=32,
        help="episodes per evaluation: the first N of the validation build of the env's harness suite (slew, "
        "orbital), else of seeded episodes of the env (default 32)",
    )
    p.add_argument("--no-harness", action="store_true", help="evaluate with the fallback, never the harness")
    p.add_argument("--checkpoint-freq", type=float, default=200_000, help="env steps between checkpoints (0: none)")
    p.add_argument("--resume", type=Path, default=None, help="checkpoint .zip to continue training from")
    p.add_argument(
        "--resume-action-scale",
        type=float,
        default=None,
        metavar="K",
        help="with --resume (PPO): multiply the resumed policy's Gaussian mean by K before training "
        "(agents.action_gain.scale_policy_mean; a warm start for another loop gain)",
    )
    p.add_argument(
        "--resume-std",
        type=float,
        default=None,
        metavar="S",
        help="with --resume (PPO): set the resumed policy's Gaussian standard deviation to S before "
        "training (agents.action_gain.set_policy_std; exploration again after it has shrunk)",
    )
    p.add_argument(
        "--time-budget",
        type=float,
        default=None,
        metavar="MINUTES",
        help="stop training after this much wall time (the steps reached are saved in config.yml)",
    )
    p.add_argument(
        "--vec-env",
        default="auto",
        choices=VEC_ENVS,
        help="training VecEnv: the native adapter (auto: when available), or SB3's DummyVecEnv / SubprocVecEnv",
    )
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument(
        "--progress-bar",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="show a progress bar (default: when stderr is a terminal)",
    )
    p.add_argument("--verbose", type=int, default=0, help="SB3's verbose level (default 0)")
    return p


def check_args(args: argparse.Namespace) -> None:
    """The flags' own ranges, files and folders, before anything runs (raises :class:`ConfigError`
    naming the flag)."""
    import zipfile

    from sc_attitude_env.core import validation as V

    def check(fn, *a, **kw):
        try:
            return fn(*a, **kw)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None

    if args.seed < 0:
        raise ConfigError(f"--seed must be an integer >= 0, got {args.seed}")
    if args.n_timesteps is not None:
        check(V.positive, args.n_timesteps, "--n-timesteps")
    if args.n_envs is not None and args.n_envs < 1:
        raise ConfigError(f"--n-envs must be an integer >= 1, got {args.n_envs}")
    check(V.positive, args.eval_freq, "--eval-freq", allow_zero=True)
    if args.eval_episodes < 1:
        raise ConfigError(f"--eval-episodes must be an integer >= 1, got {args.eval_episodes}")
    check(V.positive, args.checkpoint_freq, "--checkpoint-freq", allow_zero=True)
    if args.time_budget is not None:
        check(V.positive, args.time_budget, "--time-budget", unit="minutes")
    if args.threads < 1:
        raise ConfigError(f"--threads must be an integer >= 1, got {args.threads}")
    if args.run_name is not None:
        check(V.plain_name, args.run_name, "--run-name")
    check(V.writable_dir, args.output_dir, "--output-dir")
    if args.hyperparams_file is not None and not Path(args.hyperparams_file).is_file():
        raise ConfigError(f"--hyperparams-file {args.hyperparams_file}: no such file")
    if args.resume is not None:
        if not Path(args.resume).is_file():
            raise ConfigError(f"--resume {args.resume}: file not found")
        try:
            with zipfile.ZipFile(args.resume) as z:
                names = set(z.namelist())
                bad = z.testzip()
        except (zipfile.BadZipFile, OSError) as exc:
            raise ConfigError(f"--resume {args.resume}: not a stable-baselines3 model zip ({exc})") from None
        if bad is not None or not {"data", "policy.pth"} <= names:
            raise ConfigError(f"--resume {args.resume}: not a stable-baselines3 model zip (needs data and policy.pth)")
    for flag, value in (("--resume-action-scale", args.resume_action_scale), ("--resume-std", args.resume_std)):
        if value is None:
            continue
        if args.resume is None:
            raise ConfigError(f"{flag} needs --resume")
        if args.algo.lower() != "ppo":
            raise ConfigError(f"{flag} is for PPO (a Gaussian policy), got --algo {args.algo}")
        check(V.positive, value, flag)


def resolve(args: argparse.Namespace) -> dict[str, Any]:
    """Validate the command line; return the resolved run config (raises :class:`ConfigError`)."""
    check_args(args)
    algo = args.algo.lower()
    if algo not in ALGOS:
        raise ConfigError(f"unknown algo {args.algo!r}; valid: {', '.join(ALGOS)}")
    check_env_id(args.env)
    hp_over = parse_overrides(args.hyperparams, "--hyperparams")
    env_over = parse_overrides(args.env_kwargs, "--env-kwargs")
    hp = load_hyperparams(algo, args.env, hp_over, args.hyperparams_file)
    if algo == "recurrentppo":
        hp.setdefault("policy", "MlpLstmPolicy")
    env_kwargs = {**(hp.pop("env_kwargs", None) or {}), **env_over}
    check_env_kwargs(args.env, env_kwargs)
    n_timesteps = int(float(args.n_timesteps if args.n_timesteps is not None else hp.pop("n_timesteps", 1e6)))
    hp.pop("n_timesteps", None)
    n_envs = int(args.n_envs if args.n_envs is not None else hp.pop("n_envs", 1))
    hp.pop("n_envs", None)
    if n_timesteps <= 0 or n_envs <= 0:
        raise ConfigError(f"n_timesteps and n_envs must be > 0, got {n_timesteps}, {n_envs}")
    if algo in ("ppo", "recurrentppo") and int(hp.get("n_steps", 2048)) * n_envs < 2:
        raise ConfigError(f"n_steps * n_envs must be > 1 for PPO, got {hp.get('n_steps')} * {n_envs}")
    sb3_kwargs(algo, hp)  # validates names early
    policy_class(hp)
    if "reward_shaping" in hp:
        from agents.shaping import check_shaping

        try:
            hp["reward_shaping"] = check_shaping(hp["reward_shaping"])
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    aliases = sorted(getattr(_algo_class(algo), "policy_aliases", {}))
    if algo == "recurrentppo":
        aliases += list(RECURRENT_POLICIES)
    elif hp.get("policy") in RECURRENT_POLICIES:
        raise ConfigError(f"policy {hp['policy']} is for --algo recurrentppo")
    if aliases and hp.get("policy", "MlpPolicy") not in aliases:
        raise ConfigError(f"hyperparameter policy must be one of {', '.join(aliases)}, got {hp.get('policy')!r}")
    if hp.get("residual") is not None:
        check_residual_base(args.env, env_kwargs, hp["residual"])
    staged_groups = any(isinstance(st, dict) and "env_groups" in st for st in hp.get("curriculum") or [])
    if hp.get("pretrain") is not None:
        check_pretrain_config(algo, args.env, env_kwargs, hp, staged_groups)
    if "env_groups" in hp:
        hp["env_groups"] = check_env_groups(args.env, env_kwargs, hp["env_groups"], n_envs)
    hp["curriculum"] = check_curriculum(args.env, env_kwargs, hp.get("curriculum"), n_timesteps, n_envs)
    if not hp["curriculum"]:
        hp.pop("curriculum")
    if hp.get("residual") is not None:
        check_residual_groups(args.env, env_kwargs, hp, n_timesteps)
    slug = args.env.split("/")[-1].split("-")[0].lower()
    return {
        "algo": algo,
        "env_id": args.env,
        "env_kwargs": env_kwargs,
        "hyperparams": hp,
        "seed": int(args.seed),
        "n_timesteps": n_timesteps,
        "n_envs": n_envs,
        "run_name": args.run_name or f"{algo}-{slug}-s{args.seed}",
    }


def train(args: argparse.Namespace, argv: list[str], cfg: dict[str, Any] | None = None) -> Path:
    cfg = cfg or resolve(args)
    import torch

    torch.set_num_threads(max(1, args.threads))
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import HarnessEvalCallback, StopOnWallTime

    run_dir = args.output_dir / cfg["run_name"]
    run_dir.mkdir(parents=True, exist_ok=True)
    hp = dict(cfg["hyperparams"])
    normalize = hp.get("normalize", False)
    algo_cls = _algo_class(cfg["algo"])
    venv, vec_kind = make_vec_env(
        cfg["env_id"], cfg["n_envs"], cfg["seed"], cfg["env_kwargs"], args.vec_env, hp.get("env_groups")
    )
    venv = residual_env(shape_rewards(venv, hp), cfg["env_id"], cfg["env_kwargs"], hp)
    if normalize:
        nkw = dict(normalize) if isinstance(normalize, dict) else {}
        nkw.setdefault("gamma", hp.get("gamma", 0.99))
        if args.resume is not None:
            vn_path = _resume_vecnormalize(args.resume)
            venv = VecNormalize.load(str(vn_path), venv)
            venv.training = True
        else:
            venv = VecNormalize(venv, **nkw)
    try:
        import tensorboard  # noqa: F401

        tb = str(run_dir / "tb")
    except ImportError:
        tb = None
    if args.resume is not None:
        model = algo_cls.load(args.resume, env=venv, tensorboard_log=tb, device="cpu")
        replay = args.resume.with_name(args.resume.stem.replace("_steps", "") + "_replay_buffer.pkl")
        if cfg["algo"] == "sac" and replay.exists():
            model.load_replay_buffer(replay)
        if args.resume_action_scale is not None:
            from agents.action_gain import scale_policy_mean

            try:
                scale_policy_mean(model, args.resume_action_scale)
            except ValueError as exc:
                raise ConfigError(f"--resume-action-scale: {exc}") from None
        if args.resume_std is not None:
            from agents.action_gain import set_policy_std

            try:
                set_policy_std(model, args.resume_std)
            except ValueError as exc:
                raise ConfigError(f"--resume-std: {exc}") from None
    else:
        model = algo_cls(
            policy_class(hp),
            venv,
            seed=cfg["seed"],
            device="cpu",
            tensorboard_log=tb,
            verbose=args.verbose,
            **sb3_kwargs(cfg["algo"], hp),
        )
    pretrain_record, pre_wall, pre_cpu = None, 0.0, 0.0
    if hp.get("pretrain") is not None and args.resume is None:
        from agents.pretrain import pretrain_model

        w0, p0 = time.perf_counter(), time.process_time()
        pretrain_record = pretrain_model(model, cfg["env_id"], cfg["env_kwargs"], hp["pretrain"], seed=cfg["seed"])
        pre_wall, pre_cpu = time.perf_counter() - w0, time.process_time() - p0
        pretrain_record["wall_s"] = round(pre_wall, 1)
        print(f"[pretrain] {pretrain_record}", flush=True)
        model.save(run_dir / "pretrained_model.zip")
    revision = git_revision()
    command = command_line("agents.train", argv)
    config_out = {
        "algo": cfg["algo"],
        "env_id": cfg["env_id"],
        "env_kwargs": to_plain(cfg["env_kwargs"]),
        "hyperparams": to_plain(hp),
        "seed": cfg["seed"],
        "n_timesteps": cfg["n_timesteps"],
        "n_envs": cfg["n_envs"],
        "normalize": bool(normalize),
        "vec_env": vec_kind,
        "torch_threads": max(1, args.threads),
        "git_revision": revision,
        "resumed_from": str(args.resume) if args.resume else None,
        **({"resume_action_scale": float(args.resume_action_scale)} if args.resume_action_scale is not None else {}),
        **({"resume_std": float(args.resume_std)} if args.resume_std is not None else {}),
        **({"pretrain": pretrain_record} if pretrain_record is not None else {}),
        "python": platform.python_version(),
        "torch": str(torch.__version__),
        "stable_baselines3": __import__("stable_baselines3").__version__,
        **({"sb3_contrib": __import__("sb3_contrib").__version__} if cfg["algo"] == "recurrentppo" else {}),
    }
    (run_dir / "config.yml").write_text(yaml.safe_dump(config_out, sort_keys=False))
    cmd_file = run_dir / "command.txt"
    if args.resume is not None and cmd_file.exists():  # keep the history: first command, then each resume
        cmd_file.write_text(cmd_file.read_text() + command + "\n")
    else:
        cmd_file.write_text(command + "\n")
    (run_dir / "git_revision.txt").write_text(revision + "\n")
    if is_dirty(revision):
        print(f"warning: {describe_revision(revision)}; commit first for a run meant to be shipped", file=sys.stderr)

    callbacks = []
    if args.eval_freq and args.eval_freq > 0:
        callbacks.append(
            HarnessEvalCallback(
                run_dir,
                cfg["env_id"],
                cfg["env_kwargs"],
                int(args.eval_freq),
                args.eval_episodes,
                use_harness=not args.no_harness,
            )
        )
    if args.checkpoint_freq and args.checkpoint_freq > 0:
        callbacks.append(
            CheckpointCallback(
                max(1, int(args.checkpoint_freq) // cfg["n_envs"]),
                str(run_dir / "checkpoints"),
                name_prefix="rl_model",
                save_vecnormalize=bool(normalize),
                save_replay_buffer=False,
            )
        )
    if hp.get("pretrain") is not None and hp["pretrain"]["freeze_actor_steps"] > 0:
        from agents.callbacks import FreezeActor

        callbacks.append(FreezeActor(hp["pretrain"]["freeze_actor_steps"]))
    if hp.get("log_std_ceiling") is not None:
        from agents.callbacks import LogStdCeiling

        callbacks.append(LogStdCeiling(*hp["log_std_ceiling"], cfg["n_timesteps"]))
    if args.time_budget is not None:
        if args.time_budget <= 0:
            raise ConfigError(f"--time-budget must be > 0 minutes, got {args.time_budget}")
        callbacks.append(StopOnWallTime(60.0 * args.time_budget))
    progress = args.progress_bar if args.progress_bar is not None else sys.stderr.isatty()
    resumed_wall = resumed_steps = None
    if args.resume is not None and (run_dir / "evaluations.csv").exists():
        import csv

        rows = [
            r
            for r in csv.DictReader((run_dir / "evaluations.csv").open())
            if int(float(r["timesteps"])) <= model.num_timesteps
        ]
        if rows:
            resumed_wall, resumed_steps = float(rows[-1]["wall_time_s"]), model.num_timesteps
    t0, c0 = time.perf_counter(), time.process_time()
    # stages: (end step, env kwargs, env groups) - one model.learn per stage, envs rebuilt between stages
    stages = curriculum_stages(cfg)
    callback = CallbackList(callbacks)
    first = True
    for end, stage_kwargs, stage_groups in stages:
        if model.num_timesteps >= end:
            continue
        if stage_kwargs != cfg["env_kwargs"] or stage_groups != hp.get("env_groups") or not first:
            venv = _rebuild_venv(model, cfg, stage_kwargs, args.vec_env, stage_groups)
        if len(stages) > 1:
            groups_note = "" if stage_groups is None else f", env groups {stage_groups}"
            print(
                f"[curriculum] steps {model.num_timesteps}..{end}: env kwargs {stage_kwargs}{groups_note}", flush=True
            )
        model.learn(
            end - model.num_timesteps,
            callback=callback,
            progress_bar=progress,
            reset_num_timesteps=first and args.resume is None,
            tb_log_name=cfg["run_name"],
        )
        first = False
        if model.num_timesteps < end:  # stopped early (time budget)
            break
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    elapsed, cpu = elapsed + pre_wall, cpu + pre_cpu  # the training's times include the cloning's
    prev = prev_cpu = 0.0
    if args.resume is not None and (run_dir / "train_time_s.txt").exists():
        prev = float((run_dir / "train_time_s.txt").read_text().split()[0])
        if (run_dir / "train_cpu_s.txt").exists():
            prev_cpu = float((run_dir / "train_cpu_s.txt").read_text().split()[0])
    elif args.resume is not None and resumed_wall is not None:
        # the previous run died before writing its times: its last evaluation's wall clock is the
        # best record of its wall time (its CPU time is unknown and not counted)
        prev = resumed_wall
        config_out["cpu_time_excludes_steps_before"] = int(resumed_steps)
    model.save(run_dir / "model.zip")
    config_out["trained_timesteps"] = int(model.num_timesteps)
    config_out["train_time_s"] = round(prev + elapsed, 1)
    config_out["train_cpu_s"] = round(prev_cpu + cpu, 1)
    (run_dir / "config.yml").write_text(yaml.safe_dump(config_out, sort_keys=False))
    if normalize:
        model.get_vec_normalize_env().save(str(run_dir / "vecnormalize.pkl"))
    # wall time of model.learn (evaluations and checkpoints included) and the process CPU time
    # (the machine may be shared: CPU time ~ wall time on an otherwise idle core)
    (run_dir / "train_time_s.txt").write_text(f"{prev + elapsed:.1f}\n")
    (run_dir / "train_cpu_s.txt").write_text(f"{prev_cpu + cpu:.1f}\n")
    venv.close()
    print(
        f"saved {run_dir}/model.zip after {model.num_timesteps} steps in {elapsed:.0f} s wall, {cpu:.0f} s CPU "
        f"({model.num_timesteps / max(elapsed, 1e-9):.0f} steps/s, vec env {vec_kind})"
    )
    return run_dir


def _rebuild_venv(
    model: Any, cfg: dict[str, Any], env_kwargs: dict[str, Any], kind: str, groups: list[dict[str, Any]] | None = None
):
    """New training envs with ``env_kwargs`` and ``groups`` (curriculum stage), keeping VecNormalize statistics."""
    from stable_baselines3.common.vec_env import VecNormalize

    old = model.get_env()
    seed = cfg["seed"] + model.num_timesteps  # fresh episodes, still determined by the seed
    venv, _ = make_vec_env(cfg["env_id"], cfg["n_envs"], seed, env_kwargs, kind, groups)
    venv = residual_env(shape_rewards(venv, cfg["hyperparams"]), cfg["env_id"], env_kwargs, cfg["hyperparams"])
    if isinstance(old, VecNormalize):
        new = VecNormalize(
            venv,
            training=True,
            norm_obs=old.norm_obs,
            norm_reward=old.norm_reward,
            clip_obs=old.clip_obs,
            clip_reward=old.clip_reward,
            gamma=old.gamma,
            epsilon=old.epsilon,
        )
        for attr in ("obs_rms", "ret_rms"):
            if attr in vars(old):
                setattr(new, attr, vars(old)[attr])
        venv = new
    model.set_env(venv)
    old.close()
    return venv


def _resume_vecnormalize(ckpt: Path) -> Path:
    """VecNormalize statistics saved with a checkpoint (``rl_model_<N>_steps.zip`` ->
    ``rl_model_vecnormalize_<N>_steps.pkl``) or next to a final/best model."""
    stem = ckpt.stem
    candidates = []
    if stem.startswith("rl_model_") and stem.endswith("_steps"):
        candidates.append(ckpt.with_name(stem.replace("rl_model_", "rl_model_vecnormalize_") + ".pkl"))
    candidates += [ckpt.with_name(stem.replace("model", "vecnormalize") + ".pkl"), ckpt.with_name("vecnormalize.pkl")]
    for c in candidates:
        if c.exists():
            return c
    raise ConfigError(f"--resume {ckpt}: no VecNormalize statistics found (looked for {[str(c) for c in candidates]})")


def _engine(argv: list[str]) -> str:
    """The ``--engine`` of a command line (``sb3`` if absent or unparsable)."""
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--engine", default="sb3")
    known, _ = pre.parse_known_args(argv)
    return known.engine


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if _engine(argv) == "rllib":  # Ray RLlib: its own options and outputs (agents/rllib_train.py)
        from agents.rllib_train import main as rllib_main

        return rllib_main(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        cfg = resolve(args)
    except ConfigError as exc:
        parser.error(str(exc))
    run_dir = args.output_dir / cfg["run_name"]
    new_dir = not run_dir.exists()
    try:
        train(args, argv, cfg)
    except BaseException as exc:
        # a failed run leaves no partial folder behind: one this command created is removed unless
        # training produced something to keep (an evaluation, a checkpoint, a model)
        if new_dir and run_dir.is_dir() and not any((run_dir / f).exists() for f in _TRAINING_OUTPUTS):
            import shutil

            shutil.rmtree(run_dir, ignore_errors=True)
        if isinstance(exc, ConfigError):
            parser.error(str(exc))
        raise
    return 0


_TRAINING_OUTPUTS = ("evaluations.csv", "checkpoints", "model.zip", "best_model.zip")
"""Files of a run worth keeping after a failure (``--resume`` continues from a checkpoint)."""


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
