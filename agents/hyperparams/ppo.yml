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

# Reorient-v0: exactly the settings of ppo_gain.yml (the config of agents/trained/ppo-reorient-fast;
# tests/test_train.py checks that both resolve to the same hyperparameters): the env's angle reward
# with its rate and torque costs off, a time cost and a time-to-go potential (agents.shaping),
# action gain 3 (agents.action_gain), 32 envs x 128 steps, gamma 0.998, 3M steps. Measured (the
# shipped agent's README and ppo_gain.yml): 5 of 5 seeds 100% validation success from 0.4-0.7M steps
# on; seed 0 ran 3,002,368 steps in 296 s wall, 220 s CPU (2 cores shared with other jobs). The
# reward-curriculum config of the earlier agents is ppo_curriculum.yml (seed 0 on the native vec env:
# 0% validation success at 1M steps).
ScAttitude/Reorient-v0:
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
  action_gain: 3.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Orbital-v0:
  n_timesteps: 3.0e+6
