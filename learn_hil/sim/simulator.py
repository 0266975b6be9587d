"""The multi-quadrotor simulator: W independent worlds x N drones, seeded.

State and sensors are numpy arrays; the per-step inner loops (physics sub-steps, collisions,
ToF frames, estimator rows, neighbor tables, goals) are compiled kernels (`learn_hil/native`),
each called once per control step for the whole batch.

One `step(thrust_normalized)` is one control step: the four normalised rotor commands (W, N, 4)
are held for `control_every` physics steps of `dt_s`; then collisions are resolved, and the
sensors the drone sees are updated at the new time: noisy state estimate, goal (min-snap at t),
ToF frames (15 Hz, per-drone phase, held between frames) and the radio/neighbor tables.

Time t_s = 0 is the start of every trajectory (the first point: start x, y at take-off height);
each drone starts there hovering, level, at its start yaw, motors at hover thrust (there is no
take-off phase in simulation). After the trajectory ends the goal holds its final point.
"""

from __future__ import annotations

import math

import numpy as np

from learn_hil import native
from learn_hil.errors import SimulationError
from learn_hil.mission import Mission
from learn_hil.onboard import layout
from learn_hil.onboard.observation import tof_mm_to_m
from learn_hil.sim import tof as tof_mod
from learn_hil.sim.collisions import Collisions
from learn_hil.sim.dynamics import Dynamics, OUThrustNoise, RigidBodyState
from learn_hil.sim.params import CF21, TOF_NOISE_M, QuadParams
from learn_hil.sim.radio import Radio, RadioConfig
from learn_hil.sim.world import obstacle_arrays

CONTROL_EVERY = 2  # physics steps of dt_s per control step (the default)


def plan_worlds(missions: list[Mission]) -> list[dict]:
    """The min-snap trajectories of every world's fleet, as `Simulator(trajectories=...)` takes them."""
    from learn_hil.trajectory import plan_mission

    return [plan_mission(m) for m in missions]


def fleet_duration_s(missions: list[Mission], trajectories: list[dict]) -> float:
    """The longest trajectory of all worlds' fleets (`Simulator.trajectory_duration_s`)."""
    return float(max(trajectories[k][d.id].total_duration_s for k, m in enumerate(missions) for d in m.fleet))


class Simulator:
    """Vectorised simulator; see the module docstring and TEAM.md for the attribute contract.

    Attributes (numpy float64 unless stated): t_s; pos, vel (W, N, 3) world; rot (W, N, 3, 3)
    body -> world; omega (W, N, 3) body; thrust_actual (W, N, 4) N; goal (W, N, 13);
    tof_mm (W, N, 32) int16; tof_new (W, N) bool; neighbor_obs (W, N, 12) float32;
    neighbor_new (W, N) bool; obstacles dict of xy (W, O, 2), r (W, O), mask (W, O);
    room_size_m (W, 3); qq_collisions, qo_collisions (W, N) int; collided (W, N) bool.
    """

    def __init__(self, missions: list[Mission] | Mission, *, seed: int = 0, dt_s: float = layout.SIM_DT_S,
                 control_every: int = CONTROL_EVERY, radio: RadioConfig | None = None, noise: bool = True,
                 tof: bool = True, collisions: bool = True, params: QuadParams = CF21,
                 trajectories: list[dict] | None = None):
        from learn_hil.trajectory import TrajectoryBatch

        self.missions = [missions] if isinstance(missions, Mission) else list(missions)
        if not self.missions:
            raise SimulationError("Simulator needs at least one mission")
        counts = {len(m.fleet) for m in self.missions}
        if len(counts) != 1:
            raise SimulationError(f"all worlds must have the same drone count, got {sorted(counts)}")
        if control_every < 1:
            raise SimulationError(f"control_every must be >= 1, got {control_every}")
        self.n_worlds, self.n_drones = len(self.missions), counts.pop()
        if self.n_drones == 0:
            raise SimulationError(f"mission {self.missions[0].name!r} has no drones")
        self.params = params
        self.dt_s = float(dt_s)
        self.control_every = int(control_every)
        self.control_dt_s = self.dt_s * self.control_every
        self.noise = bool(noise)
        self.tof_enabled = bool(tof)
        self.collisions_enabled = bool(collisions)
        self.seed = seed
        self.rng = np.random.default_rng(seed)  # collisions, radio (and their schedules)
        # independent streams for the noise drawn in bulk (thrust, estimator, ToF), from the same seed
        streams = np.random.SeedSequence(seed).spawn(3)
        self._thrust_rng, self._est_rng, self._tof_rng = (np.random.default_rng(x) for x in streams)
        w, n = self.n_worlds, self.n_drones
        self.drone_ids = np.array([[d.id for d in m.fleet] for m in self.missions])
        # trajectories, flattened world-major
        if trajectories is None:
            trajectories = plan_worlds(self.missions)
        self.trajectories = trajectories
        trajs = [trajectories[k][d.id] for k, m in enumerate(self.missions) for d in m.fleet]
        self.trajectory_batch = TrajectoryBatch.stack(trajs)
        self.trajectory_duration_s = fleet_duration_s(self.missions, trajectories)
        self._goals = GoalCache(self.trajectory_batch, self.dt_s * self.control_every)
        # a yaw polynomial anywhere (derivative-major rows, yaw the 4th axis): the radio then builds the neighbor
        # observations in the drones' heading frames; at yaw 0 everywhere that is the world frame, skipped
        self._yawed = bool(self.trajectory_batch.dcoeffs[:, :, 3::4].any())
        # world
        self.room_size_m = np.array([m.world.room_size_m for m in self.missions], dtype=float)
        xy, r, mask = obstacle_arrays(self.missions)
        self.obstacles = {"xy": xy, "r": r, "mask": mask}
        self._tof_xy = np.ascontiguousarray(xy, dtype=float)
        self._tof_r2 = np.where(mask, r * r, -np.inf)  # (W, O), -inf: no slot
        self._half_room = np.ascontiguousarray(self.room_size_m[:, :2] / 2)
        self._world_of = np.repeat(np.arange(w), n)  # flat drone -> world
        # state
        self.t_s = 0.0
        self.control_step_count = 0
        goal0 = self.trajectory_batch.goal(np.zeros(w * n))
        self.state = RigidBodyState.hovering(goal0[:, 0:3], goal0[:, 12], params)
        self.dynamics = Dynamics(params, self.dt_s)
        self._thrust_noise = OUThrustNoise(self.dynamics, self._thrust_rng)
        self._est_noise = EstimatorNoise(params, w * n, self._est_rng)
        self._tof_noise = NoisePool(self._tof_rng, (layout.TOF_DIM,), TOF_NOISE_M)
        self.contacts = Collisions(w, n, xy, r, mask, self.room_size_m, params)
        if radio is None:
            rs = self.missions[0].radio
            radio = RadioConfig(rate_hz=rs.neighbor_rate_hz, latency_s=rs.latency_s, loss=rs.loss)
        self.radio_config = radio
        self.radio = Radio(w, n, self.drone_ids, radio, self.rng)
        self.tof_period_s = 1.0 / layout.TOF_RATE_HZ
        self._tof_next_s = self.rng.uniform(0.0, self.tof_period_s, size=w * n)
        self._tof_next_s[:] = 0.0 if not self.tof_enabled else self._tof_next_s
        self._tof_next_min = -np.inf
        self.tof_mm = np.full((w, n, layout.TOF_DIM), int(layout.TOF_MAX_RANGE_M * 1000), dtype=np.int16)
        self.tof_new = np.zeros((w, n), dtype=bool)
        self.last_command = np.full((w, n, 4), params.weight_n / (4 * params.max_rotor_thrust_n))
        self._update_sensors(first=True)

    # --- state views -----------------------------------------------------------------------
    @property
    def pos(self) -> np.ndarray:
        return self.state.pos.reshape(self.n_worlds, self.n_drones, 3)

    @property
    def vel(self) -> np.ndarray:
        return self.state.vel.reshape(self.n_worlds, self.n_drones, 3)

    @property
    def rot(self) -> np.ndarray:
        return self.state.rot.reshape(self.n_worlds, self.n_drones, 3, 3)

    @property
    def omega(self) -> np.ndarray:
        return self.state.omega.reshape(self.n_worlds, self.n_drones, 3)

    @property
    def thrust_actual(self) -> np.ndarray:
        return self.state.thrust_n.reshape(self.n_worlds, self.n_drones, 4)

    @property
    def qq_collisions(self) -> np.ndarray:
        return self.contacts.qq_collisions

    @property
    def qo_collisions(self) -> np.ndarray:
        return self.contacts.qo_collisions

    @property
    def collided(self) -> np.ndarray:
        return self.contacts.collided

    @property
    def shape(self) -> tuple[int, int]:
        return self.n_worlds, self.n_drones

    # --- stepping --------------------------------------------------------------------------
    def step(self, thrust_normalized: np.ndarray) -> None:
        """Advance one control step with rotor commands (W, N, 4) in [0, 1] (clipped)."""
        cmd = np.asarray(thrust_normalized, dtype=float)
        if cmd.shape != (self.n_worlds, self.n_drones, 4):
            raise SimulationError(f"thrust_normalized must have shape {(self.n_worlds, self.n_drones, 4)}, "
                                  f"got {cmd.shape}")
        if not math.isfinite(cmd.sum()) and not np.all(np.isfinite(cmd)):  # (the sum may overflow)
            raise SimulationError("thrust_normalized contains NaN or inf")
        cmd = np.maximum(cmd, 0.0)
        np.minimum(cmd, 1.0, out=cmd)
        self.last_command = cmd
        sqrt_cmd = np.sqrt(cmd).reshape(-1, 4)
        k = self.control_every
        factor = self._thrust_noise.take(self.state, k) if self.noise else None
        self.dynamics.advance(self.state, sqrt_cmd, k, factor)
        self.control_step_count += 1
        self.t_s = self.control_step_count * self.control_dt_s
        if self.collisions_enabled:
            self.contacts.apply(self.state, self.rng, self.control_dt_s)
        self._update_sensors()

    def _update_sensors(self, first: bool = False) -> None:
        w, n = self.n_worlds, self.n_drones
        st = self.state
        est = np.empty((w * n, layout.STATE_DIM))  # a new array each step (callers may keep the last)
        pos, vel, rot, omega, _, _ = st.pointers()
        noise = self._est_noise.take() if self.noise else None
        native.kernels().simEstimate(w * n, pos, vel, rot, omega, native.ptr(noise), native.ptr(est))
        self._estimate = est.reshape(w, n, layout.STATE_DIM)
        self.goal = self._goals.at(self.control_step_count).reshape(w, n, layout.GOAL_DIM)
        if self.tof_enabled:
            self._update_tof(first)
        est_pos = np.ascontiguousarray(self._estimate[..., 0:3])  # (once: the radio's kernels take them twice)
        est_vel = np.ascontiguousarray(self._estimate[..., 3:6])
        self.neighbor_new = self.radio.update(self.t_s, est_pos, est_vel, self.goal[..., 12] if self._yawed else None)
        if first:
            self.neighbor_new[:] = True

    def _update_tof(self, first: bool) -> None:
        if not first and self._tof_next_min > self.t_s + 1e-9:  # nobody's 15 Hz frame is due
            self.tof_new = np.zeros((self.n_worlds, self.n_drones), dtype=bool)
            return
        due = self._tof_next_s <= self.t_s + 1e-9
        if first:
            due[:] = True
        self.tof_new = due.reshape(self.n_worlds, self.n_drones)
        idx = np.flatnonzero(due)
        if not first:
            late = self.t_s + 1e-9 - self._tof_next_s[idx]
            self._tof_next_s[idx] += self.tof_period_s * (np.floor(late / self.tof_period_s) + 1.0)
        self._tof_next_min = float(self._tof_next_s.min())
        if idx.size:
            self.cast_tof(idx)

    def cast_tof(self, idx: np.ndarray) -> None:
        """Fresh ToF frames (int16 mm, noise on when enabled) into the rows `idx` (flat drone
        indices) of `tof_mm`: `tof.cast_rays_in_worlds` + noise + `tof.quantize_mm` in one compiled pass."""
        idx = np.ascontiguousarray(idx, dtype=np.int64)
        noise = self._tof_noise.take(len(idx)) if self.noise else None
        pos, _, rot, _, _, _ = self.state.pointers()
        native.kernels().simTofFrames(
            len(idx), native.ptr(idx), self.n_drones, self._tof_xy.shape[1], pos, rot, native.ptr(self._tof_xy),
            native.ptr(self._tof_r2), native.ptr(self._half_room), native.ptr(tof_mod.RAY_COS_SIN),
            len(tof_mod.RAY_COS_SIN), layout.TOF_MAX_RANGE_M, native.ptr(noise), native.ptr(self.tof_mm))

    # --- what the drones see ---------------------------------------------------------------
    def estimate(self) -> np.ndarray:
        """(W, N, 13) noisy estimator state per layout: p, v, quaternion xyzw, omega (this control step)."""
        return self._estimate

    @property
    def neighbor_obs(self) -> np.ndarray:
        return self.radio.obs

    @property
    def neighbor_count(self) -> np.ndarray:
        return self.radio.count

    @property
    def neighbor_heading_rad(self) -> np.ndarray:
        """(W, N) the heading (goal yaw) `neighbor_obs` of each drone is expressed in."""
        return self.radio.obs_heading_rad

    def tof_m(self) -> np.ndarray:
        """(W, N, 32) float32 ToF ranges in metres: the onboard conversion, so sim and drone agree."""
        return tof_mm_to_m(self.tof_mm)

    def observe(self) -> dict[str, np.ndarray | float]:
        """What the drones see at this control step.

        estimate (W, N, 13), goal (W, N, 13), tof_mm (W, N, 32) int16, tof_m (W, N, 32) float32,
        tof_new (W, N) bool, neighbor_obs (W, N, 12) float32, neighbor_new (W, N) bool, t_s float.
        """
        return {
            "estimate": self._estimate, "goal": self.goal, "tof_mm": self.tof_mm, "tof_m": self.tof_m(),
            "tof_new": self.tof_new, "neighbor_obs": self.neighbor_obs, "neighbor_new": self.neighbor_new,
            "t_s": self.t_s,
        }


class NoisePool:
    """Gaussian noise N(0, sigma^2) of a fixed row shape, drawn in large blocks, handed out in order."""

    def __init__(self, rng: np.random.Generator, row_shape: tuple[int, ...], sigma: float, block_rows: int = 2048):
        self.rng, self.row_shape, self.sigma, self.block_rows = rng, tuple(row_shape), float(sigma), int(block_rows)
        self._pool = np.empty((0,) + self.row_shape)
        self._next = 0

    def take(self, n_rows: int) -> np.ndarray:
        """(n_rows, *row_shape) fresh noise."""
        if self._next + n_rows > len(self._pool):
            shape = (max(self.block_rows, n_rows),) + self.row_shape
            self._pool = self.rng.standard_normal(shape, dtype=np.float32) * np.float64(self.sigma)
            self._next = 0
        k = self._next
        self._next += n_rows
        return self._pool[k:self._next]


class EstimatorNoise:
    """Estimator noise of M drones for many control steps at once: rows (M, 9) of position,
    velocity and gyro noise (the quaternion is noise-free), float64, C-contiguous."""

    def __init__(self, params: QuadParams, m: int, rng: np.random.Generator, block_steps: int = 64):
        self.m, self.rng, self.block_steps = m, rng, int(block_steps)
        self.sigma = np.array([params.pos_noise_m] * 3 + [params.vel_noise_mps] * 3 + [params.gyro_noise_radps] * 3)
        self._block = np.empty((0, m, 9))
        self._next = 0

    def take(self) -> np.ndarray:
        if self._next >= len(self._block):
            self._block = self.rng.standard_normal((self.block_steps, self.m, 9), dtype=np.float32) * self.sigma
            self._next = 0
        self._next += 1
        return self._block[self._next - 1]


class GoalCache:
    """Goals of every trajectory at control steps k (t = k * control_dt), evaluated in chunks of
    `chunk` steps with one `TrajectoryBatch.evaluate(shared_times=True)` call (the same
    coefficients, local times and flat-output map as `TrajectoryBatch.goal`). After every
    trajectory ended the final goal is returned.
    """

    def __init__(self, batch, control_dt_s: float, chunk: int | None = None):
        self.batch = batch
        self.control_dt_s = control_dt_s
        m = len(batch.total_s)
        if chunk is None:  # ~16k goals per chunk: the Python overhead is spread over many steps
            chunk = max(1, min(64, 16384 // m))
        self.chunk = int(chunk)
        self.m = m
        self.end_step = int(np.ceil(np.max(batch.total_s) / control_dt_s)) + 1
        self.final = batch.goal(batch.total_s.copy())
        self._first = -1
        self._block = None

    def at(self, k: int) -> np.ndarray:
        """(M, 13) goals at control step k."""
        if k >= self.end_step:
            return self.final
        if self._block is None or not self._first <= k < self._first + self.chunk:
            self._first = k
            self._block = self.evaluate((k + np.arange(self.chunk)) * self.control_dt_s)
        return self._block[k - self._first]

    def evaluate(self, t_s: np.ndarray) -> np.ndarray:
        """Goals at the times t_s (C,) of every trajectory: (C, M, 13) (= TrajectoryBatch.goal per row)."""
        return self.batch.evaluate(t_s, shared_times=True)
