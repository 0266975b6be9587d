"""Conventions shared by the simulator, the observation builder, the C core and the telemetry.

This module is the single source of truth for frames, sensor order and observation layout.
`firmware_app/src/learn_layout.h` mirrors these numbers for C; a test checks that they agree.

Frames
------
World frame: ENU, z up, metres. Yaw in radians, counter-clockwise about world z.
Rotation matrices map body to world (a body vector v_b is R @ v_b in world).
Quaternions are stored (x, y, z, w), body to world.
Body rates omega are in the body frame, rad/s.

Time-of-flight (ToF)
--------------------
Four VL53L5CX sensors, each 45 deg field of view, 8 x 8 zones; one middle row is used.
Sensor s (0..3) looks along body yaw TOF_SENSOR_YAW_RAD[s] = 0, +90, 180, -90 deg
(front, left, back, right: counter-clockwise). Zone j (0..7) of a sensor looks along
sensor yaw + TOF_ZONE_OFFSET_RAD[j], offsets (j - 3.5) * 5.625 deg, increasing
counter-clockwise (zone 0 is the zone on the sensor's right-hand side).
Flat index of (s, j) is 8 * s + j. Ranges are integer millimetres on the wire (what the
sensor reports), metres in the observation, clipped to [0, TOF_MAX_RANGE_M]; a zone whose
status is not valid (5 or 9) reads TOF_MAX_RANGE_M.

Heading frame: the world frame turned about z by the goal yaw (the trajectory's yaw); world vectors
of the observation are expressed in it, so the policy sees any heading as the +x traverses it was
trained on when the drone faces its line of travel. At goal yaw 0 it is the world frame.

Observation (62 float32 values, in this order)
----------------------------------------------
self (18):      p - p_goal (3, heading frame; scaled down to norm GOAL_POS_ERROR_CLIP_M when longer,
                direction kept), v - v_goal (3, heading frame),
                (Rz(-yaw_goal) R - I) flattened row-major (9), omega - omega_goal (3, body).
neighbors (12): for the K = 2 nearest neighbors heard (nearest first, by |dp|):
                dp = p_neighbor - p_self (3, heading frame, each clipped to +-NEIGHBOR_POS_CLIP_M),
                dv = v_neighbor - v_self (3, heading frame, each clipped to +-NEIGHBOR_VEL_CLIP_MPS).
                A missing neighbor reads NEIGHBOR_PLACEHOLDER_DP_M, dv = 0.
tof (32):       ranges in metres, flat index 8 * s + j as above.

Goal (13 float32 values): the min-snap evaluation at time t
                p (3), v (3), a (3), omega (3, body, from the flat outputs), yaw (1).

Estimator state given to the policy (13 float32 values)
                p (3), v (3), quaternion x, y, z, w (4), omega (3, body rad/s).

Action: 4 raw outputs a; normalised rotor thrust u = 0.5 * (clip(a, -1, 1) + 1) in [0, 1].
Motor order is the Crazyflie's: m1 front-right, m2 back-right, m3 back-left, m4 front-left
(body x forward, y left), see `learn_hil.sim.params`.
"""

from __future__ import annotations

import math

import numpy as np

# --- observation layout --------------------------------------------------------------------
SELF_DIM = 18
NEIGHBOR_K = 2
NEIGHBOR_FEATURES = 6
NEIGHBOR_DIM = NEIGHBOR_K * NEIGHBOR_FEATURES  # 12
TOF_SENSORS = 4
TOF_ZONES = 8
TOF_DIM = TOF_SENSORS * TOF_ZONES  # 32
OBS_DIM = SELF_DIM + NEIGHBOR_DIM + TOF_DIM  # 62

SELF_SLICE = slice(0, SELF_DIM)
NEIGHBOR_SLICE = slice(SELF_DIM, SELF_DIM + NEIGHBOR_DIM)
TOF_SLICE = slice(SELF_DIM + NEIGHBOR_DIM, OBS_DIM)

GOAL_DIM = 13  # p(3) v(3) a(3) omega(3) yaw(1)
STATE_DIM = 13  # p(3) v(3) quat xyzw(4) omega(3)
ACTION_DIM = 4
ATTENTION_TOKENS = 3  # self, neighbor, obstacle
ATTENTION_DIM = ATTENTION_TOKENS * ATTENTION_TOKENS  # 3x3 softmax, row-major (query, key)

# --- self ------------------------------------------------------------------------------------
# The position error the policy sees is capped at this norm, the SBC expert's tracking-pull cap
# (SBCConfig.max_tracking_error_m of the shipped recipe): beyond it the expert's action depends only on
# the direction, and a drone held back while the naive reference runs on would otherwise see errors of
# several metres that it rarely meets in training.
GOAL_POS_ERROR_CLIP_M = 1.0

# --- neighbors -------------------------------------------------------------------------------
NEIGHBOR_POS_CLIP_M = 8.0
NEIGHBOR_VEL_CLIP_MPS = 4.0
NEIGHBOR_PLACEHOLDER_DP_M = (5.0, 5.0, 5.0)
NEIGHBOR_TIMEOUT_S = 0.5  # an entry not heard for this long is dropped from the table

# --- time of flight --------------------------------------------------------------------------
TOF_MAX_RANGE_M = 2.0
TOF_FOV_RAD = math.radians(45.0)
TOF_ZONE_WIDTH_RAD = TOF_FOV_RAD / TOF_ZONES  # 5.625 deg
TOF_SENSOR_YAW_RAD = np.array([0.0, math.pi / 2, math.pi, -math.pi / 2])
TOF_ZONE_OFFSET_RAD = (np.arange(TOF_ZONES) - (TOF_ZONES - 1) / 2) * TOF_ZONE_WIDTH_RAD
TOF_VALID_STATUS = (5, 9)
TOF_RATE_HZ = 15.0


def tof_ray_yaw_body_rad() -> np.ndarray:
    """Body-frame yaw of each of the 32 rays, shape (32,), flat index 8 * s + j."""
    return (TOF_SENSOR_YAW_RAD[:, None] + TOF_ZONE_OFFSET_RAD[None, :]).reshape(-1)


# --- rates -----------------------------------------------------------------------------------
SIM_DT_S = 0.005
CONTROL_RATE_HZ = 100.0
NEIGHBOR_BROADCAST_HZ = 50.0
