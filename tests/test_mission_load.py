"""Mission files: every shipped mission loads and plans; each broken mission gives its precise message."""

from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
import pytest
import yaml

from learn_hil.errors import MissionError
from learn_hil.mission import (
    Drone,
    Mission,
    load_mission,
    load_mission_text,
    mission_json_schema,
    mission_obstacles,
    validate_mission,
)
from learn_hil.trajectory import plan_mission

ROOT = Path(__file__).resolve().parents[1]
MISSIONS = sorted((ROOT / "missions").glob("*.yaml"))
BAD = ROOT / "tests" / "data" / "bad_missions"
EXPECTED_MISSIONS = {"hover", "gap_test", "unilateral_swap", "bilateral_swap", "high_conflict", "straight_line",
                     "swap_goal", "deployment_line"}

# file -> the exact message after "<path>:"
BAD_MESSAGES = {
    "bad_enum": '6: trajectory.format: expected one of poly4d, compressed, got "compresed" (did you mean '
                "'compressed'?)",
    "bad_start_type": '5: fleet[0].start: expected [x, y, z] in metres, got [0.0, 0.0, "a"]',
    "bad_uri": "4: fleet[0].uri: expected radio://<dongle>/<channel 0-125>/<250K|1M|2M>[/<10 hex address>] or "
               'udp://<host>:<port>, got "radio://0/200/2M/E7E7E7E701"',
    "duplicate_id": "5: fleet[1].id: 1 is already used by fleet[0]",
    "duplicate_key": '7: takeoff.height_m: duplicate key "height_m"',
    "geofence_waypoint": "6: fleet[0].goal: expected inside the geofence [-1, -1, 0]..[1, 1, 2], got [1.5, 0, 1]",
    "missing_goal": "4: fleet[0]: missing 'goal' or 'waypoints' (where the drone flies)",
    "negative_speed": "6: trajectory.speed_mps: expected a number in m/s > 0, got -0.5",
    "not_a_mapping": "1: expected a mapping with keys schema_version, name, description, fleet, world, takeoff, "
                     'trajectory, policy, radio, telemetry, safety, got ["just", "a list"]',
    "start_in_obstacle": "9: fleet[0].start: [0.1, 0.1, 0] is inside world.obstacles[1] (x 0, y 0, radius 0.3 m): "
                         "0.141 m from its axis, expected >= radius + 0.046 m (the drone's arm)",
    "start_outside_room": "7: fleet[1].start: expected inside the room [-2, -2, 0]..[2, 2, 3], got [2.5, 0, 0]",
    "takeoff_above_ceiling": "5: takeoff.height_m: expected below the ceiling (2 m), got 2.5",
    "too_close_goal": "5: fleet[1].goal: goal 0.100 m from the goal of fleet[0] (cf01), closer than "
                      "safety.min_separation_m = 0.3 m",
    "too_close_start": "7: fleet[1].start: 0.200 m from fleet[0] (cf01) at the start, closer than "
                       "safety.min_separation_m = 0.3 m",
    "too_many_pieces": "8: fleet[0].waypoints: 37 trajectory pieces need 4884 B but the trajectory memory holds "
                       "4096 B: at most 31 poly4d pieces (132 B each); use fewer waypoints, a larger "
                       "trajectory.max_piece_length_m or trajectory.format: compressed",
    "unknown_key_typo": '8: trajectory.sped_mps: unknown key "sped_mps" (did you mean \'speed_mps\'?); expected one '
                        "of speed_mps, time_allocation, max_speed_mps, max_acc_mps2, format, hover_before_s, "
                        "hover_after_s, min_piece_duration_s, max_yaw_rate_radps, max_piece_length_m",
    "unknown_top_key": '5: wrold: unknown key "wrold" (did you mean \'world\'?); expected one of schema_version, '
                       "name, description, fleet, world, takeoff, trajectory, policy, radio, telemetry, safety",
    "waypoint_in_obstacle": "12: fleet[0].waypoints[1]: [1.1, 0.1, 1] is inside world.obstacles[0] (x 1, y 0, "
                            "radius 0.2 m): 0.141 m from its axis, expected >= radius + 0.046 m (the drone's arm)",
    "wrong_schema_version": "1: schema_version: expected 1 (the version this tool reads), got 2",
    "yaml_syntax": "5: not valid YAML: expected ',' or '}', but got '<scalar>'",
}


def _has_generator() -> bool:
    try:
        from learn_hil.sim.world import generate_obstacles  # noqa: F401
    except Exception:
        return False
    return True


def test_all_scenario_files_are_shipped():
    assert {p.stem for p in MISSIONS} == EXPECTED_MISSIONS


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_every_mission_loads_and_plans_within_memory(path):
    mission = load_mission(path)
    assert mission.name == path.stem and mission.source_text and mission.source_path == str(path)
    trajectories = plan_mission(mission)
    assert set(trajectories) == {d.id for d in mission.fleet}
    for drone in mission.fleet:
        traj = trajectories[drone.id]
        assert traj.n_pieces <= 31
        start = traj.evaluate(0.0)
        assert start[:3] == pytest.approx((drone.start_m[0], drone.start_m[1], mission.takeoff.height_m))
        assert traj.evaluate(traj.total_duration_s)[:3] == pytest.approx(drone.goal_m)
        assert 0.8 <= drone.goal_m[2] <= 1.0 or mission.name == "hover"
        assert traj.peak_speed_acc()[0] <= mission.trajectory.max_speed_mps + 1e-6


def test_paper_scenarios_have_the_paper_geometry():
    bilateral = load_mission(ROOT / "missions" / "bilateral_swap.yaml")
    assert len(bilateral.fleet) == 4
    for d in bilateral.fleet:  # diagonal swaps: the goal is the opposite corner
        assert d.goal_m[:2] == pytest.approx((-d.start_m[0], -d.start_m[1]))
    trajectories = plan_mission(bilateral)
    flight_s = (bilateral.takeoff.duration_s + bilateral.trajectory.hover_before_s
                + max(t.total_duration_s for t in trajectories.values()) + bilateral.trajectory.hover_after_s
                + bilateral.safety.land_duration_s)
    assert flight_s < 25.0
    assert len(load_mission(ROOT / "missions" / "high_conflict.yaml").fleet) == 3
    line = load_mission(ROOT / "missions" / "deployment_line.yaml")
    assert len(line.fleet) == 6 and all(o.radius_m == pytest.approx(0.305) for o in line.world.obstacles)
    assert all(math.dist(d.start_m[:2], d.goal_m[:2]) == pytest.approx(10.0) for d in line.fleet)
    for name in ("straight_line", "swap_goal"):
        m = load_mission(ROOT / "missions" / f"{name}.yaml")
        assert len(m.fleet) == 8 and m.world.random_obstacles is not None
        assert m.world.room_size_m == (8.0, 8.0, 3.0)
        assert all(d.start_m[0] == -3.5 and d.goal_m[0] == 3.5 for d in m.fleet)
        mirrored = all(d.goal_m[1] == pytest.approx(-d.start_m[1]) for d in m.fleet)
        assert mirrored == (name == "swap_goal")
    gaps = load_mission(ROOT / "missions" / "gap_test.yaml").world.obstacles
    widths = sorted({round(abs(a.y_m - b.y_m) - a.radius_m - b.radius_m, 3)
                     for a, b in zip(gaps[::2], gaps[1::2], strict=True)})
    assert widths == [0.2, 0.3, 0.4, 0.5, 0.6]


@pytest.mark.skipif(not _has_generator(), reason="learn_hil.sim.world.generate_obstacles not there yet")
def test_random_fields_are_generated_and_keep_starts_and_goals_clear():
    m = load_mission(ROOT / "missions" / "straight_line.yaml")
    obstacles = mission_obstacles(m)
    assert len(obstacles) > 0
    assert mission_obstacles(m) == obstacles  # same seed, same field


@pytest.mark.parametrize("name", sorted(BAD_MESSAGES))
def test_broken_mission_gives_its_precise_message(name):
    path = BAD / f"{name}.yaml"
    with pytest.raises(MissionError) as err:
        load_mission(path)
    assert str(err.value) == f"{path}:{BAD_MESSAGES[name]}"


def test_every_broken_file_has_an_expected_message():
    assert {p.stem for p in BAD.glob("*.yaml")} == set(BAD_MESSAGES) | {"random_obstacle_on_goal"}


@pytest.mark.skipif(not _has_generator(), reason="learn_hil.sim.world.generate_obstacles not there yet")
def test_goal_inside_a_generated_obstacle_is_rejected():
    with pytest.raises(MissionError, match=r":7: fleet\[0\].goal: .* is inside generated obstacle \d+ of "
                                           r"world.random_obstacles"):
        load_mission(BAD / "random_obstacle_on_goal.yaml")


def test_error_carries_file_line_and_key():
    with pytest.raises(MissionError) as err:
        load_mission_text("schema_version: 1\nname: x\nfleet:\n  - {id: 1, start: [0, 0, 0], goal: [1, 1, 1]}\n"
                          "radio:\n  k_nearest: 3\n", "inline.yaml")
    assert (err.value.file, err.value.line, err.value.key) == ("inline.yaml", 6, "radio.k_nearest")
    assert str(err.value) == "inline.yaml:6: radio.k_nearest: expected an integer >= 1 and <= 2, got 3"


def test_missing_file_is_a_mission_error(tmp_path):
    with pytest.raises(MissionError, match="cannot read the mission file"):
        load_mission(tmp_path / "nope.yaml")


def test_values_are_converted_into_typed_objects():
    m = load_mission_text(
        "schema_version: 1\nname: x\nfleet:\n"
        "  - {id: 3, uri: 'udp://127.0.0.1:19852', start: [0, 0, 0], start_yaw_deg: 90,\n"
        "     waypoints: [[0.5, 0, 1]], goal: [1, 1, 1], goal_yaw_deg: 180}\n"
        "world: {room_size_m: [5, 5, 3], obstacles: [[2, 2, 0.1], {x_m: -2, y_m: -2, radius_m: 0.2}]}\n"
        "telemetry: {groups: [state, tof]}\nsafety: {geofence_m: [[-2, -2, 0], [2, 2, 2.5]]}\n")
    d = m.fleet[0]
    assert isinstance(d, Drone) and d.name == "cf03" and d.uri == "udp://127.0.0.1:19852"
    assert d.waypoints_m == ((0.5, 0.0, 1.0), (1.0, 1.0, 1.0)) and d.goal_m == (1.0, 1.0, 1.0)
    assert d.start_yaw_rad == pytest.approx(math.pi / 2) and d.goal_yaw_rad == pytest.approx(math.pi)
    assert m.world.obstacles[1].radius_m == 0.2 and m.telemetry.groups == ("state", "tof")
    traj = plan_mission(m)[3]
    assert traj.evaluate(0.0)[3] == pytest.approx(math.pi / 2)
    assert traj.evaluate(traj.total_duration_s)[3] == pytest.approx(math.pi)


def test_validate_mission_checks_missions_built_in_code():
    ok = Mission(name="code", fleet=(Drone(1, "cf01", None, (0.0, 0.0, 0.0), 0.0, ((1.0, 0.0, 1.0),)),))
    validate_mission(ok)
    bad = Mission(name="code", fleet=(Drone(1, "cf01", "tcp://x", (0.0, 0.0, 0.0), 0.0, ((1.0, 0.0, 1.0),)),))
    with pytest.raises(MissionError, match=r"fleet\[0\].uri: expected radio://"):
        validate_mission(bad)


def test_json_schema_is_valid_and_accepts_every_mission():
    schema = mission_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for path in MISSIONS:
        validator.validate(yaml.safe_load(path.read_text()))
    assert not validator.is_valid({"schema_version": 1, "name": "x", "fleet": [{"id": 1, "start": [0, 0, 0]}]})
    assert not validator.is_valid(yaml.safe_load((BAD / "unknown_key_typo.yaml").read_text()))
    json.dumps(schema)
