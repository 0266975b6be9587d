# One Crazyflie takes off to 0.8 m, rises to 1.0 m, hovers and lands: the first flight of a lab
# set-up, for checking the radio, the positioning system and the logging.
schema_version: 1
name: hover
description: Single drone hover at 1 m in the middle of the room.

fleet:
  - id: 1
    # uri: radio://0/80/2M/E7E7E7E701   # a real drone; leave out to let the backend choose
    start: [0.0, 0.0, 0.0]
    goal: [0.0, 0.0, 1.0]

takeoff: {height_m: 0.8, duration_s: 2.0}
trajectory: {speed_mps: 0.25, hover_before_s: 1.0, hover_after_s: 5.0}
world:
  room_size_m: [4.0, 4.0, 3.0]
safety:
  min_battery_v: 3.4
  max_flight_time_s: 30.0
