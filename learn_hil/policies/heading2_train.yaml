# Candidate, second leg of the every-heading chain: heading_train.yaml (728f1700 continued on
# every heading; its iteration 7 = heading1_bdfda101.pt) continued for 24 more iterations:
#   learn-hil train learn_hil/policies/heading2_train.yaml --out /work/train_heading2
# Result (2026-12-13): best.pt = iteration 18; 50 held-out +x trials: Straight Line 0.645, Swap Goal 0.422
# (shipped 0.943, 0.598); bilateral swap (30 trials) 0.500 (shipped 0.350) - every heading costs the +x
# benchmark at this length; not shipped.
seed: 8
device: cpu
hidden: 32
init_checkpoint: heading1_bdfda101.pt
init_checkpoint_hash: bdfda101
dagger:
  iterations: 24
  worlds: 16
  drones: 8
  batches_per_iteration: 2
  settle_s: 3.0
  sample_every: 3
  beta0: 0.1
  beta_decay: 0.7
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 4
  batch_size: 2048
  lr: 0.0002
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
  random_heading: true  # every heading: the swap missions fly -x, +-y and diagonals too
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
  enabled: false
