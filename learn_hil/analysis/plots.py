"""PNG plots of a recording (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.onboard import layout

ATTENTION_LABELS = [f"{q}->{k}" for q in ("self", "nbr", "obs") for k in ("self", "nbr", "obs")]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _grid_axes(plt, n: int, height: float = 1.8):
    cols = 1 if n <= 3 else 2
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(7 * cols, height * rows + 0.6), squeeze=False, sharex=True)
    flat = axes.reshape(-1)
    for ax in flat[n:]:
        ax.set_visible(False)
    return fig, flat


def plot_paths(recording, path: Path) -> Path:
    """Top-down paths (x, y) over the obstacles, with the planned trajectories dashed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 7))
    for x, y, r in np.asarray(recording.obstacles).reshape(-1, 3):
        ax.add_patch(plt.Circle((x, y), r, color="0.6", alpha=0.8))
    for k, (i, cols) in enumerate(sorted(recording.drones.items())):
        color = f"C{k % 10}"
        p = cols.get("pos_m")
        if p is not None and len(p):
            ax.plot(p[:, 0], p[:, 1], color=color, lw=1.2, label=recording.frames.get(i, str(i)))
            ax.plot(p[0, 0], p[0, 1], "o", color=color, ms=4)
            ax.plot(p[-1, 0], p[-1, 1], "x", color=color, ms=6)
        tr = recording.trajectories.get(i)
        if tr is not None:
            t = np.linspace(0, float(np.sum(tr.durations_s)), 200)
            q = np.asarray(tr.evaluate(t))
            ax.plot(q[:, 0], q[:, 1], "--", color=color, lw=0.8, alpha=0.7)
    if recording.room_size_m:
        hx, hy = recording.room_size_m[0] / 2, recording.room_size_m[1] / 2
        ax.plot([-hx, hx, hx, -hx, -hx], [-hy, -hy, hy, hy, -hy], color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("paths (solid: flown, dashed: plan; o start, x end)")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_tof(recording, path: Path) -> Path | None:
    """Per-drone ToF heat map: 32 zones (sensor-major) over time, metres."""
    drones = [(i, c) for i, c in sorted(recording.drones.items()) if c.get("tof_mm") is not None and len(c["tof_mm"])]
    if not drones:
        return None
    plt = _plt()
    fig, axes = _grid_axes(plt, len(drones), 1.6)
    im = None
    for ax, (i, cols) in zip(axes, drones, strict=False):
        t = cols["t_s"]
        m = np.clip(cols["tof_mm"].astype(float) / 1000.0, 0, layout.TOF_MAX_RANGE_M)
        im = ax.imshow(m.T, aspect="auto", origin="lower", extent=(t[0], t[-1], -0.5, layout.TOF_DIM - 0.5),
                       vmin=0, vmax=layout.TOF_MAX_RANGE_M, cmap="viridis_r")
        ax.set_yticks([4, 12, 20, 28], ["F", "L", "B", "R"])
        ax.set_title(recording.frames.get(i, str(i)), fontsize=8)
    axes[min(len(drones), len(axes)) - 1].set_xlabel("t [s]")
    if im is not None:
        fig.colorbar(im, ax=list(axes[:len(drones)]), label="range [m]", shrink=0.8)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def _per_drone_lines(recording, key: str, path: Path, title: str, labels: list[str] | None = None,
                     transform=None, ylim=None) -> Path | None:
    drones = [(i, c) for i, c in sorted(recording.drones.items())
              if c.get(key) is not None and len(c[key]) and np.isfinite(c[key]).any()]
    if not drones:
        return None
    plt = _plt()
    fig, axes = _grid_axes(plt, len(drones))
    for ax, (i, cols) in zip(axes, drones, strict=False):
        v = np.asarray(cols[key], float)
        v = transform(v) if transform else v
        v = v.reshape(len(v), -1)
        for c in range(v.shape[1]):
            ax.plot(cols["t_s"], v[:, c], lw=0.8, label=labels[c] if labels else None)
        ax.set_title(recording.frames.get(i, str(i)), fontsize=8)
        if ylim:
            ax.set_ylim(*ylim)
    if labels:
        axes[0].legend(fontsize=6, ncol=min(len(labels), 5), loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def make_plots(recording, out_dir: str | Path, prefix: str = "") -> dict[str, Path]:
    """Write every plot the recording allows into `out_dir`; returns {name: path}."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    made = {"paths": plot_paths(recording, out_dir / f"{prefix}paths.png"),
            "tof": plot_tof(recording, out_dir / f"{prefix}tof.png"),
            "thrust": _per_drone_lines(recording, "thrust", out_dir / f"{prefix}thrust.png",
                                       "normalised rotor thrusts", ["m1", "m2", "m3", "m4"], ylim=(0, 1)),
            "attention": _per_drone_lines(recording, "attention", out_dir / f"{prefix}attention.png",
                                          "attention weights (query->key)", ATTENTION_LABELS, ylim=(0, 1)),
            "speed": _per_drone_lines(recording, "vel_mps", out_dir / f"{prefix}speed.png", "speed [m/s]",
                                      transform=lambda v: np.linalg.norm(v, axis=1))}
    return {k: v for k, v in made.items() if v is not None}
