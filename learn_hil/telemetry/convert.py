"""MCAP recording -> Rerun (.rrd with the default blueprint, or a live web viewer).

Our own conversion: Rerun's MCAP import neither draws SceneUpdate cylinders nor plots the
custom sample message, so we read the recording and log it with the same sink as live flights.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.telemetry import payload
from learn_hil.telemetry.mcap_reader import Recording, read_recording
from learn_hil.telemetry.recorder import PLAN_SAMPLE_HZ


def convert_recording(rec: Recording, rrd_path: str | Path | None, *, viewer: str = "none",
                      web_port: int | None = None, grpc_port: int | None = None,
                      open_browser: bool = False):
    """Log a Recording into Rerun; returns the (still open when serving) RerunSink."""
    from learn_hil.telemetry.rerun_sink import RerunSink

    frames = dict(rec.frames)
    for drone_id in rec.trajectories:
        frames.setdefault(drone_id, f"cf{drone_id:02d}")
    sink = RerunSink(rrd_path, frames, viewer=viewer, recording_id=rec.path.stem, batch_s=float("inf"),
                     web_port=web_port, grpc_port=grpc_port, open_browser=open_browser)
    sink.log_world(rec.obstacles, rec.room_size_m or (8.0, 8.0, 3.0))
    for drone_id, traj in sorted(rec.trajectories.items()):
        total = float(np.sum(traj.durations_s))
        t = np.linspace(0.0, total, max(2, int(total * PLAN_SAMPLE_HZ) + 1))
        sink.log_plan(frames[drone_id], payload.evaluate_pieces(traj.coeffs, traj.durations_s, t)[:, :3])
    for ev in rec.events:
        sink.log_event(ev.t_s, ev.level, f"[{ev.name}] {ev.text}")
    for drone_id, cols in sorted(rec.drones.items()):
        if len(cols.get("t_s", ())):
            sink.send_columns(frames[drone_id], cols)
    if viewer == "none":
        sink.close()
    else:
        sink.rec.flush()
    return sink


def convert_mcap(mcap_path: str | Path, rrd_path: str | Path | None = None) -> tuple[Path, Recording]:
    """LOG.mcap -> LOG.rrd (or rrd_path); returns (rrd path, the recording read)."""
    mcap_path = Path(mcap_path)
    out = Path(rrd_path) if rrd_path is not None else mcap_path.with_suffix(".rrd")
    rec = read_recording(mcap_path)
    convert_recording(rec, out)
    return out, rec
