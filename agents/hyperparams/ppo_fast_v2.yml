# PPO hyperparameters, second try at the time-optimal Reorient-v0 agent (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_fast_v2.yml
# ppo_fast.yml with three changes, from its seed-0 run (25 min budget, 2.96M steps, 561 s CPU;
# best_model.zip at 2.8M steps: canonical `slew` 100% success, Settle/eig 1.143, Settle/opt 1.314,
# fuel 24.33 N m s; the eigenaxis slew: 1.016 and 1.165, 27.06 N m s). The median episode is ~10%
# slower than the eigenaxis slew (a smooth torque ramp where the minimum-time slew switches), and
# a tail of ~10 episodes loses 5-13 s: creeping from 3 to 1 deg on near-180 deg slews, or
# arriving at 1 deg at 6-8 deg/s and overshooting to 13-17 deg.
# - time_to_go_potential 1.0 (twice time_cost): a stronger dense pull towards the bang-bang
#   time to go; still potential-based, so the optimum is unchanged.
# - gamma 0.999: the time cost weighs more over a ~100-step slew (gamma^100 = 0.90 vs 0.82) and
#   the shaping term's bias (gamma - 1) Phi(s') (a reward for a large time to go, 0.005 T_go/s
#   per step) stays the size it has in ppo_fast.yml although Phi doubles.
# - learning_rate lin_3e-4 (linear decay to 0 at n_timesteps 3M, about what 25 min reached under
#   load): the validation settle ratio of ppo_fast.yml's run moved by +-0.02 between evaluations
#   at a constant 3e-4.
# Result (seed 0, --time-budget 25, load 8-11 with other jobs: 1.23M steps in 1501 s wall, 265 s
# CPU): best_model.zip at 1.2M steps, canonical `slew` 100% success, Settle/eig 1.177, Settle/opt
# 1.348, fuel 24.79 N m s; ppo_fast.yml's run at 1M steps: 1.177 and 1.348. No gain seen at equal
# steps; the linear decay did not get past 40% of its schedule. Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 3.0e+6
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 1.0}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
