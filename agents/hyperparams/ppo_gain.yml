# PPO hyperparameters, time-optimal Reorient-v0 agent with a gain before the clip (issue 16 target 2):
#   python -m agents.train --algo ppo --env ScAttitude/Reorient-v0 --hyperparams-file agents/hyperparams/ppo_gain.yml
# ppo.yml's Reorient-v0 entry holds exactly these settings (the default PPO config for Reorient-v0;
# tests/test_train.py checks that both resolve to the same hyperparameters).
# ppo_fast.yml with one change: action_gain 3 (agents.action_gain.GainActorCriticPolicy: the
# Gaussian mean is 3 x the network output, then SB3 clips it to the torque box; the deterministic
# action is clip(3 net(obs), -1, 1), saved in the model, so the harness scores it as is). Why:
# ppo_fast.yml's seed-0 run never saturated (fuel 24 N m s against the eigenaxis slew's 27 and
# the optimum's 43, which rides the corners of the torque box) and ramped its torque smoothly
# where the minimum-time slew switches; with the gain the network output has to reach only 1/3
# to saturate an axis, and the switch is 3 times steeper. log_std_init stays -0.5 (the noise is
# in the env's action units).
# Result (shipped as agents/trained/ppo-reorient-fast, seed 0 of 5; 3.0M steps each in 269-619 s
# wall, 209-251 s CPU, 1-min load 2.5-7.6 with other jobs; the README's loop with this file):
# every seed 100% validation success from 0.4-0.7M steps on; last validation settle/eigenaxis 1.109,
# 1.118, 1.123, 1.110, 1.154 (seeds 0-4; ppo_time.yml's five at 1M steps: 1.156-1.387), still falling
# at 3M. Canonical `slew` (`python -m agents.evaluate --suite slew --policy
# runs/final/ppo-reorient-fast-s<k>/best_model.zip`), seeds 0-4: 100% success each, Settle/opt
# 1.295, 1.285, 1.302, 1.296, 1.293 (Settle/eig 1.130, 1.123, 1.134, 1.128, 1.128), fuel 23.7-24.5
# N m s; the eigenaxis slew 1.165 (1.016), 27.06 N m s, the optimum 42.81 N m s; ppo_time.yml's
# agent 1.376 (1.201). Seed 0 is shipped: the best validation evaluation of the five (the
# checkpoint rule of agents.callbacks, not the canonical suite). Target 2 (Settle/opt <= 1.15) is
# still missed. Why the agent is slower than bang-bang (seed 0; `python benchmarks/slew_profile.py
# --policy <its model> --trajectory slew-000`, the harness's histories of the canonical suite):
# the gain did not make it saturate (some axis saturated in 35% of the steps, all three in 1%; the
# optimum rides the corners of the torque box); it flies a short saturated push, a coast and a
# gentle partial-torque brake (slew-000, 90 deg: the largest |u_i| 0.35-0.65 from 7 s to 14 s,
# where a bang-bang slew brakes at full torque), first reaches 10 deg when the optimum has arrived
# (mean t_10 / T_opt 1.00) and 1 deg at 1.22 T_opt, then settles 1.2 s later: the settle tolerance
# (1 deg, 0.5 deg/s, held 2 s) costs little, the slew itself is slow. Consistent with PPO
# optimising its stochastic policy: this agent loses 0.05 / 0.09 in Settle/opt with action noise of
# sigma 0.15 / 0.25 (its learnt sigma is 0.14-0.19), the eigenaxis slew 0.04 / 0.54 (sigma 0.1 /
# 0.25; `python benchmarks/noise_probe.py --policy <model or eigenaxis> --sigma 0 0.1 0.15 0.25`,
# first 20 scenarios). But less noise from the start (ppo_gain_v2.yml) or a falling noise ceiling
# (ppo_gain_v3.yml) were worse at 3M steps.
# Longer training (seed 0, `--n-timesteps 8e6 --time-budget 25 --output-dir runs/gain --run-name
# gain-long-s0`, otherwise the README's command; its evaluations equal seed 0's up to 3M steps):
# validation settle/eigenaxis 1.109 at 3M, 1.089 at 4M, 1.081 at 6M, 1.072 at 7M, 1.080 at 8M (the
# curve flattens); best_model.zip at 7.6M steps: canonical `slew` 100% success, Settle/opt 1.232
# (Settle/eig 1.074), fuel 24.46 N m s; 8.0M steps in 1137 s wall, 574 s CPU (1-min load 1.6-6.8
# with other jobs). Not shipped: its five seeds (~19 min each here) did not fit in the session, and
# 1.23 still misses 1.15 (learnt sigma at 7.6M: 0.10-0.12).
# One-change variants (seed 0, 3M steps, the README's command plus `--hyperparams <change>
# --time-budget 12 --output-dir runs/gain --run-name <name>`; 1-min load 2.1-3.0 with other jobs):
# action_gain=10.0 (gain10-s0; 225 s wall, 223 s CPU): validation 1.132 at 3M, canonical `slew`
# 100%, Settle/opt 1.284 (Settle/eig 1.121), fuel 23.06; learning_rate=1.0e-3 (lr1e-3-s0; 237 s
# wall, 223 s CPU): validation 1.116 at 3M, best at 2.9M: 100%, 1.285 (1.123), 24.37. Both within
# the spread of this file's five seeds (1.285-1.302): no gain seen. policy_kwargs net_arch
# [256, 256] (net256-s0; budget-stopped at 2.88M steps, 720 s wall, 488 s CPU, load 3.1-4.3):
# validation 1.126 at 2.8M, best at 2.3M: 100%, Settle/opt 1.276 (Settle/eig 1.114), fuel 23.71;
# slightly below the five seeds' spread, at twice the CPU per step. n_epochs=20 (epochs20-s0;
# 571 s wall, 456 s CPU, load 2.1-4.3): validation 1.131 at 3M, best at 2.8M: 100%, Settle/opt
# 1.276 (Settle/eig 1.113), fuel 25.07; the same. None of these one-change variants is near 1.15.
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
  action_gain: 3.0
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -0.5}
  reward_shaping: {time_cost: 0.5, time_to_go_potential: 0.5}
  env_kwargs: {reward_angle: 0.2, reward_rate: 0.0, reward_torque: 0.0, reward_failure: 1000.0}

ScAttitude/Reorient-v0: {}
