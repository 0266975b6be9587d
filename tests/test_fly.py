"""End to end: `learn-hil fly` over the real cflib against the real virtual fleet."""

import dataclasses
import json
import re
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from learn_hil.cli import main
from learn_hil.errors import FleetError
from learn_hil.fleet import run_mission
from learn_hil.fleet.bench import grid_mission

MISSIONS = Path(__file__).resolve().parents[1] / "missions"


def _fly_cli(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    return exc.value.code, capsys.readouterr()


def _check_landed_at_goals(summary: dict, recording_path: str):
    from learn_hil.telemetry import read_recording

    assert summary["outcome"] == "completed", summary["reason"]
    for d in summary["drones"]:
        assert d["status"] == "landed", d
        assert d["landing_error_xy_m"] < 0.1, d
    rec = read_recording(recording_path)
    assert set(rec.drones) == {d["id"] for d in summary["drones"]}
    goals = {d["id"]: d["goal_m"] for d in summary["drones"]}
    for drone_id, cols in rec.drones.items():
        assert len(cols["t_s"]) > 50 and np.isfinite(cols["pos_m"]).all()
        assert np.hypot(*(cols["pos_m"][-1, :2] - np.asarray(goals[drone_id][:2]))) < 0.1
        assert cols["pos_m"][-1, 2] < 0.1
    # No collision: the closest approach of two airborne drones, from the recording itself.
    t = np.linspace(0.0, summary["duration_s"], 2000)
    ids = sorted(rec.drones)
    pos = np.stack([np.stack([np.interp(t, rec.drones[i]["t_s"], rec.drones[i]["pos_m"][:, k]) for k in range(3)], -1)
                    for i in ids])  # (n, T, 3)
    pos[pos[..., 2] < 0.1] = np.nan
    d = np.linalg.norm(pos[:, None] - pos[None, :], axis=-1)
    d[np.arange(len(ids)), np.arange(len(ids))] = np.inf
    closest = float(np.nanmin(d)) if np.isfinite(d).any() else np.inf
    assert summary["collisions"] == 0
    assert closest > 0.092, f"drones came within {closest:.3f} m"


def test_fly_hover_mission_lands_every_drone_at_its_goal(tmp_path, capsys, monkeypatch):
    path = MISSIONS / "hover.yaml"
    monkeypatch.setenv("LEARN_HIL_VCF_BASE_PORT", "19610")
    monkeypatch.setenv("LEARN_HIL_TOC_CACHE", str(tmp_path / "toc"))
    try:
        main(["fly", str(path), "--backend", "virtual", "--out", str(tmp_path), "--json"])
    except SystemExit as exc:
        assert exc.code in (0, None), capsys.readouterr().err
    out = capsys.readouterr().out
    summary = json.loads(out)
    assert Path(summary["log_path"]).exists()
    _check_landed_at_goals(summary, summary["log_path"])


def test_fly_bilateral_swap_lands_at_the_goals_without_collision(bilateral_flight):
    """The session's one bilateral-swap flight (tests/conftest.py), reused by replay and analysis."""
    _check_landed_at_goals(bilateral_flight.summary.to_dict(), bilateral_flight.summary.log_path)


def test_the_shipped_bilateral_swap_is_flown_by_the_policy_in_the_c_core(bilateral_learn_flight):
    """The README's first command: `missions/bilateral_swap.yaml` as shipped (policy.controller: learn). The C core
    flies every drone from the hover before the trajectories to the hover after them, each drone at the yaw of its
    diagonal (taken off at it: no yaw step when the policy engages), and the flight replays exactly."""
    from learn_hil import wire
    from learn_hil.replay import replay_recording
    from learn_hil.telemetry import read_recording

    s = bilateral_learn_flight.summary
    assert bilateral_learn_flight.mission.policy.controller == "learn"
    assert s.outcome == "completed", s.reason
    rec = read_recording(s.log_path)
    assert set(json.loads(rec.info["flight_controller"]).values()) == {"learn"}
    for d in bilateral_learn_flight.mission.fleet:
        cols = rec.drones[d.id]
        learn = np.flatnonzero(cols["mode"] == wire.MODE_LEARN)
        assert len(learn) > 1000  # ~12 s of trajectory and holds at 100 Hz
        yaw = 2 * np.arctan2(cols["quat_xyzw"][learn, 2], cols["quat_xyzw"][learn, 3])
        yaw_err = np.abs(np.angle(np.exp(1j * (yaw - d.start_yaw_rad))))
        assert np.median(yaw_err) < 0.05, d  # faces its diagonal (a contact may spin it for a moment)
        engage = learn[:50]  # the hover where the policy takes over: at its yaw and height, no step
        assert yaw_err[:50].max() < 0.05 and np.abs(cols["pos_m"][engage, 2] - d.goal_m[2]).max() < 0.1, d
    far = [e for e in s.drones if e.status != "landed" or e.landing_error_xy_m > 0.3]
    assert len(far) <= 1, far  # at most the one drone of a contact (about one flight in four) lands off its corner
    assert replay_recording(s.log_path)["match"] is True


def test_flight_records_onboard_params_and_who_flew(bilateral_flight, ccore_hover_flight):
    from learn_hil.telemetry import read_recording

    info = read_recording(bilateral_flight.log_path).info
    assert info["thrust_offset"] == "0.0" and info["tof_alpha"] == "1.0" and info["stale_ms"] == "500"
    params = json.loads(info["onboard_params"])
    # the fixture flies bilateral_swap.yaml with the SBC baseline (policy.controller: sbc): the stock controller slot
    assert bilateral_flight.mission.policy.controller == "sbc"
    assert set(params) == {"1", "2", "3", "4"} and params["1"]["stabilizer.controller"] == "1"
    assert set(json.loads(info["flight_controller"]).values()) == {"classic"}
    info = read_recording(ccore_hover_flight.log_path).info
    assert json.loads(info["flight_controller"]) == {"1": "learn"}
    assert int(json.loads(info["onboard_params"])["1"]["learn.hash"]) == int(info["policy_hash"], 16)


def test_c_core_hover_flight_is_flown_by_the_policy(ccore_hover_flight):
    from learn_hil import wire
    from learn_hil.telemetry import read_recording

    s = ccore_hover_flight.summary
    assert s.drones[0].status in ("landed", "airborne") and s.drones[0].policy_hash == read_recording(
        s.log_path).info["policy_hash"]
    mode = read_recording(s.log_path).drones[1]["mode"]
    assert (mode == wire.MODE_LEARN).sum() > 100


def test_a_drone_that_stops_answering_ends_the_flight_cleanly(tmp_path):
    mission = grid_mission(3, name="kill", hover_s=4.0)
    safety = dataclasses.replace(mission.safety, link_lost_timeout_s=0.5, on_link_lost="land_all")
    mission = dataclasses.replace(mission, safety=safety)

    ready_at = []

    def kill_later(_flight, target):
        ready_at.append(time.monotonic())
        threading.Timer(3.0, lambda: target.fleet.inject(1, "silent")).start()

    summary = run_mission(mission, backend="virtual", out_dir=tmp_path, progress=False, base_port=19630,
                          cache_dir=tmp_path / "toc", on_ready=kill_later)
    wall = time.monotonic() - ready_at[0]  # from the fleet being ready (connect and TOC time vary with load)
    assert summary.outcome == "aborted" and "cf01" in summary.reason
    by_name = {d.name: d for d in summary.drones}
    assert by_name["cf01"].status == "lost"
    assert by_name["cf00"].status == "landed" and by_name["cf02"].status == "landed"
    assert any("link lost" in e["text"] and e["drone_id"] == 1 for e in summary.events)
    # Ended by the abort, well before the mission's own end (3 s + 0.5 s + landing; un-aborted, the same flight
    # takes about 12.8 s from ready, this one about 8 s).
    assert wall < 3.0 + 0.5 + mission.safety.land_duration_s + 5.0
    from learn_hil.telemetry import read_recording

    rec = read_recording(summary.log_path)
    assert any("link lost" in e.text for e in rec.events)
    assert len(rec.drones[0]["t_s"]) > 20


def test_a_drone_off_its_plan_lands_the_fleet(tmp_path, monkeypatch):
    """The plan-deviation abort: with the threshold below what a hover's tracking error reaches, the flight
    ends early with every drone landed and the reason naming the drone and its error."""
    from learn_hil.fleet import safety

    monkeypatch.setattr(safety, "TRACKING_ABORT_M", 1e-4)
    mission = grid_mission(2, name="offplan", hover_s=6.0)
    summary = run_mission(mission, backend="virtual", out_dir=tmp_path, progress=False, base_port=19650,
                          cache_dir=tmp_path / "toc")
    assert summary.outcome == "aborted" and "off its plan" in summary.reason, summary.reason
    assert all(d.status == "landed" for d in summary.drones), [d.status for d in summary.drones]
    assert any(d.max_tracking_error_m > 1e-4 for d in summary.drones)


def test_bad_input_exits_2_before_anything_moves(tmp_path, capsys):
    code, cap = _fly_cli(["fly", str(tmp_path / "missing.yaml"), "--backend", "virtual"], capsys)
    assert code == 2 and "missing.yaml" in cap.err
    mission_yaml = tmp_path / "m.yaml"
    mission_yaml.write_text("name: x\n")
    code, cap = _fly_cli(["fly", str(mission_yaml), "--backend", "warp"], capsys)
    assert code == 2 and "warp" in cap.err


def test_radio_backend_without_a_crazyradio_refuses(tmp_path):
    mission = grid_mission(1)
    drone = dataclasses.replace(mission.fleet[0], uri="radio://0/80/2M/E7E7E7E7E7")
    mission = dataclasses.replace(mission, fleet=(drone,))
    with pytest.raises(FleetError, match="Crazyradio"):
        run_mission(mission, backend="radio", out_dir=tmp_path, progress=False)
    assert not list(tmp_path.glob("*.mcap"))  # refused before any recording or link


def test_fly_controller_override_is_recorded_as_flown_and_checked(tmp_path, capsys):
    from learn_hil.cli.fly import _with_controller
    from learn_hil.errors import MissionError
    from learn_hil.mission import load_mission

    m = load_mission(MISSIONS / "bilateral_swap.yaml")
    assert _with_controller(m, None, None) is m
    learn = _with_controller(m, "learn", None)
    assert learn.policy.controller == "learn" and learn.source_text is None  # the recording dumps it as flown
    ckpt = tmp_path / "p.pt"
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint

    save_checkpoint(ckpt, fresh_actor(0))
    named = _with_controller(m, None, ckpt)
    assert named.policy.controller == "learn" and named.policy.checkpoint == str(ckpt)
    with pytest.raises(MissionError, match="--policy flies the learned policy"):
        _with_controller(m, "sbc", ckpt)
    for argv in (["fly", str(MISSIONS / "hover.yaml"), "--controller", "pid"],
                 ["fly", str(MISSIONS / "hover.yaml"), "--policy", str(tmp_path / "missing.pt")]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
    assert "expected learn, sbc or tracking" in capsys.readouterr().err


SLOW_MOTION_MISSION = """\
schema_version: 1
name: slowmo
fleet:
  - {id: 1, start: [-0.8, 0.0, 0.0], goal: [0.8, 0.0, 1.0]}
takeoff: {height_m: 1.0, duration_s: 1.0}
trajectory: {speed_mps: 0.8, hover_before_s: 0.3, hover_after_s: 0.5}
world: {room_size_m: [4.0, 4.0, 3.0]}
policy: {controller: tracking}
"""


def test_phases_are_timed_on_the_drones_clocks_in_slow_motion(tmp_path, capsys):
    """A virtual fleet at 0.4x real time (what a busy machine amounts to, made even): the ground waits
    for the drones' clocks, so the drone is at its goal when the land command goes out, the recording's
    timeline holds the mission's own phase lengths, and the slow clocks are reported."""
    from learn_hil.analysis import analyze_recording
    from learn_hil.mission import load_mission
    from learn_hil.telemetry import read_recording
    from learn_hil.trajectory import plan_mission

    path = tmp_path / "slowmo.yaml"
    path.write_text(SLOW_MOTION_MISSION)
    mission = load_mission(path)
    traj_s = float(plan_mission(mission)[1].total_duration_s)
    ready = []
    summary = run_mission(mission, backend="virtual", out_dir=tmp_path, progress=False, base_port=19670,
                          cache_dir=tmp_path / "toc", sim_speed=0.4, on_ready=lambda *_: ready.append(time.monotonic()))
    wall_s = time.monotonic() - ready[0]
    assert summary.outcome == "completed", summary.reason
    onboard_s = 1.0 + 0.3 + traj_s + 0.5 + mission.safety.land_duration_s  # the phases by the drone's clock
    assert wall_s > 0.9 * onboard_s / 0.4, (wall_s, onboard_s)
    rec = read_recording(summary.log_path)
    t = {e.text.split(":")[0]: e.t_s for e in rec.events}
    held_s = t["landing all drones"] - t["trajectories started"]
    assert held_s == pytest.approx(traj_s + 0.5, abs=0.25), (held_s, traj_s)
    rates = [float(m.group(1)) for e in rec.events if (m := re.search(r"clocks run at ([0-9.]+)x", e.text))]
    assert len(rates) == 1 and rates[0] == pytest.approx(0.4, abs=0.05), [e.text for e in rec.events]
    a = analyze_recording(rec)
    assert a["per_drone"]["1"]["arrived"] and a["per_drone"]["1"]["final_error_m"] < 0.1, a["per_drone"]
    assert summary.drones[0].status == "landed" and summary.drones[0].landing_error_xy_m < 0.1


def test_sim_speed_outside_its_range_exits_2(tmp_path, capsys):
    code, cap = _fly_cli(["fly", str(MISSIONS / "hover.yaml"), "--backend", "virtual", "--sim-speed", "3"], capsys)
    assert code == 2 and "sim speed 3" in cap.err and "[0.05, 1]" in cap.err
