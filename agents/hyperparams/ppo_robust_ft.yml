# PPO for the robust agent (issue 16 target 1): fine-tuning of the ppo_robust.yml run on lag-free groups.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust.yml
#     --seed 0 --time-budget 27 --eval-freq 2e5 --no-harness --checkpoint-freq 0 --vec-env native
#     --output-dir runs/robust --run-name ppo-robust-ft-s0
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_ft.yml
#     --seed 0 --time-budget 17 --eval-freq 2e5 --no-harness --checkpoint-freq 0 --vec-env native
#     --output-dir runs/robust --run-name ppo-robust-ft-s0 --resume runs/robust/ppo-robust-ft-s0/model.zip
# Why: the ppo_robust.yml agent (100 % on Robust-v0 by 0.8M steps) chatters at the torque bound on
# ideal torquers (every group of ppo_robust.yml has a motor lag >= 0.2 s; see its comments); from
# scratch, lag-free groups with a 10 s hold (ppo_robust_mix.yml) or a 5x torque cost
# (ppo_robust_smooth.yml) did not learn in the budget. Here the trained policy continues with 3
# lag-free groups of 8 (two without delay, one each with 1 and 2 steps) and reward_torque 0.05.
# Measured (2026-12-24, seed 0, load 3-5): the ppo_robust.yml run (4,001,792 steps, 692 s wall,
# 401 s CPU) resumed to 9,003,008 steps (634 s wall, 538 s CPU; 1324 s in all); fallback validation
# 62-100 % (84 % at 9.0M). Final model, harness --episodes 9 --seed 123 on the nine robustness
# suites: inertia 0 %, authority 11, disturbance 0, lag 0, delay 0, noise 0, wheels 0, fault 0,
# robust 22 (the ppo_robust.yml best model on the same build: mean 27 %). robust_check
# --episodes 16 --hold-time 30 --steps 1000 --classes all nominal lag: all 44 %, nominal 0 %, lag
# 0 % (ppo_robust.yml best model: 75 / 0 / 69 %). Worse; not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 9.0e+6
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
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, reward_torque: 0.05, reward_failure: 1000.0}
  env_groups:
    - {}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0}
    - {actuator_lag: 0.0, actuator_delay: 1}
    - {actuator_lag: 0.0, actuator_delay: 2}
    - {actuator_lag: 1.0}
    - {actuator_delay: 2}
    - {actuator_lag: 0.5, actuator_delay: 1}

ScAttitude/Robust-v0: {}
