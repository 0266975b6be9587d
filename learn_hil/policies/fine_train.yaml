# Experiment: 8ecaca8f (clip10_8ecaca8f.pt, shipped until 2026-12-13) fine-tuned by its own recipe at a lower learning rate (3e-4 -> 3e-5,
# 6 epochs per iteration) and averaged over iterations 3-13, to stay near it rather than refit:
#   learn-hil train learn_hil/policies/fine_train.yaml --out /work/train_fine
# Result (2026-12-13, 21 min on one core): the first iteration still drops it (selection Straight Line 0.98 -> 0.73);
# average.pt on 50 held-out Swap Goal trials 0.667 (8ecaca8f 0.703) - not shipped.
seed: 41
device: cpu
hidden: 32
init_checkpoint: clip10_8ecaca8f.pt
init_checkpoint_hash: 8ecaca8f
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
  epochs: 6
  batch_size: 2048
  lr: 0.0003
  lr_final: 3.0e-05
  loss: mse-clip
  max_samples: 900000
  reservoir_samples: 200000
  proximity_weight: 2.0
  proximity_tof_m: 0.3
  proximity_neighbor_m: 0.4
  contact_weight: 10.0
  contact_tof_m: 0.12
  contact_neighbor_m: 0.15
  average_from: 3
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
