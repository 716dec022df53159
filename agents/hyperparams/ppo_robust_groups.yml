# PPO for the robust agent (issue 16 target 1), ppo_robust_loops.yml with the base's rate observer on
# (rate_observer_gain 0.3) and the training envs in four groups that differ only in what the base
# law cannot see (agents.train.check_residual_groups): Robust-v0 as in ppo_robust_loops.yml, a 2 s
# motor lag, torque authority down to 0.3, and the star tracker and gyro x50. Why: a residual trained
# on the observer base with Robust-v0 alone lost the 2 s lag and authority x0.3 extremes that the base
# keeps, and the shipped residual (trained without the observer) still fails MEMS x50 when flown on
# the observer base (0/10, every other count unchanged; the base alone passes 5/10): the residual
# has to see those plants in training to learn to stay out of the way there.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_groups.yml
# Measured (2026-12-24, seed 0, git eb9bde4; the command above plus --seed 0 --time-budget 20
# --eval-freq 4e5 --no-harness --checkpoint-freq 1e6 --vec-env native --output-dir runs/robust7
# --run-name ppo-robust-groups-s0): 5,512,256 steps in 1200 s wall / 1194 s CPU. Canonical robustness
# suites (python -m agents.evaluate --suite inertia authority disturbance lag delay noise wheels
# fault robust --policy <zip> --no-plots --no-optimal):
# - final model: worst class 67 % (fault: off 100, stuck 100, underactuated 0), mean 89 %;
#   authority 70 % (x0.3 10), lag 73 % (2 s 20), noise 87 % (MEMS x50 60: the base alone 50), the
#   rest 100 %. The groups taught the residual to pass x50, not to keep the torquer extremes
#   (authority and lag are scored on torquers, where the wheel-trained network sees no momenta).
# - checkpoint selection on the validation build (the same command with --seed 1, every 1M-step
#   checkpoint, best_model, final): 3M steps best (worst 67 %, mean 93 %); canonical at 3M: worst
#   67 % (fault: underactuated 0), mean 92 %, authority 80 % (x0.3 40), noise 83 % (x50 50), the
#   rest 100 %: a tie with the observer base alone (worst 67 %, fault), so not shipped.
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
    scale: 0.2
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
