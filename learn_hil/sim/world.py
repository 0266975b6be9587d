"""Worlds: the paper's random obstacle fields, obstacle arrays, and scenario generators.

Room frame per `learn_hil.mission`: centred on the origin in x, y, floor at z = 0.

Paper design (section Scenario design): a central region of 6 x 4 m or 4 x 6 m (50/50) of 1 m
cells; `density` of the cells hold one floor-to-ceiling cylinder, diameter uniform in
`diameter_range_m` (capped at cell - 2 clearance), placed uniformly so that every point of it is
at least `clearance_m` from its cell's boundary (0.075 m -> >= 0.15 m between obstacles).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from learn_hil.errors import SimulationError
from learn_hil.mission import (
    Cylinder,
    Drone,
    Mission,
    RandomObstacles,
    TrajectorySettings,
    World,
    mission_obstacles,
)


def generate_obstacles(spec: RandomObstacles, room_size_m=(8.0, 8.0, 3.0)) -> tuple[Cylinder, ...]:
    """The cylinders of one random field, drawn with `spec.seed` (same spec, same field)."""
    rng = np.random.default_rng(spec.seed)
    rx, ry = spec.region_m
    nx, ny = int(round(rx / spec.cell_m)), int(round(ry / spec.cell_m))
    if nx < 1 or ny < 1:
        raise SimulationError(f"random_obstacles.region_m {spec.region_m} holds no {spec.cell_m} m cell")
    if not 0.0 <= spec.density <= 1.0:
        raise SimulationError(f"random_obstacles.density must be in [0, 1], got {spec.density}")
    half_room = np.asarray(room_size_m[:2], dtype=float) / 2
    x0 = spec.center_m[0] - nx * spec.cell_m / 2
    y0 = spec.center_m[1] - ny * spec.cell_m / 2
    if x0 < -half_room[0] - 1e-9 or y0 < -half_room[1] - 1e-9 or -x0 + 2 * spec.center_m[0] > half_room[0] + 1e-9 \
            or -y0 + 2 * spec.center_m[1] > half_room[1] + 1e-9:
        raise SimulationError(f"random_obstacles region {spec.region_m} at {spec.center_m} does not fit the "
                              f"room {tuple(room_size_m)}")
    d_max_cell = spec.cell_m - 2.0 * spec.clearance_m
    lo, hi = spec.diameter_range_m
    if lo > d_max_cell:
        raise SimulationError(f"random_obstacles.diameter_range_m {spec.diameter_range_m}: the smallest "
                              f"diameter does not fit a {spec.cell_m} m cell with clearance {spec.clearance_m} m")
    n_cells = nx * ny
    n_occ = int(round(spec.density * n_cells))
    cells = rng.choice(n_cells, size=n_occ, replace=False)
    out = []
    for c in np.sort(cells):
        ix, iy = divmod(int(c), ny)
        dia = min(rng.uniform(lo, hi), d_max_cell)
        r = dia / 2
        slack = spec.cell_m - 2 * spec.clearance_m - dia
        cx = x0 + ix * spec.cell_m + spec.clearance_m + r + rng.uniform(0, max(slack, 0.0))
        cy = y0 + iy * spec.cell_m + spec.clearance_m + r + rng.uniform(0, max(slack, 0.0))
        out.append(Cylinder(float(cx), float(cy), float(r)))
    return tuple(out)


def obstacle_arrays(missions: list[Mission]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-world obstacle arrays: xy (W, O, 2), radius (W, O), mask (W, O) bool (O = max count)."""
    per = [mission_obstacles(m) for m in missions]
    o = max((len(p) for p in per), default=0)
    xy = np.zeros((len(missions), o, 2))
    r = np.zeros((len(missions), o))
    mask = np.zeros((len(missions), o), dtype=bool)
    for w, cyl in enumerate(per):
        for k, c in enumerate(cyl):
            xy[w, k] = (c.x_m, c.y_m)
            r[w, k] = c.radius_m
            mask[w, k] = True
    return xy, r, mask


def with_trial_seed(mission: Mission, trial: int, base_seed: int) -> Mission:
    """The same mission with its random obstacle field re-drawn for trial `trial`."""
    ro = mission.world.random_obstacles
    if ro is None:
        return mission
    seed = int(np.random.SeedSequence([base_seed, ro.seed, trial]).generate_state(1)[0])
    world = dataclasses.replace(mission.world, random_obstacles=dataclasses.replace(ro, seed=seed))
    return dataclasses.replace(mission, world=world)


def rotate_mission(mission: Mission, quarter_turns: int) -> Mission:
    """The same scenario turned by `quarter_turns` x 90 deg about the room's centre (world z).

    Starts, waypoints and obstacles turn (a random field is materialised as explicit cylinders
    first); the room's x and y sizes swap on odd turns. Drone yaws are kept, so a drone that
    flew +x with yaw 0 now flies -y, -x or +y with yaw 0: what a swarm on real missions does
    (training on one heading only leaves the others out of distribution)."""
    k = int(quarter_turns) % 4
    if k == 0:
        return mission
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][k]

    def turn(x: float, y: float) -> tuple[float, float]:
        return float(c * x - s * y), float(s * x + c * y)

    fleet = tuple(dataclasses.replace(
        d, start_m=(*turn(d.start_m[0], d.start_m[1]), d.start_m[2]),
        waypoints_m=tuple((*turn(w[0], w[1]), w[2]) for w in d.waypoints_m)) for d in mission.fleet)
    obstacles = tuple(Cylinder(*turn(o.x_m, o.y_m), o.radius_m) for o in mission_obstacles(mission))
    sx, sy, sz = mission.world.room_size_m
    room = (sy, sx, sz) if k % 2 else (sx, sy, sz)
    world = dataclasses.replace(mission.world, room_size_m=room, obstacles=obstacles, random_obstacles=None)
    return dataclasses.replace(mission, fleet=fleet, world=world, source_text=None)


# --- scenarios --------------------------------------------------------------------------------

SCENARIOS = ("straight-line", "swap-goal", "gap", "unilateral-swap", "bilateral-swap", "high-conflict", "circle-swap",
             "wall-swap")


def _drones(starts: np.ndarray, goals: np.ndarray, yaw_rad: np.ndarray | float = 0.0) -> tuple[Drone, ...]:
    yaws = np.broadcast_to(np.asarray(yaw_rad, dtype=float), (len(starts),))
    return tuple(
        Drone(id=i, name=f"cf{i + 1:02d}", uri=None, start_m=(float(s[0]), float(s[1]), 0.0),
              start_yaw_rad=float(y), waypoints_m=((float(g[0]), float(g[1]), float(g[2])),))
        for i, (s, g, y) in enumerate(zip(starts, goals, yaws, strict=True)))


def travel_yaw_rad(starts_xy: np.ndarray, goals_xy: np.ndarray) -> np.ndarray:
    """(n,) the yaw that faces each drone along its straight line from start to goal (the heading its
    observation is then expressed in: it flies it as the +x traverses the policy was trained on)."""
    d = np.asarray(goals_xy, float)[:, 0:2] - np.asarray(starts_xy, float)[:, 0:2]
    return np.arctan2(d[:, 1], d[:, 0])


def _line(n: int, length_m: float) -> np.ndarray:
    return np.zeros(1) if n == 1 else np.linspace(-length_m / 2, length_m / 2, n)


def make_scenario(name: str, n_drones: int | None = None, seed: int = 0, **kw) -> Mission:
    """A `Mission` for one of `SCENARIOS`.

    Common keywords: height_m (flight height, default 0.8), speed_mps (0.5), density (random
    fields, 0.5), room_size_m ((8, 8, 3)). Scenario keywords: gap_m (gap, unilateral/bilateral swap).

    straight-line / swap-goal (paper benchmark, 8 quads): starts spread over a 4 m line at
        x = -3.5, goals at x = +3.5 (straight-line: same y; swap-goal: y mirrored, y -> -y) through a
        random field (region 4 x 6 or 6 x 4 drawn 50/50 from `seed`), obstacle diameters
        U[0.35, 0.85] m (the paper prints "radius"; diameters > 0.75 do not fit a 1 m cell with the
        0.125 m clearance that gives the paper's minimum gap of 0.25 m, so they are capped).
    gap:  one quad flies x -2 -> +2 through a gap of gap_m (0.3) between two 0.3 m-radius cylinders.
    These three fly at yaw 0 (the paper's +x headings). The ones below are multi-heading: each drone
    faces its line of travel (`travel_yaw_rad`), as the swap missions in `missions/` do.
    unilateral-swap: 4 quads on the corners of a 3 m square swap with the one directly across a
        wall of cylinders (0.2 m radius) at x = 0 with gaps of gap_m (0.5).
    bilateral-swap: 4 quads on the corners of a 3 m square swap along the diagonals through the same wall.
    high-conflict: 3 quads, one incoming (+x -> -x) vs two outgoing, around a triangle of cylinders.
    circle-swap: 8 quads evenly on a circle of radius_m (3.0) at a random phase each fly to the antipodal
        point, all head-on at the centre, through a random field of the paper's obstacles over the
        central 4 x 4 m (the training scenario of head-on traffic; multi-heading).
    wall-swap: 8 quads in two columns of 4 at x = -+d (d ~ U[1.2, 2.5] m) swap across a wall of cylinders at
        x = 0 (radius ~ U[0.1, 0.25] m, gaps ~ U[0.4, 0.7] m, a random phase along y), head-on with the
        drone straight across or diagonally across (50/50), in a room 1-2 m larger than the formation
        (walls near the goals; the training scenario of the swap missions, whose geometries it does not
        contain; multi-heading). Draws everything from `seed`.
    """
    if name not in SCENARIOS:
        raise SimulationError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}")
    rng = np.random.default_rng(seed)
    h = float(kw.pop("height_m", 0.8))
    speed = float(kw.pop("speed_mps", 0.5))
    room = tuple(kw.pop("room_size_m", (8.0, 8.0, 3.0)))
    density = float(kw.pop("density", 0.5))
    gap = kw.pop("gap_m", None)
    radius = float(kw.pop("radius_m", 3.0))
    if kw:
        raise SimulationError(f"make_scenario({name!r}): unknown keywords {sorted(kw)}")
    obstacles: tuple[Cylinder, ...] = ()
    random_obs = None
    if name in ("straight-line", "swap-goal"):
        n = 8 if n_drones is None else int(n_drones)
        ys = _line(n, 4.0)
        starts = np.stack([np.full(n, -3.5), ys], axis=1)
        gy = ys if name == "straight-line" else -ys
        goals = np.stack([np.full(n, 3.5), gy, np.full(n, h)], axis=1)
        region = (6.0, 4.0) if rng.random() < 0.5 else (4.0, 6.0)
        random_obs = RandomObstacles(seed=int(rng.integers(2**31)), density=density, region_m=region,
                                     diameter_range_m=(0.35, 0.85), clearance_m=0.125)
    elif name == "gap":
        n = 1 if n_drones is None else int(n_drones)
        g = 0.3 if gap is None else float(gap)
        r = 0.3
        obstacles = (Cylinder(0.0, g / 2 + r, r), Cylinder(0.0, -g / 2 - r, r))
        ys = _line(n, 0.5 * (n - 1))
        starts = np.stack([np.full(n, -2.0), ys], axis=1)
        goals = np.stack([np.full(n, 2.0), ys, np.full(n, h)], axis=1)
    elif name in ("unilateral-swap", "bilateral-swap"):
        n = 4 if n_drones is None else int(n_drones)
        if n != 4:
            raise SimulationError(f"{name} is a 4-quad scenario, got n_drones={n}")
        g = 0.5 if gap is None else float(gap)
        r = 0.2
        pitch = 2 * r + g
        obstacles = tuple(Cylinder(0.0, float(y), r) for y in (np.arange(-3, 4) * pitch + pitch / 2))
        corners = np.array([[-1.5, -1.5], [-1.5, 1.5], [1.5, 1.5], [1.5, -1.5]])
        starts = corners
        if name == "unilateral-swap":  # swap with the drone directly opposite across the wall
            goal_xy = corners * np.array([-1.0, 1.0])
        else:  # along the diagonals, head-on through the wall's centre
            goal_xy = -corners
        goals = np.concatenate([goal_xy, np.full((4, 1), h)], axis=1)
    elif name == "circle-swap":
        n = 8 if n_drones is None else int(n_drones)
        angle = rng.uniform(0.0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n
        starts = radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        goals = np.concatenate([-starts, np.full((n, 1), h)], axis=1)
        random_obs = RandomObstacles(seed=int(rng.integers(2**31)), density=density, region_m=(4.0, 4.0),
                                     diameter_range_m=(0.35, 0.85), clearance_m=0.125)
    elif name == "wall-swap":
        n = 8 if n_drones is None else int(n_drones)
        if n % 2:
            raise SimulationError(f"wall-swap flies pairs, got n_drones={n}")
        half_x = rng.uniform(1.2, 2.5)
        ys = (np.arange(n // 2) - (n // 2 - 1) / 2) * rng.uniform(0.8, 1.2) + rng.uniform(-0.15, 0.15, n // 2)
        across = ys if rng.random() < 0.5 else ys[::-1]  # the drone straight across, or diagonally across
        starts = np.concatenate([np.stack([np.full(n // 2, -half_x), ys], 1), np.stack([np.full(n // 2, half_x), ys], 1)])
        goal_xy = np.concatenate([np.stack([np.full(n // 2, half_x), across], 1),
                                  np.stack([np.full(n // 2, -half_x), across], 1)])
        goals = np.concatenate([goal_xy, np.full((n, 1), h)], axis=1)
        room = (2 * half_x + rng.uniform(1.0, 2.0), float(np.ptp(ys)) + rng.uniform(1.0, 2.0), 3.0)
        r = rng.uniform(0.1, 0.25)
        pitch = 2 * r + rng.uniform(0.4, 0.7)
        wall_y = np.arange(-room[1] / 2 - pitch, room[1] / 2 + pitch, pitch) + rng.uniform(0.0, pitch)
        obstacles = tuple(Cylinder(0.0, float(y), float(r)) for y in wall_y if abs(y) < room[1] / 2)
    else:  # high-conflict
        n = 3 if n_drones is None else int(n_drones)
        if n != 3:
            raise SimulationError(f"high-conflict is a 3-quad scenario, got n_drones={n}")
        obstacles = (Cylinder(0.0, 0.6, 0.2), Cylinder(0.0, -0.6, 0.2), Cylinder(0.9, 0.0, 0.2))
        starts = np.array([[2.5, 0.0], [-2.5, 0.4], [-2.5, -0.4]])
        goals = np.array([[-2.5, 0.0, h], [2.5, 0.4, h], [2.5, -0.4, h]])
    yaw = 0.0 if name in ("straight-line", "swap-goal", "gap") else travel_yaw_rad(starts, goals)
    mission = Mission(
        name=f"{name}-{seed}", fleet=_drones(starts, goals, yaw),
        world=World(room_size_m=room, obstacles=obstacles, random_obstacles=random_obs),
        trajectory=TrajectorySettings(speed_mps=speed, hover_before_s=0.0),
        description=f"generated scenario {name} (seed {seed})",
    )
    return dataclasses.replace(mission, takeoff=dataclasses.replace(mission.takeoff, height_m=h))
