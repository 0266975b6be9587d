# Unilateral swap (paper, hardware scenarios): four drones on the corners of a square swap with
# the drone opposite them across a wall of cylinders. Each pair meets head-on in its own 0.5 m
# gap (at y = +0.75 and y = -0.75); the wall's other gaps are 0.3 and 0.2 m.
schema_version: 1
name: unilateral_swap
description: Four drones swap across a wall, two head-on pairs through two 0.5 m gaps.

fleet:
  - {id: 1, start: [-1.5, 0.75, 0.0], goal: [1.5, 0.75, 0.9]}    # uri: radio://0/80/2M/E7E7E7E701
  - {id: 2, start: [-1.5, -0.75, 0.0], goal: [1.5, -0.75, 0.9]}
  - {id: 3, start: [1.5, 0.75, 0.0], goal: [-1.5, 0.75, 0.9], start_yaw_deg: 180}
  - {id: 4, start: [1.5, -0.75, 0.0], goal: [-1.5, -0.75, 0.9], start_yaw_deg: 180}

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory: {speed_mps: 0.5}

world:
  room_size_m: [4.0, 4.0, 3.0]
  obstacles:    # the wall along x = 0, cylinders of 0.2 m diameter
    - [0.0, 1.60, 0.10]
    - [0.0, 1.10, 0.10]     # 0.5 m gap at y = 0.75 between this one and the next
    - [0.0, 0.40, 0.10]
    - [0.0, 0.00, 0.10]
    - [0.0, -0.40, 0.10]    # 0.5 m gap at y = -0.75 between this one and the next
    - [0.0, -1.10, 0.10]
    - [0.0, -1.60, 0.10]

# The shipped LEARN policy flies this swap in its heading frame (each drone faces its line) but not yet
# reliably: 0.40 in sim, the pairs touch as they pass (README, Evaluation). The SBC baseline flies it by
# default; fly the policy with `--controller learn`.
policy: {controller: sbc, control_rate_hz: 100}
