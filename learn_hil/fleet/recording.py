"""Where a flight's data goes: `learn_hil.telemetry.FlightRecorder` (MCAP + .rrd)."""

from __future__ import annotations

import json
import time
from pathlib import Path

from learn_hil.telemetry import FlightRecorder
from learn_hil.telemetry.recorder import default_log_path
from learn_hil.wire import CONTROLLER_LEARN

ONBOARD_PARAMS = {  # recording metadata key -> the app param replay needs (see replay.openloop)
    "thrust_offset": "learn.thrustOff",
    "tof_alpha": "learn.tofAlpha",
    "stale_ms": "learn.staleMs",
}
CONTROL_PARAMS = ("stabilizer.controller", "learn.enable", "learn.hash")


def onboard_metadata(links, set_params: dict[str, float]) -> dict[str, str]:
    """Recording metadata of the onboard params: replay's keys (when every drone agrees) and, per
    drone, the values of ONBOARD_PARAMS and CONTROL_PARAMS as they will fly (`set_params`, the
    ones the flight writes, override what the connect sweep read)."""
    per_drone: dict[str, dict[str, str]] = {}
    for link in links:
        vals = {}
        for name in (*ONBOARD_PARAMS.values(), *CONTROL_PARAMS):
            if name in set_params and link.has_param(name):
                vals[name] = str(set_params[name])
            elif link.has_param(name):
                try:
                    vals[name] = str(link.get_param(name))
                except Exception:  # noqa: BLE001 - a value the sweep did not read
                    continue
        per_drone[str(link.drone_id)] = vals
    out = {"onboard_params": json.dumps(per_drone, sort_keys=True),
           "flight_controller": json.dumps({d: who_flies(v) for d, v in per_drone.items()}, sort_keys=True)}
    for key, name in ONBOARD_PARAMS.items():
        values = {d.get(name) for d in per_drone.values()}
        if len(values) == 1 and None not in values:
            out[key] = values.pop()
    return out


def who_flies(params: dict[str, str]) -> str:
    """'learn' when the app's controller is selected, enabled and carries a policy, else 'classic'."""
    def num(name: str) -> float:
        try:
            return float(params.get(name, "nan"))
        except ValueError:
            return float("nan")

    if num("stabilizer.controller") == CONTROLLER_LEARN and num("learn.enable") == 1 and num("learn.hash") != 0:
        return "learn"
    return "classic"


def log_path(out_dir: str | Path, mission) -> Path:
    """`<out_dir>/<utc>_<mission>.mcap` (folder created)."""
    path = default_log_path(mission.name, out_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def open_recorder(out_dir: str | Path, mission, *, trajectories, backend: str, policy_hash: str | None,
                  viewer: str = "none", path: Path | None = None,
                  extra_metadata: dict[str, str] | None = None) -> FlightRecorder:
    """Open the flight's recording at `path` (default `<out_dir>/<utc>_<mission>.mcap`)."""
    path = log_path(out_dir, mission) if path is None else Path(path)
    rec = FlightRecorder(path, mission, trajectories=trajectories, backend=backend, policy_hash=policy_hash,
                         rrd=bool(mission.telemetry.rerun), viewer=viewer, extra_metadata=extra_metadata)
    if not hasattr(rec, "path"):
        rec.path = path
    return rec


class Clock:
    """Flight time: seconds since the flight loop started (monotonic)."""

    def __init__(self):
        self.t0 = time.monotonic()

    def __call__(self) -> float:
        return time.monotonic() - self.t0
