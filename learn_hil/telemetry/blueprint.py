"""The default Rerun layout of a flight and the entity paths it shows.

Left: the 3-D world (room, obstacle cylinders, drones with heading, planned and flown paths,
ToF hit points). Right: one tab per drone with its time series (ToF ranges, thrusts, attention
weights, tracking error, link quality). The time panel is pinned to the "time" timeline
(flight time).
"""

from __future__ import annotations

TIMELINE = "time"
WORLD = "/world"
ROOM = "/world/room"
OBSTACLES = "/world/obstacles"

PLOTS = ("tof_m", "thrust", "attention", "tracking_error_m", "link_quality")
PLOT_TITLES = {"tof_m": "ToF ranges [m]", "thrust": "thrusts [0-1]", "attention": "attention weights",
               "tracking_error_m": "tracking error [m]", "link_quality": "link quality"}


def drone_path(frame: str) -> str:
    return f"/world/{frame}"


def trail_path(frame: str) -> str:
    return f"/world/trails/{frame}"


def plan_path(frame: str) -> str:
    return f"/world/plans/{frame}"


def tof_path(frame: str) -> str:
    return f"/world/{frame}/tof"


def plot_path(frame: str, name: str) -> str:
    return f"/plots/{frame}/{name}"


def default_blueprint(frames: list[str]):
    """The default layout for drones `frames` (e.g. ["cf01", "cf02"])."""
    import rerun.blueprint as rrb

    whole_history = rrb.VisibleTimeRanges(timeline=TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                          end=rrb.TimeRangeBoundary.cursor_relative())
    world = rrb.Spatial3DView(origin=WORLD, name="world",
                              overrides={trail_path(f): whole_history for f in frames})
    tabs = []
    for f in frames:
        views = [rrb.TimeSeriesView(origin=plot_path(f, p), name=f"{f} {PLOT_TITLES[p]}") for p in PLOTS]
        tabs.append(rrb.Vertical(*views, name=f))
    right = rrb.Tabs(*tabs, name="drones") if tabs else rrb.TextDocumentView(origin="/", name="no drones")
    return rrb.Blueprint(rrb.Horizontal(world, right, column_shares=[3, 2]),
                         rrb.TimePanel(timeline=TIMELINE), collapse_panels=False)
