# Stage 2 experiment: PPO with the SBC-guided reward, anchored to the training expert (ppo.bc_weight 1000 on a
# replay of the last 900k labelled rollout states, ppo.bc_replay_samples), the critic warmed up for 10 iterations
# with the actor frozen (ppo.critic_warmup), fine-tuning 8ecaca8f (clip10_8ecaca8f.pt, shipped until 2026-12-13); the one DAgger iteration at
# lr 1e-6 only opens the run:
#   learn-hil train learn_hil/policies/ppo_anchor_train.yaml --out /work/train_ppo_anchor
# Result (2026-12-13, 80 iterations, 8 min on one core): no collapse, but no gain. 50 held-out Swap Goal trials:
# ppo_079 0.680, the mean weights of ppo_040..079 0.675 (8ecaca8f 0.703). Selection hover error 0.023 -> 0.044-0.071 m.
# With bc_weight 20 or 100 on the current rollout only, or 20 with the replay, Straight Line fell from 0.98 to
# 0.90 (6 selection worlds) within 20 iterations; starting the replay from a 240k-sample stage-1 aggregate, the dip
# remains and ppo_079 flies 0.625; charging collisions 100 (ppo.reward_weights) drifted the hover to 0.12 m - not shipped.
# These runs predate the review that made the SBC probe read the expert's own QP: their SBC reward terms took
# h_min over every obstacle, also those this ToF-view expert ignores, so a rerun now differs (the default
# expert's probe is unchanged, bit for bit).
seed: 21
device: cpu
hidden: 32
init_checkpoint: clip10_8ecaca8f.pt
init_checkpoint_hash: 8ecaca8f
dagger:
  iterations: 1
  worlds: 2
  drones: 8
  batches_per_iteration: 1
  settle_s: 3.0
  sample_every: 3
  beta0: 0.05
  beta_decay: 0.7
  beta_min: 0.05
  mix_segment_steps: 50
  epochs: 1
  batch_size: 2048
  lr: 1.0e-06
  lr_final: 1.0e-06
  loss: mse-clip
  max_samples: 900000
  reservoir_samples: 200000
  proximity_weight: 2.0
  proximity_tof_m: 0.3
  proximity_neighbor_m: 0.4
  contact_weight: 10.0
  contact_tof_m: 0.12
  contact_neighbor_m: 0.15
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
  every: 10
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
  enabled: true
  iterations: 80
  worlds: 16
  drones: 8
  horizon_steps: 200
  epochs: 4
  minibatch: 4096
  lr: 0.0001
  init_log_std: -3.0
  sbc_stage_after: 0
  bc_weight: 1000.0
  critic_warmup: 10
  bc_replay_samples: 900000
