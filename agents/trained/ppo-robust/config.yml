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
    scale: 0.2
    base_kwargs:
      torque_margin: 0.6
      capacity_margin: 0.5
      integral_gain: 0.03
      wheel_loop_gain: 0.3
      wheel_loop_limit: 0.5
      recovery_torque: 0.3
  policy_kwargs:
    net_arch:
    - 128
    - 128
    activation_fn: tanh
    log_std_init: -2.0
  reward_shaping:
    time_cost: 0.2
    wheel_momentum_cost: 1.0
seed: 0
n_timesteps: 10000000
n_envs: 32
normalize: true
vec_env: native
torch_threads: 1
git_revision: 7afd06164c47
resumed_from: null
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 5031520
train_time_s: 1200.2
train_cpu_s: 1199.5
shipped_checkpoint_timesteps: 5031520
selected_checkpoint: final model (5,031,520 steps); the final model of a 20-min run;
  final rather than best by the rule fixed before scoring (best_model, 3.6M steps,
  scores worst class 67 % with lag 2 s 0 %)
source_run: runs/robust6/ppo-robust-mask-s0
