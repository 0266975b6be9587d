# The recipe of c25874de (gm1leg3_c25874de.pt; named default_train.yaml while it was the shipped default,
# 2026-12-13): the third leg of the faster-and-wider expert, the chain contact_cap1_train.yaml (7820f6bf) ->
# gm1_train.yaml (gm1_13023d03.pt) -> gm1leg2_train.yaml (gm1leg2_4a416b28.pt) -> this file (see default_eval.md):
#   learn-hil train learn_hil/policies/gm1leg3_train.yaml --out /work/train_gm1leg3s15
# The 8ecaca8f recipe (clip10_train.yaml) with a training expert of class-K gain 1.0 (reference 0.2) that keeps
# 8 cm from obstacle surfaces (reference 5 cm, 4 mm more than the collision radius); the expert alone flies
# Swap Goal 0.994 (20 trials; the reference-gain ToF-view expert 0.969, incomplete 0.20). The weights of
# iterations 7-13 are averaged (dagger.average_from) into average.pt -> c25874de. 14 iterations, 22 min on one
# core (two runs sharing the 2 cores). The same leg with seed 16 (gm1leg3s16_train.yaml): Swap Goal 0.812.
seed: 15
device: cpu
hidden: 32
init_checkpoint: gm1leg2_4a416b28.pt
init_checkpoint_hash: 4a416b28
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
