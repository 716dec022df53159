# PPO hyperparameters for the robust agent (agents/trained/ppo-robust, issue 16 target 1):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
# Trained on Robust-v0 with its own domain randomisation (inertia, authority, misalignment,
# disturbances, sensors, wheel-motor lag, wheel faults, all at the env's defaults) and its native
# observation history (history_length 4: the past 4 observations and actions; off by default).
# Starts from ppo_time.yml (32 native envs x 128 steps, failure penalty 1000, time cost 0.2 per
# step, torque cost 0.02); differences are commented where they are set.
#
# Why PPO did not learn on the wheels (diagnosis, seed 0, ppo_time.yml, 32 native envs,
# --time-budget 8-10 --eval-freq 1e5 --no-harness, fallback validation on 32 episodes, load 4-5.6):
# - Reorient-v0 + wheels=pyramid (every other effect off): 0 % success at 0.1M-0.8M steps, mean
#   final error 95-116 deg. Its policy tumbles at ~25 deg/s with a wheel at its speed limit for the
#   whole episode: the wheels' capacity (~18.5 N m s about body x) bounds the body rate below the
#   failure bound (max_rate 1 rad/s), so the -1000 failure penalty that teaches PPO to bound the
#   rate on Reorient-v0 never comes, and saturated wheels cut the torque that would add momentum.
# - the same with wheel_max_speed 4000 (10x the capacity): 97 % at 0.9M, 100 % at 1.0M steps.
# - the same (nominal capacity) with reward_shaping.wheel_momentum_cost 1.0 (agents.shaping: a
#   per-step cost from 0.8 of a wheel's capacity, 1 at the limit): 2.5 deg at 0.5M, 100 % at 0.6M
#   and 0.7M steps (Reorient-v0 without wheels: 100 % at 0.5M).
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_time.yml
#     --env-kwargs wheels=pyramid --hyperparams 'reward_shaping={time_cost: 0.2, wheel_momentum_cost: 1.0}'
#     --vec-env native --time-budget 10 --eval-freq 1e5 --no-harness --checkpoint-freq 0 --run-name pyr-wcost1
# Not the cause: the pseudo-inverse + per-wheel clipping (a command (1,1,1) gives 0.83 N m per axis;
# ppo-reorient-fast, trained without wheels, flies Robust-v0 at 100 %: robust_check, 16 episodes),
# the history (Reorient-v0 + history 4 learns, 100 % at 0.8M), the vector env (bit-identical to
# single pyramid envs over 300 random steps).
#
# Lag and delay: Robust-v0 has a 0.2 s motor lag and no delay; the `lag` and `delay` suites' middle
# severities are 1 s and 2 steps. env_groups trains 4 groups of 8 envs side by side (agents.mixture).
#
# Earlier runs without the wheel cost (load 7-9): 1.58M steps in 28 min, 0 % success; resumed to
# 2.6M, at most 1/32; with ppo.yml's reward 0 % at 1.57M steps.
#
# This config on Robust-v0 (2026-12-23, seed 0, load 3-7 on the shared 2 cores):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
#     --seed 0 --time-budget 27 --eval-freq 2e5 --no-harness --checkpoint-freq 0 --vec-env native
#     --output-dir runs/robust --run-name ppo-robust-s0
# - 4,001,792 steps (n_timesteps) in 692 s wall, 401 s CPU. Fallback validation (32 Robust-v0
#   episodes, 2 s hold): 0 % at 0.2M, 6 % at 0.4M, 44 % at 0.6M, 100 % at 0.8M-1.4M, 88-100 % after,
#   100 % at 4.0M (mean final error 0.6-0.7 deg, near the 1 deg tolerance). The wheel cost works.
# - but the harness's robustness suites (30 episodes each, 30 s hold), best_model (1.2M):
#     python -m agents.evaluate --suite inertia authority disturbance lag delay noise wheels fault robust
#       --policy runs/robust/ppo-robust-s0/best_model.zip --no-plots --no-optimal
#   inertia 3 %, authority 67 % (x1.0 0, x0.5 100, x0.3 100), disturbance 0, lag 63 % (0.5 s 100,
#   1 s 90, 2 s 0), delay 0, noise 0, wheels 3 %, fault 0, robust 67 % (x0.5 40, x1 70, x1.5 90);
#   worst class 0 %, mean 23 % (pid: worst 33 %, mean 87 %, the same command with --policy pid).
#   Failure mode: on the ideal torquers of the Reorient-v0 classes it chatters at the torque bound
#   around the target (inertia +-20 %: final error 0.48 deg but rate 0.39 deg/s, 35 % of steps
#   saturated, 299 N m s of fuel in 200 s); one 0.2 s step at 1 N m on J = 20 changes the rate by
#   0.57 deg/s, more than the 0.5 deg/s tolerance, so the 30 s hold never completes. Robust-v0's
#   0.2 s motor lag (and authority U(0.7, 1)) filter the same chatter; with half the authority or a
#   0.5 s lag the classes pass (100 %). Every group here has a lag >= 0.2 s.
# - the final model (4.0M), first 9 episodes of each suite (--episodes 9): worst 0 %, mean 25 %.
# - the 2 s hold of training hides it: python -m agents.robust_check --policy
#   runs/robust/ppo-robust-s0/best_model.zip --episodes 16 --classes all nominal lag: 100 % in all
#   three (2 s hold); with --hold-time 30 --steps 1000: all 75 %, nominal (pyramid, no lag, no other
#   effect) 0 %, lag 69 % (lyapunov 100 % in each). A next try: train with the suites' 30 s hold.
# Variants tried (same command with their file and run name; figures in each file):
# ppo_robust_dr.yml (wider draws: stuck wheel, inertia/authority, disturbance, sensors x10),
# ppo_robust_mix.yml (lag-free groups, 10 s hold), ppo_robust_smooth.yml (5x torque cost,
# lag-free groups).
#
# action_rate_cost (agents.shaping: r -= c mean_i |a_i(t) - a_i(t-1)| / 2, against the chatter at the
# torque bound; 2026-12-24, seed 0, idle machine, load 1.0-1.5), this file with
#   --hyperparams 'reward_shaping={time_cost: 0.2, wheel_momentum_cost: 1.0, action_rate_cost: 1.0}'
#   --time-budget 17 --eval-freq 2e5 --no-harness --checkpoint-freq 0 --vec-env native --run-name ppo-robust-arate-s0
# then --resume .../model.zip --n-timesteps 1.2e7 --time-budget 14 --eval-freq 4e5: 12.0M steps in
# 1134 s wall / 1133 s CPU in all. Validation (32 Robust-v0 episodes, 2 s hold) 44 % at 3.4M, 31 % at 4M, at most
# 66 % (7.6M), 47 % at 12M: it learns the training env slower than without the cost (100 % at 0.8M).
# Harness, 9 episodes per robustness suite, scenario seed 123 (not the canonical build):
#   python -m agents.evaluate --suite inertia authority disturbance lag delay noise wheels fault robust
#     --policy <model.zip> pid --episodes 9 --seed 123 --no-plots --no-optimal
# Best model of the first 4M steps (3.4M, 44 % validation): inertia 67, authority 89, disturbance 44, lag 0, delay 11, noise 44, wheels 0, fault 0,
# robust 11 (worst 0 %, mean 30 %; pid 33 % / 89 %): the ideal-torquer classes improve on the run
# without the cost (inertia 3, disturbance 0, noise 0 on the canonical build), lag and wheels do
# not. Best model (7.6M): mean 14 %; final (12M): mean 22 %. Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 4.0e+6
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  # wheel_momentum_cost 1.0: see the diagnosis above.
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  # history_length 4: the past 4 observations and actions (Robust-v0 default: 0, no memory).
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0}
  # one group per lag/delay regime (each merged over env_kwargs, 8 of the 32 envs each)
  env_groups:
    - {}
    - {actuator_lag: 1.0}
    - {actuator_delay: 2}
    - {actuator_lag: 0.5, actuator_delay: 1}

ScAttitude/Robust-v0: {}
