schema_version: 1
name: bad
safety:
  min_separation_m: 0.3
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
  - {id: 2, start: [0.2, 0.0, 0.0], goal: [-1.0, 1.0, 1.0]}
