"""The policy inputs of one recorded drone, as arrays, and when each input was new.

A recording holds, per control step, what the onboard loop consumed: the estimator state
(pos_m, vel_mps, quat_xyzw, omega_radps), the goal, the neighbor observation fed and the latest
ToF frame (int16 mm), plus what it produced (thrust, attention, mode). Replay feeds those back.

Which steps carried a NEW ToF frame / neighbor observation is not logged, so it is derived:
    neighbor_new[k] = k == 0 or neighbor_obs[k] != neighbor_obs[k-1]   (exact: re-feeding an
        identical observation recomputes an identical embedding)
    tof_new[k]      = k == 0 or tof_mm[k] != tof_mm[k-1] or a 15 Hz tick of onboard_ms
        (frames of an open room read 2000 mm everywhere and repeat exactly; re-feeding them keeps
        the frame age as short as onboard), except in the `stale_ms` before a step recorded in
        MODE_STALE_HOLD (the deck really stopped: the frame age must grow as it did onboard).
With the ToF filter on (tof_alpha < 1) re-fed identical frames change the filter state, so then
only changed frames are fed (exact as long as no two real consecutive frames were identical).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil import wire
from learn_hil.errors import TelemetryError
from learn_hil.onboard import layout

STATE_COLUMNS = ("pos_m", "vel_mps", "quat_xyzw", "omega_radps")
INPUT_COLUMNS = (*STATE_COLUMNS, "goal", "neighbor_obs", "tof_mm")
OUTPUT_COLUMNS = ("thrust",)
TOF_TICK_MS = 1000.0 / layout.TOF_RATE_HZ


@dataclass
class DroneInputs:
    """Inputs of one drone, n rows in recorded order.

    t_s (n,) float64; now_ms (n,) int64; state (n, 13), goal (n, 13), neighbor_obs (n, 12) float32;
    tof_mm (n, 32) int16; tof_new, neighbor_new (n,) bool; recorded thrust (n, 4) and attention
    (n, 9) float32 (attention NaN when not logged); mode (n,) uint8 or None; dropped rows count.
    """

    drone_id: int
    t_s: np.ndarray
    now_ms: np.ndarray
    state: np.ndarray
    goal: np.ndarray
    neighbor_obs: np.ndarray
    tof_mm: np.ndarray
    tof_new: np.ndarray
    neighbor_new: np.ndarray
    thrust: np.ndarray
    attention: np.ndarray
    mode: np.ndarray | None
    dropped_rows: int = 0

    def __len__(self) -> int:
        return len(self.t_s)


def missing_columns(cols: dict[str, np.ndarray]) -> list[str]:
    """Columns replay needs that a drone's recording lacks (or holds only NaN)."""
    out = []
    for key in (*INPUT_COLUMNS, *OUTPUT_COLUMNS):
        arr = cols.get(key)
        if arr is None or len(arr) == 0 or (np.issubdtype(arr.dtype, np.floating) and np.isnan(arr).all()):
            out.append(key)
    return out


def drone_inputs(drone_id: int, cols: dict[str, np.ndarray], *, stale_ms: int = 500,
                 tof_alpha: float = 1.0, source: str = "recording") -> DroneInputs:
    """Arrays of one drone from `Recording.drones[drone_id]`; rows with a NaN input are dropped."""
    miss = missing_columns(cols)
    if miss:
        raise TelemetryError(f"{source}: drone {drone_id}: replay needs columns {', '.join(miss)} "
                             f"(have {', '.join(sorted(cols))})")
    state = np.concatenate([np.asarray(cols[k], np.float32) for k in STATE_COLUMNS], axis=1)
    goal = np.asarray(cols["goal"], np.float32)
    nbr = np.asarray(cols["neighbor_obs"], np.float32)
    thrust = np.asarray(cols["thrust"], np.float32)
    n = len(cols["t_s"])
    att = cols.get("attention")
    att = np.full((n, layout.ATTENTION_DIM), np.nan, np.float32) if att is None else np.asarray(att, np.float32)
    ok = np.isfinite(state).all(1) & np.isfinite(goal).all(1) & np.isfinite(nbr).all(1) & np.isfinite(thrust).all(1)
    t_s = np.asarray(cols["t_s"], np.float64)
    ms_col = cols.get("onboard_ms")
    if ms_col is not None and len(ms_col) == n and np.any(ms_col != 0):
        now_ms = np.asarray(ms_col, np.int64)
    else:
        now_ms = np.round(t_s * 1000.0).astype(np.int64)
    mode = cols.get("mode")
    mode = None if mode is None or not np.any(mode != 0) else np.asarray(mode, np.uint8)
    sel = np.flatnonzero(ok)
    tof = np.asarray(cols["tof_mm"], np.int16)[sel]
    nbr, state, goal, thrust, att, t_s, now_ms = (a[sel] for a in (nbr, state, goal, thrust, att, t_s, now_ms))
    mode = None if mode is None else mode[sel]
    nbr_new = np.ones(len(sel), bool)
    nbr_new[1:] = np.any(nbr[1:] != nbr[:-1], axis=1)
    tof_new = tof_feed_flags(tof, now_ms, mode, stale_ms=stale_ms, refresh=tof_alpha >= 1.0)
    return DroneInputs(int(drone_id), t_s, now_ms, np.ascontiguousarray(state), np.ascontiguousarray(goal),
                       np.ascontiguousarray(nbr), np.ascontiguousarray(tof), tof_new, nbr_new,
                       thrust, att, mode, dropped_rows=int(n - len(sel)))


def tof_feed_flags(tof_mm: np.ndarray, now_ms: np.ndarray, mode: np.ndarray | None, *, stale_ms: int = 500,
                   refresh: bool = True) -> np.ndarray:
    """(n,) bool: rows at which replay feeds the ToF frame as new (see the module docstring)."""
    n = len(tof_mm)
    new = np.ones(n, bool)
    if n == 0:
        return new
    new[1:] = np.any(tof_mm[1:] != tof_mm[:-1], axis=1)
    if refresh:
        tick = np.floor(now_ms / TOF_TICK_MS).astype(np.int64)
        ticks = np.zeros(n, bool)
        ticks[1:] = tick[1:] != tick[:-1]
        if mode is not None and stale_ms > 0:
            stale = mode == wire.MODE_STALE_HOLD
            starts = np.flatnonzero(stale & ~np.concatenate([[False], stale[:-1]]))
            block = stale.copy()
            force = []
            for k in starts:  # no refresh in the stale_ms before a recorded stale hold began ...
                block |= (now_ms >= now_ms[k] - stale_ms) & (now_ms <= now_ms[k])
                before = np.flatnonzero(now_ms < now_ms[k] - stale_ms)
                if len(before):  # ... and one just before it, so that the age passes stale_ms at k
                    force.append(before[-1])
            ticks &= ~block
            ticks[force] = True
        new |= ticks
    new[0] = True
    return new


def last_index(flags: np.ndarray) -> np.ndarray:
    """(n,) index of the latest row <= k whose flag is set (flags[0] must be True)."""
    idx = np.where(flags, np.arange(len(flags)), 0)
    return np.maximum.accumulate(idx) if len(idx) else idx
