# PPO hyperparameters, time-optimal Reorient-v0 agent with a falling ceiling on the exploration noise (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_gain_v3.yml
# ppo_gain.yml with one change: log_std_ceiling [-0.5, -3.0] (agents.callbacks.LogStdCeiling:
# before each rollout log_std = min(log_std, ceiling), the ceiling falling linearly from -0.5 to
# -3.0 over n_timesteps, sigma 0.61 -> 0.05). Why: ppo_gain_v2.yml (sigma 0.135 from the start)
# explored too little; ppo_gain.yml's learnt sigma (0.14-0.19 at 3M steps) still slows a bang-bang
# slew down (see ppo_gain_v2.yml's comments), so the noise is lowered only once success is learnt
# (the ceiling binds from about 1.5M steps, where ppo_gain.yml's sigma was ~0.2).
# Result (seed 0, 3.0M steps in 346 s wall, 224 s CPU, load 4.0-5.3 with other jobs; command
# `python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file
# agents/hyperparams/ppo_gain_v3.yml --seed 0 --time-budget 20 --eval-freq 1e5 --checkpoint-freq 0
# --output-dir runs/gain --run-name gainv3-s0`): about the curve of ppo_gain.yml's seed 0 up to
# 1.5M steps (validation settle/eigenaxis 1.17), then stuck at 1.18-1.21 while the ceiling fell
# (ppo_gain.yml: 1.11 at 3M); best_model.zip at 1.4M steps (sigma 0.18-0.19): canonical `slew`
# (`python -m agents.evaluate --suite slew --policy runs/gain/gainv3-s0/best_model.zip`) 100%
# success, Settle/eig 1.16, Settle/opt 1.33, fuel 22.7 N m s (ppo_gain.yml at 3M: 1.13, 1.30,
# 23.7). Less noise late stops the improvement rather than sharpening the switch. Not shipped.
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
  log_std_ceiling: [-0.5, -3.0]
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
