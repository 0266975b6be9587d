"""Every experiment runs with --trials 2 (short episodes) and writes its tables; sweeps resume and
are deterministic for a seed."""

from __future__ import annotations

import csv
import json

import pytest

from learn_hil.errors import SimulationError

DUR = 0.2  # s per episode: the plumbing, not the physics


@pytest.mark.parametrize("name", ["straight-line", "swap-goal", "comm-frequency", "scaling", "gap", "unilateral-swap",
                                  "bilateral-swap", "high-conflict", "traversability"])
def test_each_experiment_writes_its_table(name, tmp_path):
    from learn_hil.experiments import get_family, run_experiment

    fam = get_family(name)
    ctrl = "learn" if name in ("straight-line", "comm-frequency") else "sbc"
    res = run_experiment(name, trials=2, seed=3, controller=ctrl, out_dir=tmp_path, workers=1, duration_s=DUR,
                         progress=False)
    md = (tmp_path / "table.md").read_text()
    assert md.startswith(f"# {fam.title}")
    rows = list(csv.DictReader((tmp_path / "table.csv").open()))
    assert rows and all(r["controller"] == ctrl for r in rows)
    if fam.bins is None:
        assert [r["condition"] for r in rows] == [c.label for c in fam.conditions]
        assert all(r["trials"] == "2" for r in rows)
    else:
        assert sum(int(r["trials"]) for r in rows) == 2 * len(fam.conditions) and rows[0]["condition"].startswith("T [")
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert len(lines) == 2 * len(fam.conditions) == res["ran"]
    if ctrl == "learn":
        assert "WARNING" in md or "LEARN policy" in md
    for r in res["rows"]:
        assert 0.0 <= r["quad_success"] <= 1.0


def test_both_controllers_paired_and_deterministic(tmp_path):
    from learn_hil.experiments import run_experiment

    a = run_experiment("high-conflict", trials=2, seed=5, out_dir=tmp_path / "a", workers=1, duration_s=DUR,
                       progress=False)
    b = run_experiment("high-conflict", trials=2, seed=5, out_dir=tmp_path / "b", workers=2, duration_s=DUR,
                       progress=False)
    assert [r["controller"] for r in a["rows"]] == ["learn", "sbc"]
    strip = [{k: v for k, v in r.items()} for r in a["rows"]]
    assert strip == b["rows"]  # process pool or inline: the same numbers
    ra = sorted(json.loads(x)["world_seed"] for x in (tmp_path / "a" / "trials.jsonl").read_text().splitlines())
    assert ra[0] == ra[1] and ra[2] == ra[3]  # learn and sbc fly the same worlds


def test_resume_skips_done_trials(tmp_path):
    from learn_hil.experiments import run_experiment

    first = run_experiment("gap", trials=2, seed=1, controller="sbc", out_dir=tmp_path, workers=1, duration_s=DUR,
                           progress=False)
    jsonl = tmp_path / "trials.jsonl"
    lines = jsonl.read_text().splitlines()
    jsonl.write_text("\n".join(lines[:6]) + "\n" + lines[6][:20])  # killed mid-write
    again = run_experiment("gap", trials=2, seed=1, controller="sbc", out_dir=tmp_path, workers=1, duration_s=DUR,
                           progress=False)
    assert again["resumed"] == 6 and again["ran"] == 4
    assert again["rows"] == first["rows"]


def test_bad_inputs(tmp_path):
    from learn_hil.experiments import run_experiment

    with pytest.raises(SimulationError, match="unknown experiment"):
        run_experiment("nope", trials=1, out_dir=tmp_path)
    with pytest.raises(SimulationError, match="--trials"):
        run_experiment("gap", trials=0, out_dir=tmp_path, controller="sbc")
    try:
        import ray  # noqa: F401
    except ImportError:
        with pytest.raises(SimulationError, match=r"pip install 'learn-hil\[ray\]'"):
            run_experiment("gap", trials=1, out_dir=tmp_path, controller="sbc", ray_address="127.0.0.1:6379",
                           progress=False)


def test_cli_experiment(tmp_path, capsys):
    from learn_hil.cli import main

    main(["experiment", "bilateral-swap", "--trials", "2", "--controller", "sbc", "--out", str(tmp_path),
          "--workers", "1", "--duration-s", str(DUR), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["rows"][0]["condition"] == "gap 0.5 m" and (tmp_path / "table.md").is_file()
