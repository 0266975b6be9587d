# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed 13) with the weights averaged over every fitting
# epoch of iterations 7-13 (dagger.average_epochs: 70 snapshots, out/epochs/) instead of each iteration's last:
#   learn-hil train learn_hil/policies/swa_train.yaml --out /work/train_swa
# Its iterations are bit for bit those of the shipped run (same hashes); only average.pt differs.
# Result (2026-12-13, 27 min on one core), 50 held-out trials: Swap Goal 0.728 (sweep seed 0) / 0.677 (seed 1),
# Straight Line 0.968 / 0.800; the shipped iteration average 8ecaca8f: 0.703 / 0.700 and 0.975 / 0.820.
# The same on average over the two sweep seeds, worse on Straight Line. A second training seed (17): the epoch
# average 0.660, that run's iteration average 0.693 (Swap Goal, sweep seed 0) - not shipped.
seed: 13
device: cpu
hidden: 32
init_checkpoint: contact_cap1_7820f6bf.pt
init_checkpoint_hash: 7820f6bf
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
  epochs: 10
  batch_size: 2048
  lr: 0.001
  lr_final: 0.0001
  loss: mse-clip
  max_samples: 900000
  reservoir_samples: 200000
  proximity_weight: 2.0
  proximity_tof_m: 0.3
  proximity_neighbor_m: 0.4
  contact_weight: 10.0
  contact_tof_m: 0.12
  contact_neighbor_m: 0.15
  average_from: 7
  average_epochs: true
scenarios:
  weights:
    straight-line: 0.35
    swap-goal: 0.55
    hover: 0.1
  speed_mean_mps: 0.5
  speed_std_mps: 0.1
  speed_range_mps:
  - 0.3
  - 0.7
  height_range_m:
  - 0.5
  - 1.0
  density_range:
  - 0.2
  - 1.0
  random_heading: false
randomization:
  mass_scale:
  - 0.9
  - 1.1
  thrust_to_weight:
  - 1.75
  - 2.05
  motor_tau_s:
  - 0.03
  - 0.045
  sensor_noise_scale:
  - 0.5
  - 2.0
  radio_rate_hz:
  - 5.0
  - 50.0
  radio_loss:
  - 0.0
  - 0.1
evaluation:
  every: 1
  worlds: 6
  drones: 8
  seed: 400000
  scenarios:
  - straight-line
  - swap-goal
  hover_select_m: 0.05
expert:
  tof_view_only: true
  max_tracking_error_m: 1.0
ppo:
  enabled: false
