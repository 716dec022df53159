# PPO for the robust agent (issue 16 target 1): ppo_fast.yml's reward on Robust-v0, mostly lag-free groups.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_fast.yml
# Why: every group of ppo_robust.yml has a motor lag >= 0.2 s and its agent chatters at the torque
# bound on the lag-free torquers and wheels of the harness's classes (see its comments), while
# ppo-reorient-fast (ppo_fast.yml on Reorient-v0, lag-free) passes inertia, authority, disturbance,
# wheels and robust at 100 % but lag and delay at 0 %. Here: ppo_fast.yml's reward (time cost 0.5,
# time-to-go potential 0.5, gamma 0.998) with the wheel momentum cost, history 4, and 8 groups of 4
# envs: 3 lag-free, Robust-v0's own 0.2 s lag, lags of 0.5 and 1 s, and 1 and 2 steps of delay
# without lag.
# Measured (2026-12-24, seed 0, load 2-3.5 on the shared 2 cores):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_fast.yml
#     --seed 0 --time-budget 26 --eval-freq 4e5 --no-harness --checkpoint-freq 0 --vec-env native
#     --output-dir runs/robust2 --run-name fast-s0
# fallback validation (32 Robust-v0 episodes, 2 s hold) 0 % at every evaluation from 0.4M to 4.0M
# steps (561 s), mean final error 15-19 deg from 1.6M on; stopped. Did not learn; not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 1.2e+7
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.998
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}
  # 8 groups of 4 envs (agents.mixture), each merged over env_kwargs (Robust-v0: lag 0.2 s, no delay)
  env_groups:
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0}
    - {}
    - {actuator_lag: 0.5}
    - {actuator_lag: 1.0}
    - {actuator_lag: 0.0, actuator_delay: 1}
    - {actuator_lag: 0.0, actuator_delay: 2}

ScAttitude/Robust-v0: {}
