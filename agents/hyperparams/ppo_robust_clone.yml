# PPO for the robust agent (issue 16 target 1), a pure learnt policy (no base law at run time):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_clone.yml
# Before PPO starts, the actor's mean is behaviour-cloned (agents.pretrain, expert eigenaxis) from
# the residual's eigenaxis base law with its two loops (agents.residual.BaseLoops: the
# ppo_robust_loops.yml base), flown on Robust-v0's own randomised resets (seeds 1000000 + ...,
# not the harness's suites) with DART action noise, on the training config and on the groups
# below (Robust-v0 configs; the torquer groups are mapped into the training layout as the harness
# maps a torquer env: zero wheel momenta), then one DAgger round (the clone flies, the law labels).
# Memory: the env's observation history (history_length 4: the last 4 observations and actions),
# from which the clone has to infer what the law keeps in its state (plan clock, integral, wheel loop).
default:
  policy: MlpPolicy
  n_timesteps: 65536
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 5.0e-5
  clip_range: 0.1
  ent_coef: 0.0
  pretrain:
    expert: eigenaxis
    expert_kwargs: {torque_margin: 0.6, capacity_margin: 0.5, integral_gain: 0.03, wheel_loop_gain: 0.3, wheel_loop_limit: 0.5}
    n_slews: 160
    n_envs: 32
    noise: [0.0, 0.05, 0.1, 0.2]
    epochs: 120
    batch_size: 1024
    learning_rate: 1.0e-3
    dagger_rounds: 0
    freeze_actor_steps: 65536
    groups:
      - {fault_probability: 1.0}
      - {fault_mode: "off", fault_probability: 1.0}
      - {wheels: none, fault_probability: 0.0, torque_authority_min: 0.3}
      - {wheels: none, fault_probability: 0.0, actuator_lag: 1.0}
      - {wheels: none, fault_probability: 0.0, actuator_delay: 2}
      - {wheel_initial_momentum_spread: 7.0, fault_probability: 0.2}
      - {wheels: orthogonal, wheel_initial_momentum_spread: 7.0, fault_probability: 0.0}
      - {fault_probability: 0.0, disturbance_body: [0.0, 0.08], disturbance_periodic_1: [0.0, 0.04]}
      - {wheels: none, fault_probability: 0.0, disturbance_body: [0.0, 0.08], disturbance_periodic_1: [0.0, 0.04]}
      - {wheels: none, fault_probability: 0.0, star_tracker_sigma: [100.0, 100.0, 500.0], gyro_arw: 1.0e-3, gyro_rrw: 1.0e-5, gyro_bias_sigma: 1.0e-3}
  policy_kwargs: {net_arch: [256, 256], activation_fn: tanh, log_std_init: -2.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
