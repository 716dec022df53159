algo: ppo
env_id: ScAttitude/Reorient-v0
env_kwargs:
  reward_torque: 0.05
hyperparams:
  policy: MlpPolicy
  features: multiscale
  normalize:
    norm_obs: false
    norm_reward: true
  n_steps: 256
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
  curriculum:
  - at: 500000
    env_kwargs:
      reward_torque: 0.25
seed: 0
n_timesteps: 1000000
n_envs: 16
normalize: true
vec_env: dummy
torch_threads: 1
git_revision: 8d66f8132cef-dirty
resumed_from: runs/final/ppo-reorient-s0/best_model.zip
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
cpu_time_excludes_steps_before: 500000
trained_timesteps: 1003808
train_time_s: 2475.8
train_cpu_s: 909.5
shipped_checkpoint_timesteps: 1003808
selected_checkpoint: 'final model (1,003,808 steps); seed 0 of seeds 0-2: lowest validation
  settle ratio (1.221, fuel 23.97 N m s vs the Lyapunov law''s 25.48 on the same validation
  scenarios)'
source_run: runs/final/ppo-reorient-s0
training_notes: 'stage 1 (0-500k steps, reward_torque 0.05) ran as the first command
  of command.txt (then with n_timesteps 1.2e6 in the YAML, a 38-min budget and the
  default vec env); at the curriculum switch (503,808 steps) the run crashed because
  the concurrently edited native vector env (sc_attitude_env/sb3.py) was first imported
  there and was broken at that moment. Stage 2 (500k-1M steps, reward_torque 0.25)
  resumed from the 500k snapshot (best_model.zip at 500,000 steps) with the second
  command (DummyVecEnv). The wall time adds stage 1 (1346 s, its last evaluation)
  and stage 2 (1130 s); the CPU time counts stage 2 only. A single uninterrupted run
  of the same configuration is `python -m agents.train --algo ppo --env ScAttitude/Reorient-v0
  --seed 0 --vec-env dummy` (statistically equivalent, not bit-identical: the resume
  restarted the episodes).'
