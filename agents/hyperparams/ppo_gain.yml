# PPO hyperparameters, time-optimal Reorient-v0 agent with a gain before the clip (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_gain.yml
# ppo_fast.yml with one change: action_gain 3 (agents.action_gain.GainActorCriticPolicy: the
# Gaussian mean is 3 x the network output, then SB3 clips it to the torque box; the deterministic
# action is clip(3 net(obs), -1, 1), saved in the model, so the harness scores it as is). Why:
# ppo_fast.yml's seed-0 run never saturated (fuel 24 N m s against the eigenaxis slew's 27 and
# the optimum's 43, which rides the corners of the torque box) and ramped its torque smoothly
# where the minimum-time slew switches; with the gain the network output has to reach only 1/3
# to saturate an axis, and the switch is 3 times steeper. log_std_init stays -0.5 (the noise is
# in the env's action units).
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
  action_gain: 3.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
