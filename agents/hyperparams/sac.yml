# SAC hyperparameters, keyed by env id; the env's entry is merged over `default`
# (python -m agents.train --algo sac --env <id>; --hyperparams KEY=VALUE overrides).
# `features: multiscale`: see ppo.yml.
default:
  policy: MlpPolicy
  n_timesteps: 3.0e+5
  n_envs: 4
  features: multiscale
  normalize: false
  learning_rate: 3.0e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: {net_arch: [128, 128]}

# Shipped agents/trained/sac-reorient: one gradient step per 2 env steps (2 envs) to fit the
# budget; torque weight 0.15 (3x the env default) throughout (a reward change mid-run would leave
# stale rewards in the replay buffer).
ScAttitude/Reorient-v0:
  n_timesteps: 4.0e+5
  n_envs: 2
  gradient_steps: 1
  learning_rate: 5.0e-4
  learning_starts: 5000
  env_kwargs: {reward_torque: 0.15}

ScAttitude/Orbital-v0:
  n_timesteps: 5.0e+5
