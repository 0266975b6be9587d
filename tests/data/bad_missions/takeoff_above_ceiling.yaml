schema_version: 1
name: bad
world:
  room_size_m: [4.0, 4.0, 2.0]
takeoff: {height_m: 2.5}
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
