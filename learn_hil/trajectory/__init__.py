"""Minimum-snap trajectories, their evaluation (flat outputs, the 13-value goal) and the
Crazyflie trajectory-memory formats."""

from learn_hil.trajectory.flat import flat_outputs, goal_from_derivatives
from learn_hil.trajectory.minsnap import (
    allocate_durations,
    plan_min_snap,
    snap_cost,
    solve_min_snap,
    solve_min_snap_dense_reference,
)
from learn_hil.trajectory.onboard_planner import (
    held_derivatives,
    hermite_piece,
    planner_go_to,
    planner_spiral,
    relative_trajectory,
    reversed_trajectory,
)
from learn_hil.trajectory.packing import (
    POLY4D_PIECE_BYTES,
    TRAJECTORY_MEMORY_BYTES,
    check_fits,
    pack,
    pack_compressed,
    pack_poly4d,
    trajectory_bytes,
    unpack_compressed,
    unpack_poly4d,
)
from learn_hil.trajectory.piecewise import PiecewisePolynomial, TrajectoryBatch
from learn_hil.trajectory.planning import drone_waypoints, plan_drone, plan_mission

__all__ = [
    "POLY4D_PIECE_BYTES",
    "TRAJECTORY_MEMORY_BYTES",
    "PiecewisePolynomial",
    "TrajectoryBatch",
    "allocate_durations",
    "check_fits",
    "drone_waypoints",
    "flat_outputs",
    "goal_from_derivatives",
    "held_derivatives",
    "hermite_piece",
    "pack",
    "pack_compressed",
    "pack_poly4d",
    "plan_drone",
    "plan_min_snap",
    "plan_mission",
    "planner_go_to",
    "planner_spiral",
    "relative_trajectory",
    "reversed_trajectory",
    "snap_cost",
    "solve_min_snap",
    "solve_min_snap_dense_reference",
    "trajectory_bytes",
    "unpack_compressed",
    "unpack_poly4d",
]
