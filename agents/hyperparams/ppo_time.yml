# PPO hyperparameters for minimum-time agents (agents/trained/ppo-reorient-fast, ppo-orbital):
#   python -m agents.train --algo ppo --env <id> --hyperparams-file agents/hyperparams/ppo_time.yml
# Same layout as ppo.yml (the env's entry is merged over `default`). Differences from
# ppo_curriculum.yml (the reward-curriculum config):
# - reward_shaping: time_cost 0.2 per step on top of the env's reward (agents.shaping, training
#   side only). The env's angle cost -theta/pi is ~1/180 per step at 1 deg, so without a time
#   cost a policy loses almost nothing by creeping into the tolerance. A pure time cost with
#   potential-based shaping on the angle (reward_angle = reward_rate = 0, time_cost 0.05,
#   angle_potential 2) did not learn to reach the target in 700k steps (exploratory run A); keeping
#   the env's dense angle cost and adding the time cost learnt by 400k steps (exploratory run B,
#   bit for bit seed 0 of this config); time_cost 1.0 with no torque cost learnt the same curve
#   (run C, stopped at 1.2M steps); log_std_init -1.0 learnt slower (validation settle ratio
#   1.28 vs 1.22 at 1M steps, run D).
# - n_timesteps 1M: the budget of five seeds in one working session on a shared 2-core machine;
#   run B's validation settle ratio was 1.22 at 1M steps, 1.17 at 1.2M and 1.15-1.20 up to 2M.
# - reward_failure 1000 (a training-only field): with a time cost, exceeding the rate bound must
#   cost more than a whole episode can (500 x (0.2 + 1 + 0.1 + 0.02) at most), or ending the
#   episode by spinning up pays. With 100, seed 1 (Reorient-v0) and seed 0 (Orbital-v0) learnt
#   exactly that (episodes of ~95 steps ending in failure, return ~-165 against ~-350 for running
#   out the 500 steps) and never succeeded in 0.8M and 1.2M steps; seed 0 (Reorient-v0) found
#   success first.
# - reward_torque 0.02: fuel is reported, not a target, for these agents; a small weight keeps
#   the hold from chattering.
# - n_envs 32 x n_steps 128 (the same 4096 steps per update as ppo_curriculum.yml's 16 x 256): on this
#   2-core machine PPO with 16/32/64 native envs took 2.6/2.0/1.8 s CPU per 24,576 steps (env,
#   inference and update, 4096 steps per update, measured ad hoc under load ~2.5); the update
#   dominates beyond 32 envs, and 64 envs would cut the rollout to 64 steps per env (shorter
#   than an episode of ~90 steps).
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+6
  n_envs: 32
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
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.2}
  env_kwargs: {reward_torque: 0.02, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}

# hold_time 10 s as the `orbital` suite (a training-only field).
ScAttitude/Orbital-v0:
  env_kwargs: {hold_time: 10.0}
