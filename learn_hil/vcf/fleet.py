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
CONTROLLERS = ("auto", "learn", "sbc", "tracking")


def check_speed(speed: float) -> None:
    if not (isinstance(speed, (int, float)) and 0.05 <= speed <= 1.0):
        raise FleetError(f"sim speed {speed!r}: expected a number in [0.05, 1] (simulated seconds per wall second)")


class VirtualFleet:
    """One virtual Crazyflie per mission drone, in mission fleet order, on base_port + i.

    The world is always the real simulator (`simworld.SimWorld`). controller: "auto" (the
    C-core LEARN policy when a trained policy exists, else the SBC), "learn", "sbc" or "tracking".
    tof / collisions: simulate the ToF deck and contacts (off only to make protocol tests cheaper;
    the floor needs collisions). faults: {drone index: {"fault": name, **kw}} applied at start
    (see inject). speed: simulated seconds per wall second, in (0, 1] (below 1: slow motion, for
    a machine too busy for real time). start=False builds everything without starting the
    threads (then call `loop.step()`).
    """

    def __init__(self, mission: Mission, *, base_port: int = 19850, host: str = "127.0.0.1",
                 controller: str = "auto", faults: dict[int, dict] | None = None, seed: int = 0,
                 tof: bool = True, collisions: bool = True, speed: float = 1.0, start: bool = True):
        check_speed(speed)
        if controller not in CONTROLLERS:
            raise FleetError(f"controller={controller!r}: expected one of {', '.join(CONTROLLERS)}")
        if not mission.fleet:
            raise FleetError(f"mission {mission.name!r} has no drones")
        self.mission = mission
        self.host = host
        self.base_port = base_port
        from learn_hil.vcf.simworld import make_sim_world

        n = len(mission.fleet)
        self.world, self.flight = make_sim_world(mission, controller, seed, tof=tof, collisions=collisions)
        self.controller = self.flight.name
        policy_hash = self.flight.policy_hash_int
        default_ctrl = wire.CONTROLLER_LEARN if self.flight.name == "learn" else wire.CONTROLLER_PID
        self.drones = [VirtualDrone(i, d.id, d.name, policy_hash=policy_hash, controller=default_ctrl,
                                    seed=seed * 1000 + i) for i, d in enumerate(mission.fleet)]
        self.ports = [base_port + i for i in range(n)]
        self.server = CrtpServer(self.drones, self.ports, host)
        self.loop = OnboardLoop(self.drones, self.world, self.flight, speed=speed)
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
        return self.flight.policy_hash

    def set_param(self, drone_index: int, name: str, value: float) -> None:
        """Change a param on the drone side and push the new value to the client (misc 1)."""
        d = self.drones[drone_index]
        if name not in d.params.toc.ids:
            raise FleetError(f"drone {drone_index}: no param {name!r}")
        from learn_hil.vcf import crtp

        d.send(crtp.PARAM, 3, d.params.set_local(name, value))
        d.notify()

    def collisions(self) -> dict[str, list[int]]:
        """Per-drone collision counters of the simulated world."""
        with self.loop.lock:
            return self.world.collisions()

    def positions(self) -> np.ndarray:
        """(N, 3) true positions now."""
        with self.loop.lock:
            return np.array(self.world.pos, dtype=float).reshape(len(self.drones), 3).copy()

    def status(self) -> dict:
        st = self.loop.stats.as_dict()
        st.update(controller=self.controller, world=self.world.name, speed=self.loop.speed,
                  server_errors=self.server.errors,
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

