# Bilateral swap (paper, hardware scenarios): four drones on the corners of a 3 m square swap
# along the diagonals, all four through the 0.5 m gap at the centre of a wall of cylinders,
# head-on at the centre. The flight takes about 20 s: 2 s take-off, 1 s hover, ~11 s trajectory,
# 2 s hover, 2 s landing.
#
# Flying real drones: give each its URI, e.g.  uri: radio://0/80/2M/E7E7E7E701
# (left out, `learn-hil fly` flies the virtual fleet on udp://127.0.0.1:19850+i).
schema_version: 1
name: bilateral_swap
description: Four drones swap along the diagonals through a 0.5 m gap in a wall, head-on at the centre.

fleet:
  - {id: 1, start: [-1.5, -1.5, 0.0], goal: [1.5, 1.5, 0.9], start_yaw_deg: 0}
  - {id: 2, start: [1.5, 1.5, 0.0], goal: [-1.5, -1.5, 0.9], start_yaw_deg: 180}
  - {id: 3, start: [-1.5, 1.5, 0.0], goal: [1.5, -1.5, 0.9], start_yaw_deg: 0}
  - {id: 4, start: [1.5, -1.5, 0.0], goal: [-1.5, 1.5, 0.9], start_yaw_deg: 180}

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory:
  speed_mps: 0.5
  hover_before_s: 1.0
  hover_after_s: 2.0

world:
  room_size_m: [4.0, 4.0, 3.0]
  obstacles:    # the wall along x = 0: 0.2 m cylinders with 0.5 m gaps
    - [0.0, 0.35, 0.10]     # the central gap, |y| < 0.25
    - [0.0, -0.35, 0.10]
    - [0.0, 1.05, 0.10]
    - [0.0, -1.05, 0.10]
    - [0.0, 1.75, 0.10]
    - [0.0, -1.75, 0.10]

# The shipped LEARN policy (learn_hil/policies/default.pt) was trained on the paper's benchmark
# headings (+x traverses) and does not yet fly this multi-heading swap (see README, Evaluation):
# the SBC baseline flies it by default. Fly the policy with `--controller learn`.
policy: {controller: sbc, control_rate_hz: 100}
radio: {neighbor_rate_hz: 50, k_nearest: 2}
telemetry: {rate_hz: 100, rerun: true}
safety:
  min_separation_m: 0.3
  min_battery_v: 3.3
  max_flight_time_s: 60.0
