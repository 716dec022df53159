# PPO for the robust agent (issue 16 target 1), a pure learnt policy (no base law at run time):
#   python -m agents.train --algo ppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/ppo_robust_clone.yml
# Before PPO starts, the actor's mean is behaviour-cloned (agents.pretrain, expert eigenaxis) from
# the residual's eigenaxis base law with its two loops (agents.residual.BaseLoops: the
# ppo_robust_loops.yml base), flown on Robust-v0's own randomised resets (seeds 1000000 + ...,
# not the harness's suites) with DART action noise, on the training config and on the groups
# below (Robust-v0 configs; the torquer groups are mapped into the training layout as the harness
# maps a torquer env: zero wheel momenta). No DAgger round (measured harmful with this expert, below).
# Memory: the env's observation history (history_length 4: the last 4 observations and actions),
# from which the clone has to infer what the law keeps in its state (plan clock, integral, wheel loop).
# PPO does not move the actor here (freeze_actor_steps = n_timesteps: only the critic trains), so
# the agent is the clone; PPO fine-tuning on Robust-v0 alone was measured to break the torquer
# classes (below).
# Measured (2026-12-24, branch robust4 on main 5986312, load 3-6 with two other helpers; canonical
# robustness suites, 30 episodes per class:
#   python -m agents.evaluate --suite inertia authority disturbance lag delay noise wheels fault robust
#     --policy <zip> --no-plots --no-optimal), worst class / mean, then class (middle severity) [%]:
# Runs: the command above plus --seed 0 --eval-freq 32768 --no-harness --checkpoint-freq 0 --vec-env
# native --output-dir runs/robust4 --run-name clone-<x> (clone-a/b/c: --n-timesteps 4096 and the
# pretrain mapping of each variant in --hyperparams; the clone scored is pretrained_model.zip).
# - the expert, the base law alone (robust3's zero-head residual zip, runs/robust3/base-zero):
#   fault 63 / 92; disturbance 100 (100), lag 100 (100), noise 67 (x10: 100), wheels 100 (100),
#   fault 63 (off 100, stuck 90, under 0), robust 100 (100); hold RMS 500-1300 arcsec.
# - clone-a (groups: stuck, off, torquers at authority 0.3 / lag 1 s / delay 2 / sensors x10; 30
#   epochs, one DAgger round; 353k + 136k pairs, 146 s CPU): fault 23 / 69; disturbance 47 (50),
#   lag 67 (100), wheels 33 (h0 50 %: 0), fault 23 (off 30, stuck 40), robust 87 (80).
# - clone-b (+ fault in every episode of the fault groups, initial wheel momenta on the pyramid and
#   on 3 orthogonal wheels, torquer disturbances to 0.08 N m; 40 epochs, one DAgger round): fault 33
#   on the four suites scored (disturbance 63 (80), wheels 60 (20), fault 33 (off 60, stuck 40),
#   robust 90 (100)).
# - clone-s0 (clone-b with 30 epochs): fault 23 / 74; disturbance 30 (20), wheels 77 (50), fault 23
#   (off 40, stuck 30), robust 70 (70). Then PPO on Robust-v0 (lr 5e-5, clip 0.1, actor frozen to
#   0.3M): validation (fallback, 32 Robust-v0 episodes) 91 % at 0.5M, 94 % at 1M, but the 1M
#   checkpoint's canonical scores fell to worst class 3 % (inertia 3, authority 13; lag, delay
#   60): trained on the pyramid only, it lost the torquer plants the harness maps in with zero wheel
#   momenta. Stopped at 1.2M.
# - DAgger is harmful with this expert: the law tracks a plan clock, so on the clone's own flights it
#   labels "catch up with the plan" where the clone is behind it, a label no function of the
#   observation can follow (measured: action MSE 0.07-0.14 on the clone's flights against a
#   training loss of 0.009).
# - clone-c (clone-b without DAgger, 80 epochs; 357k pairs, 261 s CPU, 395 s wall, loss 0.0026):
#   fault 50 / 84; inertia 100 (100), authority 100 (100), disturbance 57 (5 %: 70), lag 83 (100),
#   delay 100 (100), noise 67 (x10: 100), wheels 100 (100), fault 50 (off 90, stuck 60, under 0),
#   robust 100 (100); hold RMS 850-1800 arcsec.
# - clone-d (clone-c + a disturbance group on the pyramid, 120 epochs; the actor frozen through
#   65,536 PPO steps; 386k pairs, 397 s CPU, 496 s wall, loss 0.0023): disturbance 57 / 85;
#   inertia 100 (100), authority 100 (100), disturbance 57 (5 %: 70, 10 %: 0), lag 83 (100), delay
#   100 (100), noise 67 (x10: 100), wheels 97 (100), fault 60 (off 100, stuck 80, under 0), robust
#   100 (100). The disturbance groups reached 0.08 N m, under the class's 5 % (0.05 N m on every
#   axis: 0.087 N m, plus periodic terms of 0.025 per axis each). This file is clone-d's config
#   (run at git b68b8a9 of branch robust4, "dirty" by a CHANGELOG edit; 9776f0a on main after the
#   rebase; re-scored on main 43bbeaa with the same figures).
# - clone-e (clone-d with both disturbance groups to 0.15 N m, periodic terms to 0.05 each; 388k
#   pairs, 386 s CPU, 480 s wall, loss 0.0024): disturbance 50 / 83; disturbance 50 (2 %: 70,
#   5 %: 50, 10 %: 30), lag 80 (100), wheels 100 (100), fault 53 (off 90, stuck 70), robust 100
#   (100), every other class as clone-d; hold RMS up to 1500-2100 arcsec: the wider disturbances
#   made the hold worse everywhere. Reverted.
# - h16 (this file with a 16-step history, 3.2 s: the command above plus --env-kwargs
#   history_length=16 --seed 0 --time-budget 28 --eval-freq 32768 --no-harness --checkpoint-freq 0
#   --vec-env native --output-dir runs/robust5 --run-name h16; run from a copy of this file with
#   history_length 16, whose resolved config agents.train.resolve finds equal to that override's;
#   branch robust5 at f5e935d, clean; load 5-8 with two other
#   helpers; 386k pairs, loss 0.0171 -> 0.0020, cloning 968 s CPU / 1841 s wall including ~9 min of
#   JIT compilation for the new layout, 1912 s wall / 991 s CPU in all; fallback validation 90.6 %
#   against clone-d's 96.9 %): fault 50 / 89; inertia 100 (100), authority 100 (100), disturbance
#   90 (2 %: 100, 5 %: 100, 10 %: 70), lag 100 (100, 2 s: 100), delay 100 (100), noise 67 (x10:
#   100, x50: 0), wheels 100 (100), fault 50 (off 100, stuck 50, under 0), robust 97 (x1: 90);
#   hold RMS 1350-2280 arcsec. The longer history closes the disturbance gap (5 %: 70 -> 100 %,
#   the class 57 -> 90 %) and lag (83 -> 100 %), but the stuck wheel falls from 80 to 50 % and
#   robust x1 to 9/10, so its worst class (50 %) is below clone-d's (57 %).
# - h16b (h16 plus one group {fault_probability: 1.0, fault_time: [5.0, 30.0]}: more stuck-wheel
#   data; same command with that copy, --run-name h16b; main abc58ec, clean; load 5-6; 442k pairs,
#   loss 0.0020, cloning 1150 s CPU / 1645 s wall, 1673 s wall / 1176 s CPU in all; validation 93.8 %):
#   disturbance 57 / 81; authority 73 (0.3: 20), disturbance 57 (80/60/30), lag 83 (2 s: 50), wheels
#   93 (90), fault 60 (off 100, stuck 70, under 10), robust 100, inertia/delay 100, noise 67; hold
#   RMS 1770-2700 arcsec. The stuck data bought stuck back (50 -> 70 %) at the cost of disturbance
#   and authority: at this size (256x256, 120 epochs) the fit trades classes against one another.
# So the best clone by worst class (clone-d) beats every registered classical baseline's worst class
# (57 % against 33 %) but misses the 95 % middle-severity target at disturbance 5 % (70 %: no physics
# cap, its expert scores 100 % with its integral, memory the 4-step history does not carry; h16
# carries it) and at the stuck wheel (80 %, the expert 90 %). fault-stuck-002, the stuck scenario the
# expert and every traced policy miss, is NOT physically infeasible: a minimum-error plan (CasADi/IPOPT,
# direct multiple shooting on a 1 s control grid, the env's action box and unclipped pseudo-inverse
# allocation, the stuck motor at exactly 0.2 N m until it reaches its speed limit at 46 s) flown
# open-loop in the scenario's env succeeds (step 995 of 1000, end error 0.03 deg, all four wheels
# at capacity in the null space, [-8, 8, -8, 8] N m s) by tumbling for ~160 s. That plan knows the
# fault in advance (its pre-fault flight differs from the eigenaxis's); from the eigenaxis's own
# state at 6.4 s the same solve did not finish (IPOPT, 400 s per try at load 8). A causal recovery
# exists: the base's later recovery loop (agents.residual.BaseLoops recovery_torque, not in this
# clone's expert_kwargs) passes it, by rotations inside the cone of rates the healthy wheels can
# give from capacity; a memoryless clone would have to learn that plan. The planning scripts are not in the repository (not regenerable from it). So
# the stuck severity's 95 % is not capped by physics, but it is capped at 90 % for any clone of this
# expert (without the recovery loop). Not shipped.
default:
  policy: MlpPolicy
  n_timesteps: 65536
  n_envs: 32
  features: multiscale
  normalize: {norm_obs: false, norm_reward: true}
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 5.0e-5
  clip_range: 0.1
  ent_coef: 0.0
  pretrain:
    expert: eigenaxis
    expert_kwargs: {torque_margin: 0.6, capacity_margin: 0.5, integral_gain: 0.03, wheel_loop_gain: 0.3, wheel_loop_limit: 0.5}
    n_slews: 160
    n_envs: 32
    noise: [0.0, 0.05, 0.1, 0.2]
    epochs: 120
    batch_size: 1024
    learning_rate: 1.0e-3
    dagger_rounds: 0
    freeze_actor_steps: 65536
    groups:
      - {fault_probability: 1.0}
      - {fault_mode: "off", fault_probability: 1.0}
      - {wheels: none, fault_probability: 0.0, torque_authority_min: 0.3}
      - {wheels: none, fault_probability: 0.0, actuator_lag: 1.0}
      - {wheels: none, fault_probability: 0.0, actuator_delay: 2}
      - {wheel_initial_momentum_spread: 7.0, fault_probability: 0.2}
      - {wheels: orthogonal, wheel_initial_momentum_spread: 7.0, fault_probability: 0.0}
      - {fault_probability: 0.0, disturbance_body: [0.0, 0.08], disturbance_periodic_1: [0.0, 0.04]}
      - {wheels: none, fault_probability: 0.0, disturbance_body: [0.0, 0.08], disturbance_periodic_1: [0.0, 0.04]}
      - {wheels: none, fault_probability: 0.0, star_tracker_sigma: [100.0, 100.0, 500.0], gyro_arw: 1.0e-3, gyro_rrw: 1.0e-5, gyro_bias_sigma: 1.0e-3}
  policy_kwargs: {net_arch: [256, 256], activation_fn: tanh, log_std_init: -2.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
