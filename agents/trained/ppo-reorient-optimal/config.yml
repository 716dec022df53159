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
  learning_rate: 0.0001
  clip_range: 0.1
  ent_coef: 0.0
  pretrain:
    expert: optimal
    n_slews: 300
    noise:
    - 0.0
    - 0.1
    - 0.3
    seed_offset: 1000000
    epochs: 30
    batch_size: 256
    learning_rate: 0.001
    freeze_actor_steps: 200000
    expert_kwargs: {}
    dagger_rounds: 0
    dagger_slews: 40
    dagger_every: 8
    dagger_seed_offset: 2000000
    loss: saturated
  policy_kwargs:
    net_arch:
    - 256
    - 256
    activation_fn: tanh
    log_std_init: -2.5
  reward_shaping:
    time_cost: 0.5
    time_to_go_potential: 0.5
seed: 4
n_timesteps: 6000000
n_envs: 32
normalize: true
vec_env: native
torch_threads: 1
git_revision: 146fbec9889f
resumed_from: null
pretrain:
  pairs: 91771
  episodes: 900
  expert_successes: 900
  plans_cpu_s: 0.4
  data_cpu_s: 4.2
  dagger_pairs: 0
  dagger_cpu_s: 0.0
  cpu_s: 23.0
  loss_first: 0.291134
  loss_last: 0.049724
  wall_s: 23.1
python: 3.11.7
torch: 2.13.0+cpu
stable_baselines3: 2.9.2
trained_timesteps: 6000640
train_time_s: 901.0
train_cpu_s: 896.4
shipped_checkpoint_timesteps: 3800000
selected_checkpoint: 'best_model.zip of the run (3,800,000 steps; best validation
  evaluation); seed 4 of seeds 0-4 of agents/hyperparams/ppo_optimal.yml (6M steps
  each), the best by validation (Settle/eig 0.985 at 3.8M; seeds 0-3: 1.0005, 1.023,
  1.048, 1.008). Canonical slew Settle/opt of the five seeds'' best models: 1.139,
  1.174, 1.198, 1.160, 1.100 (seeds 0 and 4 meet 1.15).'
source_run: runs/final/ppo-reorient-optimal-s4
