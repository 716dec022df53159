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
# Measured (2026-12-24, seed 0, load 3-4.7 on the shared 2 cores):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_lagcur.yml
#     --seed 0 --time-budget 27 --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native
#     --output-dir runs/robust2 --run-name lagcur-s0
# Fallback validation (32 Robust-v0 episodes, 2 s hold, its own 0.2 s lag): 0 % at 0.4M, 28 % at
# 0.8M, 100 % at 1.2M (lag 0.1 s stage), 91 % at 1.6M, 94 % at 2.4M, 78 % at 2.8M (lag 0.05 s),
# 81 % at 3.2M and 56 % at 3.6M (lag 0, 615 s); stopped. Harness --episodes 9 --seed 123 on the
# nine robustness suites, checkpoints 1M / 2M / 3M: mean 9 / 17 / 15 %, inertia, disturbance,
# delay, noise and fault 0 % in each (the 3M one with its mean halved, --resume-action-scale 0.5:
# mean 26 %). On an inertia-class slew (3M) it enters the 1 deg cone but its commands jump between
# the bounds step to step, the rate 0.2-0.8 deg/s against the 0.5 deg/s tolerance (299 N m s of
# fuel in 200 s). Not shipped.
# Then the 3M checkpoint resumed (run dir runs/robust2/lagcur-arate-s0; wall time before it taken as
# 536 s, the log's wall clock at the 3.2M evaluation; CPU not recorded) with this file and
#   --hyperparams 'reward_shaping={time_cost: 0.2, wheel_momentum_cost: 1.0, action_rate_cost: 1.0}'
#   --time-budget 20 --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native --resume <3M checkpoint>
# at load 5-7: validation 59 % at 3.2M, 88 % at 3.6M, 69 % at 4.0M, 72 % at 4.4M (985 s in all);
# stopped. 4M checkpoint, harness --episodes 9 --seed 123: mean 12 %, inertia 0 %; on the same
# inertia slew its commands still alternate between the bounds step to step (a period-2
# oscillation: a loop gain tuned for a lagged plant). Not shipped.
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
