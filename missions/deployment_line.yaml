# Deployment (paper, hardware scenarios): six drones fly a 10 m straight line through a field of
# 0.61 m cylinders (lab pillars / foam tubes). Needs a long room: 14 x 6 x 3 m.
schema_version: 1
name: deployment_line
description: Six drones along a 10 m line through 0.61 m cylinders.

fleet:
  - {id: 1, start: [-5.0, -1.25, 0.0], goal: [5.0, -1.25, 0.9]}    # uri: radio://0/80/2M/E7E7E7E701
  - {id: 2, start: [-5.0, -0.75, 0.0], goal: [5.0, -0.75, 0.9]}
  - {id: 3, start: [-5.0, -0.25, 0.0], goal: [5.0, -0.25, 0.9]}
  - {id: 4, start: [-5.0, 0.25, 0.0], goal: [5.0, 0.25, 0.9]}
  - {id: 5, start: [-5.0, 0.75, 0.0], goal: [5.0, 0.75, 0.9]}
  - {id: 6, start: [-5.0, 1.25, 0.0], goal: [5.0, 1.25, 0.9]}

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory: {speed_mps: 0.5}

world:
  room_size_m: [14.0, 6.0, 3.0]
  obstacles:    # 0.61 m diameter
    - [-3.0, 0.50, 0.305]
    - [-3.0, -1.50, 0.305]
    - [-1.0, -0.60, 0.305]
    - [-1.0, 1.60, 0.305]
    - [1.0, 0.40, 0.305]
    - [1.0, -1.70, 0.305]
    - [3.0, -0.50, 0.305]
    - [3.0, 1.50, 0.305]

safety: {min_separation_m: 0.3, max_flight_time_s: 60.0}
