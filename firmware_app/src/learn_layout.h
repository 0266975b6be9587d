/*
 * learn_layout.h - observation layout and conventions of the LEARN policy, for C.
 *
 * Mirrors learn_hil/onboard/layout.py (the single source of truth); tests/test_firmware_layout.py
 * parses this file and compares every number with the Python module. Do not change one side only.
 *
 * Frames: world ENU (z up, metres); rotations body -> world; quaternion stored x, y, z, w.
 * The observation's world vectors are in the heading frame: the world turned about z by the goal yaw.
 * ToF: flat index 8 * sensor + zone; sensors counter-clockwise from the front (front, left,
 * back, right); zone 0 on the sensor's right-hand side, zones increasing counter-clockwise.
 */
#ifndef LEARN_LAYOUT_H
#define LEARN_LAYOUT_H

/* --- observation layout (62 floats: self 18, neighbors 12, tof 32) --- */
#define LEARN_SELF_DIM 18
#define LEARN_NEIGHBOR_K 2
#define LEARN_NEIGHBOR_FEATURES 6
#define LEARN_NEIGHBOR_DIM 12
#define LEARN_TOF_SENSORS 4
#define LEARN_TOF_ZONES 8
#define LEARN_TOF_DIM 32
#define LEARN_OBS_DIM 62

#define LEARN_SELF_OFFSET 0
#define LEARN_NEIGHBOR_OFFSET 18
#define LEARN_TOF_OFFSET 30

#define LEARN_GOAL_DIM 13      /* p(3) v(3) a(3) omega body(3) yaw(1) */
#define LEARN_STATE_DIM 13     /* p(3) v(3) quaternion xyzw(4) omega body(3) */
#define LEARN_ACTION_DIM 4     /* m1..m4, Crazyflie motor order */
#define LEARN_ATTENTION_TOKENS 3 /* self, neighbor, obstacle */
#define LEARN_ATTENTION_DIM 9  /* 3 x 3 row-major (query, key) */

/* --- neighbors --- */
#define LEARN_GOAL_POS_ERROR_CLIP_M 1.0f /* |p - p_goal| seen by the policy is capped here */
#define LEARN_NEIGHBOR_POS_CLIP_M 8.0f
#define LEARN_NEIGHBOR_VEL_CLIP_MPS 4.0f
#define LEARN_NEIGHBOR_PLACEHOLDER_DP_X_M 5.0f
#define LEARN_NEIGHBOR_PLACEHOLDER_DP_Y_M 5.0f
#define LEARN_NEIGHBOR_PLACEHOLDER_DP_Z_M 5.0f
#define LEARN_NEIGHBOR_TIMEOUT_MS 500u   /* layout.NEIGHBOR_TIMEOUT_S * 1000 */

/* --- time of flight --- */
#define LEARN_TOF_MAX_RANGE_M 2.0f
#define LEARN_TOF_VALID_STATUS_A 5
#define LEARN_TOF_VALID_STATUS_B 9
#define LEARN_TOF_RATE_HZ 15

/* --- rates --- */
#define LEARN_CONTROL_RATE_HZ 100
#define LEARN_NEIGHBOR_BROADCAST_HZ 50

/* --- mode codes (learn_hil/wire.py MODE_*) reported in learnInfo.mode --- */
#define LEARN_MODE_IDLE 0
#define LEARN_MODE_LEARN 1
#define LEARN_MODE_CLASSIC 2
#define LEARN_MODE_STALE_HOLD 3
#define LEARN_MODE_EMERGENCY 4

#endif /* LEARN_LAYOUT_H */
