"""The paper's metrics (section Results), ONE function for simulation, experiments and flights.

Definitions (the paper's, not the reference code's), with R runs of N quads:
    quad-level success  a quad succeeds when its final position is within delta = 0.1 m of its goal
                        and it never collided; the rate is successes / (R N); `_std` is the
                        standard deviation over runs of the per-run fraction.
    overall success     fraction of runs in which every quad succeeded.
    incomplete          fraction of runs in which some quad did not end within delta of its goal.
    Q-Q / Q-O coll.     fraction of quads with at least one quad-quad / quad-obstacle collision
                        (mean and std over runs of the per-run fraction).
    distance_m          path length of each quad over the whole run (mean, std over quads).
    velocity_mps        average speed of each quad while it travels: path length up to its arrival
                        (the last entry into the delta ball; the whole run if it never arrived)
                        divided by that time.
    acceleration_mps2,  mean |a| and |jerk| of each quad over the same travel window, from
    jerk_mps3           Savitzky-Golay derivatives of the sampled positions (local polynomial fits
                        over a `smooth_s` = 0.5 s window: finite differences of 100 Hz samples
                        measure motor vibration and estimator noise, not the flight), mean and
                        std over quads.
    traversability      T = sum_i s_i / (j N_rays r), s_i the free length of ray i (see
                        `traversability`), j quads, r = 0.046 m; averaged over runs when given.
"""

from __future__ import annotations

import numpy as np

from learn_hil.errors import SimulationError
from learn_hil.sim.params import CF21

SUCCESS_RADIUS_M = 0.1  # delta of the paper

COLUMNS = ("quad_success", "overall_success", "incomplete", "qq_collision", "qo_collision", "distance_m",
           "velocity_mps", "acceleration_mps2", "jerk_mps3")


def flight_metrics(positions_m: np.ndarray, goals_m: np.ndarray, qq_collided: np.ndarray,
                   qo_collided: np.ndarray, dt_s: float, *, other_collided: np.ndarray | None = None,
                   delta_m: float = SUCCESS_RADIUS_M, traversability: np.ndarray | None = None,
                   smooth_s: float = 0.5) -> dict:
    """Paper metrics. positions_m (R, N, T, 3) sampled every dt_s; goals_m (R, N, 3) final goals;
    qq_collided, qo_collided (R, N) bool or counts; other_collided (R, N) (walls, floor crashes)
    also breaks success; traversability (R,) optional. Returns a dict of floats (columns, `_std`).
    """
    p = np.asarray(positions_m, dtype=float)
    if p.ndim != 4 or p.shape[-1] != 3:
        raise SimulationError(f"positions_m must be (runs, drones, T, 3), got {p.shape}")
    r, n, t_len, _ = p.shape
    goals = np.asarray(goals_m, dtype=float).reshape(r, n, 3)
    qq = np.asarray(qq_collided).reshape(r, n) > 0
    qo = np.asarray(qo_collided).reshape(r, n) > 0
    other = np.zeros((r, n), dtype=bool) if other_collided is None else np.asarray(other_collided).reshape(r, n) > 0
    err = np.linalg.norm(p - goals[:, :, None, :], axis=-1)  # (R, N, T)
    arrived_end = err[..., -1] <= delta_m
    success = arrived_end & ~qq & ~qo & ~other
    step = np.linalg.norm(np.diff(p, axis=2), axis=-1)  # (R, N, T-1)
    distance = step.sum(axis=2)
    # travel window: up to the last entry into the delta ball (whole run when never there at the end)
    outside = err > delta_m
    any_out = outside.any(axis=2)
    last_out = np.where(any_out, t_len - 1 - np.argmax(outside[..., ::-1], axis=2), 0)
    end_idx = np.where(arrived_end, np.minimum(last_out + 1, t_len - 1), t_len - 1)  # sample index
    idx = np.arange(t_len - 1)
    in_window = idx[None, None, :] < end_idx[..., None]
    travel = (step * in_window).sum(axis=2)
    travel_time = np.maximum(end_idx * dt_s, dt_s)
    velocity = travel / travel_time
    acc_mean = _mean_derivative_norm(p, dt_s, 2, end_idx, smooth_s)
    jerk_mean = _mean_derivative_norm(p, dt_s, 3, end_idx, smooth_s)
    out = {
        "runs": r, "drones": n,
        "quad_success": float(success.mean()), "quad_success_std": float(success.mean(axis=1).std()),
        "overall_success": float(success.all(axis=1).mean()),
        "incomplete": float((~arrived_end).any(axis=1).mean()),
        "qq_collision": float(qq.mean()), "qq_collision_std": float(qq.mean(axis=1).std()),
        "qo_collision": float(qo.mean()), "qo_collision_std": float(qo.mean(axis=1).std()),
    }
    for key, values in (("distance_m", distance), ("velocity_mps", velocity),
                        ("acceleration_mps2", acc_mean), ("jerk_mps3", jerk_mean)):
        out[key] = float(np.nanmean(values))
        out[key + "_std"] = float(np.nanstd(values))
    if traversability is not None:
        tr = np.asarray(traversability, dtype=float)
        out["traversability"] = float(tr.mean())
        out["traversability_std"] = float(tr.std())
    return out


def _mean_derivative_norm(p: np.ndarray, dt_s: float, order: int, end_idx: np.ndarray,
                          window_s: float) -> np.ndarray:
    """Mean |d^order p / dt^order| per quad over samples before end_idx, (R, N) (nan if too short).

    The derivative is a Savitzky-Golay fit of degree order + 1 over an odd window of about
    `window_s`, shortened to the trace when it is shorter (and at least degree + 2 samples)."""
    from scipy.signal import savgol_filter

    t_len = p.shape[2]
    degree = order + 1
    shortest = degree + 2 if degree % 2 else degree + 1  # the smallest odd window above the degree
    longest = t_len if t_len % 2 else t_len - 1
    window = min(max(int(round(window_s / dt_s)) | 1, shortest), longest)
    if window < shortest:
        return np.full(p.shape[:2], np.nan)
    d = savgol_filter(p, window, degree, deriv=order, delta=dt_s, axis=2, mode="interp")
    mag = np.linalg.norm(d, axis=-1)  # (R, N, T)
    w = np.arange(t_len)[None, None, :] < end_idx[..., None]
    cnt = w.sum(axis=2)
    return np.where(cnt > 0, (mag * w).sum(axis=2) / np.maximum(cnt, 1), np.nan)


def traversability(obstacle_xy: np.ndarray, obstacle_r: np.ndarray, room_size_m, n_quads: int, *,
                   n_rays: int = 2000, seed: int = 0, region_m: tuple[float, float] | None = None,
                   arm_m: float = CF21.arm_m) -> float:
    """T = sum_i s_i / (j N r) for one world.

    Rays start at uniformly random points of the obstacle region (default: the room) that are not
    inside an obstacle, in uniformly random horizontal directions; s_i is the distance to the first
    cylinder or wall. obstacle_xy (O, 2), obstacle_r (O,).
    """
    rng = np.random.default_rng(seed)
    room = np.asarray(room_size_m, dtype=float)
    ext = np.asarray(region_m if region_m is not None else room[:2], dtype=float) / 2
    xy = np.asarray(obstacle_xy, dtype=float).reshape(-1, 2)
    rad = np.asarray(obstacle_r, dtype=float).reshape(-1)
    pts = np.empty((0, 2))
    while len(pts) < n_rays:
        cand = rng.uniform(-ext, ext, size=(2 * n_rays, 2))
        if len(xy):
            inside = (np.linalg.norm(cand[:, None] - xy[None], axis=-1) <= rad[None]).any(axis=1)
            cand = cand[~inside]
        pts = np.concatenate([pts, cand])[:n_rays]
    ang = rng.uniform(-np.pi, np.pi, size=n_rays)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    half = room[:2] / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        tw = np.where(d > 0, (half - pts) / d, np.where(d < 0, (-half - pts) / d, np.inf)).min(axis=1)
    s = tw
    if len(xy):
        w = pts[:, None, :] - xy[None]
        b = (w * d[:, None, :]).sum(-1)  # (R, O)
        c = (w * w).sum(-1) - rad[None] ** 2
        disc = b * b - c
        t = np.where((disc >= 0) & (b < 0), -b - np.sqrt(np.abs(disc)), np.inf)
        s = np.minimum(s, t.min(axis=1))
    return float(s.sum() / (n_quads * n_rays * arm_m))
