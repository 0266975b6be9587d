"""Divergence between recorded and replayed outputs: per drone, over time, the largest ones."""

from __future__ import annotations

import numpy as np

MATCH_TOL = 1e-5  # a replay "matches" when every thrust and attention differs by at most this


def divergence(t_s: np.ndarray, recorded: dict[str, np.ndarray], replayed: dict[str, np.ndarray], *,
               top_k: int = 5, tol: float = MATCH_TOL, series_points: int = 200) -> dict:
    """Compare thrust (n, 4) and attention (n, 9) (attention skipped where not recorded).

    Returns max/mean absolute differences per output, the per-row maximum over time (decimated to
    `series_points` (t_s, max) pairs, each the max over its window), the `top_k` largest
    differences with time, row and channel, the first time above `tol`, and `match`.
    """
    n = len(t_s)
    per_row = np.zeros(n)
    out: dict = {"samples": int(n)}
    worst: list[tuple[float, int, str, int, float, float]] = []
    for key in ("thrust", "attention"):
        rec = np.asarray(recorded.get(key, np.zeros((n, 0))), np.float64)
        rep = np.asarray(replayed[key], np.float64)
        if rec.size == 0 or np.isnan(rec).all():
            out[key] = None
            continue
        diff = np.abs(rec - rep)
        diff = np.where(np.isnan(rec), 0.0, diff)
        row = diff.max(axis=1) if n else np.zeros(0)
        per_row = np.maximum(per_row, row)
        out[key] = {"max_abs": float(diff.max()) if n else 0.0, "mean_abs": float(diff.mean()) if n else 0.0}
        flat = np.argsort(diff, axis=None)[::-1][:top_k]
        for f in flat:
            r, c = divmod(int(f), diff.shape[1])
            worst.append((float(diff[r, c]), r, key, c, float(rec[r, c]), float(rep[r, c])))
    worst.sort(key=lambda w: -w[0])
    out["largest"] = [{"diff": d, "t_s": float(t_s[r]), "row": r, "output": k, "channel": c, "recorded": a,
                       "replayed": b} for d, r, k, c, a, b in worst[:top_k]]
    out["max_abs"] = float(per_row.max()) if n else 0.0
    above = np.flatnonzero(per_row > tol)
    out["first_above_tol_t_s"] = float(t_s[above[0]]) if len(above) else None
    out["rows_above_tol"] = int(len(above))
    out["match"] = bool(out["max_abs"] <= tol)
    out["series"] = decimate_max(t_s, per_row, series_points)
    return out


def decimate_max(t_s: np.ndarray, values: np.ndarray, points: int) -> list[tuple[float, float]]:
    """(t, max over window) pairs, at most `points` of them."""
    n = len(t_s)
    if n == 0:
        return []
    edges = np.linspace(0, n, min(points, n) + 1).astype(int)
    return [(float(t_s[a]), float(values[a:b].max())) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]
