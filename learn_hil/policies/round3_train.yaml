# Third leg of the chain of the shipped policy (stage1_train.yaml -> round2_train.yaml -> this file ->
# cap1_train.yaml -> contact_cap1_train.yaml -> default_train.yaml; see default_eval.md):
#   learn-hil train learn_hil/policies/round3_train.yaml --out /work/train_run3
# continues from round2_adb19b6a.pt (= the LAST iteration, dagger_015, of round2_train.yaml) at a lower
# learning rate, more epochs and more swap-goal worlds; best.pt (= iteration 5, hash 728f1700) ->
# round3_728f1700.pt (the default until 2026-12-13).
seed: 2
device: cpu
hidden: 32
init_checkpoint: round2_adb19b6a.pt
init_checkpoint_hash: adb19b6a
dagger:
  iterations: 14
  worlds: 16
  drones: 8
  batches_per_iteration: 2
  settle_s: 3.0
  sample_every: 3
  beta0: 0.1
  beta_decay: 0.7
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 6
  batch_size: 2048
  lr: 0.0001
  lr_final: 0.00003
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
  seed: 200000
  scenarios: [straight-line, swap-goal]
  hover_select_m: 0.05  # keep a hover margin: best.pt = iteration 5 (728f1700)
ppo:
  enabled: false
