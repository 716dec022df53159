# PPO hyperparameters, a residual on the eigenaxis slew (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_residual.yml
# ppo_gain.yml's reward (the env's with angle weight 0.2, no rate or torque cost, plus the time cost
# and the bang-bang time-to-go potential of agents.shaping) and network, with the action a residual
# on the eigenaxis slew law (agents.residual): a = clip(u_eig + scale * r, -1, 1), the network sees
# the observation and u_eig, its action head starts at zero (the untrained agent flies the law).
default:
  policy: MlpPolicy
  n_timesteps: 3.0e+6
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
  residual: {base: eigenaxis, scale: 1.0, base_kwargs: {torque_margin: 1.0}}
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
