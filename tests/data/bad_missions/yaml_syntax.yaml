schema_version: 1
name: bad
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]
trajectory: {speed_mps: 0.5}
