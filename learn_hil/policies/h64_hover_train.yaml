# Candidate: h64_train.yaml with hover worlds weighted up (0.25), to see whether the H = 64 actor's
# upward drift in hover.yaml goes away:
#   learn-hil train learn_hil/policies/h64_hover_train.yaml --out /work/train_h64b
# Result (2026-12-13): hovers (0.047-0.060 m in hover.yaml), but best.pt = iteration 10 on 50 held-out trials:
# Swap Goal 0.570, Straight Line 0.887 (shipped 0.598, 0.943) - not shipped.
seed: 9
device: cpu
hidden: 64
dagger:
  iterations: 16
  worlds: 16
  drones: 8
  batches_per_iteration: 2
  settle_s: 3.0
  sample_every: 3
  beta0: 1.0
  beta_decay: 0.6
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 4
  batch_size: 2048
  lr: 0.003
  lr_final: 0.0001
  loss: mse-clip
  max_samples: 900000
  reservoir_samples: 200000
  proximity_weight: 2.0
  proximity_tof_m: 0.3
  proximity_neighbor_m: 0.4
scenarios:
  weights: {straight-line: 0.3, swap-goal: 0.45, hover: 0.25}
  speed_mean_mps: 0.5
  speed_std_mps: 0.1
  speed_range_mps: [0.3, 0.7]
  height_range_m: [0.5, 1.0]
  density_range: [0.2, 1.0]
  random_heading: false  # the paper's +x headings (the goals are measured there)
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
expert:
  tof_view_only: true
ppo:
  enabled: false
