# PPO for the robust agent (issue 16 target 1): Robust-v0 with its own randomisation, the actuator
# regimes of the harness's lag/delay classes and of ideal torquers, and a 10 s hold.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_mix.yml
# Why (measured, see ppo_robust.yml): the ppo_robust.yml agent (every group with a motor lag
# >= 0.2 s) is 100 % on Robust-v0's own 2 s-hold episodes but on the harness's suites succeeds
# only with a lag or a reduced authority (authority x0.5/x0.3 100 %, x1.0 0 %; lag 0.5 s 100 %,
# noise x1 0 %, delay 0 %): on the ideal torquers of the Reorient-v0 classes it is too aggressive.
# Here half the groups have no motor lag, and hold_time is 10 s (the suites hold 30 s).
# Measured (2026-12-23, seed 0, load 4-5; --time-budget 27 --eval-freq 2e5 --no-harness
# --checkpoint-freq 0 --vec-env native): fallback validation (32 episodes, 10 s hold) 0 % to 1.2M,
# 9-28 % from 1.4M to 3.4M steps (626 s), mean final error 2.7-4.5 deg; stopped. Its best model
# (3.0M), harness --episodes 9 on the nine robustness suites: 0-11 % per class (mean 2 %). Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 8.0e+6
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
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0, hold_time: 10.0}
  # 8 groups of 4 envs (agents.mixture), each merged over env_kwargs (Robust-v0: lag 0.2 s, no delay)
  env_groups:
    - {}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0, torque_authority_min: 1.0}
    - {actuator_lag: 0.0, actuator_delay: 1}
    - {actuator_lag: 0.0, actuator_delay: 2}
    - {actuator_lag: 1.0}
    - {actuator_lag: 0.5, actuator_delay: 1}
    - {actuator_delay: 2}

ScAttitude/Robust-v0: {}
