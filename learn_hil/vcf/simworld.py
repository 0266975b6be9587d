"""The real simulator behind the virtual fleet, and the onboard flight controllers on top of it.

`SimWorld` wraps one `learn_hil.sim.simulator.Simulator` world (W = 1). The simulator starts
every drone hovering at its trajectory start; the virtual fleet instead starts them parked on
their pads with motors off. A parked drone (motors off, or landing at the floor) is held at
rest at `PARK_Z_M` (the ground reaction the simulator has no model for: it would count any floor
touch as a crash). A drone whose motors stop in the air falls and crashes, as it should.

P2P broadcasts are the simulator's radio model (latency, loss from the mission). Its scheduler
offers a broadcast from every drone at every control step; each sender's own `learn.nbrHz`
(`broadcast_hz`) thins them to its own schedule with its own phase before they reach any table,
so the simulator's tables and the C core see the honoured rate. Every delivery (receiver, sender,
estimate of the sender) is captured and handed to the onboard controllers, so the C core's own
neighbor table is filled packet by packet (`CorePolicy.neighbor_update_batch`).

The policy runs at each drone's `learn.ctrlHz` (a divisor of the 100 Hz loop, rounded to whole
steps): between its steps the drone holds its last thrusts, as the firmware app holds the motor
setpoints between policy runs; ToF frames that arrive meanwhile are consumed at its next step.

Flight controllers (per drone, chosen by the `stabilizer.controller` param):
    6 LEARN: the C core (`CorePolicy.step_batch`, host build of the flying code).
    1 PID:   the SBC (barrier QP on what the drone heard) or plain tracking, batched.
"""

from __future__ import annotations

import logging

import numpy as np

from learn_hil import wire
from learn_hil.mission import Mission
from learn_hil.onboard import layout
from learn_hil.vcf.flight import FlightOut

log = logging.getLogger(__name__)
PARK_Z_M = 0.015  # body centre of a Crazyflie standing on the floor


class SimWorld:
    name = "sim"

    def __init__(self, mission: Mission, seed: int = 0, *, tof: bool = True, collisions: bool = True):
        from learn_hil.sim.dynamics import RigidBodyState
        from learn_hil.sim.radio import RadioConfig
        from learn_hil.sim.simulator import Simulator
        from learn_hil.trajectory import PiecewisePolynomial

        hover = {}
        for d in mission.fleet:  # the simulator's own goals are unused: the HL commander sets them
            c = np.zeros((1, 4, 8))
            c[0, :3, 0], c[0, 3, 0] = d.start_m, d.start_yaw_rad
            hover[d.id] = PiecewisePolynomial(c, np.array([1.0]))
        control_every = 2
        rs = mission.radio  # offered at every control step; thinned per sender (broadcast_hz)
        radio = RadioConfig(rate_hz=1.0 / (layout.SIM_DT_S * control_every), latency_s=rs.latency_s, loss=rs.loss)
        self.sim = Simulator(mission, seed=seed, dt_s=layout.SIM_DT_S, control_every=control_every,
                             radio=radio, tof=tof, collisions=collisions, trajectories=[hover])
        self.n = self.sim.n_drones
        self.ids = np.array([d.id for d in mission.fleet])
        self.params = self.sim.params
        self.u_hover = self.params.weight_n / (4.0 * self.params.max_rotor_thrust_n)
        starts = np.array([d.start_m for d in mission.fleet], dtype=float)
        starts[:, 2] = np.maximum(starts[:, 2], PARK_Z_M)
        yaws = np.array([d.start_yaw_rad for d in mission.fleet], dtype=float)
        self._rest = RigidBodyState.hovering
        st = self.sim.state
        rest = RigidBodyState.hovering(starts, yaws, self.params)
        for f in ("pos", "vel", "rot", "omega", "motor_sqrt", "thrust_n"):
            getattr(st, f)[:] = getattr(rest, f)
        self.sim._update_sensors(first=True)
        self.packets: list[tuple[np.ndarray, np.ndarray, np.ndarray, float]] = []
        self.broadcast_hz = np.full(self.n, float(rs.neighbor_rate_hz))  # learn.nbrHz per drone
        rng = np.random.default_rng(seed + 7)
        self._next_broadcast_s = rng.uniform(0.0, 1.0 / self.broadcast_hz)  # own phase per drone
        self._offered_s = -1.0
        self._keep = np.ones(self.n, dtype=bool)
        self.delivered = np.zeros(self.n, dtype=int)  # packets delivered per sender (all receivers)
        table = self.sim.radio.table
        original = table.receive

        def receive(mask, pos, vel, now_s):  # thin to each sender's rate; capture for the onboard tables
            mask = mask & self._senders_due(now_s)[None, :]
            self.delivered += np.count_nonzero(mask, axis=0)
            self.packets.append((mask.copy(), np.array(pos), np.array(vel), now_s))
            return original(mask, pos, vel, now_s)

        table.receive = receive
        self.parked = np.ones(self.n, dtype=bool)

    # --- world interface used by the loop ------------------------------------------------------
    @property
    def pos(self) -> np.ndarray:
        return self.sim.pos[0]

    @property
    def tof_mm(self) -> np.ndarray:
        return self.sim.tof_mm[0]

    @property
    def tof_new(self) -> np.ndarray:
        return self.sim.tof_new[0]

    def estimate(self) -> np.ndarray:
        return self.sim.estimate()[0]

    def collisions(self) -> dict[str, list[int]]:
        c = self.sim.contacts
        return {"quad_quad": c.qq_collisions[0].tolist(), "quad_obstacle": c.qo_collisions[0].tolist(),
                "crashed": c.crashed[0].astype(int).tolist()}

    def _senders_due(self, now_s: float) -> np.ndarray:
        """(N,) senders whose own broadcast schedule (broadcast_hz, own phase) is due at now_s."""
        if now_s != self._offered_s:  # once per offered broadcast (latency shifts all alike)
            self._offered_s = now_s
            period = 1.0 / np.maximum(self.broadcast_hz, 1e-3)
            late = now_s + 1e-9 - self._next_broadcast_s
            self._keep = late >= 0
            self._next_broadcast_s[self._keep] += period[self._keep] * (np.floor(late[self._keep]
                                                                                  / period[self._keep]) + 1.0)
        return self._keep

    def take_packets(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, float]]:
        out, self.packets = self.packets, []
        return out

    def step(self, thrust: np.ndarray, motors_on: np.ndarray, goals: np.ndarray) -> None:
        st = self.sim.state
        z, vz = st.pos[:, 2], st.vel[:, 2]
        gz, gvz = goals[:, 2], goals[:, 5]
        touch = (motors_on & (z <= PARK_Z_M + 0.005) & (vz <= 0.05) & (gvz <= 0.0)
                 & ((gz <= PARK_Z_M + 0.02) | (gvz < 0.0)))  # landing onto the floor
        park = (~motors_on & (z <= PARK_Z_M + 0.03) & (np.abs(vz) < 1.0)) | touch
        park |= self.parked & ~motors_on
        cmd = np.array(thrust, dtype=float)
        if park.any():
            idx = np.flatnonzero(park)
            p = st.pos[idx].copy()
            p[:, 2] = PARK_Z_M
            yaw = np.arctan2(st.rot[idx, 1, 0], st.rot[idx, 0, 0])
            rest = self._rest(p, yaw, self.params)
            for f in ("pos", "vel", "rot", "omega", "motor_sqrt", "thrust_n"):
                getattr(st, f)[idx] = getattr(rest, f)
            cmd[idx] = self.u_hover  # stands in for the floor's reaction force
        self.parked = park
        self.sim.step(cmd[None])


class OnboardFlight:
    """Per-drone controllers on the simulator: C core (LEARN) or SBC / tracking (classic)."""

    def __init__(self, world: SimWorld, mission: Mission, classic: str, policy):
        from learn_hil.control import AttitudeGains, SafetyFilter, SBCConfig

        self.world = world
        self.n = world.n
        self.policy = policy  # CorePolicy or None
        self.classic = classic  # "sbc" or "tracking"
        self.name = "learn" if policy is not None else classic
        self.policy_hash = policy.policy_hash if policy is not None else None
        self.policy_hash_int = int(policy.policy_hash, 16) if policy is not None else 0
        self.gains = AttitudeGains()
        self.sbc_config = SBCConfig()
        self.filter = SafetyFilter(self.n, self.sbc_config) if classic == "sbc" else None
        self.obstacles = np.array([[c.x_m, c.y_m, c.radius_m] for c in _cylinders(world)],
                                  dtype=float).reshape(-1, 3)
        self.room = np.asarray(mission.world.room_size_m, dtype=float)
        self.out = FlightOut.empty(self.n)
        self._tof_ms = np.full(self.n, -1e9)
        self.controller_codes = np.full(self.n, wire.CONTROLLER_LEARN if policy is not None else wire.CONTROLLER_PID)
        self._params_seen: list[tuple] = [()] * self.n
        self.policy_every = np.ones(self.n, dtype=int)  # learn.ctrlHz as whole 100 Hz loop steps
        self._tof_pending = np.zeros(self.n, dtype=bool)  # frames not yet consumed by the policy
        self._learn_thrust = np.zeros((self.n, 4))
        self._loop_hz = 1.0 / (world.sim.dt_s * world.sim.control_every)
        if policy is not None:
            for i, ident in enumerate(world.ids):
                policy.set_self_id(i, int(ident))

    def sync_params(self, drones) -> None:
        """Mirror the app params of each drone into its C core context."""
        for i, d in enumerate(drones):
            p = d.params
            key = (p["learn.thrustOff"], p["learn.ablateNbr"], p["learn.tofAlpha"], p["learn.staleMs"])
            ctrl_hz, nbr_hz = p["learn.ctrlHz"], p["learn.nbrHz"]
            self.policy_every[i] = max(1, round(self._loop_hz / ctrl_hz)) if ctrl_hz > 0 else 1
            self.world.broadcast_hz[i] = min(float(nbr_hz), self._loop_hz) if nbr_hz > 0 else self._loop_hz
            # the app's controller flies when selected and enabled; anything else is the classic one
            on = p["stabilizer.controller"] == wire.CONTROLLER_LEARN and p["learn.enable"] != 0
            self.controller_codes[i] = wire.CONTROLLER_LEARN if on else wire.CONTROLLER_PID
            if self.policy is not None and key != self._params_seen[i]:
                alpha = key[2] if 0.0 < key[2] <= 1.0 else 1.0
                self.policy.set_params(i, thrust_offset=key[0], ablate_neighbors=bool(key[1]),
                                       tof_alpha=alpha, stale_ms=int(key[3]))
                self._params_seen[i] = key

    def act(self, loop, est: np.ndarray, t_ms: int) -> FlightOut:
        self.sync_params(loop.drones)
        world = self.world
        out = self.out
        tof_new = world.tof_new.copy()
        self._tof_ms[tof_new] = t_ms
        out.tof_mm[:] = world.tof_mm
        out.tof_age_ms[:] = np.clip(t_ms - self._tof_ms, 0, 65535)
        packets = world.take_packets()
        use_learn = (self.controller_codes == wire.CONTROLLER_LEARN) & (self.policy is not None)
        if self.policy is not None:
            for mask, pos, vel, now_s in packets:
                self._deliver(mask, pos, vel, int(round(now_s * 1000)))
            self._step_policy(loop.tick, est, loop.goals, t_ms, tof_new)
        if not use_learn.all():
            classic = self._classic(est, loop.goals)
            rows = ~use_learn
            out.thrust[rows] = classic[rows]
            out.attention[rows] = 0.0
            out.mode[rows] = wire.MODE_CLASSIC
            if self.policy is None:
                out.neighbor_obs[:] = world.sim.neighbor_obs[0]
                out.nbr_count[:] = world.sim.neighbor_count[0]
        return out

    def _deliver(self, mask: np.ndarray, pos: np.ndarray, vel: np.ndarray, now_ms: int) -> None:
        """P2P packets (receiver r heard sender slot s) into the C core's neighbor tables."""
        rs, ss = np.nonzero(mask)
        if len(rs):
            self.policy.neighbor_update_batch(rs, self.world.ids[ss], pos[rs, ss], vel[rs, ss], now_ms)

    def _step_policy(self, tick: int, est: np.ndarray, goals: np.ndarray, t_ms: int, tof_new: np.ndarray) -> None:
        """The C core for the drones whose learn.ctrlHz step is due; the others hold their thrusts."""
        pol, out, world = self.policy, self.out, self.world
        self._tof_pending |= tof_new
        due = tick % self.policy_every == 0
        if due.all():  # the usual case: every drone at the loop rate, one C call
            thrust, att, nbr, modes = pol.step_batch(est, goals, t_ms, tof_mm=world.tof_mm,
                                                     tof_new=self._tof_pending)
            self._learn_thrust[:] = thrust
            out.attention[:] = att
            out.neighbor_obs[:] = nbr
            out.mode[:] = modes
        else:
            for i in np.flatnonzero(due).tolist():
                if self._tof_pending[i]:
                    pol.set_tof_frame(i, world.tof_mm[i])
                thrust, att, nbr = pol.step(i, est[i], goals[i], t_ms)
                self._learn_thrust[i] = thrust
                out.attention[i] = att
                out.neighbor_obs[i] = nbr
                out.mode[i] = pol.last_mode
        self._tof_pending &= ~due
        out.thrust[:] = self._learn_thrust
        out.nbr_count[:] = [pol.neighbor_count(i) for i in range(self.n)]

    def _classic(self, est: np.ndarray, goals: np.ndarray) -> np.ndarray:
        from learn_hil.control.sbc import all_rows, nearest_obstacles
        from learn_hil.control.tracking import goal_to_thrusts, tracking_acceleration
        from learn_hil.sim.dynamics import quat_xyzw_to_rotation

        pos, vel = est[:, 0:3], est[:, 3:6]
        rot = quat_xyzw_to_rotation(est[:, 6:10])
        a = tracking_acceleration(pos, vel, goals)
        if self.filter is not None:
            cfg = self.sbc_config
            nbr_pos, nbr_vel, nbr_mask = self._heard_neighbors(pos, cfg.neighbor_k, cfg.sensing_range_m)
            o = self.obstacles
            oxy, orad, omask = nearest_obstacles(pos[None], o[None, :, :2], o[None, :, 2],
                                                 np.ones((1, len(o)), dtype=bool), cfg)
            rows = all_rows(pos, vel, nbr_pos, nbr_vel, nbr_mask, oxy[0], orad[0], omask[0],
                            np.broadcast_to(self.room, (self.n, 3)), cfg)
            active = rows[3].copy()
            active[:, cfg.neighbor_k + cfg.max_obstacles + 4] = False  # the floor: drones land on it
            a = self.filter.filter(a, rows[0], rows[1], rows[2], active)
        return goal_to_thrusts(a, goals, rot, est[:, 10:13], vel_mps=vel, params=self.world.params,
                               gains=self.gains)

    def _heard_neighbors(self, pos: np.ndarray, k: int, range_m: float):
        """Each drone's K nearest entries of its own (radio-fed) neighbor table."""
        table = self.world.sim.radio.table
        d = np.linalg.norm(table.pos - pos[:, None, :], axis=-1)
        d = np.where(table.valid, d, np.inf)
        kk = min(k, d.shape[1])
        idx = np.argsort(d, axis=1)[:, :kk]
        near = np.take_along_axis(d, idx, axis=1)
        nbr_pos = np.full((self.n, k, 3), 1e3)
        nbr_vel = np.zeros((self.n, k, 3))
        mask = np.zeros((self.n, k), dtype=bool)
        rows = np.arange(self.n)[:, None]
        nbr_pos[:, :kk] = table.pos[rows, idx]
        nbr_vel[:, :kk] = table.vel[rows, idx]
        mask[:, :kk] = near <= range_m
        return nbr_pos, nbr_vel, mask


def _cylinders(world: SimWorld):
    obs = world.sim.obstacles
    xy, r, mask = obs["xy"][0], obs["r"][0], obs["mask"][0]
    from learn_hil.mission import Cylinder

    return [Cylinder(float(x), float(y), float(rr)) for (x, y), rr, m in zip(xy, r, mask, strict=True) if m]


def make_sim_world(mission: Mission, controller: str, seed: int, *, tof: bool = True, collisions: bool = True):
    """(world, flight) for controller auto | learn | sbc | tracking."""
    world = SimWorld(mission, seed, tof=tof, collisions=collisions)
    policy = None
    if controller in ("auto", "learn"):
        from learn_hil.policy.checkpoint import default_checkpoint_path

        ckpt = mission.policy.checkpoint or default_checkpoint_path()
        if controller == "learn" or (ckpt is not None and mission.policy.controller == "learn"):
            from learn_hil.onboard.ccore import CorePolicy

            policy = CorePolicy(world.n, ckpt)
    classic = "tracking" if controller == "tracking" else "sbc"
    return world, OnboardFlight(world, mission, classic, policy)
