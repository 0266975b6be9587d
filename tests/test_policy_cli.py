"""`learn-hil policy info|export` through the real CLI entry point."""

from __future__ import annotations

import json
import subprocess
import sys

from learn_hil.cli import main
from learn_hil.policy.checkpoint import fresh_actor, policy_hash, save_checkpoint


def run_cli(args, capsys):
    code = 0
    try:
        main(args)
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_info_json_of_a_checkpoint(tmp_path, capsys):
    actor = fresh_actor(seed=4, hidden=16)
    path = tmp_path / "p.pt"
    save_checkpoint(path, actor, meta={"seed": 4, "config": {"stage": "dagger"}})
    code, out, _ = run_cli(["policy", "info", str(path), "--json"], capsys)
    assert code == 0
    info = json.loads(out)
    assert info["architecture"]["hidden"] == 16
    assert info["parameters"] == 3204 and info["parameter_bytes_float32"] == 4 * 3204
    assert info["hash"] == policy_hash(actor)
    assert info["meta"]["config"] == {"stage": "dagger"}
    assert [a["name"] for a in info["arrays"]][:3] == ["obs_mean", "obs_std", "self_w"]


def test_info_text_of_an_h64_checkpoint(tmp_path, capsys):
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint

    save_checkpoint(tmp_path / "h64.pt", fresh_actor(seed=0, hidden=64))
    code, out, _ = run_cli(["policy", "info", str(tmp_path / "h64.pt")], capsys)
    assert code == 0
    assert "37380" in out and "hash" in out


def test_info_without_checkpoint_describes_the_shipped_policy(capsys):
    from learn_hil.policy.checkpoint import default_checkpoint_path

    code, out, _ = run_cli(["policy", "info"], capsys)
    assert code == 0
    assert str(default_checkpoint_path()) in out


def test_info_missing_checkpoint_is_one_line_exit_2(tmp_path, capsys):
    code, _, err = run_cli(["policy", "info", str(tmp_path / "none.pt")], capsys)
    assert code == 2
    assert "none.pt: policy checkpoint not found" in err and err.count("\n") == 1


def test_export_writes_header_with_the_hash(tmp_path, capsys):
    actor = fresh_actor(seed=2, hidden=16)
    path = tmp_path / "p.pt"
    save_checkpoint(path, actor)
    header = tmp_path / "learn_weights.h"
    code, out, err = run_cli(["policy", "export", str(path), "--out", str(header), "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["hash"] == policy_hash(actor)
    assert f"0x{policy_hash(actor)}" in header.read_text()


def test_registering_the_policy_commands_does_not_import_torch():
    code = ("import sys, typer\nfrom learn_hil.cli import policy\n"
            "policy.register(typer.Typer(), typer.Typer())\n"
            "assert 'torch' not in sys.modules, 'torch imported'\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
