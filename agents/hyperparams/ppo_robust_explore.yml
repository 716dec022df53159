# PPO for the robust agent (issue 16 target 1): ppo_robust_scaled.yml resumed with its exploration
# noise restored, a 3x smaller learning rate and the action-rate cost.
#   (the ppo_robust.yml run, 4,001,792 steps, 692 s wall, copied to runs/robust2/explore-s0)
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_explore.yml
#     --seed 0 --time-budget 16 --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native
#     --output-dir runs/robust2 --run-name explore-s0 --resume runs/robust2/explore-s0/model.zip
#     --resume-action-scale 0.5 --resume-std 0.15
# Why: a trained PPO policy's Gaussian std has shrunk to 0.03 (the ppo_robust.yml agent at 4M
# steps; ppo-reorient-fast ends at 0.14-0.19), so a resumed run explores little and its log-prob
# gradients scale with 1/std^2; every fine-tuning of the robust agent so far degraded it
# (ppo_robust_ft.yml, ppo_robust_scaled.yml, ppo_robust_lagcur.yml + action_rate_cost). Here the
# halved agent (mean 66 % over the nine classes, canonical) is resumed with std 0.15, learning
# rate 1e-4 and reward_shaping.action_rate_cost 1.0 (against the step-to-step command alternation
# of the stiff policies on lag-free plants); groups and 10 s hold as ppo_robust_scaled.yml.
# Measured (2026-12-24, seed 0, load 5-6 on the shared 2 cores): resumed to 6.8M steps (1225 s wall
# in all, 692 s of them before the resume), stopped. Fallback validation (32 Robust-v0 episodes,
# 10 s hold): 88 % at 4.4M, 100 % at 4.8M, 94 % at 5.2M, 97 % at 5.6M, 91 % at 6.0M, 100 % at 6.4M,
# 94 % at 6.8M. Harness --episodes 9 --seed 123 on the nine robustness suites, checkpoints
# 5M / 6M / 7M: mean 57 / 31 / 44 %, fault 0 % in each (5M: inertia 78, authority 100, disturbance
# 67, lag 78, delay 22, noise 33, wheels 78, fault 0, robust 56); the halved start on the same
# build: mean 67 %, worst 22 % (fault). Training on Robust-v0's groups with a 100 % validation still
# degraded it on the harness's classes. Not shipped.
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
  learning_rate: 1.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0, action_rate_cost: 1.0}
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
