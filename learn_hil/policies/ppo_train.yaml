# Stage 2 experiment: PPO with the asymmetric critic and the SBC-guided reward, fine-tuning the
# shipped policy (728f1700); the one DAgger iteration at lr 1e-6 only fills the normalisation:
#   learn-hil train learn_hil/policies/ppo_train.yaml --out /work/train_ppo
# Result (2026-12-13): selection Swap Goal 0.42-0.62 for 30 iterations, hover drift 0.025 -> 0.11 m, then
# collapse (Straight Line 0.21 at iteration 38); ppo_018 on 50 held-out trials: Swap Goal 0.560 - not shipped.
seed: 6
device: cpu
hidden: 32
init_checkpoint: round3_728f1700.pt
init_checkpoint_hash: 728f1700
dagger:
  iterations: 1
  worlds: 4
  drones: 8
  batches_per_iteration: 1
  beta0: 0.05
  beta_min: 0.05
  epochs: 1
  lr: 0.000001
  lr_final: 0.000001
  loss: mse-clip
scenarios:
  weights: {straight-line: 0.4, swap-goal: 0.6}
  speed_mean_mps: 0.5
  speed_std_mps: 0.1
  speed_range_mps: [0.3, 0.7]
  height_range_m: [0.5, 1.0]
  density_range: [0.2, 1.0]
  random_heading: false
randomization:
  mass_scale: [0.9, 1.1]
  thrust_to_weight: [1.75, 2.05]
  motor_tau_s: [0.03, 0.045]
  sensor_noise_scale: [0.5, 2.0]
  radio_rate_hz: [5.0, 50.0]
  radio_loss: [0.0, 0.1]
evaluation:
  every: 2
  worlds: 6
  drones: 8
  seed: 200000
  scenarios: [straight-line, swap-goal]
  hover_select_m: 0.05
ppo:
  enabled: true
  iterations: 40
  worlds: 16
  drones: 8
  horizon_steps: 200
  epochs: 4
  minibatch: 4096
  lr: 0.0001
  init_log_std: -3.0
  sbc_stage_after: 0
