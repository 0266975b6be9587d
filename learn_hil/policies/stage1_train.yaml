# The recipe of learn_hil/policies/stage1_b9b9afd4.pt (the first shipped default, DAgger from scratch):
#   learn-hil train learn_hil/policies/stage1_train.yaml --out /work/train_run
# best held-out checkpoint = iteration 8 (hash b9b9afd4); round2_train.yaml warm-starts from it.
seed: 0
device: cpu
hidden: 32
dagger:
  iterations: 10
  worlds: 16
  drones: 8
  batches_per_iteration: 1
  settle_s: 3.0
  sample_every: 3
  beta0: 1.0
  beta_decay: 0.6
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 4
  batch_size: 2048
  lr: 0.003
  lr_final: 0.0003
  loss: mse-clip
scenarios:
  weights: {straight-line: 0.4, swap-goal: 0.4, hover: 0.2}
  speed_mean_mps: 0.5
  speed_std_mps: 0.1
  speed_range_mps: [0.3, 0.7]
  height_range_m: [0.5, 1.0]
  density_range: [0.1, 1.0]
  random_heading: false  # this policy was trained on the paper's +x headings only
randomization:
  mass_scale: [0.9, 1.1]
  thrust_to_weight: [1.75, 2.05]
  motor_tau_s: [0.03, 0.045]
  sensor_noise_scale: [0.5, 2.0]
  radio_rate_hz: [5.0, 50.0]
  radio_loss: [0.0, 0.1]
evaluation:
  every: 2
  worlds: 4
  drones: 8
  seed: 100000
  scenarios: [straight-line, swap-goal]
ppo:
  enabled: false
