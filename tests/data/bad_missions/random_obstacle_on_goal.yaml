schema_version: 1
name: bad
world:
  room_size_m: [8.0, 8.0, 3.0]
  random_obstacles: {seed: 3, density: 1.0, region_m: [4.0, 4.0], diameter_range_m: [0.8, 0.85], clearance_m: 0.075}
fleet:
  - {id: 1, start: [-3.5, 0.0, 0.0], goal: [0.5, 0.5, 1.0]}
