"""Analysis of a synthetic recording with known arrivals, collisions and a link gap."""

from __future__ import annotations

import json

import numpy as np
import pytest


def _mission():
    from learn_hil.mission import Cylinder, Drone, Mission, World

    fleet = (
        Drone(0, "cf01", None, (-2.0, -1.0, 0.0), 0.0, ((2.0, -1.0, 0.8),)),   # arrives cleanly
        Drone(1, "cf02", None, (-2.0, 1.0, 0.0), 0.0, ((2.0, 1.0, 0.8),)),     # arrives, but hits drone 2
        Drone(2, "cf03", None, (0.0, 3.0, 0.0), 0.0, ((0.0, -1.0, 0.8),)),     # hits the pole and drone 1, stops short
    )
    return Mission("known", fleet, world=World(obstacles=(Cylinder(0.0, 2.0, 0.1),)))


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    from learn_hil.telemetry import FlightRecorder, read_recording

    mission = _mission()
    t = np.arange(0, 10.0 + 1e-9, 0.01)
    s = np.clip(t / 8.0, 0, 1)[:, None]
    starts = np.array([[-2, -1, 0.8], [-2, 1, 0.8], [0, 3, 0.8]])
    goals = np.array([[2, -1, 0.8], [2, 1, 0.8], [0, -1, 0.8]])
    path = tmp_path_factory.mktemp("an") / "known.mcap"
    with FlightRecorder(path, mission, backend="synthetic", policy_hash="deadbeef", rrd=False) as rec:
        for i in range(3):
            p = starts[i] + s * (goals[i] - starts[i])
            if i == 2:  # stops 0.5 m short of its goal
                p = starts[i] + np.minimum(s, 0.875) * (goals[i] - starts[i])
            v = np.gradient(p, t, axis=0)
            cols = {"t_s": t, "onboard_ms": np.round(t * 1000), "pos_m": p, "vel_mps": v,
                    "goal": np.concatenate([p, v, np.zeros((len(t), 7))], axis=1),
                    "thrust": np.full((len(t), 4), 0.4), "attention": np.full((len(t), 9), 1 / 3),
                    "tof_mm": np.full((len(t), 32), 1500), "link_quality": np.full(len(t), 0.9)}
            if i == 0:  # a 0.5 s radio gap
                keep = (t < 3.0) | (t >= 3.5)
                cols = {k: x[keep] for k, x in cols.items()}
            rec.add_samples(i, cols)
    return read_recording(path)


def test_known_metrics(recording):
    from learn_hil.analysis import analyze_recording

    a = analyze_recording(recording)
    m = a["metrics"]
    assert m["drones"] == 3
    assert m["quad_success"] == pytest.approx(1 / 3)   # only drone 0
    assert m["overall_success"] == 0.0
    assert m["incomplete"] == 1.0                      # drone 2 never arrived
    assert m["qq_collision"] == pytest.approx(2 / 3)   # drones 1 and 2
    assert m["qo_collision"] == pytest.approx(1 / 3)   # drone 2 through the pole
    assert m["distance_m"] == pytest.approx((4 + 4 + 3.5) / 3, abs=0.02)
    pd = a["per_drone"]
    assert pd["0"]["arrived"] and pd["1"]["arrived"] and not pd["2"]["arrived"]
    assert pd["2"]["final_error_m"] == pytest.approx(0.5, abs=1e-3)
    assert pd["1"]["qq_contact"] and pd["2"]["qq_contact"] and not pd["0"]["qq_contact"]
    sep = a["separations"]
    assert sep["drone_drone_min_m"] < 0.01 and sorted(sep["drone_drone_pair"]) == [1, 2]
    assert sep["drone_drone_t_s"] == pytest.approx(4.0, abs=0.02)  # they meet half-way, at t = 4 s
    assert sep["drone_obstacle_min_m"] < 0.0 and sep["drone_obstacle_drone"] == 2
    link = pd["0"]["link"]
    assert link["max_gap_s"] == pytest.approx(0.51, abs=0.011) and link["max_gap_at_t_s"] == pytest.approx(2.99, abs=0.011)
    assert link["gaps_over_3x_median"] == 1 and pd["1"]["link"]["gaps_over_3x_median"] == 0
    assert link["link_quality"]["mean"] == pytest.approx(0.9, abs=1e-6)
    assert pd["1"]["tracking"]["max_m"] == pytest.approx(0.0, abs=1e-5)


def test_plots_and_report(recording, tmp_path):
    from learn_hil.analysis import analyze_recording
    from learn_hil.analysis.plots import make_plots
    from learn_hil.analysis.report import write_report

    a = analyze_recording(recording)
    plots = make_plots(recording, tmp_path / "plots")
    assert set(plots) == {"paths", "tof", "thrust", "attention", "speed"}
    for p in plots.values():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = write_report(a, plots, tmp_path / "report.md").read_text()
    assert "![paths](plots/paths.png)" in md and "quad_success" in md and "cf03 (2)" in md


def test_cli_analyze(recording, tmp_path, capsys):
    from learn_hil.cli import main

    report = tmp_path / "r" / "flight.md"
    main(["analyze", str(recording.path), "--report", str(report), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["metrics"]["qq_collision"] == pytest.approx(2 / 3)
    assert report.is_file() and (tmp_path / "r" / "flight_plots" / "tof.png").is_file()


def test_analyze_the_bilateral_swap_flight(bilateral_flight, tmp_path, capsys):
    """`learn-hil analyze` on what `fly missions/bilateral_swap.yaml` leaves: arrival judged at the
    landing command, every drone arrived without contact, plots and report written."""
    from learn_hil.cli import main

    main(["analyze", str(bilateral_flight.log_path), "--report", str(tmp_path / "r.md"), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["drones"] == 4 and out["landing_command_t_s"] is not None
    assert out["metrics"]["quad_success"] == 1.0 and out["metrics"]["qq_collision"] == 0.0, (out["metrics"], out["per_drone"])
    assert 4.0 < out["metrics"]["distance_m"] < 10.0  # 4.2 m diagonal + 0.9 m climb + avoidance
    for e in out["per_drone"].values():
        assert e["arrived"] and e["landed_xy_error_m"] < 0.1
    assert out["separations"]["drone_drone_min_m"] > 0.092
    assert (tmp_path / "r.md").exists() and len(out["plots"]) >= 3
