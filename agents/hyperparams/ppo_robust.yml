# PPO hyperparameters for the robust agent (agents/trained/ppo-robust, issue 16 target 1):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
# Trained on Robust-v0 with its own domain randomisation (inertia, authority, misalignment,
# disturbances, sensors, wheel-motor lag, wheel faults, all at the env's defaults) and its native
# observation history (history_length 4: the past 4 observations and actions; off by default).
# Starts from ppo_time.yml (32 native envs x 128 steps, failure penalty 1000, time cost 0.2 per
# step, torque cost 0.02); differences are commented where they are set.
default:
  policy: MlpPolicy
  n_timesteps: 4.0e+6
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
  reward_shaping: {time_cost: 0.2}
  # history_length 4: the past 4 observations and actions (Robust-v0 default: 0, no memory).
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0}

ScAttitude/Robust-v0: {}
