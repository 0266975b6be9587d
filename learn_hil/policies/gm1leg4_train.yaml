# Experiment: a fourth leg of the shipped chain, the shipped recipe (default_train.yaml) from the shipped policy
# c25874de with training seed 17:
#   learn-hil train learn_hil/policies/gm1leg4_train.yaml --out /work/train_gm1leg4
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13, hash 29be9ff2) on 50 held-out Swap Goal
# trials 0.825 / 0.380 (shipped c25874de 0.818 / 0.360): within the seed spread, so the chain has levelled off;
# not shipped (Straight Line, sweep seed 1 and hover not measured).
seed: 17
device: cpu
hidden: 32
init_checkpoint: default.pt
init_checkpoint_hash: c25874de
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
  hover_select_m: 0.05
expert:
  tof_view_only: true  # the expert avoids only the obstacles the ToF sectors see now
  max_tracking_error_m: 1.0
  class_k_gain: 1.0  # the barrier's class-K gain (reference 0.2)
  obstacle_margin_m: 0.08  # distance kept from obstacle surfaces (reference 0.05)
ppo:
  enabled: false
