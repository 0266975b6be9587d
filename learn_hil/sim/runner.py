"""Closed-loop runs: a controller flies a batch of worlds in the simulator, as fast as it can.

Episode length: the longest trajectory of the batch plus `settle_s` (default 5 s) so that late
quads can still arrive, unless `duration_s` is given (the paper's training horizon is 15 s; its
benchmark trajectories at 0.5 m/s over ~7 m last ~14 s, so 15 s would cut them off).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from learn_hil.errors import SimulationError
from learn_hil.mission import Mission
from learn_hil.sim.metrics import flight_metrics, traversability
from learn_hil.sim.simulator import Simulator

DEFAULT_SETTLE_S = 5.0


class Controller(Protocol):
    name: str

    def reset(self, sim: Simulator) -> None: ...

    def act(self, sim: Simulator) -> np.ndarray: ...  # (W, N, 4) normalised rotor thrusts in [0, 1]


@dataclass
class RunResult:
    """Traces of one closed-loop batch, sampled every control step (T samples incl. t = 0).

    t_s (T,); pos (W, N, T, 3); vel (W, N, T, 3); thrust (W, N, T-1, 4) commands;
    goal_final (W, N, 3); qq_collisions, qo_collisions, wall_collisions (W, N) counts;
    crashed (W, N) bool; qq_pair_collisions (W, N, N); metrics (the paper's columns).
    """

    controller: str
    t_s: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    thrust: np.ndarray
    goal_final: np.ndarray
    qq_collisions: np.ndarray
    qo_collisions: np.ndarray
    wall_collisions: np.ndarray
    crashed: np.ndarray
    qq_pair_collisions: np.ndarray
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)


def run_closed_loop(missions: list[Mission] | Mission, controller: Controller, *, seed: int = 0,
                    duration_s: float | None = None, settle_s: float = DEFAULT_SETTLE_S,
                    sim: Simulator | None = None, with_traversability: bool = True, **sim_kwargs) -> RunResult:
    """Fly `controller` in one batch of worlds (one per mission) and measure the paper's metrics."""
    if sim is None:
        sim = Simulator(missions, seed=seed, **sim_kwargs)
    duration = sim.trajectory_duration_s + settle_s if duration_s is None else float(duration_s)
    if not duration > 0:
        raise SimulationError(f"duration_s must be > 0, got {duration}")
    n_steps = int(round(duration / sim.control_dt_s))
    w, n = sim.shape
    pos = np.empty((n_steps + 1, w, n, 3))
    vel = np.empty((n_steps + 1, w, n, 3))
    thrust = np.empty((n_steps, w, n, 4))
    pos[0], vel[0] = sim.pos, sim.vel
    controller.reset(sim)
    for k in range(n_steps):
        u = np.asarray(controller.act(sim), dtype=float)
        sim.step(u)
        thrust[k] = sim.last_command
        pos[k + 1], vel[k + 1] = sim.pos, sim.vel
    pos_t = np.ascontiguousarray(pos.transpose(1, 2, 0, 3))
    vel_t = np.ascontiguousarray(vel.transpose(1, 2, 0, 3))
    goal_final = sim.trajectory_batch.goal(sim.trajectory_batch.total_s.copy())[:, 0:3].reshape(w, n, 3)
    c = sim.contacts
    trav = None
    if with_traversability:
        xy, r, mask = sim.obstacles["xy"], sim.obstacles["r"], sim.obstacles["mask"]
        trav = np.array([traversability(xy[k][mask[k]], r[k][mask[k]], sim.room_size_m[k], n, seed=seed + k)
                         for k in range(w)])
    metrics = flight_metrics(pos_t, goal_final, c.qq_collisions, c.qo_collisions, sim.control_dt_s,
                             other_collided=(c.wall_collisions > 0) | c.crashed, traversability=trav)
    info = {"duration_s": duration, "control_steps": n_steps, "worlds": w, "drones": n,
            "trajectory_duration_s": sim.trajectory_duration_s}
    infeasible = getattr(controller, "infeasible_count", None)
    if infeasible is not None:
        info["qp_infeasible"] = int(infeasible)
    return RunResult(controller=getattr(controller, "name", type(controller).__name__),
                     t_s=np.arange(n_steps + 1) * sim.control_dt_s, pos=pos_t, vel=vel_t,
                     thrust=np.ascontiguousarray(thrust.transpose(1, 2, 0, 3)), goal_final=goal_final,
                     qq_collisions=c.qq_collisions.copy(), qo_collisions=c.qo_collisions.copy(),
                     wall_collisions=c.wall_collisions.copy(), crashed=c.crashed.copy(),
                     qq_pair_collisions=c.qq_pair_collisions.copy(), metrics=metrics, info=info)
