# Continuation of the previous default (728f1700, round3_728f1700.pt) with a capped tracking pull in the expert: the SBC's
# tracking PD sees its position error capped at 1.0 m (SBCConfig.max_tracking_error_m), so a drone
# held back behind an obstacle is not pulled ever harder into it while its reference runs on (the
# labels in those lagging states become easier to fit), plus the perception-aware expert:
#   learn-hil train learn_hil/policies/cap1_train.yaml --out /work/train_cap1_train
# Result (2026-12-13, 14 iterations, 15 min on one core): best.pt = iteration 9 (662f8b4b) on 50 held-out trials:
# Swap Goal 0.645 (728f1700: 0.598), Straight Line 0.915 (728f1700: 0.943); iteration 13: Swap Goal 0.608. The expert
# itself (20 trials): Swap Goal 0.969, Straight Line 0.994. Iteration 9 is committed as cap1_662f8b4b.pt: the
# fourth leg of the shipped chain (contact_cap1_train.yaml continues from it).
seed: 6
device: cpu
hidden: 32
init_checkpoint: round3_728f1700.pt
init_checkpoint_hash: 728f1700
dagger:
  iterations: 14
  worlds: 16
  drones: 8
  batches_per_iteration: 2
  settle_s: 3.0
  sample_every: 3
  beta0: 0.3
  beta_decay: 0.7
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 4
  batch_size: 2048
  lr: 0.0003
  lr_final: 0.00005
  loss: mse-clip
  max_samples: 900000
  reservoir_samples: 200000
  proximity_weight: 2.0
  proximity_tof_m: 0.3
  proximity_neighbor_m: 0.4
scenarios:
  weights: {straight-line: 0.35, swap-goal: 0.55, hover: 0.1}
  speed_mean_mps: 0.5
  speed_std_mps: 0.1
  speed_range_mps: [0.3, 0.7]
  height_range_m: [0.5, 1.0]
  density_range: [0.2, 1.0]
  random_heading: false  # the warm start was trained on the paper's +x headings only
randomization:
  mass_scale: [0.9, 1.1]
  thrust_to_weight: [1.75, 2.05]
  motor_tau_s: [0.03, 0.045]
  sensor_noise_scale: [0.5, 2.0]
  radio_rate_hz: [5.0, 50.0]
  radio_loss: [0.0, 0.1]
evaluation:
  every: 1
  worlds: 6
  drones: 8
  seed: 600000
  scenarios: [straight-line, swap-goal]
  hover_select_m: 0.05  # keep a hover margin: best.pt = iteration 5 (728f1700)
expert:
  tof_view_only: true  # the expert avoids only the obstacles the ToF sectors see now
  max_tracking_error_m: 1.0
ppo:
  enabled: false
