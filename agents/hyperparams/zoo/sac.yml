# rl-baselines3-zoo hyperparameters of the project's SAC agent (the same agent as
# `python -m agents.train --algo sac --env <id>`, from ../sac.yml). From the checkout:
#   python -m rl_zoo3.train --algo sac --env ScAttitude/Reorient-v0 --gym-packages sc_attitude_env \
#       -conf agents/hyperparams/zoo/sac.yml
ScAttitude/Reorient-v0:
  policy: agents.zoo.MultiScaleSACPolicy
  n_timesteps: !!float 4e5
  n_envs: 2
  learning_rate: !!float 5e-4
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"
  env_kwargs: {reward_torque: 0.15}

ScAttitude/Orbital-v0:
  policy: agents.zoo.MultiScaleSACPolicy
  n_timesteps: !!float 5e5
  n_envs: 4
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"
