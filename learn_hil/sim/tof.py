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
    r2 = obstacle_r * obstacle_r
    return cast_rays_r2(origin_xy, body_yaw_rad, obstacle_xy, np.where(obstacle_mask, r2, -np.inf),
                        half_room_xy, max_range_m)


def cast_rays_r2(origin_xy: np.ndarray, body_yaw_rad: np.ndarray, obstacle_xy: np.ndarray,
                 obstacle_r2: np.ndarray, half_room_xy: np.ndarray,
                 max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """`cast_rays` with squared radii (B, O) where a masked (absent) slot holds -inf."""
    b = origin_xy.shape[0]
    ang = body_yaw_rad[:, None] + RAY_YAW_BODY_RAD  # (B, 32)
    d = np.empty((b, 2, RAY_YAW_BODY_RAD.shape[0]))  # unit ray directions, x row then y row
    np.cos(ang, out=d[:, 0])
    np.sin(ang, out=d[:, 1])
    # walls: the plane a ray heads for along each axis is at sign(d) * half; distance
    # (half - sign(d) o) / |d| (a ray parallel to a wall never reaches it: +inf)
    num = np.copysign(1.0, d)
    num *= origin_xy[:, :, None]
    np.subtract(half_room_xy[:, :, None], num, out=num)
    with np.errstate(divide="ignore", invalid="ignore"):
        num /= np.abs(d)
        rng = np.minimum(num[:, 0], num[:, 1])
        np.minimum(rng, max_range_m, out=rng)
        np.maximum(rng, 0.0, out=rng)
        if obstacle_xy.shape[1]:
            # cylinders: |o + t d - c|^2 = r^2; with e = c - o: t^2 - 2 (d.e) t + |e|^2 - r^2 = 0,
            # first hit t = d.e - sqrt((d.e)^2 - |e|^2 + r^2) when the centre is ahead (d.e > 0).
            # Misses are NaN (sqrt of a negative: behind, or the ray passes by; absent slots have
            # |e|^2 - r^2 = +inf) and np.fmin skips them. Layout (B, O, 32): reduce over O.
            e = obstacle_xy - origin_xy[:, None, :]  # (B, O, 2)
            e2 = np.einsum("boi,boi->bo", e, e)
            c = e2 - obstacle_r2  # |e|^2 - r^2 (+inf for absent slots)
            if e.shape[1] > 2 and b * e.shape[1] >= 256:  # (a few drones: the gathers cost more)
                # cull: a cylinder farther than max range + r (|e|^2 - r^2 > R^2 + 2 R r) cannot be
                # hit before max range; keep the nearest kmax columns per drone (kmax = most in reach)
                r = np.sqrt(np.maximum(obstacle_r2, 0.0))
                reach = c <= max_range_m * (max_range_m + 2.0 * r)
                kmax = int(np.count_nonzero(reach, axis=1).max())
                if kmax == 0:
                    return rng
                if kmax < e.shape[1]:
                    keep = np.argsort(~reach, axis=1, kind="stable")[:, :kmax]  # reachable first
                    e = np.take_along_axis(e, keep[:, :, None], axis=1)
                    c = np.take_along_axis(c, keep, axis=1)
                    c[~np.take_along_axis(reach, keep, axis=1)] = np.inf  # padding: never hit
            proj = e @ d  # (B, O, 32): d.e
            np.sqrt(proj, out=proj)  # NaN where the centre is behind the ray ...
            np.multiply(proj, proj, out=proj)  # ... then d.e again
            disc = proj * proj
            disc -= c[:, :, None]
            np.sqrt(disc, out=disc)
            proj -= disc
            np.fmin(rng, np.fmin.reduce(proj, axis=1), out=rng)
            inside = (c <= 0.0).any(axis=1)  # the ray origin is inside a cylinder: reads 0
            if inside.any():
                rng[inside] = 0.0
    return rng


def quantize_mm(range_m: np.ndarray, max_range_m: float = layout.TOF_MAX_RANGE_M) -> np.ndarray:
    """Ranges in metres -> int16 millimetres as the sensor reports them, clipped to [0, max]."""
    mm = np.maximum(range_m, 0.0)
    np.minimum(mm, max_range_m, out=mm)
    mm *= 1000.0
    return np.rint(mm, out=mm).astype(np.int16)

