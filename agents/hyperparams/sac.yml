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

ScAttitude/Reorient-v0:
  n_timesteps: 5.0e+5

ScAttitude/Orbital-v0:
  n_timesteps: 5.0e+5
