# PPO for a robust agent (issue 16 target 1; the shipped agents/trained/ppo-robust is ppo_robust_groups_small.yml's,
# which scores above this config's run below: worst class 70 % against 67 %): a residual on the
# eigenaxis slew law with its three loops on (agents.residual.BaseLoops: integral action on the trim
# error, the wheel loop that tracks the delivered body torque from the measured wheel momenta, and
# the recovery from a momentum freeze, recovery_torque 0.3), on Robust-v0 with half the episodes'
# wheel stuck at 0.2 of its bound (the harness's `fault` stuck level; the env default is 0.5).
# The residual adds nothing while the base flies a recovery plan (agents.residual._compose).
# Measured (2026-12-24, canonical robustness suites, load 1): the shipped run (git 7afd061, 5.03M
# steps in 1200 s) scores every middle severity 100 %, worst class 67 % (noise: x50 0), mean 93 %,
# fault 70 % (it passes fault-under-007, which its base misses). The same command with the base's
# rate observer on (base_kwargs rate_observer_gain: 0.3; git 6c54836, run ppo-robust-obs-s0, 6.91M
# steps in 1200 s): worst class 67 % (lag: 2 s 0 %), mean 87 %, authority 73 % (x0.3 20 %), noise
# 77 % (x50 30 %), fault 67 % (under 0): its residual lost the lag and authority extremes that the
# base alone keeps at 100 %, so it is not shipped and the observer stays off here.
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_loops.yml
# Why (measured, see README "Robust agent"): the classical laws fail `fault` stuck because the
# env's pseudo-inverse allocation delivers only 0.25 of the command along the failed wheel's axis
# (the pyramid's A+ A has 0.75 on its diagonal), the stuck wheel's 0.2 N m acts along that very
# axis, and the trim's offset 0.2 / (0.25 J wn^2) is ~6 deg; once the null-space momentum that the
# stuck wheel pumps in saturates all four wheels (0.2 N m/s on each) the body freezes wherever it
# is. The wheel loop makes up the allocation's shortfall and the stuck torque in a few steps; the
# schedule planned with 0.6 of the torque bound and 0.5 of the wheel capacity keeps headroom for
# braking with three wheels; the integral (gain 0.03 s^-3, under the Routh bound 0.056 of the weak
# direction) removes the disturbance offset on torquers.
# Memory: the base's own state (plan clock, integral, wheel loop); the network also sees the env's
# observation history (history_length 4).
# Measured (2026-12-24, load 3-7, canonical robustness suites, 30 episodes per class:
#   python -m agents.evaluate --suite inertia authority disturbance lag delay noise wheels fault robust
#     --policy <zip> --no-plots --no-optimal):
# - the base alone (the run's model with its action head zeroed: the untrained residual, which flies
#   the base exactly; tests/test_residual.py): worst class 63 % (fault: off 100, stuck 90, under 0),
#   mean 92 %; every other class 100 % except noise 67 % (x50: 0, as every classical law); every
#   middle severity 100 % except fault stuck 90 %. The eigenaxis baseline: worst 33 % (stuck 0).
# - seed 0 (git 62bdbfe; the command above plus --seed 0 --time-budget 25 --eval-freq 4e5
#   --no-harness --checkpoint-freq 1e6 --vec-env native --output-dir runs/robust3 --run-name loops-s0):
#   6,180,928 steps in 1500 s wall / 801 s CPU. Fallback validation (32 Robust-v0 episodes, these
#   kwargs) 100 % at 0.4/0.8/2.0-3.2M, 97 % at 1.2/1.6M and from 3.6M. best_model (0.8M): worst 60 %
#   (fault, stuck 80), mean 92 %; final (6.2M): worst 63 % (fault, stuck 90), mean 91 %, authority
#   87 % (0.3: 60), hold RMS 10-60 % above the base's. The residual learnt nothing the base lacks on
#   the harness's classes and lost a little: not shipped.
# - base variants on `fault` (same scenarios, zero residual): the wheel loop alone (gain 0.3, limit
#   0.5): stuck 60 %; + capacity_margin 0.5: 80 %; + torque_margin 0.6: 90 % (0.4-0.6 alike; gain
#   0.5 / limit 1.0 no change). The integral alone (gain 0.03, 10 deg zone) takes `disturbance` from
#   67 to 100 % and leaves lag/delay/authority/inertia at 100 %; gain 0.08 (over the weak
#   direction's Routh bound 0.056) puts the pyramid with a wheel off into a limit cycle (off 0 %).
# - (before the recovery loop) the stuck scenario still failed (fault-stuck-002) looked infeasible for a body-torque command: the
#   wheel sticks at 6 s with 134 deg to go at 9 deg/s, three wheels through the env's pseudo-inverse
#   allocation brake at ~0.2 N m along the weak axis, and the null-space momentum saturates all four
#   wheels at ~33 s; every policy traced on it fails it (eigenaxis, pid, ppo-reorient-fast, sac-reorient,
#   this base).
#   But it is not physically infeasible: a plan that knows the fault in advance, flown open-loop in
#   the env, passes it by tumbling for ~160 s into all four wheels at capacity (measured; see
#   ppo_robust_clone.yml). The recovery loop (recovery_torque) passes it causally: frozen 48 deg off at
#   39 s with all four wheels at capacity, it names the stuck wheel from the torque mismatch, turns
#   312 deg the long way round about an axis in the cone of rates the three healthy wheels can still
#   give, and succeeds at 117.6 s (tests/test_residual.py). With it the base alone scores every middle
#   severity at 100 % (fault stuck 10/10), worst class 67 % (fault: under 0; noise: x50 0), mean 93 %
#   (2026-12-24, git 106179d, load 1-2).
# - the underactuated severity (3 orthogonal wheels, one off): the off wheel keeps its momentum h_k,
#   so the body ends turning at h_k / J_kk about that axis (measured on the base, all 10: rate at
#   the end = -h_k / J_kk, 0.3-7 deg/s); only fault-under-007 (h_k 0.04 N m s) can come to rest (the
#   base stops 9 deg off). The `fault` class's ceiling is therefore ~63-67 % for any policy.
default:
  policy: MlpPolicy
  n_timesteps: 1.0e+7
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 1.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual:
    base: eigenaxis
    scale: 0.2
    base_kwargs: {torque_margin: 0.6, capacity_margin: 0.5, integral_gain: 0.03, wheel_loop_gain: 0.3, wheel_loop_limit: 0.5, recovery_torque: 0.3}
  policy_kwargs: {net_arch: [128, 128], activation_fn: tanh, log_std_init: -2.0}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
