schema_version: 1
name: bad
fleet:
  - {id: 1, uri: "radio://0/200/2M/E7E7E7E701", start: [0.0, 0.0, 0.0], goal: [1.0, 1.0, 1.0]}
