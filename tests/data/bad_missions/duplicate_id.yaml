schema_version: 1
name: bad
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
  - {id: 1, start: [1.0, 0.0, 0.0], goal: [-1.0, 1.0, 1.0]}
