# rl-baselines3-zoo hyperparameters of the project's PPO agents: Reorient-v0 is the reward-curriculum
# config (`python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file
# agents/hyperparams/ppo_curriculum.yml`; ../ppo.yml's Reorient-v0 entry, ppo_gain.yml's settings,
# needs the action gain and reward shaping of agents.train, which have no zoo hook here), Orbital-v0
# the same agent as `python -m agents.train --algo ppo --env ScAttitude/Orbital-v0` (../ppo.yml).
# From the checkout:
#   python -m rl_zoo3.train --algo ppo --env ScAttitude/Reorient-v0 --gym-packages sc_attitude_env \
#       -conf agents/hyperparams/zoo/ppo.yml
# `policy` is SB3's MlpPolicy with the multiscale feature layer (agents/features.py) and the
# curriculum is a zoo `callback` (both in agents/zoo.py). Zoo's own evaluation replaces the
# project's harness evaluation during training; score the result with
#   python -m agents.evaluate --policy logs/ppo/ScAttitude-Reorient-v0_1/ScAttitude-Reorient-v0.zip
ScAttitude/Reorient-v0: &reorient
  policy: agents.zoo.MultiScalePPOPolicy
  n_timesteps: !!float 1e6
  n_envs: 16
  normalize: "dict(norm_obs=False, norm_reward=True)"
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], activation_fn=nn.Tanh, log_std_init=-0.5)"
  env_kwargs: {reward_torque: 0.05}
  callback:
    - agents.zoo.RewardCurriculum:
        stages: [{at: !!float 5e5, env_kwargs: {reward_torque: 0.25}}]

ScAttitude/Orbital-v0:
  <<: *reorient
  n_timesteps: !!float 3e6
  env_kwargs: {}
  callback: []
