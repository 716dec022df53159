# PPO hyperparameters for the faster minimum-time agents (issue 16 targets 2 and 3):
#   python -m agents.train --algo ppo --env <id> --hyperparams-file agents/hyperparams/ppo_fast.yml
# Same layout as ppo_time.yml (the env's entry is merged over `default`); differences from it:
# - env reward_rate 0 and reward_torque 0: both per-step costs grow with a fast, saturated slew,
#   which is what a minimum-time objective wants; fuel is reported, not a target.
# - gamma 0.998 and time_cost 0.5: more weight on the time to success; env reward_angle 0.2
#   (ppo_time.yml: the env's 1.0) so that the integrated angle, whose optimum is not the
#   minimum time, weighs less than the time cost.
# - time_to_go_potential 0.5 (= time_cost): potential-based shaping (agents.shaping) with
#   Phi = -0.5 T_go / control_dt, T_go the double integrator's bang-bang time to go about the
#   error axis; the shaped reward is about 0 per step along a bang-bang slew and the optimum is
#   unchanged (Ng, Harada & Russell 1999).
# Runs (seed 0, --time-budget 25 on the shared 2-core machine, load 6-9): Orbital-v0 reached 100%
# validation success at 600k steps (ppo_time.yml: 1.3M) and is agents/trained/ppo-orbital (2.9M
# steps). Reorient-v0: 2.96M steps, validation settle/eigenaxis 1.15 at the end, not shipped (one
# seed; ppo-reorient-fast has five); its canonical figures are in ppo_fast_v2.yml's comments.
default:
  policy: MlpPolicy
  n_timesteps: 3.0e+6
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.998
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}

ScAttitude/Orbital-v0:
  env_kwargs: {hold_time: 10.0}
