# High conflict (paper, hardware scenarios): three cylinders in an equilateral triangle
# (circumradius 0.6 m). One drone comes in from +x along y = 0; two go out towards +x along the
# lines parallel to the triangle's other sides. All three straight lines cross at the triangle's
# centre and pass its gaps with 0.25 m of clearance to the cylinders.
schema_version: 1
name: high_conflict
description: Three drones cross at the centre of a triangle of cylinders, one incoming vs two outgoing.

fleet:
  - {id: 1, start: [1.7, 0.0, 0.0], goal: [-1.7, 0.0, 0.9], start_yaw_deg: 180}    # incoming
  - {id: 2, start: [-0.85, 1.47, 0.0], goal: [0.85, -1.47, 0.9], start_yaw_deg: -60}   # outgoing
  - {id: 3, start: [-0.85, -1.47, 0.0], goal: [0.85, 1.47, 0.9], start_yaw_deg: 60}    # outgoing

takeoff: {height_m: 0.9, duration_s: 2.0}
trajectory: {speed_mps: 0.5}

world:
  room_size_m: [4.0, 4.0, 3.0]
  obstacles:
    - [0.0, 0.6, 0.10]
    - [-0.52, -0.3, 0.10]
    - [0.52, -0.3, 0.10]

# The shipped LEARN policy flies this mission in its heading frame without a contact, but the incoming
# drone stops about 0.11 m short of its goal 0.3 m from the wall (0.67 in sim by the paper's 0.1 m; README,
# Evaluation). The SBC baseline flies it by default; fly the policy with `--controller learn`.
policy: {controller: sbc, control_rate_hz: 100}
