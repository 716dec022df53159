algo: sac
env_id: ScAttitude/Reorient-v0
env_kwargs:
  reward_torque: 0.15
hyperparams:
  policy: MlpPolicy
  features: multiscale
  normalize: false
  learning_rate: 0.0005
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch:
    - 128
    - 128
seed: 0
n_timesteps: 400000
n_envs: 2
normalize: false
vec_env: dummy
torch_threads: 1
git_revision: 934f5e002430
resumed_from: null
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 400000
train_time_s: 1759.9
train_cpu_s: 1538.6
shipped_checkpoint_timesteps: 400000
selected_checkpoint: best_model.zip of the run (400,000 steps; best validation evaluation);
  the run's only seed; best_model.zip = highest validation success rate, then lowest
  validation settle ratio (1.327 at 400k steps; fuel 26.23 N m s vs the Lyapunov law's
  25.48 on the same validation scenarios)
source_run: runs/final/sac-reorient-s0
