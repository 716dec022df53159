# RecurrentPPO (sb3-contrib, the `recurrent` extra) for the robust agent (issue 16 target 1), a pure
# learnt policy with an LSTM actor:
#   python -m agents.train --algo recurrentppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/recurrentppo_robust_clone.yml
# ppo_robust_clone.yml (clone-d) with the 4-frame history kept and an LSTM (64 cells) beside the
# actor's MLP (agents.recurrent.SkipLstmPolicy: the MLP reads the LSTM output and the features): the eigenaxis BaseLoops expert's episodes (same groups, seeds and DART noise) are
# cloned whole (agents.pretrain.behaviour_clone_recurrent: truncated BPTT in chunks of seq_len steps,
# the LSTM state carried through each episode), so that the clone can keep what the law keeps
# (its integral over tens of seconds) instead of inferring it from 4 frames. The fit stops after
# the epoch that passes fit_budget_s. PPO then trains the critic only (freeze_actor_steps =
# n_timesteps): the agent is the clone.
default:
  policy: SkipLstmPolicy
  n_timesteps: 16384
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
    flat_epochs: 30
    flat_batch_size: 1024
    epochs: 200
    batch_size: 32
    seq_len: 64
    seq_columns: 256
    fit_budget_s: 540
    learning_rate: 1.0e-3
    seq_learning_rate: 2.0e-4
    dagger_rounds: 0
    freeze_actor_steps: 16384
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
  policy_kwargs: {lstm_hidden_size: 64, n_lstm_layers: 1, net_arch: [256, 256], activation_fn: tanh, log_std_init: -2.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
