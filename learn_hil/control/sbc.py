"""Safety barrier certificates (Wang, Ames & Egerstedt 2017) as used by LEARN, vectorised.

Each drone i has double-integrator dynamics (its commanded acceleration a_i, world frame,
without gravity). For a pair with dp = p_i - p_j, d = |dp|, n = dp / d, dv = v_i - v_j and
A = alpha_i + alpha_j::

    h = sqrt(2 A (d - D)) + n^T dv                                   (paper's h_ij)
    h_dot = n^T (a_i - a_j) + (|dv|^2 - (n^T dv)^2) / d + A (n^T dv) / sqrt(2 A (d - D))

Forward invariance asks h_dot + gamma h^3 >= 0 (Wang et al.'s class-K function, gamma = 0.2, the
reference's "aggressiveness"), i.e. -n^T (a_i - a_j) <= c + gamma h^3 with c the velocity terms.
As in Wang et al. the pair's budget is split by authority: drone i takes
    -n^T a_i <= alpha_i / A (c + gamma h^3)
and its neighbor the rest, so each drone solves its own 3-variable QP.

- Quadrotors: the K = 2 nearest within `sensing_range_m`, D = D_s, alpha_j = alpha_max.
- Obstacles (floor-to-ceiling cylinders): agents with alpha_j = 0 (drone i takes the whole
  budget), horizontal distance, D = D_s / 2 + r_k; those whose surface is within range.
- Walls, floor, ceiling: half-spaces with the same h (no curvature term), D = D_s / 2.

The rows, the nearest obstacles and the ToF view are computed per drone in C (`learn_hil/native/sbc.c`), each
operation numpy's in the same order and libm's pow, asin and atan2, so they are bit for bit what the vectorised numpy
code gave without AVX-512, on every x86-64 CPU (tests/test_control_kernels.py holds that code; numpy's AVX-512
builds of those three functions round otherwise, so the numpy expert's labels, and the policies trained on them,
depended on the CPU). The obstacles' sort is numpy's argsort.

QP: minimise |a - a_des|^2 s.t. those rows and the box |a_k| <= alpha_max, solved exactly by a
dual active-set method in C (`active_set.py`, the default) or by OSQP (`qp.py`, the reference).
When a drone's QP is infeasible (in practice: a neighbor row against an obstacle row with nearly
opposite normals) it is solved again with its neighbor rows dropped, obstacles, walls, floor,
ceiling and box kept hard (`relaxed_count`); only when even that has no solution does it fall back
to its last safe acceleration (`fallback_count`). `infeasible_count` counts both. With
`SBCConfig.soft_fallback` (training) that last case gets the least-violating acceleration instead: the
smallest uniform slack on the obstacle, wall, floor and ceiling rows that makes the QP feasible (neighbor
rows dropped, box kept; the one-row bound first, bisection when it is not enough), i.e. the hardest push away
the box allows, a function of the state and not of the drone's history.

Deadlock resolution (`deadlock.py`, off by default: `SBCConfig.deadlock_resolution`): a blocked drone's a_des gets a consistent
right-hand bias before the QP (see `SBCConfig.deadlock_*`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from learn_hil.control.active_set import ActiveSetQP
from learn_hil.control.deadlock import biased_acceleration, blocked_mask, right_hand_direction
from learn_hil.control.qp import BatchOSQP, PerDroneOSQP
from learn_hil.errors import SimulationError

N_WALL_ROWS = 6  # -x, +x, -y, +y walls, floor, ceiling
# infeasible QP: slack (m/s^2) added to the neighbor rows' bounds, tried in turn; inf drops them
NEIGHBOR_SLACK_LADDER_MPS2 = (0.25, 0.5, 1.0, 2.0, 4.0, np.inf)


@dataclass(frozen=True)
class SBCConfig:
    """Reference values (learn-reference-facts.md, SBC)."""

    alpha_max_mps2: float = 2.0  # max acceleration per agent; also the box of the QP
    safety_distance_m: float = 0.10  # D_s between two drones (2 x robot radius 0.05 m)
    class_k_gain: float = 0.2  # gamma ("aggressiveness")
    class_k_power: int = 3  # alpha(h) = gamma h^3 as in Wang et al. 2017
    neighbor_k: int = 2
    sensing_range_m: float = 2.0  # neighbors and obstacles further than this are ignored
    max_obstacles: int = 8  # rows reserved for obstacles (nearest first)
    wall_margin_m: float | None = None  # None: D_s / 2
    # distance kept from an obstacle's surface (None: D_s / 2, the reference). The collision check fires at
    # the arm length (0.046 m), so the reference keeps only 4 mm in hand; more costs the expert itself dearly
    # in the dense forests (Swap Goal, 20 trials: 0.969 at 5 cm, 0.912 at 6 cm, 0.831 at 8 cm)
    obstacle_margin_m: float | None = None
    min_gap_m: float = 1e-4  # d - D is floored here inside the square root's derivative
    # infeasible QP: solve again with the neighbor rows dropped (obstacles, walls, box stay hard);
    # False: the reference behaviour (last safe acceleration at once)
    relax_neighbors_when_infeasible: bool = True
    # still infeasible without the neighbor rows: False holds the last safe acceleration (the reference); True
    # solves with the smallest uniform slack on the other barrier rows (a label the state determines)
    soft_fallback: bool = False
    # deadlock resolution (deadlock.py): a drone is blocked when an obstacle/neighbor row bound at
    # the last step, it is slower than deadlock_speed_mps and further than deadlock_error_m from its
    # reference; then a_des is capped to deadlock_cap_mps2 and gets deadlock_bias_mps2 to its right
    deadlock_resolution: bool = False  # off: measured not to raise arrivals in the fixed window (see deadlock.py)
    deadlock_speed_mps: float = 0.15
    deadlock_error_m: float = 0.3
    deadlock_cap_mps2: float = 1.5
    deadlock_bias_mps2: float = 1.0
    deadlock_hold_s: float = 1.0  # blocked state kept this long after the last blocked step
    binding_tol_mps2: float = 1e-3  # a row binds when G a - b > -this
    # perception-aware expert (training): keep only the obstacles some ToF sector can see now
    # (the cylinder's angular extent overlaps a sensor's 45 deg field of view, surface within the
    # 2 m range), so the expert reacts to what the student's observation contains
    tof_view_only: bool = False
    # radio-aware expert (training): the neighbors are those of the drone's radio table, as the student's
    # observation holds them ([dp, dv] of the 2 nearest heard, stale between broadcasts, lost packets
    # missing), not the true state of the nearest drones (needs neighbor_k <= 2)
    radio_view_only: bool = False
    # tracking pull (training): the position error of the tracking PD is capped at this norm, so a
    # drone held back behind an obstacle is not pulled into it ever harder as its reference runs
    # on (None: uncapped, the reference behaviour)
    max_tracking_error_m: float | None = None

    @property
    def wall_distance_m(self) -> float:
        return self.safety_distance_m / 2.0 if self.wall_margin_m is None else self.wall_margin_m

    @property
    def obstacle_distance_m(self) -> float:
        return self.safety_distance_m / 2.0 if self.obstacle_margin_m is None else self.obstacle_margin_m

    @property
    def n_rows(self) -> int:
        return self.neighbor_k + self.max_obstacles + N_WALL_ROWS


@functools.lru_cache(maxsize=64)
def _kernel_config(config: SBCConfig) -> np.ndarray:
    """The constants of `sbcRows` (learn_hil/native/sbc.c, CFG_*), in its order."""
    return np.array([config.alpha_max_mps2, config.safety_distance_m, config.obstacle_distance_m,
                     config.wall_distance_m, config.sensing_range_m, config.class_k_gain, float(config.class_k_power),
                     config.min_gap_m])


def _rows(pos_m, vel_mps, nbr, obstacles, room_size_m, config: SBCConfig):
    """The rows (G, b, h, active) of B problems from the kernel `sbcRows` (learn_hil/native/sbc.c): nbr = (pos
    (B, K, 3), vel, mask (B, K)) or None, obstacles = (xy (B, M, 2), radius (B, M), mask (B, M)) or None,
    room_size_m (3,) or (B, 3) or None (no walls)."""
    from learn_hil.native import broadcast_contiguous as _as
    from learn_hil.native import contiguous, kernels, ptr

    pos = contiguous(np.asarray(pos_m, dtype=float).reshape(-1, 3))
    n_prob = len(pos)
    if nbr is None:
        nbr = (np.zeros((n_prob, 0, 3)), np.zeros((n_prob, 0, 3)), np.zeros((n_prob, 0), bool))
    if obstacles is None:
        obstacles = (np.zeros((n_prob, 0, 2)), np.zeros((n_prob, 0)), np.zeros((n_prob, 0), bool))
    k, mo = np.shape(nbr[2])[-1], np.shape(obstacles[2])[-1]
    vel = _as(vel_mps, (n_prob, 3))
    nbr_pos, nbr_vel = _as(nbr[0], (n_prob, k, 3)), _as(nbr[1], (n_prob, k, 3))
    nbr_mask = _as(nbr[2], (n_prob, k), bool)
    obs_xy, obs_r = _as(obstacles[0], (n_prob, mo, 2)), _as(obstacles[1], (n_prob, mo))
    obs_mask = _as(obstacles[2], (n_prob, mo), bool)
    walls = room_size_m is not None
    room = _as(room_size_m if walls else 0.0, (n_prob, 3))
    m = k + mo + (N_WALL_ROWS if walls else 0)
    g, b, h = np.empty((n_prob, m, 3)), np.empty((n_prob, m)), np.empty((n_prob, m))
    active = np.empty((n_prob, m), dtype=np.uint8)
    kernels().sbcRows(n_prob, k, mo, int(walls), ptr(pos), ptr(vel), ptr(nbr_pos), ptr(nbr_vel), ptr(nbr_mask),
                      ptr(obs_xy), ptr(obs_r), ptr(obs_mask), ptr(room), ptr(_kernel_config(config)), ptr(g), ptr(b),
                      ptr(h), ptr(active))
    return g, b, h, active.view(bool)


def neighbor_rows(
    pos_m: np.ndarray, vel_mps: np.ndarray, nbr_pos_m: np.ndarray, nbr_vel_mps: np.ndarray,
    nbr_mask: np.ndarray, config: SBCConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """pos, vel (B, 3); nbr_* (B, K, 3), nbr_mask (B, K) -> G (B, K, 3), b, h, active (B, K).

    Each row: n = (p_i - p_j) / d, D = D_s, A = 2 alpha_max, drone i's share 1/2, curvature 1 / d;
    active when the neighbor is real and within `sensing_range_m`."""
    return _rows(pos_m, vel_mps, (nbr_pos_m, nbr_vel_mps, nbr_mask), None, None, config)


def obstacle_rows(
    pos_m: np.ndarray, vel_mps: np.ndarray, obs_xy_m: np.ndarray, obs_radius_m: np.ndarray,
    obs_mask: np.ndarray, config: SBCConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """pos, vel (B, 3); obs_xy (B, M, 2), obs_radius (B, M), obs_mask (B, M) -> (B, M, ...) rows.

    Floor-to-ceiling cylinders: horizontal distance and velocity, obstacle at rest, alpha_j = 0 (share 1,
    A = alpha_max), D = obstacle distance + r; active when masked in and the surface is within range."""
    return _rows(pos_m, vel_mps, None, (obs_xy_m, obs_radius_m, obs_mask), None, config)


def wall_rows(
    pos_m: np.ndarray, vel_mps: np.ndarray, room_size_m: np.ndarray, config: SBCConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """pos, vel (B, 3); room_size_m (3,) or (B, 3), room centred in x, y, floor at z = 0.

    -> rows (B, 6, ...) for the walls at -x, +x, -y, +y, the floor and the ceiling (normals into the room,
    D = wall distance, share 1, no curvature), always active."""
    return _rows(pos_m, vel_mps, None, None, room_size_m, config)


def nearest_neighbors(
    pos_m: np.ndarray, vel_mps: np.ndarray, config: SBCConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Privileged: pos, vel (W, N, 3) -> the K nearest other drones in the same world within
    range: nbr_pos, nbr_vel (W, N, K, 3), mask (W, N, K)."""
    n_drones = pos_m.shape[1]
    k = config.neighbor_k
    dist = np.linalg.norm(pos_m[:, :, None, :] - pos_m[:, None, :, :], axis=-1)  # (W, N, N)
    dist[:, np.arange(n_drones), np.arange(n_drones)] = np.inf
    kk = min(k, max(n_drones - 1, 0))
    idx = np.argsort(dist, axis=-1)[..., :kk] if kk else np.zeros(dist.shape[:2] + (0,), dtype=int)
    near = np.take_along_axis(dist, idx, axis=-1)
    w = np.arange(pos_m.shape[0])[:, None, None]
    nbr_pos = np.full(pos_m.shape[:2] + (k, 3), 1e3)
    nbr_vel = np.zeros(pos_m.shape[:2] + (k, 3))
    mask = np.zeros(pos_m.shape[:2] + (k,), dtype=bool)
    nbr_pos[..., :kk, :] = pos_m[w, idx]
    nbr_vel[..., :kk, :] = vel_mps[w, idx]
    mask[..., :kk] = near <= config.sensing_range_m
    return nbr_pos, nbr_vel, mask


def radio_neighbors(
    pos_m: np.ndarray, vel_mps: np.ndarray, neighbor_obs: np.ndarray, neighbor_count: np.ndarray, config: SBCConfig,
    heading_rad: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The neighbors as the drone's radio reports them: neighbor_obs (W, N, 12) in the onboard layout
    ([dp, dv] neighbor - self of the nearest heard, real ones first, in the heading frame of heading_rad
    (W, N), None: world axes) and neighbor_count (W, N) of the real ones, placed relative to the drone's own
    pos, vel (W, N, 3) -> nbr_pos, nbr_vel (W, N, K, 3), mask (W, N, K), as `nearest_neighbors` returns
    them; one further than `sensing_range_m` is masked out."""
    from learn_hil.onboard import layout
    from learn_hil.onboard.observation import heading_to_world

    k = config.neighbor_k
    if k > layout.NEIGHBOR_K:
        raise ValueError(f"radio_view_only: neighbor_k {k} > the {layout.NEIGHBOR_K} neighbors the radio observation "
                         "holds")
    obs = np.asarray(neighbor_obs, float).reshape(pos_m.shape[:2] + (layout.NEIGHBOR_K, layout.NEIGHBOR_FEATURES))
    dp, dv = obs[..., :k, 0:3], obs[..., :k, 3:6]
    if heading_rad is not None and np.any(heading_rad):
        dp = heading_to_world(dp, np.asarray(heading_rad)[..., None])
        dv = heading_to_world(dv, np.asarray(heading_rad)[..., None])
    mask = (np.arange(k) < np.asarray(neighbor_count)[..., None]) & (np.linalg.norm(dp, axis=-1) <= config.sensing_range_m)
    nbr_pos = np.where(mask[..., None], pos_m[:, :, None, :] + dp, 1e3)
    nbr_vel = np.where(mask[..., None], vel_mps[:, :, None, :] + dv, 0.0)
    return nbr_pos, nbr_vel, mask


def nearest_obstacles(
    pos_m: np.ndarray, obs_xy_m: np.ndarray, obs_radius_m: np.ndarray, obs_mask: np.ndarray,
    config: SBCConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """pos (W, N, 3); obstacles of each world obs_xy (W, M, 2), radius (W, M), mask (W, M) ->
    the `max_obstacles` nearest (by surface distance, in numpy's argsort order) per drone: xy (W, N, Mo, 2), r,
    mask (the surface within `sensing_range_m`); slots past the world's obstacles hold xy 1e3, r 0, mask False.
    The kernels `sbcObstacleSurface` and `sbcGatherObstacles` (learn_hil/native/sbc.c) around numpy's argsort."""
    from learn_hil.native import contiguous, kernels, ptr

    mo = config.max_obstacles
    pos = contiguous(np.asarray(pos_m, dtype=float))
    w_count, n_drones = pos.shape[:2]
    m = obs_xy_m.shape[1] if np.ndim(obs_xy_m) == 3 else 0
    xy = contiguous(np.asarray(obs_xy_m, dtype=float).reshape(w_count, m, 2))
    radius = contiguous(np.asarray(obs_radius_m, dtype=float).reshape(w_count, m))
    mask = contiguous(np.asarray(obs_mask, dtype=bool).reshape(w_count, m), np.uint8)
    lib = kernels()
    surface = np.empty((w_count, n_drones, m))
    lib.sbcObstacleSurface(w_count, n_drones, m, ptr(pos), ptr(xy), ptr(radius), ptr(mask), ptr(surface))
    take = min(mo, m)
    idx = contiguous(np.argsort(surface, axis=-1)[..., :take], np.int64)  # numpy's order (ties included)
    out_xy = np.empty((w_count, n_drones, mo, 2))
    out_r = np.empty((w_count, n_drones, mo))
    out_mask = np.empty((w_count, n_drones, mo), dtype=np.uint8)
    lib.sbcGatherObstacles(w_count, n_drones, m, mo, take, ptr(idx), ptr(xy), ptr(radius), ptr(surface),
                           float(config.sensing_range_m), ptr(out_xy), ptr(out_r), ptr(out_mask))
    return out_xy, out_r, out_mask.view(bool)


def in_tof_view(pos_m: np.ndarray, yaw_rad: np.ndarray, obs_xy_m: np.ndarray, obs_radius_m: np.ndarray,
               obs_mask: np.ndarray) -> np.ndarray:
    """(W, N, Mo) mask of the obstacles (as from `nearest_obstacles`) that a ToF sector sees now:
    the cylinder's angular extent (bearing +- asin(r / d) from the drone's centre) overlaps a
    sensor's field of view (body yaw + TOF_SENSOR_YAW_RAD +- TOF_FOV_RAD / 2) and its surface is
    within TOF_MAX_RANGE_M. Occlusion is ignored; a drone inside a cylinder sees it. The kernel `sbcTofView`."""
    from learn_hil.native import contiguous, kernels, ptr
    from learn_hil.onboard import layout

    mask = np.asarray(obs_mask, dtype=bool)
    mo = mask.shape[-1]
    n_prob = mask.size // max(mo, 1)
    mask_u8 = contiguous(mask, np.uint8)  # held in a name: a temporary's memory is freed before the call
    pos = contiguous(np.asarray(pos_m, dtype=float).reshape(n_prob, 3))
    yaw = contiguous(np.broadcast_to(np.asarray(yaw_rad, dtype=float), mask.shape[:-1]).reshape(n_prob))
    xy = contiguous(np.asarray(obs_xy_m, dtype=float).reshape(n_prob, mo, 2))
    radius = contiguous(np.asarray(obs_radius_m, dtype=float).reshape(n_prob, mo))
    sensors = _tof_sensor_yaw()
    seen = np.empty(mask.shape, dtype=np.uint8)
    kernels().sbcTofView(n_prob, mo, ptr(pos), ptr(yaw), ptr(xy), ptr(radius), ptr(mask_u8), len(sensors),
                         ptr(sensors), float(layout.TOF_FOV_RAD), float(layout.TOF_MAX_RANGE_M), ptr(seen))
    return seen.view(bool)


@functools.lru_cache(maxsize=1)
def _tof_sensor_yaw() -> np.ndarray:
    from learn_hil.onboard import layout

    return np.ascontiguousarray(layout.TOF_SENSOR_YAW_RAD, dtype=float)


def all_rows(
    pos_m: np.ndarray, vel_mps: np.ndarray, nbr_pos_m: np.ndarray, nbr_vel_mps: np.ndarray,
    nbr_mask: np.ndarray, obs_xy_m: np.ndarray, obs_radius_m: np.ndarray, obs_mask: np.ndarray,
    room_size_m: np.ndarray, config: SBCConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Flat problems (B leading): G (B, m, 3), b (B, m), h (B, m), active (B, m), m = config.n_rows: the neighbor,
    obstacle and wall rows in that order (one `sbcRows` call)."""
    return _rows(pos_m, vel_mps, (nbr_pos_m, nbr_vel_mps, nbr_mask), (obs_xy_m, obs_radius_m, obs_mask),
                 room_size_m, config)


class SafetyFilter:
    """The SBC QP for B drones with the last-safe fallback and infeasibility counters.

    solver "active-set" (default: exact, in C, `active_set.py`), "osqp-batch"
    (one block-diagonal OSQP problem) or "osqp" (one OSQP object per drone); `screen` lets drones
    whose box-clipped a_des already meets every row skip OSQP (that point is the QP's exact optimum)."""

    def __init__(
        self, n_drones: int, config: SBCConfig | None = None, *, solver: str = "active-set", screen: bool = True
    ) -> None:
        self.config = config or SBCConfig()
        self.n_drones = n_drones
        solvers = {"active-set": ActiveSetQP, "osqp-batch": BatchOSQP, "osqp": PerDroneOSQP}
        if solver not in solvers:
            raise SimulationError(f"SBC solver {solver!r}: expected one of {sorted(solvers)}")
        self.solver_name = solver
        self._qp = solvers[solver](n_drones, self.config.n_rows, self.config.alpha_max_mps2, screen=screen)
        self.reset()

    def reset(self) -> None:
        self.last_safe = np.zeros((self.n_drones, 3))
        self.infeasible_count = 0  # drone-steps whose QP had no solution
        self.infeasible_per_drone = np.zeros(self.n_drones, dtype=np.int64)
        self.last_feasible = np.ones(self.n_drones, dtype=bool)
        self.relaxed_count = 0  # drone-steps solved with the neighbor rows dropped
        self.fallback_count = 0  # drone-steps that fell back to the last safe acceleration
        self.relaxed_per_drone = np.zeros(self.n_drones, dtype=np.int64)
        self.fallback_per_drone = np.zeros(self.n_drones, dtype=np.int64)
        self._g = np.zeros((self.n_drones, self.config.n_rows, 3))
        self._binding = np.zeros((self.n_drones, self.config.n_rows), dtype=bool)
        self.blocked = np.zeros(self.n_drones, dtype=bool)  # deadlock bias applied at the last step
        self._blocked_left_s = np.zeros(self.n_drones)
        self._direction = np.zeros((self.n_drones, 3))
        self.blocked_steps = 0  # drone-steps with the deadlock bias on
        self.min_h = np.full(self.n_drones, np.inf)  # smallest active barrier value seen
        self.last_h_min = np.full(self.n_drones, np.inf)
        self.last_a_des = np.zeros((self.n_drones, 3))  # the acceleration asked of the last QP
        self.steps = 0

    def filter(
        self, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, h: np.ndarray, active: np.ndarray
    ) -> np.ndarray:
        """a_des (B, 3), rows (B, m, ...) -> safe acceleration (B, 3)."""
        a, feasible = self._qp.solve(a_des, g, b, active)
        bad = ~feasible
        relaxed = np.zeros_like(bad)  # solved with slack on the neighbor rows
        if bad.any() and self.config.relax_neighbors_when_infeasible:
            # slack on the neighbor rows only, the smallest of a ladder that makes the QP feasible
            # (inf: rows dropped); obstacles, walls, floor, ceiling and box stay hard
            k = self.config.neighbor_k
            for slack in NEIGHBOR_SLACK_LADDER_MPS2:
                idx = np.flatnonzero(bad & ~relaxed)
                if idx.size == 0:
                    break
                b_r = b[idx].copy()
                act = active[idx].copy()
                if np.isfinite(slack):
                    b_r[:, :k] += slack
                else:
                    act[:, :k] = False
                a_r, ok = self._qp.solve(a_des[idx], g[idx], b_r, act) if _same_size(self._qp, idx) else _solve_subset(self, a_des[idx], g[idx], b_r, act)
                a[idx[ok]] = a_r[ok]
                relaxed[idx[ok]] = True
        fallback = bad & ~relaxed
        if fallback.any() and self.config.soft_fallback:
            idx = np.flatnonzero(fallback)
            a[idx] = _least_violating(self, a_des[idx], g[idx], b[idx], active[idx])
        else:
            a = np.where(fallback[:, None], self.last_safe, a)
        self.last_safe = a.copy()
        self.last_feasible = feasible
        self.infeasible_count += int(bad.sum())
        self.infeasible_per_drone += bad
        self.relaxed_count += int(relaxed.sum())
        self.relaxed_per_drone += relaxed
        self.fallback_count += int(fallback.sum())
        self.fallback_per_drone += fallback
        self._g = g
        rows = self.config.neighbor_k + self.config.max_obstacles  # neighbors and obstacles
        self._binding = np.zeros_like(active)
        self._binding[:, :rows] = active[:, :rows] & (np.einsum("bmi,bi->bm", g[:, :rows], a) - b[:, :rows] > -self.config.binding_tol_mps2)
        self.last_a_des = a_des
        self.last_h_min = np.min(np.where(active, h, np.inf), axis=1)  # smallest active barrier value now
        self.min_h = np.minimum(self.min_h, self.last_h_min)
        self.steps += 1
        return a

    def resolve_deadlock(
        self, a_des: np.ndarray, vel_mps: np.ndarray, error_m: np.ndarray, dt_s: float
    ) -> np.ndarray:
        """a_des (B, 3), vel (B, 3), error_m (B,) distance to the reference -> the a_des for the QP.

        Uses the rows that bound at the last `filter` call (`deadlock.py`); identity when
        `config.deadlock_resolution` is off."""
        cfg = self.config
        if not cfg.deadlock_resolution:
            self.blocked[:] = False
            return a_des
        now = blocked_mask(np.linalg.norm(vel_mps, axis=1), error_m, self._binding, cfg.deadlock_speed_mps, cfg.deadlock_error_m)
        self._blocked_left_s = np.where(now, cfg.deadlock_hold_s, np.maximum(self._blocked_left_s - dt_s, 0.0))
        self.blocked = now | (self._blocked_left_s > 0.0)
        if not self.blocked.any():
            return a_des
        direction = right_hand_direction(self._g, self._binding)
        self._direction = np.where(now[:, None], direction, self._direction)
        self.blocked_steps += int(self.blocked.sum())
        return biased_acceleration(a_des, self._direction, self.blocked, cfg.deadlock_cap_mps2, cfg.deadlock_bias_mps2)

    def report(self) -> dict[str, object]:
        return {
            "solver": self.solver_name,
            "steps": self.steps,
            "infeasible_count": self.infeasible_count,
            "relaxed_count": self.relaxed_count,
            "fallback_count": self.fallback_count,
            "blocked_steps": self.blocked_steps,
            "infeasible_per_drone": self.infeasible_per_drone.tolist(),
        }


SOFT_BISECTION_STEPS = 12  # halvings of the slack interval left when the one-row bound is not enough


def _least_violating(
    flt: SafetyFilter, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
) -> np.ndarray:
    """(P, 3) accelerations for P problems infeasible even without their neighbor rows: the QP's solution with
    every other barrier row's bound raised by the smallest uniform slack t that makes it feasible. The box stays
    hard. No row can be met with less than t_row = -b - alpha_max |G|_1 (its best point in the box), so
    t >= max t_row; that bound is tried first (one solve: it is exact when one row is the whole conflict, as when a
    drone is deep in one obstacle's margin), then bisection up to max(-b), where a = 0 meets every row."""
    k = flt.config.neighbor_k
    box = flt.config.alpha_max_mps2
    act = active.copy()
    act[:, :k] = False
    solve = flt._qp.solve if _same_size(flt._qp, act) else (lambda *p: _solve_subset(flt, *p))
    lo = np.max(np.where(act, -b - box * np.abs(g).sum(axis=2), 0.0), axis=1)
    lo = np.maximum(lo, 0.0) * (1.0 + 1e-9) + 1e-9
    hi = np.maximum(np.max(np.where(act, -b, 0.0), axis=1), lo) + 1e-9
    a, ok = solve(a_des, g, b + lo[:, None], act)
    todo = np.flatnonzero(~ok)
    if todo.size:
        lo_t, hi_t = lo[todo], hi[todo]
        for _ in range(SOFT_BISECTION_STEPS):
            mid = 0.5 * (lo_t + hi_t)
            _, ok_t = solve(a_des[todo], g[todo], b[todo] + mid[:, None], act[todo])
            hi_t = np.where(ok_t, mid, hi_t)
            lo_t = np.where(ok_t, lo_t, mid)
        a_t, ok_t = solve(a_des[todo], g[todo], b[todo] + hi_t[:, None], act[todo])
        a[todo] = np.where(ok_t[:, None], a_t, np.clip(a_des[todo], -box, box))
    return a


def _same_size(qp: object, idx: np.ndarray) -> bool:
    """Whether the solver takes any batch size (the OSQP solvers are set up for n_problems)."""
    return isinstance(qp, ActiveSetQP)


def _solve_subset(
    flt: SafetyFilter, a_des: np.ndarray, g: np.ndarray, b: np.ndarray, active: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The relaxed problems through an OSQP solver set up for B problems: pad with box-only copies."""
    n = flt.n_drones
    pad_a = np.zeros((n, 3))
    pad_g = np.zeros((n,) + g.shape[1:])
    pad_b = np.zeros((n,) + b.shape[1:])
    pad_act = np.zeros((n,) + active.shape[1:], dtype=bool)
    m = len(a_des)
    pad_a[:m], pad_g[:m], pad_b[:m], pad_act[:m] = a_des, g, b, active
    a, ok = flt._qp.solve(pad_a, pad_g, pad_b, pad_act)
    return a[:m], ok[:m]
