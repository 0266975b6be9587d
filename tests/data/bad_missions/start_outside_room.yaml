schema_version: 1
name: bad
world:
  room_size_m: [4.0, 4.0, 3.0]
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
  - {id: 2, start: [2.5, 0.0, 0.0], goal: [1.0, -1.0, 1.0]}
