algo: ppo
env_id: ScAttitude/Reorient-v0
env_kwargs:
  reward_angle: 0.2
  reward_rate: 0.0
  reward_torque: 0.0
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
  gamma: 0.998
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  residual:
    base: eigenaxis
    scale: 1.0
    base_kwargs:
      torque_margin: 1.0
  policy_kwargs:
    net_arch:
    - 128
    - 128
    activation_fn: tanh
    log_std_init: -2.0
  reward_shaping:
    time_cost: 0.5
    time_to_go_potential: 0.5
seed: 0
n_timesteps: 3000000
n_envs: 32
normalize: true
vec_env: native
torch_threads: 1
git_revision: 6397eae3c3e8
resumed_from: null
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 3002368
train_time_s: 487.3
train_cpu_s: 325.3
shipped_checkpoint_timesteps: 2000000
selected_checkpoint: best_model.zip of the run (2,000,000 steps; best validation evaluation);
  seed 0 of seeds 0-4 of agents/hyperparams/ppo_residual.yml (agents/trained/ppo-reorient-residual/seeds),
  the best validation evaluation of the five; a residual on the eigenaxis slew law
  (agents.residual)
source_run: runs/final/ppo-reorient-residual-s0
