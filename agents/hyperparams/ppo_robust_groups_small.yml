# ppo_robust_groups.yml with a residual of 0.1 of the torque bound instead of 0.2 (issue 16 target 1):
# the residual trained there on the observer base lost authority x0.3 and the 2 s lag (both scored
# on torquers, where the wheel-trained network sees no wheel momenta) as training went on; half
# the residual's reach halves what it can break. Checkpoint rule (fixed before the run): the
# checkpoint (every 1M steps, best_model, final) with the highest worst-class success, then mean,
# on the validation build of the nine robustness suites (python -m agents.evaluate --suite ...
# --seed 1), never the canonical one.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_groups_small.yml
# Shipped as agents/trained/ppo-robust. Measured (2026-12-24, seed 0, git cf1ddc8; the command above
# plus --seed 0 --time-budget 20 --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native
# --output-dir runs/robust8 --run-name ppo-robust-groups-small-s0): 5,722,144 steps in 1200 s wall /
# 1176 s CPU. Validation build of the robustness suites (--seed 1), worst class / mean: best_model
# (400k steps) 67 / 94 %, 2M 67 / 90, 4M 67 / 90, 1M 63 / 91, 3M 60 / 90, 5M 60 / 90, final 60 / 90:
# best_model chosen. Canonical suites (python -m agents.evaluate --suite inertia authority
# disturbance lag delay noise wheels fault robust --policy <zip> --no-plots --no-optimal): worst class
# 70 % (fault: off 100, stuck 100, underactuated 10: it passes fault-under-007), mean 95 %, noise
# 83 % (MEMS x50 50), every other class 100 %, every middle severity 100 %.
# Seed 1 (same command, --seed 1 --output-dir runs/robust9 --run-name ppo-robust-groups-small-s1, git
# 611891a): 4,464,672 steps in 1200 s wall / 1200 s CPU. Validation build, worst / mean: 1M 67 / 95 %
# (chosen), 2M 67 / 94, 3M, best_model (400k) and final 63 / 94, 4M 60 / 93. Canonical at 1M: worst
# class 67 % (fault: underactuated 0), mean 94 %, noise x50 40 %, every middle severity 100 %: a tie
# with the base alone. The one-scenario margin over the base (fault-under-007) is seed 0's, not the
# config's.
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+7
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 1.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual:
    base: eigenaxis
    scale: 0.1
    base_kwargs: {torque_margin: 0.6, capacity_margin: 0.5, integral_gain: 0.03, wheel_loop_gain: 0.3, wheel_loop_limit: 0.5, recovery_torque: 0.3, rate_observer_gain: 0.3}
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}
  # four groups of 8 envs: Robust-v0 as above; a 2 s motor lag; torque authority U(0.3, 1);
  # the sensors x50 (the `noise` class's hardest severity). None changes the base law's model.
  env_groups:
    - {}
    - {actuator_lag: 2.0}
    - {torque_authority_min: 0.3}
    - {star_tracker_sigma: [500.0, 500.0, 2500.0], gyro_arw: 5.0e-3, gyro_rrw: 5.0e-5, gyro_bias_sigma: 5.0e-3}

ScAttitude/Robust-v0: {}
