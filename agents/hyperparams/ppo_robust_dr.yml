# PPO for the robust agent, widened domain randomisation (issue 16 target 1; variant of ppo_robust.yml):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_dr.yml
# As ppo_robust.yml (Robust-v0 with its own randomisation, history_length 4, wheel momentum cost)
# with 8 env groups of 4 envs: the 4 lag/delay groups of ppo_robust.yml, plus one group per
# robustness class whose middle severity lies outside the Robust-v0 draws (agents.suites): stuck
# wheels (0.2 of the bound, the `fault` class's middle), inertia +-50 % and authority down to 0.4
# (`inertia` +-35 %, `authority` 0.5), disturbances up to 0.09 N m body bias + 0.03 N m periodic
# terms (`disturbance` 5 % per axis), sensors x10 (`noise` x10). Each group is merged over env_kwargs
# (Robust-v0's other effects stay on).
# Measured (2026-12-23, seed 0, load 4-7; --time-budget 27 --eval-freq 2e5 --no-harness
# --checkpoint-freq 0 --vec-env native): from scratch, fallback validation (32 Robust-v0 episodes)
# 0 % up to 2.4M steps, 3 % at 2.6M-3.0M (641 s), stopped. Resumed from the ppo_robust.yml run's
# final model (4.0M steps, 692 s) with --resume .../model.zip --time-budget 16: 9,003,008 steps,
# 1619 s wall in all (927 s + 692 s), validation 69-97 %; harness, first 9 episodes of each
# robustness suite (--episodes 9): inertia 67 %, authority 89, disturbance 33, lag 44, delay 0,
# noise 22, wheels 0, fault 0, robust 33 (worst 0 %, mean 32 %). Not shipped.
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
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0}
  env_groups:
    - {}
    - {actuator_lag: 1.0}
    - {actuator_delay: 2}
    - {actuator_lag: 0.5, actuator_delay: 1}
    - {fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
    - {inertia_uncertainty: 0.5, torque_authority_min: 0.4}
    - {disturbance_body: [0.0, 0.09], disturbance_periodic_1: [0.0, 0.03], disturbance_periodic_2: [0.0, 0.03]}
    - {star_tracker_sigma: [100.0, 100.0, 500.0], gyro_arw: 1.0e-3, gyro_rrw: 1.0e-5, gyro_bias_sigma: 1.0e-3}

ScAttitude/Robust-v0: {}
