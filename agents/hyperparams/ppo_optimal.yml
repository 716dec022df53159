# PPO hyperparameters, a time-optimal Reorient-v0 agent cloned from the minimum-time manoeuvre (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_optimal.yml
# Before PPO starts, the actor's mean is fitted (agents.pretrain, needs CasADi) to the `optimal`
# baseline's actions on 300 training-env slews (env seeds 1000000 + i, not the harness's suites),
# each flown three times, with action noise 0, 0.1 and 0.3 (DART-style: the states off the plan are
# labelled with the expert's correction). No base law: the agent is a pure policy on the env's
# observation, so whatever it flies better than its first iterate was learnt (cloned or by PPO).
# `loss: saturated`: the error of clip(mean) against the label, except that a mean beyond the bound
# on a saturated label's side costs nothing. Then PPO (ppo_fast.yml's reward) with the actor frozen
# for the first 0.2M steps (critic warm-up), lr 1e-4, clip 0.1, log_std_init -2.5, net [256, 256].
# Cost of the cloning: a grid plan takes 0.3-0.4 s CPU per slew (3.6 s for the first, CasADi's
# setup); the data set (92,395 pairs, 900 of 900 expert episodes successful) took 88 s CPU / 100 s
# wall at load ~1.5-3, 4.7 s CPU once the plans are cached; 30 epochs of regression ~20-27 s CPU.
#
# Measured: seed 0 meets the target (Settle/opt <= 1.15 on `slew`) at 6M steps, seeds 1 and 2 miss
# it (1.174, 1.198); seeds 3 and 4 (git 146fbec, side by side, load ~2; 895 / 901 s wall with the
# cloning): canonical `slew` 100 %, Settle/opt 1.160 and 1.100 (fuel 35.9, 35.8), best validation
# Settle/eig 1.008 (5.6M) and 0.985 (3.8M). Seed 4, the best by validation, is shipped as
# agents/trained/ppo-reorient-optimal.
# Clone-only variants on
# a non-canonical build (`python -m agents.evaluate --suite slew --policy <zip> --no-plots --seed 777`,
# 50 episodes, 100 % success unless said; load 2.5-5 with two other helpers), Settle/opt:
#   mse 30 epochs 1.56; mse 60 epochs 1.48; mse with the expert's trim stiffened to 1.5 rad/s 1.88;
#   mse 30 epochs + one DAgger round (agents.pretrain.dagger_dataset: the clone's own states on
#   40 slews replanned every 8 steps, 16,883 pairs, 203 s CPU) + 20 epochs 1.46;
#   saturated 30 epochs 1.37 (this file's clone); saturated 60 epochs 1.40; saturated 30 + one DAgger
#   round (15,927 pairs, 171 s CPU) + 30 epochs 1.32 on its successes but 96 % success (48 of 50).
# Where the time goes (canonical `slew`, `python benchmarks/slew_profile.py --policy <zip>`, means
# over 50 episodes of t10deg/T_opt, t1deg/T_opt, settle - t1deg): optimal 0.845, 0.964, 0.62 s;
# this file's clone 0.885, 1.315, 1.13 s; after PPO (best) 0.896, 1.157, 0.69 s. The clone is close
# to the optimum far from the target and loses its time in the last ten degrees: the bang-bang
# labels switch sign across a thin surface near the target, the regression averages them and the
# clone creeps in. The saturated loss helps, DAgger a little; PPO shortens the approach.
# Canonical `slew` (`python -m agents.evaluate --suite slew --policy <zip> --no-plots`, 50 episodes):
#   mse 60 epochs, the clone alone: 100 %, Settle/opt 1.50 (Settle/eig 1.31), fuel 39.6 N m s;
#     after 1M PPO steps (333 s wall, 161 s CPU): 1.33 (1.17), 39.2 (load 4.7);
#   this file at 3M steps, seed 0 (593 s wall + ~35 s cloning, 447 s CPU + 27 s; load 2-5): the clone
#     alone 1.40 (1.22), 39.0; best validation 1.023 Settle/eig at 2.9M: 100 %, Settle/opt 1.20
#     (Settle/eig 1.05), fuel 37.4 N m s; final model 1.22 (1.06), 37.5 (load 2.1);
#   this file (6M steps), seed 0 (git 4be8fb6, the same code paths; 6.0M steps in 1031 s wall + ~30 s
#     cloning, 886 s CPU + 25 s; load 3.4-4.1): validation 1.232 (the clone, actor frozen to 0.2M),
#     1.084 (0.7M), 1.053 (1.9M), 1.023 (2.9M), 1.013 (5.7M), best 1.0005 at 6.0M (still falling);
#     canonical `slew` of best_model.zip: 100 % success, Settle/opt 1.139 (95 % CI 1.114-1.163),
#     Settle/eig 0.996, fuel 35.4 N m s, unwinding 1.11 (load 3.8); slew_profile 0.893, 1.091, 0.66 s;
#   reference: eigenaxis 1.165 (1.02), fuel 27.06; optimal 1.008, fuel 42.81; ppo-reorient-fast (pure
#     PPO, 3M) 1.295, 23.7; at 1M steps ppo_fast_v2.yml's run scored 1.348; ppo-reorient-residual
#     1.139 (its base law alone 1.137).
# So with no base law the cloned-then-PPO policy is faster than the eigenaxis slew (1.139 vs 1.165)
# and as fast as the residual agent; its speed is learnt: the clone alone 1.40, PPO takes it to 1.139.
#   this file, seed 1 (the README's loop; git b1999df, "dirty" by comment edits made while it ran;
#     6.0M steps in 924 s wall / 909 s CPU, the cloning's 24.5 s included; load 2-4): validation best
#     1.023 at 2.2M, then 1.036-1.057 to 6M; canonical `slew` of best_model.zip: 100 %, Settle/opt
#     1.174 (95 % CI 1.139-1.210), Settle/eig 1.028, fuel 36.4 N m s (load 1.9): misses 1.15.
#   this file, seed 2 (the README's loop, git e84be9d; 6.0M steps in 914 s wall / 913 s CPU; load
#     1-3): validation 1.164 (1M), 1.128 (2M), 1.098 (3M), 1.087 (5M), best 1.048 at 5.9M; canonical
#     `slew`: 100 %, Settle/opt 1.198 (95 % CI 1.161-1.235), Settle/eig 1.046, fuel 37.4 (load 0.6).
# So two seeds of five meet the target (1.139, 1.174, 1.198, 1.160, 1.100; mean 1.154): the best by
# validation (seed 4) is shipped (agents/trained/ppo-reorient-optimal), but the config is not
# reliable across seeds.
default:
  policy: MlpPolicy
  n_timesteps: 6.0e+6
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
