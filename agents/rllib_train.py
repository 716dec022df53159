"""Train PPO or SAC with Ray RLlib (new API stack): one laptop or a Ray cluster, unchanged.

Usage (``python -m agents.train --engine rllib ...`` dispatches here)::

    python -m agents.train --engine rllib --algo ppo --env ScAttitude/Reorient-v0 --seed 0 \\
        [--num-env-runners 2] [--num-envs-per-env-runner 8] [--num-learners 0] \\
        [--address auto] [--n-timesteps 2e6] [--hyperparams training.lr=1e-4 model.fcnet_hiddens=[64,64]] \\
        [--env-kwargs reward_torque=0.1] [--output-dir runs] [--run-name NAME] [--time-budget MIN]

Without ``--address`` (and without ``RAY_ADDRESS`` in the environment) a local Ray instance is
started (``ray.init()``); ``--address auto`` (or ``RAY_ADDRESS``) joins a running cluster
(``ray start --head`` on the head node, ``ray start --address=<head>:6379`` on each worker
node). Every env runner holds ``num_envs_per_env_runner`` sub-envs of the native vector env
(``gym.make_vec(id, vectorization_mode="vector_entry_point")``, Gymnasium's next-step
autoreset, which RLlib's env runner expects); ``--vectorize sync`` uses Gymnasium's
``SyncVectorEnv`` of single envs instead (for comparison).

Hyperparameters live in ``agents/hyperparams/rllib/<algo>.yml``, keyed by env id with a
``default`` entry (as ``agents/hyperparams/<algo>.yml`` for SB3); each entry has the sections
``training``, ``env_runners``, ``learners`` (keyword arguments of the ``AlgorithmConfig`` method
of that name) and ``model`` (``DefaultModelConfig`` fields), and the special keys
``n_timesteps``, ``env_kwargs``, ``features``, ``features_kwargs`` and ``curriculum`` (as for SB3).
``--hyperparams section.key=value`` overrides (values parsed as YAML).

Outputs in ``<output-dir>/<run-name>/``, as for the SB3 path: ``config.yml`` (resolved config,
Ray/torch versions, git revision, steps reached, wall and CPU times), ``command.txt``,
``git_revision.txt``, ``train_time_s.txt``, ``train_cpu_s.txt`` (the driver's CPU plus the env
runners'), ``checkpoint/`` (final RLlib algorithm checkpoint, with ``policy.yml``),
``checkpoints/step_<N>/`` (every ``--checkpoint-freq`` steps), ``best_checkpoint/`` (best
evaluation), ``progress.csv`` (one row per training iteration: steps, wall time, episode return
and length) and ``evaluations.csv`` (every ``--eval-freq`` steps, deterministic, the columns and
episodes of the SB3 path's :class:`agents.callbacks.HarnessEvalCallback`); ``learning_curve.png``
when matplotlib is installed. ``python -m agents.evaluate --policy <run>/checkpoint`` scores the
agent with the harness.
"""

from __future__ import annotations

import argparse
import csv
import inspect
import math
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from agents.provenance import command_line, git_revision
from agents.rllib_policy import INSTALL_HINT, POLICY_FILE, RLlibMissing, RLlibPolicy, require_ray
from sc_attitude_env.plain import to_plain

ALGOS = ("ppo", "sac")
HYPERPARAMS_DIR = Path(__file__).resolve().parent / "hyperparams" / "rllib"
REPO_ROOT = Path(__file__).resolve().parent.parent
SECTIONS = ("training", "env_runners", "learners", "model")
SPECIAL_KEYS = ("n_timesteps", "env_kwargs", "features", "features_kwargs", "curriculum")
VECTORIZE = {"native": "vector_entry_point", "sync": "sync"}
PROGRESS_COLUMNS = (
    "iteration",
    "timesteps",
    "wall_time_s",
    "episode_return_mean",
    "episode_len_mean",
    "episode_len_min",
    "episode_len_max",
    "num_episodes",
)
CLUSTER_EXCLUDES = [".git", "runs", "results", ".ci-venv", ".ci-venv-*", ".venv*", "agents/trained", "**/__pycache__"]


class ConfigError(ValueError):
    """Bad command line or hyperparameter file (the message names the input and the valid choices)."""


# -- configuration --------------------------------------------------------------------------------------
def _config_class(algo: str) -> type:
    if algo == "ppo":
        from ray.rllib.algorithms.ppo import PPOConfig

        return PPOConfig
    from ray.rllib.algorithms.sac import SACConfig

    return SACConfig


def _section_keys(algo: str) -> dict[str, set[str]]:
    """The keywords each section accepts (``AlgorithmConfig`` methods; ``DefaultModelConfig`` fields)."""
    import dataclasses

    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    cls = _config_class(algo)
    out = {}
    for section in ("training", "env_runners", "learners"):  # the method and those it forwards **kwargs to
        names: set[str] = set()
        for klass in cls.__mro__:
            if section in vars(klass):
                params = inspect.signature(vars(klass)[section]).parameters.values()
                names |= {p.name for p in params if p.kind is not p.VAR_KEYWORD and p.name != "self"}
        out[section] = names
    out["model"] = {f.name for f in dataclasses.fields(DefaultModelConfig)}
    return out


def parse_overrides(items: list[str] | None, what: str) -> dict[str, Any]:
    """``["training.lr=1e-4", "n_timesteps=2e5"]`` -> nested dict (values parsed as YAML)."""
    from agents.train import parse_overrides as flat

    try:
        pairs = flat(items, what)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    out: dict[str, Any] = {}
    for key, value in pairs.items():
        if isinstance(value, str):  # YAML 1.1 reads 1e-4 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if "." in key:
            section, _, sub = key.partition(".")
            out.setdefault(section, {})[sub] = value
        else:
            out[key] = value
    return out


def load_hyperparams(algo: str, env_id: str, overrides: dict[str, Any], path: Path | None = None) -> dict[str, Any]:
    """``default``, then the env's entry, then ``overrides``; sections and ``env_kwargs`` are merged
    key by key. Unknown keys raise :class:`ConfigError` listing the valid ones."""
    path = path or HYPERPARAMS_DIR / f"{algo}.yml"
    if not path.is_file():
        raise ConfigError(f"hyperparameter file {path} not found")
    table = yaml.safe_load(path.read_text()) or {}
    if "default" not in table:
        raise ConfigError(f"{path}: missing 'default' entry")
    hp: dict[str, Any] = {}
    for layer in (table["default"], table.get(env_id) or {}, overrides):
        for k, v in layer.items():
            if k in SECTIONS + ("env_kwargs", "features_kwargs") and isinstance(v, dict):
                hp[k] = {**hp.get(k, {}), **v}
            else:
                hp[k] = v
    unknown = sorted(set(hp) - set(SECTIONS) - set(SPECIAL_KEYS))
    if unknown:
        raise ConfigError(f"unknown RLlib hyperparameter(s) {unknown}; valid: {', '.join(SECTIONS + SPECIAL_KEYS)}")
    valid = _section_keys(algo)
    for section in SECTIONS:
        value = hp.get(section) or {}
        if not isinstance(value, dict):
            raise ConfigError(f"hyperparameter section {section!r} must be a mapping, got {value!r}")
        bad = sorted(set(value) - valid[section])
        if bad:
            raise ConfigError(f"unknown {algo} {section} option(s) {bad}; valid: {', '.join(sorted(valid[section]))}")
        hp[section] = dict(value)
    if hp.get("features") not in (None, "multiscale"):
        raise ConfigError(f"features must be 'multiscale' or null, got {hp['features']!r}")
    return hp


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m agents.train --engine rllib",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--engine", default="rllib", choices=["rllib"], help="training engine (this module: rllib)")
    p.add_argument("--algo", required=True, help=f"one of {', '.join(ALGOS)}")
    p.add_argument("--env", required=True, help="env id, e.g. ScAttitude/Reorient-v0")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-timesteps", type=float, default=None, help="total env steps (overrides the YAML)")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE", help="overrides, e.g. training.lr=1e-4")
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE", help="AttitudeConfig fields")
    p.add_argument(
        "--hyperparams-file", type=Path, default=None, help="YAML file instead of hyperparams/rllib/<algo>.yml"
    )
    p.add_argument("--output-dir", type=Path, default=Path("runs"))
    p.add_argument("--run-name", default=None, help="default: rllib-<algo>-<env>-s<seed>")
    p.add_argument("--num-env-runners", type=int, default=2, help="remote env runners (sampling actors; default 2)")
    p.add_argument("--num-envs-per-env-runner", type=int, default=None, help="sub-envs per runner (default: YAML)")
    p.add_argument("--num-cpus-per-env-runner", type=float, default=1, help="CPUs reserved per env runner (default 1)")
    p.add_argument(
        "--num-learners", type=int, default=None, help="remote learners (0: learn in the driver; default: YAML)"
    )
    p.add_argument(
        "--vectorize", default="native", choices=sorted(VECTORIZE), help="native vector env or SyncVectorEnv"
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join ('auto' or host:port; default: RAY_ADDRESS if set, else a local Ray instance)",
    )
    p.add_argument(
        "--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: enough for the runners)"
    )
    p.add_argument("--eval-freq", type=float, default=50_000, help="env steps between evaluations (0: none)")
    p.add_argument("--eval-episodes", type=int, default=32)
    p.add_argument("--checkpoint-freq", type=float, default=200_000, help="env steps between checkpoints (0: none)")
    p.add_argument("--time-budget", type=float, default=None, metavar="MINUTES", help="stop after this much wall time")
    p.add_argument("--threads", type=int, default=1, help="torch threads in the driver (default 1)")
    p.add_argument("--verbose", type=int, default=0)
    return p


def _check_flags(args: argparse.Namespace) -> None:
    """The flags' own ranges and folders, as ``agents.train`` checks them (``ConfigError`` naming the flag)."""
    from sc_attitude_env.core import validation as V

    def check(fn, *a, **kw):
        try:
            fn(*a, **kw)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None

    check(V.integer, args.seed, "--seed", lo=0)
    if args.n_timesteps is not None:
        check(V.positive, args.n_timesteps, "--n-timesteps")
    check(V.positive, args.eval_freq, "--eval-freq", allow_zero=True)
    check(V.integer, args.eval_episodes, "--eval-episodes", lo=1)
    check(V.positive, args.checkpoint_freq, "--checkpoint-freq", allow_zero=True)
    if args.time_budget is not None:
        check(V.positive, args.time_budget, "--time-budget", unit="minutes")
    check(V.integer, args.threads, "--threads", lo=1)
    check(V.positive, args.num_cpus_per_env_runner, "--num-cpus-per-env-runner")
    if args.run_name is not None:
        check(V.plain_name, args.run_name, "--run-name")
    check(V.writable_dir, args.output_dir, "--output-dir")


def resolve(args: argparse.Namespace) -> dict[str, Any]:
    """Validate the command line; the resolved run config (raises :class:`ConfigError`)."""
    from agents.train import ConfigError as TrainConfigError
    from agents.train import check_curriculum, check_env_id, check_env_kwargs

    algo = args.algo.lower()
    if algo not in ALGOS:
        raise ConfigError(f"unknown algo {args.algo!r}; valid: {', '.join(ALGOS)}")
    _check_flags(args)
    for name in ("num_env_runners", "num_envs_per_env_runner", "num_learners", "num_cpus"):
        v = getattr(args, name)
        low = 1 if name in ("num_envs_per_env_runner", "num_cpus") else 0
        if v is not None and v < low:
            raise ConfigError(f"--{name.replace('_', '-')} must be an integer >= {low}, got {v}")
    if args.num_cpus_per_env_runner <= 0:
        raise ConfigError(f"--num-cpus-per-env-runner must be > 0, got {args.num_cpus_per_env_runner}")
    try:
        check_env_id(args.env)
        hp = load_hyperparams(algo, args.env, parse_overrides(args.hyperparams, "--hyperparams"), args.hyperparams_file)
        env_kwargs = {**(hp.pop("env_kwargs", None) or {}), **parse_overrides(args.env_kwargs, "--env-kwargs")}
        check_env_kwargs(args.env, env_kwargs)
        n_timesteps = int(float(args.n_timesteps if args.n_timesteps is not None else hp.pop("n_timesteps", 1e6)))
        hp.pop("n_timesteps", None)
        if n_timesteps <= 0:
            raise ConfigError(f"n_timesteps must be > 0, got {n_timesteps}")
        hp["curriculum"] = check_curriculum(args.env, env_kwargs, hp.get("curriculum"), n_timesteps)
    except TrainConfigError as exc:
        raise ConfigError(str(exc)) from None
    if not hp["curriculum"]:
        hp.pop("curriculum")
    runners = hp["env_runners"]
    runners["num_env_runners"] = int(args.num_env_runners)
    if args.num_envs_per_env_runner is not None:
        runners["num_envs_per_env_runner"] = int(args.num_envs_per_env_runner)
    runners["num_cpus_per_env_runner"] = args.num_cpus_per_env_runner
    runners["gym_env_vectorize_mode"] = VECTORIZE[args.vectorize]
    if args.num_learners is not None:
        hp["learners"]["num_learners"] = int(args.num_learners)
    slug = args.env.split("/")[-1].split("-")[0].lower()
    return {
        "algo": algo,
        "engine": "rllib",
        "env_id": args.env,
        "env_kwargs": env_kwargs,
        "hyperparams": hp,
        "seed": int(args.seed),
        "n_timesteps": n_timesteps,
        "run_name": args.run_name or f"rllib-{algo}-{slug}-s{args.seed}",
    }


def build_config(cfg: dict[str, Any], env_kwargs: dict[str, Any] | None = None):
    """The RLlib ``AlgorithmConfig`` of a resolved run config (env kwargs: ``env_kwargs`` or the run's)."""
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    hp = cfg["hyperparams"]
    features = hp.get("features")
    gains = tuple((hp.get("features_kwargs") or {}).get("gains", (10.0, 100.0)))
    runners = dict(hp["env_runners"])
    if features == "multiscale":

        def connector(env, spaces, device):
            from agents.rllib_connectors import MultiScaleObservation

            return MultiScaleObservation(gains=gains)

        runners["env_to_module_connector"] = connector
    env_config = dict(cfg["env_kwargs"] if env_kwargs is None else env_kwargs)
    config = (
        _config_class(cfg["algo"])()
        .environment(f"sc_attitude_env:{cfg['env_id']}", env_config=env_config)
        .framework("torch")
        .env_runners(**runners)
        .learners(**hp["learners"])
        .training(**hp["training"])
        .rl_module(model_config=DefaultModelConfig(**hp["model"]))
        .debugging(seed=cfg["seed"])
        .reporting(metrics_num_episodes_for_smoothing=20)
    )
    return config


# -- Ray ------------------------------------------------------------------------------------------------
def init_ray(address: str | None, num_cpus: int | None, needed: float, verbose: int = 0) -> str:
    """``ray.init`` on a cluster (``address`` or ``RAY_ADDRESS``) or locally; returns which.

    Locally, the workers find ``agents``/``baselines`` through ``PYTHONPATH`` (the checkout) and
    run with one OpenMP/torch thread; on a cluster the checkout is shipped as the job's
    ``working_dir`` (``sc_attitude_env`` and Ray must be installed on every node).
    """
    ray = require_ray()
    env_vars = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}
    address = address or os.environ.get("RAY_ADDRESS") or None
    if address:
        runtime_env = {"working_dir": str(REPO_ROOT), "excludes": CLUSTER_EXCLUDES, "env_vars": env_vars}
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=verbose > 0)
        return f"cluster {address}"
    path = os.pathsep.join(p for p in (str(REPO_ROOT), os.environ.get("PYTHONPATH", "")) if p)
    cpus = num_cpus or max(os.cpu_count() or 1, math.ceil(needed))
    if cpus < needed:
        raise ConfigError(
            f"--num-cpus {cpus} is fewer than the env runners reserve ({needed:g}); "
            "lower --num-env-runners or --num-cpus-per-env-runner"
        )
    ray.init(
        num_cpus=cpus,
        include_dashboard=False,
        log_to_driver=verbose > 0,
        runtime_env={"env_vars": {**env_vars, "PYTHONPATH": path}},
    )
    return f"local ({cpus} CPUs)"


# -- training -------------------------------------------------------------------------------------------
def _metric(result: dict[str, Any], key: str) -> float:
    v = (result.get("env_runners") or {}).get(key)
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _steps(result: dict[str, Any]) -> int:
    v = result.get("num_env_steps_sampled_lifetime")
    if v is None:
        v = (result.get("env_runners") or {}).get("num_env_steps_sampled_lifetime", 0)
    return int(float(v))


def save_checkpoint(algo: Any, path: Path, cfg: dict[str, Any]) -> Path:
    """``algo.save_to_path(path)`` plus :data:`POLICY_FILE` (what scoring needs to know)."""
    path.mkdir(parents=True, exist_ok=True)
    algo.save_to_path(str(path.resolve()))
    hp = cfg["hyperparams"]
    meta = {
        "algo": cfg["algo"],
        "engine": "rllib",
        "env_id": cfg["env_id"],
        "env_kwargs": cfg["env_kwargs"],
        "features": hp.get("features"),
        "features_kwargs": hp.get("features_kwargs") or {},
    }
    (path / POLICY_FILE).write_text(yaml.safe_dump(to_plain(meta), sort_keys=False))
    return path


def _set_env_kwargs(algo: Any, env_kwargs: dict[str, Any]) -> None:
    """A curriculum stage: every env runner rebuilds its envs with ``env_kwargs``."""

    def rebuild(runner: Any) -> None:
        if runner.env is None:  # the driver's local runner holds no env when remote runners sample
            return
        runner.config.env_config.clear()
        runner.config.env_config.update(env_kwargs)
        runner.make_env()

    algo.env_runner_group.foreach_env_runner(rebuild, local_env_runner=True)


def _env_runner_cpu(algo: Any) -> float:
    """CPU seconds used so far by the remote env runner processes (0 if they cannot be asked)."""
    try:
        times = algo.env_runner_group.foreach_env_runner(lambda r: time.process_time(), local_env_runner=False)
        return float(sum(times))
    except Exception:  # noqa: BLE001  (a runner died: its time is lost)
        return 0.0


def train(args: argparse.Namespace, argv: list[str]) -> Path:
    cfg = resolve(args)
    ray = require_ray()
    import torch

    from agents.callbacks import EVAL_COLUMNS, VALIDATION_SEED, eval_env_kwargs, fallback_evaluate, suite_evaluate

    torch.set_num_threads(max(1, args.threads))
    hp = cfg["hyperparams"]
    runners = hp["env_runners"]
    needed = runners["num_env_runners"] * runners["num_cpus_per_env_runner"]
    where = init_ray(args.address, args.num_cpus, needed, args.verbose)
    run_dir = args.output_dir / cfg["run_name"]
    run_dir.mkdir(parents=True, exist_ok=True)
    revision = git_revision()
    command = command_line("agents.train", argv)

    config_out = {
        "algo": cfg["algo"],
        "engine": "rllib",
        "env_id": cfg["env_id"],
        "env_kwargs": to_plain(cfg["env_kwargs"]),
        "hyperparams": to_plain(hp),
        "seed": cfg["seed"],
        "n_timesteps": cfg["n_timesteps"],
        "vectorize": args.vectorize,
        "ray_cluster": where,
        "torch_threads": max(1, args.threads),
        "git_revision": revision,
        "python": platform.python_version(),
        "ray": ray.__version__,
        "torch": str(torch.__version__),
        "gymnasium": __import__("gymnasium").__version__,
    }
    (run_dir / "config.yml").write_text(yaml.safe_dump(config_out, sort_keys=False))
    (run_dir / "command.txt").write_text(command + "\n")
    (run_dir / "git_revision.txt").write_text(revision + "\n")

    t0, c0 = time.perf_counter(), time.process_time()
    algo = build_config(cfg).build_algo()
    use_suite = cfg["env_id"] == "ScAttitude/Reorient-v0"
    eval_kwargs = eval_env_kwargs(cfg["env_kwargs"])
    progress_path, eval_path = run_dir / "progress.csv", run_dir / "evaluations.csv"
    with progress_path.open("w", newline="") as f:
        csv.writer(f).writerow(PROGRESS_COLUMNS)
    eval_freq = int(args.eval_freq or 0)
    if eval_freq > 0:
        with eval_path.open("w", newline="") as f:
            csv.writer(f).writerow(EVAL_COLUMNS)
    ckpt_freq = int(args.checkpoint_freq or 0)
    next_eval, next_ckpt = eval_freq, ckpt_freq
    stages = list(hp.get("curriculum") or [])
    kw = dict(cfg["env_kwargs"])
    budget = None if args.time_budget is None else 60.0 * args.time_budget
    if budget is not None and budget <= 0:
        raise ConfigError(f"--time-budget must be > 0 minutes, got {args.time_budget}")
    best_key, steps, iteration = None, 0, 0
    try:
        while steps < cfg["n_timesteps"]:
            result = algo.train()
            iteration += 1
            steps = _steps(result)
            wall = time.perf_counter() - t0
            row = [
                iteration,
                steps,
                round(wall, 2),
                _metric(result, "episode_return_mean"),
                _metric(result, "episode_len_mean"),
                _metric(result, "episode_len_min"),
                _metric(result, "episode_len_max"),
                _metric(result, "num_episodes"),
            ]
            with progress_path.open("a", newline="") as f:
                csv.writer(f).writerow(row)
            if args.verbose or iteration % 10 == 1:
                print(f"[rllib] iter {iteration} steps {steps} wall {wall:.0f}s return {row[3]:.2f} len {row[4]:.1f}")
            while stages and steps >= stages[0]["at"]:
                kw = {**kw, **stages.pop(0)["env_kwargs"]}
                print(f"[curriculum] from step {steps}: env kwargs {kw}", flush=True)
                _set_env_kwargs(algo, kw)
            if eval_freq > 0 and steps >= next_eval:
                next_eval = (steps // eval_freq + 1) * eval_freq
                policy = RLlibPolicy(algo.get_module(), hp.get("features"), hp.get("features_kwargs"), cfg["run_name"])
                res, evaluator = None, "fallback"
                if use_suite:
                    res, evaluator = (
                        suite_evaluate(policy, "slew", args.eval_episodes),
                        f"suite:slew:seed{VALIDATION_SEED}",
                    )
                if res is None:
                    res, evaluator = (
                        fallback_evaluate(policy, cfg["env_id"], eval_kwargs, args.eval_episodes),
                        "fallback",
                    )
                res = dict(res, evaluator=evaluator, timesteps=steps, wall_time_s=round(time.perf_counter() - t0, 2))
                with eval_path.open("a", newline="") as f:
                    csv.writer(f).writerow([res[c] for c in EVAL_COLUMNS])
                settle = res["mean_settle_ratio"] if math.isfinite(res["mean_settle_ratio"]) else math.inf
                key = (res["success_rate"], -settle, -res["mean_final_error_deg"])
                print(
                    f"[eval] t={steps} success={res['success_rate']:.3f} err={res['mean_final_error_deg']:.3f}deg "
                    f"settle_ratio={res['mean_settle_ratio']:.3f} ({evaluator})",
                    flush=True,
                )
                if best_key is None or key > best_key:
                    best_key = key
                    save_checkpoint(algo, run_dir / "best_checkpoint", cfg)
            if ckpt_freq > 0 and steps >= next_ckpt:
                next_ckpt = (steps // ckpt_freq + 1) * ckpt_freq
                save_checkpoint(algo, run_dir / "checkpoints" / f"step_{steps}", cfg)
            if budget is not None and time.perf_counter() - t0 >= budget:
                print(f"[rllib] time budget reached after {steps} steps", flush=True)
                break
        elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
        runner_cpu = _env_runner_cpu(algo)
        save_checkpoint(algo, run_dir / "checkpoint", cfg)
    finally:
        algo.stop()
        ray.shutdown()
    config_out.update(
        trained_timesteps=steps,
        iterations=iteration,
        train_time_s=round(elapsed, 1),
        train_cpu_s=round(cpu + runner_cpu, 1),
        driver_cpu_s=round(cpu, 1),
        env_runner_cpu_s=round(runner_cpu, 1),
    )
    (run_dir / "config.yml").write_text(yaml.safe_dump(config_out, sort_keys=False))
    (run_dir / "train_time_s.txt").write_text(f"{elapsed:.1f}\n")
    (run_dir / "train_cpu_s.txt").write_text(f"{cpu + runner_cpu:.1f}\n")
    if eval_freq > 0 and eval_path.is_file() and sum(1 for _ in eval_path.open()) > 1:
        try:
            from agents.learning_curves import plot_learning_curves

            plot_learning_curves({f"RLlib {cfg['algo'].upper()}": [run_dir]}, run_dir / "learning_curve.png")
        except ImportError:
            pass
    print(
        f"saved {run_dir}/checkpoint after {steps} steps in {elapsed:.0f} s wall, {cpu + runner_cpu:.0f} s CPU "
        f"({steps / max(elapsed, 1e-9):.0f} steps/s incl. start-up; Ray {where})"
    )
    return run_dir


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        require_ray()
    except RLlibMissing:
        print(f"error: --engine rllib: {INSTALL_HINT}", file=sys.stderr)
        return 2
    try:
        train(args, argv)
    except ConfigError as exc:
        parser.error(str(exc))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
