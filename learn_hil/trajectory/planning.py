"""Trajectories for a whole mission: one min-snap trajectory per drone, checked against the memory."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from learn_hil.errors import TrajectoryError
from learn_hil.trajectory.minsnap import plan_min_snap, subdivide
from learn_hil.trajectory.packing import TRAJECTORY_MEMORY_BYTES, check_fits
from learn_hil.trajectory.piecewise import PiecewisePolynomial

END_PIECE_FACTOR = 2.0  # first and last pieces accelerate from / brake to rest

if TYPE_CHECKING:
    from learn_hil.mission import Drone, Mission


def wrap_angle_rad(angle: float | np.ndarray) -> float | np.ndarray:
    """Angle wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def drone_waypoints(drone: Drone, takeoff_height_m: float) -> np.ndarray:
    """(n + 1, 4) waypoints x, y, z, yaw: the point above the pad at take-off height, then the
    drone's waypoints; yaw goes from the start yaw to the goal yaw (the shorter way round) in
    proportion to the distance flown."""
    start = np.array([drone.start_m[0], drone.start_m[1], takeoff_height_m])
    points = np.vstack([start, np.asarray(drone.waypoints_m, dtype=float).reshape(-1, 3)])
    goal_yaw = drone.final_yaw_rad
    turn = float(wrap_angle_rad(goal_yaw - drone.start_yaw_rad))
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    fraction = cumulative / cumulative[-1] if cumulative[-1] > 1e-9 else np.linspace(0.0, 1.0, len(points))
    yaw = drone.start_yaw_rad + turn * fraction
    return np.column_stack([points, yaw])


def piece_count(drone: Drone, mission: Mission) -> int:
    """Pieces the drone's trajectory will have (after splitting long segments)."""
    points = drone_waypoints(drone, mission.takeoff.height_m)
    return len(subdivide(points, getattr(mission.trajectory, "max_piece_length_m", 1.0))) - 1


def plan_drone(drone: Drone, mission: Mission) -> PiecewisePolynomial:
    """The min-snap trajectory of one drone with the mission's trajectory settings."""
    settings = mission.trajectory
    waypoints = drone_waypoints(drone, mission.takeoff.height_m)
    try:
        return plan_min_snap(
            waypoints,
            speed_mps=settings.speed_mps,
            min_piece_s=getattr(settings, "min_piece_duration_s", 0.3),
            max_yaw_rate_radps=getattr(settings, "max_yaw_rate_radps", 1.0),
            max_speed_mps=settings.max_speed_mps,
            max_acc_mps2=settings.max_acc_mps2,
            uniform_time=settings.time_allocation == "uniform",
            max_piece_length_m=getattr(settings, "max_piece_length_m", 1.0),
            end_factor=END_PIECE_FACTOR,
        )
    except TrajectoryError as exc:
        raise TrajectoryError(f"drone {drone.id} ({drone.name}): {exc}") from exc


def plan_mission(mission: Mission, *, memory_bytes: int = TRAJECTORY_MEMORY_BYTES) -> dict[int, PiecewisePolynomial]:
    """Drone id -> trajectory from (start x, y, take-off height) at rest through its waypoints, at rest
    at the goal. Raises TrajectoryError naming the drone when one does not fit the memory."""
    out: dict[int, PiecewisePolynomial] = {}
    for drone in mission.fleet:
        traj = plan_drone(drone, mission)
        check_fits(traj, mission.trajectory.format, drone=f"drone {drone.id} ({drone.name})",
                   memory_bytes=memory_bytes)
        out[drone.id] = traj
    return out
