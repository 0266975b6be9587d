"""Training pipeline: config errors, a short DAgger run that learns, checkpoint -> C export, PPO updates."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.errors import LearnHilError
from learn_hil.train.config import TrainConfigError, config_from_dict, load_config

TINY = {"seed": 3, "dagger": {"iterations": 2, "worlds": 2, "drones": 4, "sample_every": 1, "epochs": 6,
                              "batch_size": 256, "lr": 0.003, "lr_final": 0.001},
        "scenarios": {"weights": {"straight-line": 1.0}}}


def test_shipped_recipe_loads():
    from pathlib import Path

    cfg = load_config(Path(__file__).resolve().parents[1] / "learn_hil" / "policies" / "default_train.yaml")
    assert cfg.dagger.iterations >= 2 and cfg.hidden == 32


def test_bad_key_names_file_and_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("dagger:\n  iterations: 2\n  itterations: 3\n")
    with pytest.raises(TrainConfigError) as exc:
        load_config(path)
    msg = str(exc.value)
    assert str(path) in msg and "dagger.itterations" in msg and "unknown key" in msg
    assert isinstance(exc.value, LearnHilError)


@pytest.mark.parametrize("data, key", [
    ({"dagger": {"beta0": 1.5}}, "dagger.beta0"),
    ({"dagger": {"worlds": "many"}}, "dagger.worlds"),
    ({"scenarios": {"weights": {"loop-the-loop": 1.0}}}, "scenarios.weights.loop-the-loop"),
    ({"randomization": {"mass_scale": [1.2, 0.8]}}, "randomization.mass_scale"),
    ({"device": "tpu"}, "device"),
    ([1, 2], "top level"),
])
def test_bad_values_are_named(data, key):
    with pytest.raises(TrainConfigError, match=key):
        config_from_dict(data, "cfg.yaml")


def test_cli_bad_config_exits_2(tmp_path, capsys):
    from learn_hil.cli import main

    path = tmp_path / "bad.yaml"
    path.write_text("ppo: {bogus: 1}\n")
    with pytest.raises(SystemExit) as exc:
        main(["train", str(path), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "ppo.bogus" in err and str(path) in err and len(err.strip().splitlines()) == 1


def test_imitation_loss_ignores_beyond_saturation():
    import torch

    from learn_hil.train.dagger import imitation_loss

    target = torch.tensor([[1.0, -1.0, 0.0, 0.5]])
    assert float(imitation_loss(torch.tensor([[3.0, -2.0, 0.0, 0.5]]), target)) == 0.0
    assert float(imitation_loss(torch.tensor([[0.0, 0.0, 0.0, 0.5]]), target)) == pytest.approx(0.5)
    assert float(imitation_loss(torch.tensor([[3.0, -2.0, 0.0, 0.5]]), target, "mse")) == pytest.approx(5.0 / 4)


def test_short_training_reduces_loss_and_exports(tmp_path):
    from learn_hil.policy.checkpoint import load_checkpoint, policy_hash
    from learn_hil.policy.export import export_header
    from learn_hil.train.trainer import train

    cfg = config_from_dict(TINY, "tiny")
    summary = train(cfg, tmp_path / "run", max_steps=120, evaluate=False)
    hist = summary["dagger"]
    assert sum(r["samples_new"] for r in hist) >= 1500  # a few thousand samples
    first = hist[0]
    # the fresh (normalised) actor's loss on the expert data vs the loss after training on it
    assert first["loss"] < 0.5 * first["loss_new_before"]
    assert hist[-1]["beta"] < 1.0 and hist[0]["beta"] == 1.0
    assert (tmp_path / "run" / "curves.csv").read_text().count("\n") == 3  # header + 2 iterations
    actor, meta = load_checkpoint(tmp_path / "run" / "best.pt")
    assert meta["seed"] == 3 and meta["stage"] == "dagger"
    assert not np.allclose(actor.obs_std.numpy(), 1.0)  # the normalisation was fitted and stored
    header = tmp_path / "learn_weights.h"
    digest = export_header(actor, (actor.obs_mean.numpy(), actor.obs_std.numpy()), header)
    assert digest == policy_hash(actor) == meta["hash"]
    assert digest in header.read_text()


def test_ppo_runs_and_updates():
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.ppo import run_ppo

    torch.set_num_threads(1)
    cfg = config_from_dict({"ppo": {"enabled": True, "iterations": 2, "worlds": 1, "drones": 3, "horizon_steps": 20,
                                    "epochs": 2, "minibatch": 32, "sbc_stage_after": 1}}, "ppo")
    actor = fresh_actor(seed=0)
    before = [p.detach().clone() for p in actor.parameters()]
    out = run_ppo(cfg, actor)
    hist = out["history"]
    assert [r["reward_stage"] for r in hist] == [1, 2]
    assert all(np.isfinite(r["reward"]) and r["updates"] > 0 for r in hist)
    assert "cost_sbc_disagree" in hist[1] and "cost_sbc_disagree" not in hist[0]
    assert any(not torch.equal(b, a) for b, a in zip(before, actor.parameters(), strict=True))


def test_sdf_grid_sees_obstacle():
    from learn_hil.mission import Cylinder
    from learn_hil.sim.simulator import Simulator
    from learn_hil.sim.world import make_scenario
    from learn_hil.train.ppo import critic_observation, sdf_grid

    m = make_scenario("gap", 1, seed=0, gap_m=0.4)
    sim = Simulator(m, seed=0, noise=False)
    d = sdf_grid(sim)
    assert d.shape == (1, 1, 9)
    # drone at x = -2: the obstacles at x = 0 are ~1.7 m (minus radius) away, walls 2 m+ away
    cyl: Cylinder = m.world.obstacles[0]
    expected = np.hypot(-2.0 - cyl.x_m, 0.0 - cyl.y_m) - cyl.radius_m
    assert d[0, 0, 4] == pytest.approx(min(expected, 2.0), abs=0.05)
    assert critic_observation(sim).shape == (1, 1, 39)
