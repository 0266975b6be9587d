# Candidate: the recipe of contact_cap1_train.yaml continued from its policy (7820f6bf), with the observation's
# position error capped at 1 m (layout.GOAL_POS_ERROR_CLIP_M):
#   learn-hil train learn_hil/policies/clip_train.yaml --out /work/train_clipA
# Result (2026-12-13, 14 iterations, 15 min on one core; weights of iterations 7-13 averaged, average.pt) on 50
# held-out trials: Swap Goal 0.625; with seed 12 Swap Goal 0.680, Straight Line 0.948 - not shipped. The same
# with 10 epochs per iteration at a higher learning rate is clip10_train.yaml (shipped as 8ecaca8f).
seed: 11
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
  hover_select_m: 0.05  # best.pt = iteration 13; the shipped iteration 9 hovers 0.06 m from its goal
expert:
  tof_view_only: true  # the expert avoids only the obstacles the ToF sectors see now
  max_tracking_error_m: 1.0
ppo:
  enabled: false
