# PPO hyperparameters, a residual agent on the eigenaxis slew law (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_residual.yml
# The action is a residual on the eigenaxis slew (agents.residual): a = clip(u_eig + r, -1, 1), u_eig
# the normalised torque of baselines.slew.EigenaxisSlewController (the minimum-time schedule about the
# eigenaxis planned at the episode's first step, plus its trim), r the network's action; the network
# sees the observation followed by u_eig, its action head starts at zero (the untrained agent flies
# the law exactly). `base_kwargs: {torque_margin: 1.0}`: the law plans its schedule with the full
# torque bound (the `eigenaxis` baseline plans with 95 % of it, headroom for its trim). ppo_gain.yml's
# reward (the env's with angle weight 0.2, no rate or torque cost, plus agents.shaping's time cost and
# bang-bang time-to-go potential) and network; learning rate 3e-4, log_std_init -2 (sigma 0.135).
# Measured base laws alone (no network; canonical `slew` 50 episodes / validation build seed 1, 32
# episodes, Settle/eig): the `eigenaxis` baseline (torque_margin 0.95) Settle/opt 1.165 (1.016) /
# validation 1.0153; torque_margin 1.0: Settle/opt 1.137 (0.991), fuel 27.78 N m s / validation 0.9905.
# So the gap from the eigenaxis baseline to the 1.15 target is its planning margin.
# Variants, seed 0, 1M steps each (the README's command with `--n-timesteps 1e6 --time-budget 10
# --output-dir runs/res --run-name <name> --hyperparams <change>`; 123-186 s wall, 99-104 s CPU each,
# 1-min load 1.9-3.6 with other jobs); best validation Settle/eig (step), canonical `slew` of
# best_model.zip: 100 % success each:
#   torque_margin 0.95 (the baseline's law), lr 1e-4: 1.009 (1.0M), Settle/opt 1.160 (Settle/eig
#     1.011), fuel 27.54: PPO improves on its base (1.0153 validation, 1.165) by ~0.5 %, mostly by
#     arriving in the tolerance with a lower rate (final error ~0.4 deg, settle - t_1deg 0.38 s
#     against the law's 0.76 s; `python benchmarks/slew_profile.py --policy <model>`);
#   the same with lr 3e-4: 1.009 (0.9M), 1.160 (1.011), 27.20;
#   lr 3e-4, log_std_init -3: 1.014 (0.3M), 1.164 (1.015), 27.08 (less noise: no progress);
#   lr 3e-4, log_std_ceiling [-2, -4]: 1.012 (0.6M), 1.161 (1.012), 27.22;
#   torque_margin 1.0 (this file at 1M): 1.008 at 0.1M, 1.017 at 0.2M, best 0.995 (0.6M), Settle/opt
#     1.141 (0.994), fuel 28.05: PPO first loses ~2 % against its base (the stochastic policy's
#     optimum is gentler) and climbs back towards it;
#   torque_margin 1.0, log_std_init -3: 0.991 (0.1M), 1.138 (0.992), 27.78: stays at its base.
# This file, five seeds (the README's loop; 3.0M steps each in 461-698 s wall, 324-340 s CPU, 1-min
# load 2.4-5.5 at the starts and ends, with other jobs; git revisions 6397eae, 123125f, 6aee11d x2,
# 7bf2eb7: only comments and docs changed between them): 100 % validation success at every
# evaluation of every seed; best validation Settle/eig 0.992 (2.0M), 0.994 (0.5M), 0.992 (1.5M),
# 0.994 (1.1M), 0.994 (1.9M) for seeds 0-4 (the base law alone 0.9905), last 0.994-0.996.
# Canonical `slew` of each best_model.zip: 100 % success, Settle/opt 1.139, 1.141, 1.140, 1.141,
# 1.140 (Settle/eig 0.993, 0.995, 0.994, 0.995, 0.994), fuel 27.68-28.06 N m s (the base law alone
# 1.137, 27.78; the eigenaxis baseline 1.165, 27.06; the optimum 42.81). Shipped: seed 0 (the best
# validation evaluation of the five) as agents/trained/ppo-reorient-residual. So target 2 is met,
# but by the base law's full-torque schedule: the residual PPO learnt is 0.1-0.4 % slower than its
# base, not faster.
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
