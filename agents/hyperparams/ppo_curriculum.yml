# PPO hyperparameters, the reward-curriculum Reorient-v0 config (the config of the earlier agents
# of this project; agents/trained/learning_curves.png shows its seeds 0-2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_curriculum.yml
# The env's reward, no time cost, no action gain. Reward curriculum: the env's default torque
# weight 0.05 for the first 500k steps (learns to slew and hold; two runs with 0.25 from the start -
# and 5 epochs, batch 1024 - had not learnt to move after 250k steps), then 0.25 (5x) to trade a
# little slew time for fuel (with 0.05 throughout a 2M-step run reached the eigenaxis time ratio
# 1.22 on the slew suite but used 12% more fuel than the Lyapunov law). `features: multiscale` and
# the reward-only VecNormalize: see ppo.yml.
# Seed-sensitive, measured: seeds 0 and 1 learnt by ~300k steps, seed 2 never left the "do not
# turn" policy in 1M steps (agents/trained/learning_curves.md). On the native vec env (what
# `--vec-env auto`, the default, picks) seed 0 does not learn: the command above plus `--seed 0`
# ran 1,003,520 steps in 118 s wall, 116 s CPU (8511 steps/s), and every validation evaluation
# from 550k to 1M steps scored 0.000 success, final error ~129 deg. Its shipped agent (seed 0,
# resumed at 500k steps on the dummy vec env, 41.3 min wall) missed issue 16's target "each
# shipped agent trains in <= 30 min wall" and is retired; ppo.yml's Reorient-v0 entry holds
# ppo_gain.yml's settings (agents/trained/ppo-reorient-fast: 5 of 5 seeds 100% validation success).
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+6
  n_envs: 16
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}

ScAttitude/Reorient-v0:
  n_timesteps: 1.0e+6
  env_kwargs: {reward_torque: 0.05}
  curriculum:
    - {at: 5.0e+5, env_kwargs: {reward_torque: 0.25}}
