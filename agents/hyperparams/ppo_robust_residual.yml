# PPO for the robust agent (issue 16 target 1): a residual on the eigenaxis slew law (agents.residual)
# on Robust-v0 with half the episodes' wheel stuck at 0.2 of its bound.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_residual.yml
# Why: the classical laws' worst robustness class is `fault` (33 %: a stuck wheel, the class's middle
# severity, defeats them all), while the learnt robust agents fail the lag-free classes (see
# ppo_robust*.yml). A residual of at most 0.3 of the torque bound on the eigenaxis law (the
# untrained agent flies the law exactly) keeps the law's behaviour where it works and may learn
# to reject the stuck wheel's torque. The run has Robust-v0's own 0.2 s lag only (no env_groups); ppo_robust.yml otherwise (history 4, wheel
# momentum cost), log_std_init -2 as ppo_residual.yml.
# Measured (2026-12-24, seed 0, load 3-6; --time-budget 22 --eval-freq 4e5 --no-harness
# --checkpoint-freq 1e6 --vec-env native --output-dir runs/robust2 --run-name residual-s0):
# fallback validation (32 Robust-v0 episodes with these kwargs, 2 s hold) 84 % at 0.4M, 88 % at
# 0.8M, 84 % at 1.2M. Harness --episodes 9 --seed 123 on the nine robustness suites: the 0.4M best
# model and the 1M checkpoint as the eigenaxis law on the same build (worst class 33 %, fault;
# mean 84 %, eigenaxis 85 %). The run: 4,722,720 steps in 1321 s wall, 610 s CPU; validation 84 %
# at 1.6M, 81 % at 2.0M, 69-78 % from 2.4M, 72 % at 4.4M. Checkpoints 2M / 4M / final: mean 72 /
# 68 / 64 %, worst 33 % (disturbance) / 11 % (fault) / 11 % (disturbance); the stuck-wheel severity
# stays at 0 % (fault: off 100 %, stuck 0, underactuated 0). The residual learnt nothing the law
# lacks on the harness's classes and lost some of what it has. Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+7
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual: {base: eigenaxis, scale: 0.3}
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
