algo: ppo
env_id: ScAttitude/Reorient-v0
env_kwargs:
  reward_torque: 0.02
  reward_failure: 1000.0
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
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 128
    - 128
    activation_fn: tanh
    log_std_init: -0.5
  reward_shaping:
    time_cost: 0.2
seed: 0
n_timesteps: 1000000
n_envs: 32
normalize: true
vec_env: native
torch_threads: 1
git_revision: a3551f2e3954
resumed_from: null
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 1003520
train_time_s: 253.6
train_cpu_s: 96.9
shipped_checkpoint_timesteps: 1000000
selected_checkpoint: best_model.zip of the run (1,000,000 steps; best validation evaluation);
  seed 0 of seeds 0-4 of the same config (agents/trained/ppo-reorient-fast/seeds)
source_run: runs/final/ppo-reorient-fast-s0
