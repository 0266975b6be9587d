"""The SBC baseline controller: tracking PD -> barrier-certificate QP -> geometric attitude loop.

`SBCController` flies every drone of every world of a `Simulator` from privileged truth.
`SingleDroneSBC` / `sbc_thrusts_single` fly one drone from what that drone knows (its state,
the neighbors it heard, the obstacles near it): what the virtual fleet runs per drone.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from learn_hil.control.attitude import AttitudeGains
from learn_hil.control.sbc import (
    SafetyFilter,
    SBCConfig,
    all_rows,
    in_tof_view,
    nearest_neighbors,
    nearest_obstacles,
    radio_neighbors,
)
from learn_hil.control.tracking import (
    KD_VEL_PER_S,
    KP_POS_PER_S2,
    goal_to_thrusts,
    sim_params,
    tracking_acceleration,
)
from learn_hil.mission import Cylinder
from learn_hil.sim.dynamics import yaw_of
from learn_hil.sim.params import CF21, QuadParams


def sim_obstacle_arrays(sim: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The simulator's obstacles as xy (W, O, 2), radius (W, O), mask (W, O)."""
    for names in (("obstacle_xy", "obstacle_r", "obstacle_mask"), ("obstacle_xy", "obstacle_radius", "obstacle_mask")):
        if all(hasattr(sim, n) for n in names):
            return tuple(np.asarray(getattr(sim, n)) for n in names)  # type: ignore[return-value]
    obs = getattr(sim, "obstacles", None)
    if isinstance(obs, tuple) and len(obs) == 3:
        return tuple(np.asarray(o) for o in obs)  # type: ignore[return-value]
    if isinstance(obs, dict):
        return (np.asarray(obs["xy"]), np.asarray(obs.get("radius", obs.get("r"))), np.asarray(obs["mask"]))
    if obs is not None and hasattr(obs, "xy"):
        radius = getattr(obs, "radius", None)
        radius = getattr(obs, "r", None) if radius is None else radius
        return np.asarray(obs.xy), np.asarray(radius), np.asarray(obs.mask)
    w = sim.pos.shape[0]
    return np.zeros((w, 0, 2)), np.zeros((w, 0)), np.zeros((w, 0), dtype=bool)


def _room_per_world(sim: Any) -> np.ndarray:
    room = np.asarray(sim.room_size_m, dtype=float)
    return np.broadcast_to(room, (sim.pos.shape[0], 3)) if room.ndim == 1 else room


class SBCController:
    """Barrier-certificate baseline with privileged state (the Controller protocol of the sim).

    After each `act`, `filter.last_feasible` (W*N,) says which drones had a feasible QP and
    `filter.blocked` which got the deadlock bias; `infeasible_count` totals the infeasible
    drone-steps, `filter.relaxed_count` / `filter.fallback_count` split them (neighbor rows
    dropped / last safe acceleration, or the least-violating one with `SBCConfig.soft_fallback`).
    """

    name = "sbc"

    def __init__(
        self,
        config: SBCConfig | None = None,
        *,
        kp_per_s2: float = KP_POS_PER_S2,
        kd_per_s: float = KD_VEL_PER_S,
        gains: AttitudeGains | None = None,
        solver: str = "active-set",
    ) -> None:
        self.config = config or SBCConfig()
        self.kp_per_s2 = kp_per_s2
        self.kd_per_s = kd_per_s
        self.gains = gains or AttitudeGains()
        self.solver = solver
        self.params: QuadParams = CF21
        self.filter: SafetyFilter | None = None
        self.qp_time_s = 0.0

    @property
    def infeasible_count(self) -> int:
        return 0 if self.filter is None else self.filter.infeasible_count

    def reset(self, sim: Any) -> None:
        self.params = sim_params(sim)
        w, n = sim.pos.shape[:2]
        self.filter = SafetyFilter(w * n, self.config, solver=self.solver)
        self.qp_time_s = 0.0

    def safe_acceleration(self, sim: Any) -> np.ndarray:
        """(W, N, 3) safe acceleration for the simulator's current state."""
        if self.filter is None or self.filter.n_drones != sim.pos.shape[0] * sim.pos.shape[1]:
            self.reset(sim)
        w, n = sim.pos.shape[:2]
        a_des = tracking_acceleration(sim.pos, sim.vel, sim.goal, kp_per_s2=self.kp_per_s2, kd_per_s=self.kd_per_s,
                                      max_error_m=self.config.max_tracking_error_m)
        if self.config.radio_view_only:
            nbr_pos, nbr_vel, nbr_mask = radio_neighbors(sim.pos, sim.vel, sim.neighbor_obs, sim.neighbor_count,
                                                         self.config, sim.neighbor_heading_rad)
        else:
            nbr_pos, nbr_vel, nbr_mask = nearest_neighbors(sim.pos, sim.vel, self.config)
        obs_xy, obs_r, obs_mask = nearest_obstacles(sim.pos, *sim_obstacle_arrays(sim), self.config)
        if self.config.tof_view_only:
            yaw = yaw_of(sim.rot)
            obs_mask = in_tof_view(sim.pos, yaw, obs_xy, obs_r, obs_mask)
        room = np.repeat(_room_per_world(sim), n, axis=0)
        flat = w * n
        rows = all_rows(
            sim.pos.reshape(flat, 3), sim.vel.reshape(flat, 3),
            nbr_pos.reshape(flat, -1, 3), nbr_vel.reshape(flat, -1, 3), nbr_mask.reshape(flat, -1),
            obs_xy.reshape(flat, -1, 2), obs_r.reshape(flat, -1), obs_mask.reshape(flat, -1),
            room, self.config,
        )
        t0 = time.perf_counter()
        error = np.linalg.norm(sim.goal[..., 0:3] - sim.pos, axis=-1).reshape(flat)
        dt_s = float(getattr(sim, "control_dt_s", 0.01))
        a_des = self.filter.resolve_deadlock(a_des.reshape(flat, 3), sim.vel.reshape(flat, 3), error, dt_s)  # type: ignore[union-attr]
        a = self.filter.filter(a_des, *rows)  # type: ignore[union-attr]
        self.qp_time_s += time.perf_counter() - t0
        return a.reshape(w, n, 3)

    def act(self, sim: Any) -> np.ndarray:
        """(W, N, 4) normalised rotor thrusts."""
        a = self.safe_acceleration(sim)
        return goal_to_thrusts(a, sim.goal, sim.rot, sim.omega, vel_mps=sim.vel, params=self.params, gains=self.gains)

    def report(self) -> dict[str, object]:
        out: dict[str, object] = {"controller": self.name, "qp_time_s": self.qp_time_s}
        if self.filter is not None:
            out.update(self.filter.report())
        return out


def _obstacle_arrays_single(obstacles: Sequence[Cylinder] | np.ndarray | None) -> np.ndarray:
    if obstacles is None or len(obstacles) == 0:
        return np.zeros((0, 3))
    if isinstance(obstacles, np.ndarray):
        return np.asarray(obstacles, dtype=float).reshape(-1, 3)
    return np.array([[c.x_m, c.y_m, c.radius_m] for c in obstacles], dtype=float)


class SingleDroneSBC:
    """The SBC for one drone that knows only its own state and the neighbors it heard.

    obstacles: the mission's cylinders (or an (O, 3) array of x, y, r); room_size_m (3,).
    solver as in `SafetyFilter` ("active-set" default; "osqp": one small warm-started OSQP
    problem); `infeasible_count` counts its infeasible QPs (relaxed or fallen back);
    control_dt_s: the period it is called at (the deadlock hold timer).
    """

    def __init__(
        self,
        room_size_m: Sequence[float],
        obstacles: Sequence[Cylinder] | np.ndarray | None = None,
        config: SBCConfig | None = None,
        *,
        params: QuadParams = CF21,
        gains: AttitudeGains | None = None,
        kp_per_s2: float = KP_POS_PER_S2,
        kd_per_s: float = KD_VEL_PER_S,
        solver: str = "active-set",
        control_dt_s: float = 0.01,
    ) -> None:
        self.config = config or SBCConfig()
        self.control_dt_s = control_dt_s  # for the deadlock hold timer
        self.room_size_m = np.asarray(room_size_m, dtype=float)
        self.obstacles = _obstacle_arrays_single(obstacles)
        self.params = params
        self.gains = gains or AttitudeGains()
        self.kp_per_s2 = kp_per_s2
        self.kd_per_s = kd_per_s
        self.filter = SafetyFilter(1, self.config, solver=solver)

    @property
    def infeasible_count(self) -> int:
        return self.filter.infeasible_count

    @property
    def last_feasible(self) -> bool:
        return bool(self.filter.last_feasible[0])

    def safe_acceleration(
        self, pos_m: np.ndarray, vel_mps: np.ndarray, goal: np.ndarray,
        neighbor_pos_m: np.ndarray | None = None, neighbor_vel_mps: np.ndarray | None = None,
    ) -> np.ndarray:
        """(3,) safe acceleration; neighbor_* (k, 3) world (any k; the K nearest in range are used)."""
        cfg = self.config
        pos = np.asarray(pos_m, dtype=float).reshape(1, 3)
        vel = np.asarray(vel_mps, dtype=float).reshape(1, 3)
        a_des = tracking_acceleration(pos, vel, np.asarray(goal, float).reshape(1, -1), kp_per_s2=self.kp_per_s2,
                                      kd_per_s=self.kd_per_s, max_error_m=cfg.max_tracking_error_m)
        k = cfg.neighbor_k
        nbr_pos = np.full((1, k, 3), 1e3)
        nbr_vel = np.zeros((1, k, 3))
        nbr_mask = np.zeros((1, k), dtype=bool)
        if neighbor_pos_m is not None and len(neighbor_pos_m):
            npos = np.asarray(neighbor_pos_m, dtype=float).reshape(-1, 3)
            nvel = np.zeros_like(npos) if neighbor_vel_mps is None else np.asarray(neighbor_vel_mps, float).reshape(-1, 3)
            dist = np.linalg.norm(npos - pos, axis=1)
            order = np.argsort(dist)[:k]
            nbr_pos[0, : len(order)] = npos[order]
            nbr_vel[0, : len(order)] = nvel[order]
            nbr_mask[0, : len(order)] = dist[order] <= cfg.sensing_range_m
        obs = self.obstacles
        obs_xy, obs_r, obs_mask = nearest_obstacles(
            pos[None], obs[None, :, :2], obs[None, :, 2], np.ones((1, len(obs)), dtype=bool), cfg
        )
        rows = all_rows(pos, vel, nbr_pos, nbr_vel, nbr_mask, obs_xy[0], obs_r[0], obs_mask[0], self.room_size_m, cfg)
        error = np.linalg.norm(np.asarray(goal, float)[0:3] - pos[0]).reshape(1)
        a_des = self.filter.resolve_deadlock(a_des, vel, error, self.control_dt_s)
        return self.filter.filter(a_des, *rows)[0]

    def thrusts(
        self, pos_m: np.ndarray, vel_mps: np.ndarray, rot: np.ndarray, omega_radps: np.ndarray,
        goal: np.ndarray, neighbor_pos_m: np.ndarray | None = None, neighbor_vel_mps: np.ndarray | None = None,
    ) -> np.ndarray:
        """(4,) normalised rotor thrusts; rot (3, 3) body->world, omega (3,) body, goal (13,)."""
        a = self.safe_acceleration(pos_m, vel_mps, goal, neighbor_pos_m, neighbor_vel_mps)
        return goal_to_thrusts(a, np.asarray(goal, float), np.asarray(rot, float), np.asarray(omega_radps, float),
                               vel_mps=np.asarray(vel_mps, float), params=self.params, gains=self.gains)

    def thrusts_from_state(
        self, state13: np.ndarray, goal13: np.ndarray,
        neighbor_pos_m: np.ndarray | None = None, neighbor_vel_mps: np.ndarray | None = None,
    ) -> np.ndarray:
        """(4,) from the estimator state per layout (p, v, quat xyzw, omega)."""
        from learn_hil.sim.dynamics import quat_xyzw_to_rotation

        s = np.asarray(state13, dtype=float)
        return self.thrusts(s[0:3], s[3:6], quat_xyzw_to_rotation(s[6:10]), s[10:13], goal13, neighbor_pos_m, neighbor_vel_mps)


def sbc_thrusts_single(
    sbc: SingleDroneSBC, state13: np.ndarray, goal13: np.ndarray,
    neighbor_pos_m: np.ndarray | None = None, neighbor_vel_mps: np.ndarray | None = None,
) -> tuple[np.ndarray, bool]:
    """One control step of one drone: (4,) thrusts and whether its QP was feasible."""
    thrust = sbc.thrusts_from_state(state13, goal13, neighbor_pos_m, neighbor_vel_mps)
    return thrust, sbc.last_feasible
