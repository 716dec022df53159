# RecurrentPPO (sb3-contrib, the `recurrent` extra) for the robust agent (issue 16 target 1), a pure
# learnt policy with an LSTM actor:
#   python -m agents.train --algo recurrentppo --env ScAttitude/Robust-v0 --hyperparams-file agents/hyperparams/recurrentppo_robust_clone.yml
# ppo_robust_clone.yml (clone-d) with the 4-frame history kept and an LSTM (64 cells) beside the
# actor's MLP (agents.recurrent.SkipLstmPolicy: the MLP reads the LSTM output and the features): the eigenaxis BaseLoops expert's episodes (same groups, seeds and DART noise) are
# cloned whole (agents.pretrain.behaviour_clone_recurrent: truncated BPTT in chunks of seq_len steps,
# the LSTM state carried through each episode), so that the clone can keep what the law keeps
# (its integral over tens of seconds) instead of inferring it from 4 frames. The fit stops after
# the epoch that passes fit_budget_s. PPO then trains the critic only (freeze_actor_steps =
# n_timesteps): the agent is the clone.
# Measured (2026-12-24, branch rnn5, load 6-8 with two other helpers; the canonical robustness
# suites, 30 episodes per class: python -m agents.evaluate --suite inertia authority disturbance lag
# delay noise wheels fault robust --policy <zip> --no-plots --no-optimal, 2181 s wall with JIT
# compilation). Runs: the command above plus --seed 0 --time-budget 5 --eval-freq 16384 --no-harness
# --checkpoint-freq 0 --vec-env native --output-dir runs/rnn5 --run-name rnn-<x>:
# - rnn-a (git 2df11f8: policy MlpLstmPolicy, lstm_hidden_size 128, no flat stage, lr 1e-3,
#   fit_budget_s 1020, n_timesteps and freeze_actor_steps 32768): 385,568 pairs in 1,909 sequences;
#   56 epochs in 1028 s wall, loss 0.037 -> 0.0066 (the MLP clone-d: 0.0023); 1166 s wall / 622 s CPU
#   in all. Fallback validation 31 % (clone-d 97 %). Canonical: worst class 0 % (inertia), mean 7 %:
#   inertia 0, authority 0, disturbance 13 (2 %: 20, 5 %: 20, 10 %: 0), lag 0, delay 0, noise 0,
#   wheels 27, fault 0, robust 23. Open-loop action MSE on held-out expert episodes 0.05.
# - rnn-b (git 963f85e: SkipLstmPolicy, 64 cells, no flat stage, lr 1e-3, fit_budget_s 1080): loss
#   0.030, 0.010, 0.012, ... 0.0117, 0.0081 at epochs 2-16 (~37 s an epoch at load 8); stopped at epoch
#   16 to make room for the flat stage (nothing scored).
# - rnn-c (flat_epochs 60, fit_budget_s 780): stopped in its flat stage at 15 min, as its total would
#   have passed the 28 min a run may take at load 7-8.
# - rnn-d (this file, git b7e2741; --time-budget 3 --eval-freq 8192): flat fit 30 epochs, 637 s, loss
#   0.0154 -> 0.0036; TBPTT 36 epochs in 554 s at lr 2e-4, loss 0.0034 -> 0.0044 (0.0033-0.0044,
#   no lower than the flat clone); 1292 s wall / 595 s CPU in all; fallback validation 87.5 % at
#   8192 and 16384 steps (actor frozen). Canonical (pretrained_model.zip = model.zip's actor; 55 s
#   wall, warm JIT): worst class 13 % (fault), mean 77 %: inertia 100 (100), authority 100 (100),
#   disturbance 57 (2 %: 80, 5 %: 70, 10 %: 20), lag 70 (0.5 s: 100, 1 s: 100, 2 s: 10), delay 100,
#   noise 67 (x10: 90), wheels 93 (90), fault 13 (off 20, stuck 20, under 0), robust 97 (x1: 100);
#   hold RMS 1950-2600 arcsec (clone-d 760-1760). Not shipped: below clone-d (57 / 85).
default:
  policy: SkipLstmPolicy
  n_timesteps: 16384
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
    flat_epochs: 30
    flat_batch_size: 1024
    epochs: 200
    batch_size: 32
    seq_len: 64
    seq_columns: 256
    fit_budget_s: 540
    learning_rate: 1.0e-3
    seq_learning_rate: 2.0e-4
    dagger_rounds: 0
    freeze_actor_steps: 16384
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
  policy_kwargs: {lstm_hidden_size: 64, n_lstm_layers: 1, net_arch: [256, 256], activation_fn: tanh, log_std_init: -2.5}
  reward_shaping: {time_cost: 0.2, wheel_momentum_cost: 1.0}
  env_kwargs: {history_length: 4, hold_time: 10.0, reward_torque: 0.02, reward_failure: 1000.0, fault_probability: 0.5, fault_mode: stuck, fault_stuck_level: 0.2}

ScAttitude/Robust-v0: {}
