"""What a flight returns: per-drone and fleet summaries (JSON-able, and a table)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from learn_hil.fleet.state import DroneState

LANDED_Z_M = 0.1


@dataclass
class DroneSummary:
    id: int
    name: str
    uri: str
    status: str  # landed | lost | airborne | not flown
    connect_s: float | None
    final_pos_m: list[float]
    goal_m: list[float]
    landing_error_xy_m: float
    max_tracking_error_m: float
    min_battery_v: float
    log_packets: int
    log_rows: int
    incomplete_rows: int
    policy_hash: str | None = None


@dataclass
class FlightSummary:
    mission: str
    backend: str
    outcome: str  # completed | aborted | failed
    reason: str
    log_path: str | None
    duration_s: float
    drones: list[DroneSummary]
    events: list[dict]
    min_separation_m: float
    collisions: int
    log_rate_hz: float
    log_blocks: int
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def all_landed(self) -> bool:
        return all(d.status == "landed" for d in self.drones)

    def to_dict(self) -> dict:
        return asdict(self)

    def table(self) -> tuple[list[str], list[list]]:
        headers = ["drone", "status", "land err xy m", "max track err m", "min bat V", "log rows", "connect s"]
        rows = [[d.name, d.status, d.landing_error_xy_m, d.max_tracking_error_m, d.min_battery_v, d.log_rows,
                 d.connect_s if d.connect_s is not None else "-"] for d in self.drones]
        return headers, rows


def drone_summaries(flight,  states: list[DroneState], mission) -> list[DroneSummary]:
    out = []
    for s in states:
        pos = s.pos_m
        goal = np.asarray(s.drone.goal_m, dtype=float)
        did = s.link.drone_id
        landed = np.isfinite(pos).all() and pos[2] < LANDED_Z_M and s.status != "lost"
        status = "lost" if s.status == "lost" else ("landed" if landed else "airborne")
        if flight is None or not flight.airborne:
            status = "not flown"
        err = float(np.hypot(*(pos[:2] - goal[:2]))) if np.isfinite(pos).all() else float("nan")
        out.append(DroneSummary(
            id=did, name=s.name, uri=s.link.uri, status=status, connect_s=s.link.connect_s,
            final_pos_m=[round(float(v), 4) for v in pos], goal_m=goal.tolist(), landing_error_xy_m=err,
            max_tracking_error_m=s.max_track_err_m,
            min_battery_v=(flight.min_battery[did] if flight and np.isfinite(flight.min_battery[did]) else s.battery_v),
            log_packets=sum(s.assembler.packets.values()) if s.assembler else 0,
            log_rows=flight.rows[did] if flight else 0,
            incomplete_rows=s.assembler.incomplete_rows if s.assembler else 0,
            policy_hash=s.reported_hash))
    return out
