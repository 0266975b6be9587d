"""The Markdown report of an analysis, embedding its PNG plots (relative links)."""

from __future__ import annotations

import os
from pathlib import Path

from learn_hil.sim.metrics import COLUMNS


def _f(v, digits: int = 3) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def render_report(analysis: dict, plots: dict[str, Path], md_path: str | Path) -> str:
    """Markdown text of the report written at `md_path` (plot links are relative to it)."""
    md_dir = Path(md_path).resolve().parent
    m = analysis["metrics"]
    lines = [f"# Flight analysis: {analysis['mission'] or Path(analysis['recording']).name}", "",
             f"- recording: `{analysis['recording']}`" + (" (truncated: recovered)" if analysis["recovered"] else ""),
             f"- backend: {analysis['backend'] or '-'}; policy hash: `{analysis['policy_hash'] or '-'}`",
             f"- duration: {analysis['duration_s']:.2f} s; drones: {analysis['drones']}; "
             f"events: {analysis['events']['count']} {analysis['events']['by_level'] or ''}", "",
             "## Paper metrics (the simulator's metric function)", "",
             "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS),
             "| " + " | ".join(_f(m.get(c)) for c in COLUMNS) + " |", ""]
    s = analysis["separations"]
    lines += ["## Minimum separations", "",
              f"- drone-drone (centres): {_f(s.get('drone_drone_min_m'))} m"
              + (f" ({s['drone_drone_pair']} at t = {s['drone_drone_t_s']:.2f} s)" if s.get("drone_drone_pair") else ""),
              f"- drone-obstacle (to the surface): {_f(s.get('drone_obstacle_min_m'))} m"
              + (f" (drone {s['drone_obstacle_drone']} at t = {s['drone_obstacle_t_s']:.2f} s)"
                 if s.get("drone_obstacle_drone") is not None else ""), "",
              "## Per drone", "",
              "| drone | final err [m] | arrived | Q-Q | Q-O | track mean [m] | track max [m] | samples | rate [Hz] "
              "| max gap [s] | gaps > 3x | link q mean |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, d in analysis["per_drone"].items():
        tr = d["tracking"] or {}
        ln = d["link"]
        lq = (ln.get("link_quality") or {}).get("mean")
        lines.append(f"| {d['frame']} ({i}) | {_f(d['final_error_m'])} | {d['arrived']} | {d['qq_contact']} | "
                     f"{d['qo_contact']} | {_f(tr.get('mean_m'))} | {_f(tr.get('max_m'))} | {ln['samples']} | "
                     f"{_f(ln.get('rate_hz'), 1)} | {_f(ln.get('max_gap_s'))} | {ln.get('gaps_over_3x_median', '-')} "
                     f"| {_f(lq)} |")
    lines.append("")
    titles = {"paths": "Paths (top-down)", "tof": "ToF ranges", "thrust": "Thrusts", "attention": "Attention",
              "speed": "Speed"}
    for name, p in plots.items():
        rel = os.path.relpath(Path(p).resolve(), md_dir)
        lines += [f"## {titles.get(name, name)}", "", f"![{name}]({rel})", ""]
    return "\n".join(lines)


def write_report(analysis: dict, plots: dict[str, Path], md_path: str | Path) -> Path:
    md_path = Path(md_path)
    md_path.parent.mkdir(parents=True, exist_ok=True)
    md_path.write_text(render_report(analysis, plots, md_path))
    return md_path
