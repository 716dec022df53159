algo: ppo
env_id: ScAttitude/Robust-v0
env_kwargs:
  history_length: 4
  hold_time: 10.0
  reward_torque: 0.02
  reward_failure: 1000.0
  fault_probability: 0.5
  fault_mode: stuck
  fault_stuck_level: 0.2
hyperparams:
  policy: MlpPolicy
  features: multiscale
  normalize:
    norm_obs: false
    norm_reward: true
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.0
  residual:
    base: eigenaxis
    scale: 0.1
    base_kwargs:
      torque_margin: 0.6
      capacity_margin: 0.5
      integral_gain: 0.03
      wheel_loop_gain: 0.3
      wheel_loop_limit: 0.5
      recovery_torque: 0.3
      rate_observer_gain: 0.3
  policy_kwargs:
    net_arch:
    - 128
    - 128
    activation_fn: tanh
    log_std_init: -2.0
  reward_shaping:
    time_cost: 0.2
    wheel_momentum_cost: 1.0
  env_groups:
  - {}
  - actuator_lag: 2.0
  - torque_authority_min: 0.3
  - star_tracker_sigma:
    - 500.0
    - 500.0
    - 2500.0
    gyro_arw: 0.005
    gyro_rrw: 5.0e-05
    gyro_bias_sigma: 0.005
seed: 0
n_timesteps: 10000000
n_envs: 32
normalize: true
vec_env: native
torch_threads: 1
git_revision: cf1ddc8bd022
resumed_from: null
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 5722144
train_time_s: 1200.1
train_cpu_s: 1176.1
shipped_checkpoint_timesteps: 400000
selected_checkpoint: 'best_model.zip of the run (400,000 steps: best fallback evaluation during
  training), chosen by the rule fixed before the run
  (agents/hyperparams/ppo_robust_groups_small.yml): the highest worst-class success,
  then mean, on the validation build of the nine robustness suites (python -m agents.evaluate
  --suite inertia authority disturbance lag delay noise wheels fault robust --seed
  1) among every 1M-step checkpoint, best_model and final: best_model 67 % / 94 %
  (2M and 4M 67 % / 90 %, final 60 % / 90 %); the run''s only seed'
source_run: runs/robust8/ppo-robust-groups-small-s0
