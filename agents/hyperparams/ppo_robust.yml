# PPO hyperparameters for the robust agent (agents/trained/ppo-robust, issue 16 target 1):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
# Trained on Robust-v0 with its own domain randomisation (inertia, authority, misalignment,
# disturbances, sensors, wheel-motor lag, wheel faults, all at the env's defaults) and its native
# observation history (history_length 4: the past 4 observations and actions; off by default).
# Starts from ppo_time.yml (32 native envs x 128 steps, failure penalty 1000, time cost 0.2 per
# step, torque cost 0.02); differences are commented where they are set.
# NOT YET SHIPPED: this config has not learnt the task in the budget (issue 16 target 1 missed).
# Measured on the shared 2-core machine (load average 7-9), fallback validation on 32 Robust-v0 episodes:
# - seed 0, --time-budget 28: 1,576,992 steps, 1752 s wall, 452 s CPU, 0 % success at every evaluation
#   (mean final error 45 deg at the end); resumed for ~11 min more (to 2.6M steps): at most 1/32
#   successes, mean final error 21-30 deg; the 2.58M checkpoint scored 0 % in every robustness class
#   (harness, first 9 episodes of each suite; the wheels class n/a: 3 wheels, trained on 4).
# - the same with reward_shaping {} and reward_torque 0.05 -> 0.25 at 1.5M (ppo.yml's reward): 1,568,800
#   steps in 1680 s wall, 430 s CPU, 0 % success (final error 68 deg).
# Even with every effect off (nominal pyramid, history 4) the 1.78M checkpoint ends 3-60 deg off with
# 1-7 deg/s of rate on 8 paired episodes: it approaches and oscillates; ppo_time.yml on Reorient-v0 learns
# in 0.3-0.5M steps, so the wheels and/or the 67-entry history observation slow PPO by > 5x here.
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
  reward_shaping: {time_cost: 0.2}
  # history_length 4: the past 4 observations and actions (Robust-v0 default: 0, no memory).
  env_kwargs: {history_length: 4, reward_torque: 0.02, reward_failure: 1000.0}

ScAttitude/Robust-v0: {}
