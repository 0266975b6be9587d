# Straight Line (paper benchmark, Table main_comparison): 8 drones, 8 x 8 x 3 m room, the paper's
# randomized field of floor-to-ceiling cylinders in a 6 x 4 m region (24 cells of 1 m^2),
# generated from the seed. Starts along one 4 m side at x = -3.5, goals at x = +3.5.
# Change the seed for another field; `learn-hil sim --trials N` draws N fields.
schema_version: 1
name: straight_line
description: "Straight Line: eight drones traverse a random obstacle field from x = -3.5 to x = +3.5."

fleet:
  - {id: 1, start: [-3.5, -1.75, 0.0], goal: [3.5, -1.75, 0.9]}    # uri: radio://0/80/2M/E7E7E7E701
  - {id: 2, start: [-3.5, -1.25, 0.0], goal: [3.5, -1.25, 0.9]}
  - {id: 3, start: [-3.5, -0.75, 0.0], goal: [3.5, -0.75, 0.9]}
  - {id: 4, start: [-3.5, -0.25, 0.0], goal: [3.5, -0.25, 0.9]}
  - {id: 5, start: [-3.5, 0.25, 0.0], goal: [3.5, 0.25, 0.9]}
  - {id: 6, start: [-3.5, 0.75, 0.0], goal: [3.5, 0.75, 0.9]}
  - {id: 7, start: [-3.5, 1.25, 0.0], goal: [3.5, 1.25, 0.9]}
  - {id: 8, start: [-3.5, 1.75, 0.0], goal: [3.5, 1.75, 0.9]}

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory: {speed_mps: 0.5}

world:
  room_size_m: [8.0, 8.0, 3.0]
  random_obstacles:
    seed: 7
    density: 0.5
    region_m: [6.0, 4.0]
    center_m: [0.0, 0.0]
    cell_m: 1.0
    diameter_range_m: [0.2, 0.85]
    clearance_m: 0.075

safety: {min_separation_m: 0.3, max_flight_time_s: 60.0}
