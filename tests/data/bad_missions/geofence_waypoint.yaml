schema_version: 1
name: bad
safety:
  geofence_m: [[-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]]
fleet:
  - {id: 1, start: [0.0, 0.0, 0.0], goal: [1.5, 0.0, 1.0]}
