# Continuation of the previous default (728f1700, round3_728f1700.pt): capped tracking pull in the expert (1.0 m,
# SBCConfig.max_tracking_error_m) plus a contact tier of loss weight x11 (dagger.contact_weight) on the
# last centimetres (ToF < 0.12 m, neighbor < 0.15 m), where the shipped student pushes away ~5x weaker
# on average than the expert (it creeps sideways into obstacles its side sensors see):
#   learn-hil train learn_hil/policies/contact_train.yaml --out /work/train_contact
# Result (2026-12-13, 14 iterations, 14 min on one core): iteration 11 (best selection score) on 50 held-out
# Swap Goal trials 0.585 (728f1700: 0.598). The same tier warm from cap1_662f8b4b.pt is contact_cap1_train.yaml (shipped 2026-12-13 as 7820f6bf).
seed: 7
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
  contact_weight: 10.0
  contact_tof_m: 0.12
  contact_neighbor_m: 0.15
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
  seed: 400000
  scenarios: [straight-line, swap-goal]
  hover_select_m: 0.05  # keep a hover margin: best.pt = iteration 5 (728f1700)
expert:
  tof_view_only: true  # the expert avoids only the obstacles the ToF sectors see now
  max_tracking_error_m: 1.0
ppo:
  enabled: false
