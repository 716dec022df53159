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
