# PPO hyperparameters, time-optimal Reorient-v0 agent with less exploration noise (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_gain_v2.yml
# ppo_gain.yml with one change: log_std_init -2.0 (sigma 0.135 in the env's action units; -0.5: 0.61).
# Why: PPO optimises its stochastic policy, and exploration noise slows a bang-bang slew down. The
# eigenaxis baseline with Gaussian noise of sigma added to its (clipped) action, first 20 `slew`
# scenarios (`python benchmarks/noise_probe.py`): Settle/opt 1.161 (sigma 0), 1.161 (0.05), 1.199
# (0.1), 1.705 (0.25); ppo_gain.yml's seed-0 run had learnt sigma 0.20-0.28 at 1M steps and
# 0.14-0.19 at 3M, and flew a short saturated push, a coast and a gentle partial-torque brake.
# Result (seed 0, 3.0M steps in 254 s wall, 204 s CPU, load 3.6-5.0 with other jobs; command
# `python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file
# agents/hyperparams/ppo_gain_v2.yml --seed 0 --time-budget 14 --eval-freq 1e5 --checkpoint-freq 0
# --output-dir runs/gain --run-name gainv2-s0`): first success at 0.7M steps (ppo_gain.yml: 0.3M)
# and a slow policy from there: validation settle/eigenaxis 4.3 at 0.8M, 1.67 at 1.7M, 1.36 at 3M
# (ppo_gain.yml: 1.11 at 3M); canonical `slew` (`python -m agents.evaluate --suite slew --policy
# runs/gain/gainv2-s0/best_model.zip`) 100% success, Settle/eig 1.33, Settle/opt 1.53, fuel
# 22.6 N m s. Less noise from the start explores less: worse. Not shipped.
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
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
