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
# Each drone faces its line of travel (start_yaw_deg): the policy sees the world in its heading frame.
  - {id: 1, start: [-1.5, -1.5, 0.0], goal: [1.5, 1.5, 0.9], start_yaw_deg: 45}
  - {id: 2, start: [1.5, 1.5, 0.0], goal: [-1.5, -1.5, 0.9], start_yaw_deg: -135}
  - {id: 3, start: [-1.5, 1.5, 0.0], goal: [1.5, -1.5, 0.9], start_yaw_deg: -45}
  - {id: 4, start: [1.5, -1.5, 0.0], goal: [-1.5, 1.5, 0.9], start_yaw_deg: 135}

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

# The shipped LEARN policy flies it in the C core, each drone in its heading frame (README, Evaluation:
# 0.60 in sim by the paper's 0.1 m success radius, the misses mostly 0.08-0.11 m short of these corner goals;
# `--controller sbc` flies the barrier baseline instead).
policy: {controller: learn, control_rate_hz: 100}
radio: {neighbor_rate_hz: 50, k_nearest: 2}
telemetry: {rate_hz: 100, rerun: true}
safety:
  min_separation_m: 0.3
  min_battery_v: 3.3
  max_flight_time_s: 60.0
