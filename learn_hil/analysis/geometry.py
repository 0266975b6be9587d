"""Recorded positions on one time grid; separations and contacts measured from positions.

A recording holds each drone's samples at its own times (a radio drops some). `common_grid`
interpolates every drone onto one grid over the span they all cover, so the simulator's metric
function (`learn_hil.sim.metrics.flight_metrics`, (runs, drones, T, 3)) applies to flights too.
Contacts are detected from positions with the simulator's thresholds: quad-quad when two
centres are within 2 r (r = arm 0.046 m), quad-obstacle when the horizontal distance to a
cylinder's axis is within r + its radius.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil.errors import TelemetryError
from learn_hil.sim.params import CF21


@dataclass
class Grid:
    """t_s (T,); pos (N, T, 3) float64; ids (N,) drone ids in order; dt_s the grid step."""

    t_s: np.ndarray
    pos: np.ndarray
    ids: list[int]
    dt_s: float


def common_grid(drones: dict[int, dict[str, np.ndarray]], *, key: str = "pos_m", dt_s: float | None = None,
                source: str = "recording") -> Grid:
    """Interpolate column `key` (n, 3) of every drone that has it onto one grid (default dt: median)."""
    tracks = {}
    for drone_id, cols in sorted(drones.items()):
        t = np.asarray(cols.get("t_s", ()), np.float64)
        p = cols.get(key)
        if p is None or len(t) < 2:
            continue
        p = np.asarray(p, np.float64)
        ok = np.isfinite(p).all(axis=1) & np.isfinite(t)
        if ok.sum() >= 2:
            tracks[drone_id] = (t[ok], p[ok])
    if not tracks:
        raise TelemetryError(f"{source}: no drone has at least 2 samples of column {key!r}")
    t0 = max(t[0] for t, _ in tracks.values())
    t1 = min(t[-1] for t, _ in tracks.values())
    if dt_s is None:
        dt_s = float(np.median(np.concatenate([np.diff(t) for t, _ in tracks.values()])))
        dt_s = max(dt_s, 1e-3)
    if t1 <= t0:
        t1 = t0
    grid = t0 + np.arange(int(np.floor((t1 - t0) / dt_s + 1e-9)) + 1) * dt_s
    pos = np.stack([np.stack([np.interp(grid, t, p[:, a]) for a in range(3)], axis=-1)
                    for t, p in tracks.values()])
    return Grid(grid, pos, list(tracks), float(dt_s))


def pair_distances(pos: np.ndarray) -> np.ndarray:
    """pos (N, T, 3) -> (N, N, T) centre distances (inf on the diagonal)."""
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    idx = np.arange(len(pos))
    d[idx, idx] = np.inf
    return d


def obstacle_clearance(pos: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """pos (N, T, 3), obstacles (K, 3) x, y, radius -> (N, T) horizontal distance to the nearest surface."""
    obstacles = np.asarray(obstacles, np.float64).reshape(-1, 3)
    if len(obstacles) == 0:
        return np.full(pos.shape[:2], np.inf)
    d = np.linalg.norm(pos[:, :, None, :2] - obstacles[None, None, :, :2], axis=-1) - obstacles[None, None, :, 2]
    return d.min(axis=-1)


def contacts(pos: np.ndarray, obstacles: np.ndarray, arm_m: float = CF21.arm_m) -> tuple[np.ndarray, np.ndarray]:
    """(qq (N,) bool, qo (N,) bool): each drone ever within 2 arm of another / arm of an obstacle surface."""
    qq = (pair_distances(pos) <= 2 * arm_m).any(axis=(1, 2)) if len(pos) > 1 else np.zeros(len(pos), bool)
    qo = (obstacle_clearance(pos, obstacles) <= arm_m).any(axis=1)
    return qq, qo


def separations(pos: np.ndarray, t_s: np.ndarray, obstacles: np.ndarray, ids: list[int]) -> dict:
    """Minimum drone-drone and drone-obstacle separations (centre / surface distances) with times."""
    out: dict = {}
    if len(pos) > 1:
        d = pair_distances(pos)
        i, j, k = np.unravel_index(np.argmin(d), d.shape)
        out["drone_drone_min_m"] = float(d[i, j, k])
        out["drone_drone_pair"] = [ids[i], ids[j]]
        out["drone_drone_t_s"] = float(t_s[k])
        out["per_drone_nearest_drone_m"] = {str(ids[a]): float(d[a].min()) for a in range(len(ids))}
    else:
        out["drone_drone_min_m"] = None
    c = obstacle_clearance(pos, obstacles)
    if np.isfinite(c).any():
        a, k = np.unravel_index(np.argmin(c), c.shape)
        out["drone_obstacle_min_m"] = float(c[a, k])
        out["drone_obstacle_drone"] = ids[a]
        out["drone_obstacle_t_s"] = float(t_s[k])
        out["per_drone_nearest_obstacle_m"] = {str(ids[b]): float(c[b].min()) for b in range(len(ids))}
    else:
        out["drone_obstacle_min_m"] = None
    return out
