"""Time-of-flight ray casting: 32 horizontal rays per drone against cylinders and room walls.

Conventions are `learn_hil.onboard.layout`'s: ray k = 8 * sensor + zone looks along world yaw
(body yaw + TOF_SENSOR_YAW_RAD[sensor] + TOF_ZONE_OFFSET_RAD[zone]), sensors front, left, back,
right (counter-clockwise), zone 0 on the sensor's right-hand side. Rays are cast in the
horizontal plane through the drone's centre (the middle row of an 8 x 8 image; roll and pitch are
ignored, as in the reference simulator). The obstacles are floor-to-ceiling cylinders, so only
x, y matter; the room walls are the planes x = +-size_x/2, y = +-size_y/2. Other drones are not
seen (as in the reference simulator).
"""

from __future__ import annotations

import numpy as np

from learn_hil.onboard import layout

RAY_YAW_BODY_RAD = layout.tof_ray_yaw_body_rad()  # (32,)


def cast_rays(origin_xy: np.ndarray, body_yaw_rad: np.ndarray, obstacle_xy: np.ndarray,
              obstacle_r: np.ndarray, obstacle_mask: np.ndarray, half_room_xy: np.ndarray,
              max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """Exact ranges (m) of the 32 rays of B drones, clipped to `max_range_m`.

    origin_xy (B, 2); body_yaw_rad (B,); obstacle_xy (B, O, 2), obstacle_r (B, O),
    obstacle_mask (B, O) bool (the obstacles of each drone's world); half_room_xy (B, 2).
    Returns (B, 32). A ray starting inside a cylinder reads 0.
    """
    ang = body_yaw_rad[:, None] + RAY_YAW_BODY_RAD[None, :]  # (B, 32)
    dx, dy = np.cos(ang), np.sin(ang)
    # walls: distance along the ray to the plane it is heading for
    with np.errstate(divide="ignore", invalid="ignore"):
        hx = half_room_xy[:, 0:1]
        hy = half_room_xy[:, 1:2]
        ox = origin_xy[:, 0:1]
        oy = origin_xy[:, 1:2]
        tx = np.where(dx > 0, (hx - ox) / dx, np.where(dx < 0, (-hx - ox) / dx, np.inf))
        ty = np.where(dy > 0, (hy - oy) / dy, np.where(dy < 0, (-hy - oy) / dy, np.inf))
    rng = np.minimum(np.minimum(tx, ty), max_range_m)
    rng = np.maximum(rng, 0.0)
    if obstacle_xy.shape[1]:
        # cylinders: |o + t d - c|^2 = r^2, w = o - c: t^2 + 2 (d.w) t + |w|^2 - r^2 = 0.
        # A hit needs the centre ahead (d.w < 0) and disc >= 0; masked slots get c = +inf.
        w = origin_xy[:, None, :] - obstacle_xy  # (B, O, 2)
        c = w[:, :, 0] * w[:, :, 0] + w[:, :, 1] * w[:, :, 1] - obstacle_r * obstacle_r  # (B, O)
        c = np.where(obstacle_mask, c, np.inf)
        bdot = dx[:, :, None] * w[:, None, :, 0]
        bdot += dy[:, :, None] * w[:, None, :, 1]  # (B, 32, O)
        disc = bdot * bdot
        disc -= c[:, None, :]
        ok = (disc >= 0) & (bdot < 0)
        t = np.where(ok, -bdot - np.sqrt(np.abs(disc)), np.inf)
        rng = np.minimum(rng, t.min(axis=2))
        inside = (c <= 0).any(axis=1)  # the ray origin is inside a cylinder: reads 0
        if inside.any():
            rng[inside] = 0.0
    return rng


def quantize_mm(range_m: np.ndarray, max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """Ranges in metres -> int16 millimetres as the sensor reports them, clipped to [0, max]."""
    return np.rint(np.clip(range_m, 0.0, max_range_m) * 1000.0).astype(np.int16)


def mm_to_m(tof_mm: np.ndarray, max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """int16 millimetres -> float32 metres clipped to [0, max] (the observation's ToF block)."""
    return np.clip(tof_mm.astype(np.float32) * np.float32(0.001), 0.0, max_range_m).astype(np.float32)
