# RLlib PPO hyperparameters (python -m agents.train --engine rllib --algo ppo --env <id>), keyed by
# env id; the env's entry is merged over `default`, section by section. Sections are the keyword
# arguments of RLlib's AlgorithmConfig methods (`training`, `env_runners`, `learners`) and the
# fields of DefaultModelConfig (`model`); the special keys are those of ../ppo.yml.
# The values follow the SB3 PPO of ../ppo_curriculum.yml (Reorient-v0) and ../ppo.yml (the other
# ids): 16 envs in all (2 env runners x 8 sub-envs of the native vector env), 4096-step batches
# (16 x 256), minibatches of 512, 10 epochs, the multiscale observation features, 128x128 tanh
# networks, the same reward curriculum. ../ppo.yml's Reorient-v0 entry (ppo_gain.yml's settings)
# has no RLlib counterpart: the RLlib path has no action gain or reward shaping. RLlib has no reward
# normalisation (SB3's VecNormalize norm_reward); the value-function loss is clipped at a large
# value instead of RLlib's default 10, since returns here reach a few hundred.
default:
  n_timesteps: 1.0e+6
  features: multiscale
  env_runners: {num_envs_per_env_runner: 8}
  learners: {num_learners: 0}
  training:
    train_batch_size_per_learner: 4096
    minibatch_size: 512
    num_epochs: 10
    gamma: 0.995
    lambda_: 0.95
    lr: 3.0e-4
    clip_param: 0.2
    entropy_coeff: 0.0
    vf_clip_param: 1000.0
  model: {fcnet_hiddens: [128, 128], fcnet_activation: tanh}

ScAttitude/Reorient-v0:
  env_kwargs: {reward_torque: 0.05}
  curriculum:
    - {at: 5.0e+5, env_kwargs: {reward_torque: 0.25}}

ScAttitude/Orbital-v0:
  n_timesteps: 3.0e+6
