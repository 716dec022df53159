# PPO for the robust agent (issue 16 target 1): the ppo_robust.yml agent with its commands halved,
# trained further on lag-free, long-lag, delay, fault and disturbance groups with a 10 s hold.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
#     --seed 0 --time-budget 27 --eval-freq 2e5 --no-harness --checkpoint-freq 0 --vec-env native
#     --output-dir runs/robust2 --run-name scaled-s0
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_scaled.yml
#     --seed 0 --time-budget 17 --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native
#     --output-dir runs/robust2 --run-name scaled-s0 --resume runs/robust2/scaled-s0/model.zip --resume-action-scale 0.5
# Why: the ppo_robust.yml agent (every group with a motor lag >= 0.2 s) is too stiff for the
# lag-free torquers and wheels of the harness's classes (chatter at the torque bound, see its
# comments); with its Gaussian mean halved (agents.action_gain.scale_policy_mean, no training)
# it holds there: harness --episodes 9 --seed 123, the final model (4.0M): worst class 22 %
# (fault), mean 67 % (unscaled: worst 0 %, mean 25 %); the best model (1.2M) x0.5: mean 68 %,
# x0.4 68 %, x0.3 65 %, x0.7 32 % (fault 0 % each); the final model x0.35: worst 22 % (fault), mean
# 72 %; x0.25: 22 % (disturbance), 67 %; x0.2: 11 % (disturbance), 65 %; x0.7: 0 % (delay), 32 % (same
# command, --run-name x<K> --resume-action-scale K, load ~1, 2026-12-24): no scale reaches the
# classical worst class (33 %). Then trained on: 2 lag-free groups, Robust-v0's
# own 0.2 s lag, lags of 1 and 2 s, 2 steps of delay, stuck wheels (the `fault` class's middle
# severity) and disturbances up to 0.1 N m (the `disturbance` class), all at a 10 s hold.
# A scaled model without training: the first command's run resumed with ppo_robust.yml,
#   --resume runs/robust2/ppo-robust-x0.5/model.zip --resume-action-scale 0.5 --n-timesteps 4001792
#   --run-name ppo-robust-x0.5 (nothing trained, the model saved; the same figures as above).
# Measured (2026-12-24, seed 0, load 2.5-3.5): the ppo_robust.yml run (4,001,792 steps, 692 s wall,
# 401 s CPU; run dir copied to runs/robust2/scaled-s0) resumed with the second command, stopped at
# 6.8M steps (1154 s wall in all). Fallback validation (32 Robust-v0 episodes, 10 s hold): 81 % at
# 4.4M, 88 % at 4.8M, 84 % at 5.2M-5.6M, 53 % at 6.0M, 69 % at 6.4M, 62 % at 6.8M. Harness
# --episodes 9 --seed 123 on the nine robustness suites, checkpoints: 5.0M worst 11 % (fault),
# mean 59 %; 6.0M worst 0 %, mean 41 %. Training degraded the scaled start (mean 67 %), as the
# fine-tuning of ppo_robust_ft.yml degraded the unscaled one. Not shipped.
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
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0, hold_time: 10.0}
  # 8 groups of 4 envs (agents.mixture), each merged over env_kwargs (Robust-v0: lag 0.2 s, no delay)
  env_groups:
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0}
    - {}
    - {actuator_lag: 1.0}
    - {actuator_lag: 2.0}
    - {actuator_lag: 0.0, actuator_delay: 2}
    - {actuator_lag: 0.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
    - {actuator_lag: 0.0, disturbance_body: [0.0, 0.1], disturbance_periodic_1: [0.0, 0.03], disturbance_periodic_2: [0.0, 0.03]}

ScAttitude/Robust-v0: {}
