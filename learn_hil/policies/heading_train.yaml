# Candidate recipe: the previous default (728f1700, round3_728f1700.pt) continued on every heading (random_heading), so
# that it can fly the multi-heading swap missions:
#   learn-hil train learn_hil/policies/heading_train.yaml --out /work/train_heading
seed: 3
device: cpu
hidden: 32
init_checkpoint: round3_728f1700.pt
init_checkpoint_hash: 728f1700
dagger:
  iterations: 12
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
  lr_final: 0.0001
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
  every: 1
  worlds: 6
  drones: 8
  seed: 200000
  scenarios: [straight-line, swap-goal]
  hover_select_m: 0.05
ppo:
  enabled: false
