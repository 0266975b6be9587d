schema_version: 1
name: bad
world:
  room_size_m: [8.0, 8.0, 3.0]
fleet:
  - id: 1
    start: [-3.0, -3.0, 0.0]
    waypoints: [[3, -3, 1], [3, 3, 1], [-3, 3, 1], [-3, -3, 1], [3, -3, 1]]
    goal: [3.0, 3.0, 1.0]
