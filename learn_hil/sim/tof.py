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

from learn_hil.native import contiguous, kernels, ptr
from learn_hil.onboard import layout

RAY_YAW_BODY_RAD = layout.tof_ray_yaw_body_rad()  # (32,)
RAY_COS_SIN = np.ascontiguousarray(np.stack([np.cos(RAY_YAW_BODY_RAD), np.sin(RAY_YAW_BODY_RAD)], 1))  # (32, 2)


def cast_rays(origin_xy: np.ndarray, body_yaw_rad: np.ndarray, obstacle_xy: np.ndarray,
              obstacle_r: np.ndarray, obstacle_mask: np.ndarray, half_room_xy: np.ndarray,
              max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """Exact ranges (m) of the 32 rays of B drones, clipped to `max_range_m`.

    origin_xy (B, 2); body_yaw_rad (B,); obstacle_xy (B, O, 2), obstacle_r (B, O),
    obstacle_mask (B, O) bool (the obstacles of each drone's world); half_room_xy (B, 2).
    Returns (B, 32). A ray starting inside a cylinder reads 0.
    """
    r2 = np.where(obstacle_mask, obstacle_r * obstacle_r, -np.inf)
    return cast_rays_in_worlds(origin_xy, body_yaw_rad, np.arange(len(origin_xy)), obstacle_xy, r2,
                               half_room_xy, max_range_m)


def cast_rays_in_worlds(origin_xy: np.ndarray, body_yaw_rad: np.ndarray, world: np.ndarray,
                        obstacle_xy: np.ndarray, obstacle_r2: np.ndarray, half_room_xy: np.ndarray,
                        max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """`cast_rays` for B drones in W worlds: world (B,) index of each drone's world; the world's
    obstacle_xy (W, O, 2), squared radii obstacle_r2 (W, O) (-inf: an absent slot) and
    half_room_xy (W, 2).

    Walls: a ray heads for the plane sign(d) * half along each axis, at distance
    (half - sign(d) o) / |d|. Cylinders: |o + t d - c|^2 = r^2; with e = c - o the first hit is
    t = d.e - sqrt((d.e)^2 - |e|^2 + r^2) when the centre is ahead (d.e > 0) and the root is
    real. One compiled loop over drones, cylinders in reach and rays (`native/tof.c: simCastRays`).
    """
    b = len(origin_xy)
    out = np.empty((b, RAY_YAW_BODY_RAD.shape[0]))
    # converted copies held in names until the call returns (a temporary's memory is freed once ptr() returns)
    xy, origin, yaw = contiguous(obstacle_xy), contiguous(origin_xy), contiguous(body_yaw_rad)
    world_i, r2, half = contiguous(world, np.int64), contiguous(obstacle_r2), contiguous(half_room_xy)
    kernels().simCastRays(b, xy.shape[1], ptr(origin), ptr(yaw), ptr(world_i), ptr(xy), ptr(r2), ptr(half),
                          ptr(RAY_COS_SIN), len(RAY_COS_SIN), float(max_range_m), ptr(out))
    return out


def quantize_mm(range_m: np.ndarray, max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """Ranges in metres -> int16 millimetres as the sensor reports them, clipped to [0, max], rounded
    to nearest (ties to even); `native/tof.c: tofQuantize`, which the simulator's frames use too."""
    r = contiguous(np.asarray(range_m, dtype=float))
    out = np.empty(r.shape, dtype=np.int16)
    kernels().tofQuantize(r.size, ptr(r), float(max_range_m), ptr(out))
    return out
