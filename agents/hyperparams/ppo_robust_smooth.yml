# PPO for the robust agent (issue 16 target 1): ppo_robust.yml with a 5x torque cost and lag-free groups.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_smooth.yml
# Why (measured; figures and commands in ppo_robust.yml): the ppo_robust.yml agent chatters at the
# torque bound around the target on the ideal torquers of the harness's Reorient-v0 classes (48 %
# of steps saturated, 314 N m s of fuel in 200 s on `delay`) and fails their 30 s hold, but passes
# with a lag or half the authority (lag 0.5 s, authority x0.5: 100 %). Here reward_torque is 0.1
# (0.02 before) and 3 of the 8 groups have no motor lag.
# Measured (2026-12-24, seed 0, load 4-5; --time-budget 27 --eval-freq 2e5 --no-harness
# --checkpoint-freq 0 --vec-env native): fallback validation (32 Robust-v0 episodes) 0 % to 1.6M,
# 3-16 % from 1.8M to 5.2M steps (909 s), mean final error 4.6-16 deg; stopped. Its best model,
# harness --episodes 9 on the nine robustness suites: 0 % in every class. Not shipped.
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
  env_kwargs: {history_length: 4, reward_torque: 0.1, reward_failure: 1000.0}
  # 8 groups of 4 envs (agents.mixture), each merged over env_kwargs (Robust-v0: lag 0.2 s, no delay)
  env_groups:
    - {}
    - {}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0, actuator_delay: 1}
    - {actuator_lag: 0.0, actuator_delay: 2}
    - {actuator_lag: 1.0}
    - {actuator_delay: 2}
    - {actuator_lag: 0.5, actuator_delay: 1}

ScAttitude/Robust-v0: {}
