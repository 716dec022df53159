# RLlib SAC hyperparameters (python -m agents.train --engine rllib --algo sac --env <id>); layout as
# in ppo.yml. The values follow the SB3 SAC of ../sac.yml: 300k-step replay buffer, batches of
# 256, tau 0.005, gamma 0.99, learning starts after 10k steps, 128x128 networks, the multiscale
# features; one sub-env per env runner.
default:
  n_timesteps: 3.0e+5
  features: multiscale
  env_runners: {num_envs_per_env_runner: 1}
  learners: {num_learners: 0}
  training:
    actor_lr: 3.0e-4
    critic_lr: 3.0e-4
    alpha_lr: 3.0e-4
    tau: 0.005
    gamma: 0.99
    train_batch_size_per_learner: 256
    num_steps_sampled_before_learning_starts: 10000
    replay_buffer_config: {type: EpisodeReplayBuffer, capacity: 300000}
  model: {fcnet_hiddens: [128, 128], fcnet_activation: relu}

ScAttitude/Reorient-v0:
  n_timesteps: 4.0e+5
  env_kwargs: {reward_torque: 0.15}
  training: {actor_lr: 5.0e-4, critic_lr: 5.0e-4, num_steps_sampled_before_learning_starts: 5000}

ScAttitude/Orbital-v0:
  n_timesteps: 5.0e+5
