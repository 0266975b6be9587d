# Gap test (paper, hardware scenarios): one drone flies a straight line through pairs of
# cylinders whose gaps shrink from 0.6 m to 0.2 m. Cylinders of 0.2 m diameter, floor to ceiling.
# The drone is 0.092 m across its motors, so the 0.2 m gap leaves 0.054 m on each side.
schema_version: 1
name: gap_test
description: Single drone through gaps of 0.6, 0.5, 0.4, 0.3 and 0.2 m.

fleet:
  - id: 1
    # uri: radio://0/80/2M/E7E7E7E701
    start: [-3.0, 0.0, 0.0]
    goal: [3.0, 0.0, 0.9]

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory: {speed_mps: 0.5}

world:
  room_size_m: [8.0, 4.0, 3.0]
  # [x, y, radius] in metres; each pair at y = +-(gap / 2 + radius)
  obstacles:
    - [-2.0, 0.40, 0.10]    # gap 0.6 m
    - [-2.0, -0.40, 0.10]
    - [-1.0, 0.35, 0.10]    # gap 0.5 m
    - [-1.0, -0.35, 0.10]
    - [0.0, 0.30, 0.10]     # gap 0.4 m
    - [0.0, -0.30, 0.10]
    - [1.0, 0.25, 0.10]     # gap 0.3 m
    - [1.0, -0.25, 0.10]
    - [2.0, 0.20, 0.10]     # gap 0.2 m
    - [2.0, -0.20, 0.10]
