schema_version: 1
name: bad
fleet:
  - id: 1
    start: [0.0, 0.0, 0.0]
