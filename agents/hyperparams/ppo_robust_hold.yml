# PPO for the robust agent (issue 16 target 1): ppo_robust_ft.yml with the suites' 30 s hold.
#   (the ppo_robust.yml run, resumed with this file; commands as in ppo_robust_ft.yml with
#   --hyperparams-file agents/hyperparams/ppo_robust_hold.yml --run-name ppo-robust-hold-s0)
# Why: the ppo_robust.yml agent passes a 2 s hold on the lag-free pyramid (100 %) but not a 30 s one
# (0 %); fine-tuning on lag-free groups with the 2 s hold (ppo_robust_ft.yml) did not help.
# Measured (2026-12-24, seed 0, load 3-5; --time-budget 16 --resume of the ppo_robust.yml run's
# final model): to 9,003,008 steps, 694 s wall / 580 s CPU (1385 s in all); fallback validation
# (32 Robust-v0 episodes, 30 s hold) 100 % at 4.2M-4.6M, then down to 66 % at 9.0M. Final model,
# harness --episodes 9 --seed 123 on the nine robustness suites: authority 56 %, robust 11 %,
# every other class 0 % (mean 7 %). Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 9.0e+6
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
  env_kwargs: {history_length: 4, reward_torque: 0.05, reward_failure: 1000.0, hold_time: 30.0}
  env_groups:
    - {}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0, actuator_delay: 1}
    - {actuator_lag: 0.0, actuator_delay: 2}
    - {actuator_lag: 1.0}
    - {actuator_delay: 2}
    - {actuator_lag: 0.5, actuator_delay: 1}

ScAttitude/Robust-v0: {}
