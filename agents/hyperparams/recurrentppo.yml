# RecurrentPPO (sb3-contrib, the `recurrent` extra: pip install -e '.[recurrent]'), an LSTM policy:
#   python -m agents.train --algo recurrentppo --env ScAttitude/Reorient-v0 --seed 0
# Defaults only (no shipped agent is trained from this file); the robust agent's recurrent
# configuration is recurrentppo_robust_clone.yml.
default:
  policy: MlpLstmPolicy
  n_timesteps: 1000000
  n_envs: 16
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {lstm_hidden_size: 128, n_lstm_layers: 1, net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}

ScAttitude/Reorient-v0: {}
