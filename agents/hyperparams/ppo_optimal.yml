# PPO hyperparameters, a time-optimal Reorient-v0 agent cloned from the minimum-time manoeuvre (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_optimal.yml
# Before PPO starts, the actor's mean is fitted (agents.pretrain) to the `optimal` baseline's
# actions on training-env slews (env seeds 1000000 + i, not the harness's suites), flown with
# action noise 0, 0.1, 0.3 (DART-style: the states off the plan are labelled with the expert's
# correction). No base law: the agent is a pure policy on the env's observation.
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
  learning_rate: 1.0e-4
  clip_range: 0.1
  ent_coef: 0.0
  pretrain: {expert: optimal, n_slews: 300, noise: [0.0, 0.1, 0.3], epochs: 30, loss: saturated, freeze_actor_steps: 200000}
  policy_kwargs: {net_arch: [256, 256], activation_fn: tanh, log_std_init: -2.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
