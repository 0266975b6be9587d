"""Loading mission YAML into `learn_hil.mission` dataclasses, with line numbers and geometry checks."""

from __future__ import annotations

import math
import re
from itertools import combinations
from pathlib import Path
from typing import Any

import yaml

from learn_hil.errors import LearnHilError, MissionError
from learn_hil.mission import (
    SCHEMA_VERSION,
    Cylinder,
    Drone,
    Mission,
    PolicySettings,
    RadioSettings,
    RandomObstacles,
    SafetySettings,
    Takeoff,
    TelemetrySettings,
    TrajectorySettings,
    World,
)
from learn_hil.mission_schema import (
    Context,
    Key,
    build_section,
    did_you_mean,
    format_path,
    json_schema_of,
    show,
)
from learn_hil.trajectory.planning import piece_count

POLY4D_MAX_PIECES = 31  # 4096 B / 132 B
DRONE_ARM_M = 0.046  # a drone's centre closer than radius + arm to an obstacle's axis touches it
TELEMETRY_GROUPS = ("state", "tof", "goal", "neighbors", "output", "info")
RADIO_URI = re.compile(r"^radio://\d+/(\d{1,3})/(250K|1M|2M)(/[0-9A-Fa-f]{10})?$")
UDP_URI = re.compile(r"^udp://[A-Za-z0-9.\-]+:(\d{1,5})$")

_POS = {"minimum": 0.0, "exclusive_minimum": True}

RANDOM_KEYS = {
    "seed": Key("int", "seed of the generator (same seed, same field)", required=True, minimum=0),
    "density": Key("float", "fraction of the 1 m cells that hold a cylinder", minimum=0.0, maximum=1.0),
    "region_m": Key("vec2", "obstacle region extent (x, y) in metres", **_POS),
    "center_m": Key("vec2", "centre of the obstacle region (x, y) in metres"),
    "cell_m": Key("float", "cell size in metres", **_POS),
    "diameter_range_m": Key("vec2", "cylinder diameter range [min, max] in metres", **_POS),
    "clearance_m": Key("float", "minimum distance of a cylinder from its cell boundary", minimum=0.0),
}
WORLD_KEYS = {
    "room_size_m": Key("vec3", "room size [x, y, z] in metres, centred on the origin, floor at z = 0", **_POS),
    "obstacles": Key("cylinders", "floor-to-ceiling cylinders, each [x, y, radius] in metres"),
    "random_obstacles": Key("section", "the paper's randomized obstacle field", section=RANDOM_KEYS,
                            cls=RandomObstacles, nullable=True),
}
DRONE_KEYS = {
    "id": Key("int", "drone id 0..255 (radio address low byte, P2P id)", required=True, minimum=0, maximum=255),
    "name": Key("str", "frame name in telemetry (default cfNN from the id)"),
    "uri": Key("str", "radio://0/80/2M/E7E7E7E701 or udp://127.0.0.1:19850; leave out to let the backend choose",
               nullable=True),
    "start": Key("vec3", "take-off pad [x, y, z] in metres", required=True),
    "start_yaw_deg": Key("float", "yaw on the pad in degrees (counter-clockwise from +x)"),
    "waypoints": Key("points", "via points [[x, y, z], ...] in metres (flown before the goal)"),
    "goal": Key("vec3", "goal [x, y, z] in metres (appended after the waypoints)"),
    "goal_yaw_deg": Key("float", "yaw at the goal in degrees (default: the start yaw)", nullable=True),
}
TAKEOFF_KEYS = {
    "height_m": Key("float", "take-off height in metres", **_POS),
    "duration_s": Key("float", "take-off duration in seconds", **_POS),
}
TRAJECTORY_KEYS = {
    "speed_mps": Key("float", "desired speed for time allocation", **_POS),
    "time_allocation": Key("enum", "piece durations from distance / speed, or uniform",
                           choices=("distance", "uniform")),
    "max_speed_mps": Key("float", "time is stretched until the peak speed is below this", **_POS),
    "max_acc_mps2": Key("float", "time is stretched until the peak acceleration is below this", **_POS),
    "format": Key("enum", "trajectory memory format", choices=("poly4d", "compressed")),
    "hover_before_s": Key("float", "hover at take-off height before all start together", minimum=0.0),
    "hover_after_s": Key("float", "hover at the goal before landing", minimum=0.0),
    "min_piece_duration_s": Key("float", "shortest piece duration", **_POS),
    "max_yaw_rate_radps": Key("float", "turning pieces last at least |yaw change| / this", **_POS),
    "max_piece_length_m": Key("float", "longer segments are split into pieces (0: never)", minimum=0.0),
}
POLICY_KEYS = {
    "controller": Key("enum", "what flies the drones", choices=("learn", "sbc", "tracking")),
    "checkpoint": Key("str", "policy checkpoint (null: the shipped default)", nullable=True),
    "control_rate_hz": Key("float", "policy rate", minimum=1.0, maximum=500.0),
    "takeoff_landing": Key("enum", "who flies take-off and landing: the stock controller, or the policy",
                           choices=("classic", "policy")),
}
RADIO_KEYS = {
    "neighbor_rate_hz": Key("float", "P2P neighbor broadcast rate", minimum=0.0, exclusive_minimum=True,
                            maximum=100.0),
    "k_nearest": Key("int", "neighbors in the observation", minimum=1, maximum=2),
    "latency_s": Key("float", "simulated broadcast latency", minimum=0.0),
    "loss": Key("float", "simulated probability of losing a broadcast", minimum=0.0, maximum=1.0),
}
TELEMETRY_KEYS = {
    "groups": Key("strlist", "onboard log groups to record", choices=TELEMETRY_GROUPS),
    "rate_hz": Key("float", "log rate (cflib: at most 100 Hz per block)", minimum=0.0, exclusive_minimum=True,
                   maximum=100.0),
    "rerun": Key("bool", "also write a Rerun .rrd next to the MCAP"),
}
SAFETY_KEYS = {
    "geofence_m": Key("box", "[[x_min, y_min, z_min], [x_max, y_max, z_max]] (null: the room)", nullable=True),
    "min_battery_v": Key("float", "refuse to take off below this battery voltage", minimum=0.0),
    "min_separation_m": Key("float", "starts and goals closer than this are rejected", minimum=0.0),
    "connect_timeout_s": Key("float", "per drone connection timeout", **_POS),
    "reply_timeout_s": Key("float", "timeout of any reply", **_POS),
    "link_lost_timeout_s": Key("float", "silence after which a link counts as lost", **_POS),
    "on_link_lost": Key("enum", "what the fleet does when a link is lost", choices=("land_all", "continue")),
    "max_flight_time_s": Key("float", "land everyone after this", **_POS),
    "land_duration_s": Key("float", "landing duration", **_POS),
}
TOP_KEYS = {
    "schema_version": Key("int", f"mission schema version (this tool reads {SCHEMA_VERSION})", required=True),
    "name": Key("str", "mission name (used in log file names)", required=True),
    "description": Key("str", "what the mission is for"),
    "fleet": Key("list", "the drones", section=DRONE_KEYS, cls=None, required=True),
    "world": Key("section", "room and obstacles", section=WORLD_KEYS, cls=World),
    "takeoff": Key("section", "take-off", section=TAKEOFF_KEYS, cls=Takeoff),
    "trajectory": Key("section", "min-snap trajectory settings", section=TRAJECTORY_KEYS, cls=TrajectorySettings),
    "policy": Key("section", "policy", section=POLICY_KEYS, cls=PolicySettings),
    "radio": Key("section", "neighbor radio", section=RADIO_KEYS, cls=RadioSettings),
    "telemetry": Key("section", "recording", section=TELEMETRY_KEYS, cls=TelemetrySettings),
    "safety": Key("section", "safety limits", section=SAFETY_KEYS, cls=SafetySettings),
}
_TOP_KEY = Key("section", "a learn-hil mission", section=TOP_KEYS, cls=None)


def json_schema() -> dict:
    schema = json_schema_of(_TOP_KEY)
    schema["properties"]["fleet"]["items"]["anyOf"] = [{"required": ["goal"]}, {"required": ["waypoints"]}]
    schema["properties"]["schema_version"]["const"] = SCHEMA_VERSION
    for name, key, cls in (("world", WORLD_KEYS, World), ("takeoff", TAKEOFF_KEYS, Takeoff),
                           ("trajectory", TRAJECTORY_KEYS, TrajectorySettings), ("policy", POLICY_KEYS, PolicySettings),
                           ("radio", RADIO_KEYS, RadioSettings), ("telemetry", TELEMETRY_KEYS, TelemetrySettings),
                           ("safety", SAFETY_KEYS, SafetySettings)):
        schema["properties"][name] = json_schema_of(Key("section", TOP_KEYS[name].doc, section=key, cls=cls))
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "learn-hil mission",
            **schema}


# --- YAML with line numbers --------------------------------------------------------------------

def _line_map(node: yaml.Node, path: tuple, lines: dict[tuple, int], ctx: Context) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: set = set()
        for key_node, value_node in node.value:
            key = key_node.value
            if key in seen:
                raise MissionError(f"duplicate key {show(key)}", file=ctx.source, line=key_node.start_mark.line + 1,
                                   key=format_path(path + (key,)))
            seen.add(key)
            lines[path + (key,)] = key_node.start_mark.line + 1
            _line_map(value_node, path + (key,), lines, ctx)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _line_map(item, path + (i,), lines, ctx)


def load_mission_file(path: str | Path) -> Mission:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise MissionError(f"cannot read the mission file: {exc.strerror or exc}", file=str(path)) from exc
    return parse_mission_text(text, str(path))


def parse_mission_text(text: str, source: str = "<mission>") -> Mission:
    ctx = Context(source, {})
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise MissionError(f"not valid YAML: {exc.problem or exc}", file=source, line=line) from exc
    except yaml.YAMLError as exc:
        raise MissionError(f"not valid YAML: {exc}", file=source) from exc
    if node is None or not isinstance(data, dict):
        raise MissionError(f"expected a mapping with keys {', '.join(TOP_KEYS)}, got {show(data)}", file=source,
                           line=1)
    _line_map(node, (), ctx.lines, ctx)
    mission = _build_mission(data, ctx, text)
    check_mission(mission, ctx)
    return mission


def _build_mission(data: dict, ctx: Context, text: str) -> Mission:
    for k in data:
        if k not in TOP_KEYS:
            raise ctx.error((k,), f"unknown key {show(k)}{did_you_mean(str(k), TOP_KEYS)}; expected one of "
                            f"{', '.join(TOP_KEYS)}")
    version = data.get("schema_version")
    if "schema_version" in data and version != SCHEMA_VERSION:
        raise ctx.error(("schema_version",), f"expected {SCHEMA_VERSION} (the version this tool reads), "
                        f"got {show(version)}")
    fleet_raw = data.get("fleet")
    top = dict(data)
    top.pop("fleet", None)
    sections = build_section(top, Key("section", "", section={k: v for k, v in TOP_KEYS.items() if k != "fleet"}),
                             (), ctx)
    if "fleet" not in data:
        raise ctx.error((), "missing required key 'fleet' (the drones)")
    if not isinstance(fleet_raw, list) or not fleet_raw:
        raise ctx.error(("fleet",), f"expected a non-empty list of drones, got {show(fleet_raw)}")
    fleet = tuple(_build_drone(raw, ("fleet", i), ctx) for i, raw in enumerate(fleet_raw))
    sections.pop("schema_version", None)
    return Mission(fleet=fleet, source_path=ctx.source, source_text=text, **sections)


def _build_drone(raw: Any, path: tuple, ctx: Context) -> Drone:
    values = build_section(raw, Key("section", "", section=DRONE_KEYS), path, ctx)
    waypoints = list(values.get("waypoints", ()))
    if "goal" in values:
        waypoints.append(values["goal"])
    if not waypoints:
        raise ctx.error(path, "missing 'goal' or 'waypoints' (where the drone flies)")
    goal_yaw = values.get("goal_yaw_deg")
    uri = values.get("uri")
    if uri is not None:
        _check_uri(uri, path + ("uri",), ctx)
    return Drone(id=values["id"], name=values.get("name", f"cf{values['id']:02d}"), uri=uri,
                 start_m=values["start"], start_yaw_rad=math.radians(values.get("start_yaw_deg", 0.0)),
                 waypoints_m=tuple(waypoints), goal_yaw_rad=None if goal_yaw is None else math.radians(goal_yaw))


def _check_uri(uri: str, path: tuple, ctx: Context | None) -> None:
    radio = RADIO_URI.match(uri)
    udp = UDP_URI.match(uri)
    ok = (radio is not None and int(radio.group(1)) <= 125) or (udp is not None and 0 < int(udp.group(1)) < 65536)
    if not ok:
        raise _err(ctx, path, f"expected radio://<dongle>/<channel 0-125>/<250K|1M|2M>[/<10 hex address>] or "
                   f"udp://<host>:<port>, got {show(uri)}")


def _err(ctx: Context | None, path: tuple, problem: str, mission: Mission | None = None) -> MissionError:
    if ctx is not None:
        return ctx.error(path, problem)
    source = mission.source_path if mission is not None else None
    return MissionError(problem, file=source, key=format_path(path) or None)


# --- geometry and fleet checks -------------------------------------------------------------------

def all_obstacles(world: World) -> tuple[Cylinder, ...]:
    """Fixed obstacles plus the generated random field (the simulator's generator)."""
    generated: tuple[Cylinder, ...] = ()
    if world.random_obstacles is not None:
        from learn_hil.sim.world import generate_obstacles

        generated = tuple(generate_obstacles(world.random_obstacles, world.room_size_m))
    return tuple(world.obstacles) + generated


def check_mission(mission: Mission, ctx: Context | None) -> None:
    """Ids, names and URIs unique; starts and waypoints in the room/geofence and clear of obstacles;
    starts and goals separated; trajectories within the memory. MissionError on the first problem."""
    room = mission.world.room_size_m
    room_low = (-room[0] / 2, -room[1] / 2, 0.0)
    room_high = (room[0] / 2, room[1] / 2, room[2])
    fence = mission.safety.geofence_m or (room_low, room_high)
    takeoff = mission.takeoff.height_m
    if takeoff >= room[2]:
        raise _err(ctx, ("takeoff", "height_m"), f"expected below the ceiling ({room[2]:g} m), got {takeoff:g}",
                   mission)
    seen: dict[str, dict] = {"id": {}, "name": {}, "uri": {}}
    for i, drone in enumerate(mission.fleet):
        for attr, key in (("id", "id"), ("name", "name"), ("uri", "uri")):
            value = getattr(drone, attr)
            if value is None:
                continue
            if value in seen[attr]:
                raise _err(ctx, ("fleet", i, key), f"{show(value)} is already used by fleet[{seen[attr][value]}]",
                           mission)
            seen[attr][value] = i
        if ctx is None and drone.uri is not None:
            _check_uri(drone.uri, ("fleet", i, "uri"), ctx)
    try:
        obstacles = all_obstacles(mission.world)
    except LearnHilError as exc:
        raise _err(ctx, ("world", "random_obstacles"), str(exc), mission) from exc
    n_fixed = len(mission.world.obstacles)
    for i, drone in enumerate(mission.fleet):
        start = drone.start_m
        if not _inside(start, room_low, room_high):
            raise _err(ctx, ("fleet", i, "start"), f"expected inside the room {_box(room_low, room_high)}, "
                       f"got {_vec(start)}", mission)
        above = (start[0], start[1], takeoff)
        if not _inside(above, fence[0], fence[1]):
            raise _err(ctx, ("fleet", i, "start"), f"expected the take-off point {_vec(above)} inside the geofence "
                       f"{_box(*fence)}, got start {_vec(start)}", mission)
        _check_clear(start, obstacles, n_fixed, ctx, ("fleet", i, "start"), mission)
        key = "waypoints" if _has_waypoints(ctx, i) else "goal"
        for j, point in enumerate(drone.waypoints_m):
            path = _point_path(ctx, i, j, len(drone.waypoints_m))
            if not _inside(point, fence[0], fence[1]):
                where = "geofence" if mission.safety.geofence_m else "room"
                raise _err(ctx, path, f"expected inside the {where} {_box(*fence)}, got {_vec(point)}", mission)
            _check_clear(point, obstacles, n_fixed, ctx, path, mission)
        pieces = piece_count(drone, mission)
        if mission.trajectory.format == "poly4d" and pieces > POLY4D_MAX_PIECES:
            raise _err(ctx, ("fleet", i, key), f"{pieces} trajectory pieces need {pieces * 132} B but the trajectory "
                       f"memory holds 4096 B: at most {POLY4D_MAX_PIECES} poly4d pieces (132 B each); use fewer "
                       "waypoints, a larger trajectory.max_piece_length_m or trajectory.format: compressed", mission)
    min_sep = mission.safety.min_separation_m
    for (i, a), (j, b) in combinations(enumerate(mission.fleet), 2):
        d = math.dist(a.start_m, b.start_m)
        if d < min_sep:
            raise _err(ctx, ("fleet", j, "start"), f"{d:.3f} m from fleet[{i}] ({a.name}) at the start, closer "
                       f"than safety.min_separation_m = {min_sep:g} m", mission)
        d = math.dist(a.goal_m, b.goal_m)
        if d < min_sep:
            n = len(b.waypoints_m)
            raise _err(ctx, _point_path(ctx, j, n - 1, n), f"goal {d:.3f} m from the goal of fleet[{i}] ({a.name}), "
                       f"closer than safety.min_separation_m = {min_sep:g} m", mission)


def _has_waypoints(ctx: Context | None, i: int) -> bool:
    return ctx is not None and ("fleet", i, "waypoints") in ctx.lines


def _point_path(ctx: Context | None, i: int, j: int, n: int) -> tuple:
    """Key path of the drone's j-th flown point (the `goal` key when it is the appended goal)."""
    if ctx is None:
        return ("fleet", i, "waypoints_m", j)
    if j == n - 1 and ("fleet", i, "goal") in ctx.lines:
        return ("fleet", i, "goal")
    return ("fleet", i, "waypoints", j)


def _check_clear(point, obstacles, n_fixed: int, ctx, path: tuple, mission) -> None:
    for k, cyl in enumerate(obstacles):
        d = math.hypot(point[0] - cyl.x_m, point[1] - cyl.y_m)
        if d < cyl.radius_m + DRONE_ARM_M:
            name = f"world.obstacles[{k}]" if k < n_fixed else f"generated obstacle {k - n_fixed} of world.random_obstacles"
            raise _err(ctx, path, f"{_vec(point)} is inside {name} (x {cyl.x_m:g}, y {cyl.y_m:g}, radius "
                       f"{cyl.radius_m:g} m): {d:.3f} m from its axis, expected >= radius + {DRONE_ARM_M} m "
                       "(the drone's arm)", mission)


def _inside(p, low, high) -> bool:
    return all(lo <= v <= hi for v, lo, hi in zip(p, low, high, strict=True))


def _vec(p) -> str:
    return "[" + ", ".join(f"{v:g}" for v in p) + "]"


def _box(low, high) -> str:
    return f"{_vec(low)}..{_vec(high)}"
