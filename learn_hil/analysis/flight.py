"""Post-flight analysis of one recording: the paper's metrics, tracking, separations, link.

Metrics come from THE metric function (`learn_hil.sim.metrics.flight_metrics`) on the recorded
positions interpolated onto one grid (`learn_hil.analysis.geometry.common_grid`), with each
drone's goal = its mission goal (last waypoint; else its trajectory's end, else its last
recorded goal) and contacts detected from the positions.

A flight lands at the end: its drones end on the floor under their (airborne) goals. Arrival is
therefore judged where the flight loop started landing (the first "landing all drones" event;
the whole recording when there is none): metrics run over [start, landing command]; the landing
itself is reported separately (xy error on the floor). Recorded positions are the onboard
estimate (noisy at 100 Hz), so the metric function gets them smoothed by a centred moving
average of `SMOOTH_S` (path length of raw estimates would count the noise as distance).
"""

from __future__ import annotations

import numpy as np

from learn_hil.analysis.geometry import Grid, common_grid, contacts, separations
from learn_hil.sim.metrics import SUCCESS_RADIUS_M, flight_metrics


def drone_goals(recording, ids: list[int]) -> np.ndarray:
    """(N, 3) final goal of each drone in `ids`."""
    fleet = {d.id: d for d in getattr(recording.mission, "fleet", ()) or ()}
    out = np.zeros((len(ids), 3))
    for a, i in enumerate(ids):
        if i in fleet:
            out[a] = fleet[i].goal_m
        elif i in recording.trajectories:
            tr = recording.trajectories[i]
            out[a] = np.asarray(tr.evaluate(float(np.sum(tr.durations_s))))[:3]
        else:
            g = recording.drones[i].get("goal")
            out[a] = g[-1, :3] if g is not None and len(g) else np.nan
    return out


def tracking_error(cols: dict[str, np.ndarray]) -> dict | None:
    """|p - p_goal| against the recorded goal (the plan at each sample): mean, rms, max (+ time), final."""
    p, g, t = cols.get("pos_m"), cols.get("goal"), cols.get("t_s")
    if p is None or g is None or len(p) == 0:
        return None
    e = np.linalg.norm(np.asarray(p, float) - np.asarray(g, float)[:, :3], axis=1)
    ok = np.isfinite(e)
    if not ok.any():
        return None
    e, t = e[ok], np.asarray(t)[ok]
    k = int(np.argmax(e))
    return {"mean_m": float(e.mean()), "rms_m": float(np.sqrt((e**2).mean())), "max_m": float(e[k]),
            "max_t_s": float(t[k]), "final_m": float(e[-1])}


def link_stats(cols: dict[str, np.ndarray]) -> dict:
    """Sample count, rate, gaps (median, max with time, count > 3 x median), link quality, battery."""
    t = np.asarray(cols.get("t_s", ()), float)
    out: dict = {"samples": int(len(t))}
    if len(t) >= 2:
        dt = np.diff(t)
        med = float(np.median(dt))
        k = int(np.argmax(dt))
        out.update({"duration_s": float(t[-1] - t[0]), "rate_hz": float((len(t) - 1) / max(t[-1] - t[0], 1e-9)),
                    "median_gap_s": med, "max_gap_s": float(dt[k]), "max_gap_at_t_s": float(t[k]),
                    "gaps_over_3x_median": int(np.sum(dt > 3 * med))})
    for key, name in (("link_quality", "link_quality"), ("battery_v", "battery_v")):
        v = cols.get(key)
        if v is not None and len(v) and np.isfinite(v).any():
            v = np.asarray(v, float)[np.isfinite(v)]
            out[name] = {"mean": float(v.mean()), "min": float(v.min())}
    return out


SMOOTH_S = 0.1
LAND_EVENT = "landing all drones"


def landing_time_s(recording) -> float | None:
    """Flight time of the first land-all command recorded (None: the recording never landed)."""
    times = [e.t_s for e in recording.events if str(e.text).startswith(LAND_EVENT)]
    return min(times) if times else None


def smooth_positions(pos: np.ndarray, dt_s: float, smooth_s: float = SMOOTH_S) -> np.ndarray:
    """pos (N, T, 3) -> centred moving average over `smooth_s` (edges: shorter windows)."""
    k = max(1, int(round(smooth_s / dt_s)))
    if k <= 1 or pos.shape[1] < k:
        return pos
    c = np.cumsum(np.pad(pos, ((0, 0), (1, 0), (0, 0))), axis=1)
    t = pos.shape[1]
    lo = np.clip(np.arange(t) - k // 2, 0, t)
    hi = np.clip(np.arange(t) + (k - k // 2), 0, t)
    return (c[:, hi] - c[:, lo]) / (hi - lo)[None, :, None]


def analyze_recording(recording, *, delta_m: float = SUCCESS_RADIUS_M) -> dict:
    """JSON-able analysis of a `Recording` (see the module docstring); `grid` kept under "_grid"."""
    grid: Grid = common_grid(recording.drones, source=str(recording.path))
    goals = drone_goals(recording, grid.ids)
    qq, qo = contacts(grid.pos, recording.obstacles)
    t_land = landing_time_s(recording)
    upto = len(grid.t_s)
    if t_land is not None and grid.t_s[0] < t_land < grid.t_s[-1]:
        upto = int(np.searchsorted(grid.t_s, t_land, side="right"))
    upto = max(upto, 2)
    pos_eval = smooth_positions(grid.pos[:, :upto], grid.dt_s)
    metrics = flight_metrics(pos_eval[None], goals[None], qq[None], qo[None], grid.dt_s, delta_m=delta_m)
    final_err = np.linalg.norm(pos_eval[:, -1] - goals, axis=1)
    landed_xy = np.hypot(*(grid.pos[:, -1, :2] - goals[:, :2]).T)
    per_drone = {}
    for a, i in enumerate(grid.ids):
        cols = recording.drones[i]
        per_drone[str(i)] = {
            "frame": recording.frames.get(i, str(i)), "final_error_m": float(final_err[a]),
            "landed_xy_error_m": float(landed_xy[a]) if t_land is not None else None,
            "arrived": bool(final_err[a] <= delta_m), "qq_contact": bool(qq[a]), "qo_contact": bool(qo[a]),
            "tracking": tracking_error(cols), "link": link_stats(cols),
        }
    levels: dict[str, int] = {}
    for e in recording.events:
        levels[e.level] = levels.get(e.level, 0) + 1
    return {
        "recording": str(recording.path), "mission": recording.info.get("mission", ""),
        "backend": recording.info.get("backend", ""), "policy_hash": recording.info.get("policy_hash", ""),
        "recovered": bool(recording.recovered), "lost_bytes": int(recording.lost_bytes),
        "duration_s": float(recording.duration_s), "drones": len(grid.ids), "grid_dt_s": grid.dt_s,
        "grid_span_s": [float(grid.t_s[0]), float(grid.t_s[-1])],
        "metrics": metrics, "metrics_window_s": [float(grid.t_s[0]), float(grid.t_s[upto - 1])],
        "landing_command_t_s": t_land, "smoothing_s": SMOOTH_S, "separations": separations(grid.pos, grid.t_s, recording.obstacles, grid.ids),
        "per_drone": per_drone, "events": {"count": len(recording.events), "by_level": levels},
        "_grid": grid,
    }
