"""`learn-hil mission check|schema`, `learn-hil plan`, `learn-hil bench minsnap`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from learn_hil.cli import main

ROOT = Path(__file__).resolve().parents[1]
MISSIONS = sorted(str(p) for p in (ROOT / "missions").glob("*.yaml"))
BAD = ROOT / "tests" / "data" / "bad_missions"


def _run(capsys, argv: list[str]) -> tuple[int, str, str]:
    try:
        main(argv)
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_check_passes_every_shipped_mission(capsys):
    code, out, err = _run(capsys, ["mission", "check", *MISSIONS])
    assert code == 0, err
    assert out.count("OK ") == len(MISSIONS) and err == ""


@pytest.mark.parametrize("path", sorted(BAD.glob("*.yaml")), ids=lambda p: p.stem)
def test_check_reports_each_broken_mission_in_one_line_with_exit_2(capsys, path):
    code, out, err = _run(capsys, ["mission", "check", str(path)])
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"learn-hil: error: {path}:")
    assert "Traceback" not in err


def test_check_reports_good_and_bad_files_together(capsys):
    code, out, err = _run(capsys, ["mission", "check", MISSIONS[0], str(BAD / "bad_enum.yaml"), "nope.yaml"])
    assert code == 2
    assert out.startswith("OK ")
    assert "bad_enum.yaml:6: trajectory.format" in err and "nope.yaml: cannot read" in err


def test_check_json(capsys):
    code, out, _ = _run(capsys, ["mission", "check", "--json", MISSIONS[0]])
    assert code == 0
    assert json.loads(out)["ok"][0]["file"] == MISSIONS[0]


def test_schema_prints_json_schema(capsys):
    code, out, _ = _run(capsys, ["mission", "schema"])
    assert code == 0
    schema = json.loads(out)
    assert schema["$schema"].startswith("https://json-schema.org/") and "fleet" in schema["required"]


def test_plan_json_prints_valid_trajectories(capsys):
    from learn_hil.trajectory import PiecewisePolynomial

    code, out, _ = _run(capsys, ["plan", str(ROOT / "missions" / "bilateral_swap.yaml"), "--json"])
    assert code == 0
    report = json.loads(out)
    assert len(report["drones"]) == 4
    for d in report["drones"]:
        assert d["bytes"] == 132 * d["n_pieces"] <= report["memory_bytes"]
        coeffs = [[p["coefficients"][a] for a in ("x", "y", "z", "yaw")] for p in d["pieces"]]
        traj = PiecewisePolynomial(coeffs, [p["duration_s"] for p in d["pieces"]])
        assert traj.total_duration_s == pytest.approx(d["total_duration_s"])
        assert traj.peak_speed_acc()[0] == pytest.approx(d["peak_speed_mps"], rel=0.02)


def test_plan_table_and_plot(capsys, tmp_path):
    png = tmp_path / "plan.png"
    code, out, _ = _run(capsys, ["plan", str(ROOT / "missions" / "gap_test.yaml"), "--plot", str(png)])
    assert code == 0 and "cf01" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_plan_of_a_broken_mission_is_one_line_exit_2(capsys):
    code, _, err = _run(capsys, ["plan", str(BAD / "duplicate_id.yaml")])
    assert code == 2 and "fleet[1].id: 1 is already used by fleet[0]" in err


def test_bench_minsnap_json(capsys):
    code, out, _ = _run(capsys, ["bench", "minsnap", "--json", "--repeats", "2"])
    assert code == 0
    rows = json.loads(out)["rows"]
    assert [r["waypoints"] for r in rows] == [2, 5, 10, 30]
    assert all(r["max_coeff_diff"] < 1e-2 and r["speedup"] > 0 for r in rows)


def test_console_entry_point_exit_code_via_subprocess():
    proc = subprocess.run([sys.executable, "-m", "learn_hil", "mission", "check", str(BAD / "bad_start_type.yaml")],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2
    assert 'fleet[0].start: expected [x, y, z] in metres, got [0.0, 0.0, "a"]' in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "learn_hil", "plan", "missions/bilateral_swap.yaml", "--json"],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 0 and json.loads(proc.stdout)["mission"] == "bilateral_swap"


def test_usage_errors_are_one_message_and_exit_2_not_a_traceback(capsys):
    from learn_hil.cli import main

    for argv in (["plan", "--no-such-option"], ["sim", "missions/hover.yaml", "--trials", "x"], ["fly"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2, argv
        err = capsys.readouterr().err
        assert "Error:" in err and "Traceback" not in err, err
