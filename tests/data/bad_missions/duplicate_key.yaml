schema_version: 1
name: bad
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
takeoff:
  height_m: 0.8
  height_m: 1.0
