schema_version: 1
name: bad
world:
  room_size_m: [4.0, 4.0, 3.0]
  obstacles:
    - [1.0, 0.0, 0.2]
fleet:
  - id: 1
    start: [-1.0, 0.0, 0.0]
    waypoints:
      - [0.0, 0.0, 1.0]
      - [1.1, 0.1, 1.0]
    goal: [1.5, 1.5, 1.0]
