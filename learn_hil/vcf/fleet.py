"""`VirtualFleet`: one CRTP-over-UDP server per drone in front of one real-time world.

    with VirtualFleet(mission) as fleet:
        fleet.uris            # ['udp://127.0.0.1:19850', ...], in mission fleet order
        fleet.inject(0, "latency", ms=50)

Threads: one protocol thread serves every socket (`server.CrtpServer`); one world thread runs
the onboard loop at 100 Hz (`loop.OnboardLoop`). They share only lock-free deques and small
per-drone locks, so a slow world step never delays a reply by more than a GIL switch.
"""

from __future__ import annotations

import logging

import numpy as np

from learn_hil import wire
from learn_hil.errors import FleetError
from learn_hil.mission import Mission
from learn_hil.vcf.drone import VirtualDrone
from learn_hil.vcf.faults import FAULTS
from learn_hil.vcf.loop import OnboardLoop
from learn_hil.vcf.server import CrtpServer

log = logging.getLogger(__name__)
CONTROLLERS = ("auto", "learn", "sbc", "tracking", "kinematic")


class VirtualFleet:
    """One virtual Crazyflie per mission drone, in mission fleet order, on base_port + i.

    controller: "auto" (the C-core LEARN policy when a trained policy exists, else the SBC),
    "learn", "sbc", "tracking", or "kinematic" (no dynamics: drones sit on their goal).
    world: "auto" (the real simulator; the kinematic stand-in only if it cannot be imported),
    "sim" (the simulator or an error) or "kinematic". faults: {drone index: {"fault": name, **kw}} applied at start (see inject).
    start=False builds everything without starting the threads (then call `loop.step()`).
    """

    def __init__(self, mission: Mission, *, base_port: int = 19850, host: str = "127.0.0.1",
                 controller: str = "auto", faults: dict[int, dict] | None = None, seed: int = 0,
                 world: str = "auto", start: bool = True):
        if controller not in CONTROLLERS:
            raise FleetError(f"controller={controller!r}: expected one of {', '.join(CONTROLLERS)}")
        if not mission.fleet:
            raise FleetError(f"mission {mission.name!r} has no drones")
        self.mission = mission
        self.host = host
        self.base_port = base_port
        n = len(mission.fleet)
        starts = np.array([d.start_m for d in mission.fleet], dtype=float)
        yaws = np.array([d.start_yaw_rad for d in mission.fleet], dtype=float)
        self.world, self.flight = _make_world(mission, starts, yaws, controller, world, seed)
        self.controller = self.flight.name
        policy_hash = int(getattr(self.flight, "policy_hash_int", 0))
        default_ctrl = wire.CONTROLLER_LEARN if self.flight.name == "learn" else wire.CONTROLLER_PID
        self.drones = [VirtualDrone(i, d.id, d.name, policy_hash=policy_hash, controller=default_ctrl,
                                    seed=seed * 1000 + i) for i, d in enumerate(mission.fleet)]
        self.ports = [base_port + i for i in range(n)]
        self.server = CrtpServer(self.drones, self.ports, host)
        self.loop = OnboardLoop(self.drones, self.world, self.flight)
        for i, spec in (faults or {}).items():
            spec = dict(spec)
            self.inject(i, spec.pop("fault"), **spec)
        self._started = False
        if start:
            self.start()

    @property
    def uris(self) -> list[str]:
        return [f"udp://{self.host}:{p}" for p in self.ports]

    def start(self) -> None:
        if not self._started:
            self._started = True
            self.server.start()
            self.loop.start()

    def inject(self, drone_index: int, fault: str, **kw: float) -> None:
        """Inject a fault into one drone: latency (ms=), log_loss (p=), silent (on=), low_battery
        (vbat= or drop_v=), clear."""
        if not 0 <= drone_index < len(self.drones):
            raise FleetError(f"drone index {drone_index} out of range 0..{len(self.drones) - 1}")
        if fault not in FAULTS:
            raise FleetError(f"unknown fault {fault!r}: expected one of {', '.join(FAULTS)}")
        self.drones[drone_index].faults.apply(fault, **kw)

    @property
    def policy_hash(self) -> str | None:
        """Hex hash of the policy the C core flies (what learn.hash reports), None without one."""
        return getattr(self.flight, "policy_hash", None) or None

    def set_param(self, drone_index: int, name: str, value: float) -> None:
        """Change a param on the drone side and push the new value to the client (misc 1)."""
        d = self.drones[drone_index]
        if name not in d.params.toc.ids:
            raise FleetError(f"drone {drone_index}: no param {name!r}")
        from learn_hil.vcf import crtp

        d.send(crtp.PARAM, 3, d.params.set_local(name, value))
        d.notify()

    def collisions(self) -> dict[str, list[int]]:
        """Per-drone collision counters of the simulated world (zeros for the kinematic world)."""
        fn = getattr(self.world, "collisions", None)
        if fn is None:
            z = [0] * len(self.drones)
            return {"quad_quad": z, "quad_obstacle": z, "crashed": z}
        with self.loop.lock:
            return fn()

    def positions(self) -> np.ndarray:
        """(N, 3) true positions now."""
        with self.loop.lock:
            return np.array(self.world.pos, dtype=float).reshape(len(self.drones), 3).copy()

    def status(self) -> dict:
        st = self.loop.stats.as_dict()
        st.update(controller=self.controller, world=self.world.name, server_errors=self.server.errors,
                  log_sent=sum(d.log_sent for d in self.drones),
                  log_dropped=sum(d.log_dropped for d in self.drones))
        return st

    def close(self) -> None:
        self.loop.close()
        self.server.close()

    def __enter__(self) -> VirtualFleet:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _make_world(mission: Mission, starts: np.ndarray, yaws: np.ndarray, controller: str, world: str,
                seed: int):
    from learn_hil.vcf.flight import KinematicFlight
    from learn_hil.vcf.world import KinematicWorld

    if controller == "kinematic" or world == "kinematic":
        return KinematicWorld(starts, yaws), KinematicFlight(len(starts))
    from learn_hil.vcf.simworld import make_sim_world

    try:
        return make_sim_world(mission, controller, seed)
    except ImportError as exc:  # the simulator (or a controller) is not installed
        if world == "sim":
            raise
        log.warning("real simulator unavailable (%s): using the kinematic stand-in world", exc)
        return KinematicWorld(starts, yaws), KinematicFlight(len(starts))
