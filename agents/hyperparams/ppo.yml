# PPO hyperparameters, keyed by env id; the env's entry is merged over `default`
# (python -m agents.train --algo ppo --env <id>; --hyperparams KEY=VALUE overrides).
# `features: multiscale` = agents.features.MultiScaleExtractor: obs, tanh(10 obs), tanh(100 obs), so
# that the fine-pointing signal (~0.009 at 1 deg) is resolved; the obs are already in [-1, 1], so
# VecNormalize only normalises the reward (running-observation statistics did not learn at all in
# 2M steps, runs/explore/A).
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+6
  n_envs: 16
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}

# Shipped agents/trained/ppo-reorient (seed 0). Reward curriculum: the env's default torque weight
# 0.05 for the first 500k steps (learns to slew and hold; two runs with 0.25 from the start - and
# 5 epochs, batch 1024 - had not learnt to move after 250k steps), then 0.25 (5x) to trade a little
# slew time for fuel (with 0.05 throughout a 2M-step run reached the eigenaxis time ratio 1.22 on
# the slew suite but used 12% more fuel than the Lyapunov law). Seed-sensitive: seeds 0 and 1
# learnt by ~300k steps, seed 2 never left the "do not turn" policy in 1M steps
# (agents/trained/RESULTS.md).
ScAttitude/Reorient-v0:
  n_timesteps: 1.0e+6
  env_kwargs: {reward_torque: 0.05}
  curriculum:
    - {at: 5.0e+5, env_kwargs: {reward_torque: 0.25}}

ScAttitude/Orbital-v0:
  n_timesteps: 3.0e+6
