# PPO for the robust agent (issue 16 target 1): ppo_robust.yml with a motor-lag curriculum through
# env_groups (agents.train: a curriculum stage's env_groups replace the groups from its `at` on).
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_lagcur.yml
# Why: ppo_robust.yml (every group with a motor lag >= 0.2 s) learns Robust-v0 by 0.8M steps but is
# too stiff for the lag-free torquers and wheels of the harness's classes; lag-free groups from the
# start (ppo_robust_mix.yml, ppo_robust_smooth.yml, ppo_robust_fast.yml) learnt too slowly, and
# switching a trained agent to lag-free groups at once (ppo_robust_ft.yml, ppo_robust_scaled.yml)
# degraded it. Here the lag of 6 of the 8 groups falls 0.2 -> 0.1 -> 0.05 -> 0 s in stages (from
# 1M steps), the other two keep lags of 1 and 2 s; from 1M one group has a stuck wheel (the
# `fault` class's middle severity) and one disturbances up to 0.1 N m (the `disturbance` class);
# the last stage holds 6 s.
default:
  policy: MlpPolicy
  n_timesteps: 1.2e+7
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
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0}
  # 8 groups of 4 envs (agents.mixture), each merged over env_kwargs (Robust-v0: lag 0.2 s, no delay)
  env_groups:
    - {}
    - {}
    - {}
    - {actuator_delay: 2}
    - {actuator_lag: 1.0}
    - {actuator_lag: 2.0}
    - {}
    - {}
  curriculum:
    - at: 1.0e+6
      env_groups:
        - {actuator_lag: 0.1}
        - {actuator_lag: 0.1}
        - {}
        - {actuator_lag: 0.1, actuator_delay: 2}
        - {actuator_lag: 1.0}
        - {actuator_lag: 2.0}
        - {actuator_lag: 0.1, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
        - {actuator_lag: 0.1, disturbance_body: [0.0, 0.1], disturbance_periodic_1: [0.0, 0.03], disturbance_periodic_2: [0.0, 0.03]}
    - at: 2.0e+6
      env_groups:
        - {actuator_lag: 0.05}
        - {actuator_lag: 0.05}
        - {actuator_lag: 0.1}
        - {actuator_lag: 0.05, actuator_delay: 2}
        - {actuator_lag: 1.0}
        - {actuator_lag: 2.0}
        - {actuator_lag: 0.05, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
        - {actuator_lag: 0.05, disturbance_body: [0.0, 0.1], disturbance_periodic_1: [0.0, 0.03], disturbance_periodic_2: [0.0, 0.03]}
    - at: 3.0e+6
      env_kwargs: {hold_time: 6.0}
      env_groups:
        - {actuator_lag: 0.0}
        - {actuator_lag: 0.0}
        - {}
        - {actuator_lag: 0.0, actuator_delay: 2}
        - {actuator_lag: 1.0}
        - {actuator_lag: 2.0}
        - {actuator_lag: 0.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
        - {actuator_lag: 0.0, disturbance_body: [0.0, 0.1], disturbance_periodic_1: [0.0, 0.03], disturbance_periodic_2: [0.0, 0.03]}

ScAttitude/Robust-v0: {}
