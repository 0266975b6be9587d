"""Training pipeline: config errors, a short DAgger run that learns, checkpoint -> C export, PPO updates."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from learn_hil.errors import LearnHilError
from learn_hil.train.config import TrainConfigError, config_from_dict, load_config

TINY = {"seed": 3, "dagger": {"iterations": 2, "worlds": 2, "drones": 4, "sample_every": 1, "epochs": 6,
                              "batch_size": 256, "lr": 0.003, "lr_final": 0.001},
        "scenarios": {"weights": {"straight-line": 1.0}}}


def test_shipped_recipe_loads():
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


def test_base_recipe_is_merged_key_by_key_and_the_file_wins(tmp_path):
    (tmp_path / "parent.yaml").write_text(
        "seed: 3\ndagger:\n  iterations: 5\n  lr: 0.002\nexpert:\n  class_k_gain: 1.0\n  tof_view_only: true\n")
    (tmp_path / "child.yaml").write_text("base: parent.yaml\ndagger:\n  lr: 0.0005\nexpert:\n  radio_view_only: true\n")
    (tmp_path / "grandchild.yaml").write_text("base: child.yaml\nseed: 9\n")
    cfg = load_config(tmp_path / "grandchild.yaml")
    assert cfg.seed == 9 and cfg.dagger.iterations == 5 and cfg.dagger.lr == 0.0005
    assert cfg.expert == {"class_k_gain": 1.0, "tof_view_only": True, "radio_view_only": True}
    assert cfg.source_path == str(tmp_path / "grandchild.yaml")
    flat = config_from_dict({"seed": 9, "dagger": {"iterations": 5, "lr": 0.0005},
                             "expert": {"class_k_gain": 1.0, "tof_view_only": True, "radio_view_only": True}})
    assert cfg.to_dict() == flat.to_dict()


def test_a_bad_key_from_a_base_names_the_base_that_set_it(tmp_path):
    (tmp_path / "parent.yaml").write_text("dagger:\n  itterations: 3\n")
    (tmp_path / "child.yaml").write_text("base: parent.yaml\nseed: 2\n")
    with pytest.raises(TrainConfigError, match=r"child\.yaml: dagger\.itterations \(set in parent\.yaml\): unknown key"):
        load_config(tmp_path / "child.yaml")
    (tmp_path / "own.yaml").write_text("base: parent.yaml\ndagger:\n  itterations: 4\n")
    with pytest.raises(TrainConfigError, match=r"own\.yaml: dagger\.itterations: unknown key"):
        load_config(tmp_path / "own.yaml")


@pytest.mark.parametrize("files, match", [
    ({"a.yaml": "base: missing.yaml\n"}, r"a\.yaml: base: missing\.yaml not found"),
    ({"a.yaml": "base: b.yaml\n", "b.yaml": "base: a.yaml\n"}, "leads back to itself"),
    ({"a.yaml": "base: a.yaml\n"}, "leads back to itself"),
    ({"a.yaml": "base: [b.yaml]\n"}, "base: expected the file name"),
    ({"a.yaml": "base: b.yaml\n", "b.yaml": "dagger:\n  itterations: 3\n"}, r"a\.yaml: dagger\.itterations"),
])
def test_bad_base_is_named(tmp_path, files, match):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    with pytest.raises(TrainConfigError, match=match):
        load_config(tmp_path / "a.yaml")


@pytest.mark.parametrize("data, key", [
    ({"dagger": {"beta0": 1.5}}, "dagger.beta0"),
    ({"dagger": {"worlds": "many"}}, "dagger.worlds"),
    ({"scenarios": {"weights": {"loop-the-loop": 1.0}}}, "scenarios.weights.loop-the-loop"),
    ({"randomization": {"mass_scale": [1.2, 0.8]}}, "randomization.mass_scale"),
    ({"device": "tpu"}, "device"),
    ({"dagger": {"iterations": 4, "average_from": 4}}, "dagger.average_from"),
    ({"dagger": {"average_epochs": True}}, "dagger.average_epochs"),
    ({"ppo": {"bc_weight": -1.0}}, "ppo.bc_weight"),
    ({"ppo": {"bc_replay_samples": -5}}, "ppo.bc_replay_samples"),
    ({"ppo": {"reward_weights": {"qo_typo": 5.0}}}, "ppo.reward_weights.qo_typo"),
    ({"seed": -1}, "seed"),
    ([1, 2], "top level"),
])
def test_bad_values_are_named(data, key):
    with pytest.raises(TrainConfigError, match=key):
        config_from_dict(data, "cfg.yaml")


def test_cli_show_config_prints_the_resolved_recipe_of_a_base_chain(tmp_path, capsys):
    import yaml

    from learn_hil.cli import main

    (tmp_path / "parent.yaml").write_text("dagger:\n  iterations: 5\nexpert:\n  class_k_gain: 1.0\n")
    (tmp_path / "child.yaml").write_text("base: parent.yaml\nseed: 7\nexpert:\n  radio_view_only: true\n")
    main(["train", str(tmp_path / "child.yaml"), "--show-config", "--out", str(tmp_path / "out")])
    shown = yaml.safe_load(capsys.readouterr().out)
    assert shown["seed"] == 7 and shown["dagger"]["iterations"] == 5
    assert shown["expert"] == {"class_k_gain": 1.0, "radio_view_only": True}
    assert config_from_dict(shown).to_dict() == load_config(tmp_path / "child.yaml").to_dict()
    assert not (tmp_path / "out").exists()  # nothing trained


def test_cli_bad_config_exits_2(tmp_path, capsys):
    from learn_hil.cli import main

    path = tmp_path / "bad.yaml"
    path.write_text("ppo: {bogus: 1}\n")
    with pytest.raises(SystemExit) as exc:
        main(["train", str(path), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "ppo.bogus" in err and str(path) in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("args", [["--seed", "-1"], ["--seed-offset", "-57"]])
def test_cli_a_negative_seed_exits_2(tmp_path, capsys, args):
    from learn_hil.cli import main

    recipe = Path(__file__).resolve().parents[1] / "learn_hil" / "policies" / "default_train.yaml"  # seed 56
    with pytest.raises(SystemExit) as exc:
        main(["train", str(recipe), *args, "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "would be -1" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_cli_fit_threads_below_one_exits_2(tmp_path, capsys):
    from learn_hil.cli import main

    recipe = Path(__file__).resolve().parents[1] / "learn_hil" / "policies" / "default_train.yaml"
    with pytest.raises(SystemExit) as exc:
        main(["train", str(recipe), "--fit-threads", "0", "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert "--fit-threads" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# A trained policy these tests start from: the previous default 57348104, pinned by name so that shipping a new
# default.pt does not change what they measure (how far an anchor pulls a perturbed student back depends on it).
TRAINED_POLICY = Path(__file__).resolve().parents[1] / "learn_hil" / "policies" / "dropcol_57348104.pt"


def _perturbed_trained_actor():
    """A trained policy (TRAINED_POLICY) with every weight moved by 0.3 x its tensor's mean magnitude (seeded
    noise): a student that flies badly and collides, whose imitation loss an anchor can pull back down."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint

    actor, _ = load_checkpoint(TRAINED_POLICY)
    gen = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for p in actor.parameters():
            p.add_(0.3 * p.abs().mean() * torch.randn(p.shape, generator=gen))
    return actor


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


@pytest.mark.parametrize("replay", [0, 400])
def test_ppo_critic_warmup_freezes_actor_and_anchor_pulls_it_to_the_expert(replay):
    """critic_warmup: the actor is unchanged while the critic learns; bc_weight: PPO on the student's
    own states pulls a perturbed trained actor back toward the training expert's thrusts (on held-out
    expert states), further than the same PPO run without the anchor; with a replay (bc_replay_samples)
    as well as on the current rollout alone."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint
    from learn_hil.train.config import expert_config
    from learn_hil.train.dagger import imitation_loss
    from learn_hil.train.ppo import run_ppo
    from learn_hil.train.rollout import collect_dagger, sample_batch

    torch.set_num_threads(1)
    cfg = config_from_dict({"expert": {"tof_view_only": True},
                            "ppo": {"enabled": True, "iterations": 4, "worlds": 1, "drones": 3, "horizon_steps": 40,
                                    "epochs": 4, "minibatch": 32, "lr": 1e-3, "sbc_stage_after": 0,
                                    "bc_weight": 50.0, "critic_warmup": 1, "bc_replay_samples": replay}}, "ppo")
    rng = np.random.default_rng(5)
    trained, _ = load_checkpoint(TRAINED_POLICY)
    held = collect_dagger(trained, sample_batch(rng, 1, 3, cfg.scenarios, cfg.randomization), beta=1.0, rng=rng,
                          sample_every=2, settle_s=0.0, mix_segment_steps=50, max_steps=120,
                          expert_config=expert_config(cfg))
    obs, tgt = torch.from_numpy(held.obs), torch.from_numpy(held.target)

    def held_loss(actor) -> float:
        with torch.no_grad():
            return float(imitation_loss(actor(obs)[0], tgt))

    actor = _perturbed_trained_actor()
    loss0 = held_loss(actor)
    start = [p.detach().clone() for p in actor.parameters()]
    after_warmup = []

    def on_iteration(record):
        if record["iteration"] == 0:
            after_warmup.extend(p.detach().clone() for p in actor.parameters())

    hist = run_ppo(cfg, actor, on_iteration=on_iteration)["history"]
    assert hist[0]["critic_warmup"] and hist[0]["policy_loss"] == 0.0 and hist[0]["bc_loss"] == 0.0
    assert all(torch.equal(a, b) for a, b in zip(start, after_warmup, strict=True))
    assert all(r["bc_loss"] > 0 and not r["critic_warmup"] for r in hist[1:])
    assert (0 < hist[-1]["bc_replay"] <= replay + 40 * 3) if replay else hist[-1]["bc_replay"] == 0
    anchored = held_loss(actor)
    plain = _perturbed_trained_actor()
    run_ppo(config_from_dict({**cfg.to_dict(), "ppo": {**cfg.to_dict()["ppo"], "bc_weight": 0.0}}, "ppo"), plain)
    assert anchored < 0.5 * loss0 and anchored < 0.8 * held_loss(plain)


def test_ppo_anchor_replay_starts_from_stage_1_aggregate(tmp_path):
    """With dagger then PPO in one run, the anchor's replay holds stage 1's samples plus the rollout's."""
    from learn_hil.train.trainer import train

    cfg = config_from_dict({"dagger": {"iterations": 1, "worlds": 1, "drones": 3, "sample_every": 2, "epochs": 1,
                                       "batch_size": 128},
                            "scenarios": {"weights": {"straight-line": 1.0}},
                            "ppo": {"enabled": True, "iterations": 1, "worlds": 1, "drones": 3, "horizon_steps": 20,
                                    "epochs": 1, "minibatch": 32, "bc_weight": 1.0, "bc_replay_samples": 100000}},
                           "replay")
    summary = train(cfg, tmp_path / "run", max_steps=30, evaluate=False)
    stage1 = summary["dagger"][-1]["dataset"]
    assert stage1 > 0 and summary["ppo"][0]["bc_replay"] == stage1 + 10 * 3  # every 2nd of 20 steps, 3 drones


def test_step_reward_weights_override_by_name():
    """ppo.reward_weights: an overridden weight scales only its own term of the reward."""
    from learn_hil.sim.simulator import Simulator
    from learn_hil.sim.world import make_scenario
    from learn_hil.train.ppo import WEIGHTS, step_reward

    sim = Simulator(make_scenario("straight-line", 3, seed=1), seed=0, noise=False)
    u = np.full((1, 3, 4), 0.4)
    sim.step(u)
    zero = np.zeros((1, 3), int)
    base, terms = step_reward(sim, u, u, zero, zero, None)
    heavier, _ = step_reward(sim, u, u, zero, zero, None, {**WEIGHTS, "position": 3.0})
    pos_err = np.linalg.norm(sim.pos - sim.goal[..., 0:3], axis=-1)
    assert terms["position"] > 0
    np.testing.assert_allclose(heavier - base, -sim.control_dt_s * 2.0 * pos_err, rtol=1e-9, atol=1e-12)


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


def test_dataset_take_gathers_the_rows_of_arrays():
    """Dataset.take(idx) equals arrays()[idx] across recent chunks and the reservoir, in any index order."""
    from learn_hil.train.dagger import Dataset

    data = Dataset(max_samples=100, reservoir=30, seed=0)
    rng = np.random.default_rng(3)
    for k in range(6):
        data.add(rng.random((40, 62), dtype=np.float32) + k, rng.random((40, 4), dtype=np.float32) - k)
    obs, tgt = data.arrays()
    idx = rng.integers(0, len(data), 500)
    got_obs, got_tgt = data.take(idx)
    assert data.res_obs is not None and len(data.obs) > 1  # both kinds of chunk are sampled
    np.testing.assert_array_equal(got_obs, obs[idx])
    np.testing.assert_array_equal(got_tgt, tgt[idx])


def test_dataset_window_and_reservoir_bounded():
    from learn_hil.train.dagger import Dataset

    data = Dataset(max_samples=100, reservoir=30, seed=0)
    for k in range(10):
        obs = np.full((40, 62), float(k), np.float32)
        data.add(obs, np.zeros((40, 4), np.float32))
    obs, tgt = data.arrays()
    assert data.recent <= 100 + 40 and len(obs) == len(data) == data.recent + 30
    recent_ids = set(np.unique(obs[:data.recent, 0]))
    assert recent_ids == {8.0, 9.0}  # the newest chunks (80 <= 100 samples)
    old = np.unique(obs[data.recent:, 0])
    assert set(old) <= set(range(8)) and len(old) >= 3  # the reservoir holds a spread of evicted chunks


def test_encounter_weights():
    from learn_hil.onboard import layout
    from learn_hil.train.config import DaggerConfig
    from learn_hil.train.dagger import imitation_loss, sample_weights

    obs = np.zeros((3, 62), np.float32)
    obs[:, layout.TOF_SLICE] = 2.0
    obs[:, layout.NEIGHBOR_SLICE] = 5.0
    obs[1, layout.TOF_SLICE.start + 5] = 0.3  # an obstacle close in one zone
    obs[2, layout.NEIGHBOR_SLICE.start:layout.NEIGHBOR_SLICE.start + 3] = (0.2, 0.1, 0.0)  # a close neighbor
    d = DaggerConfig(proximity_weight=3.0, proximity_tof_m=0.4, proximity_neighbor_m=0.4)
    assert sample_weights(obs, d).tolist() == [1.0, 4.0, 4.0]
    assert sample_weights(obs, DaggerConfig()) is None
    # the contact tier adds on top, only for the closer obstacle (0.3 < 0.35) / neighbor (0.22 > 0.15)
    d = DaggerConfig(proximity_weight=3.0, proximity_tof_m=0.4, proximity_neighbor_m=0.4, contact_weight=10.0,
                     contact_tof_m=0.35, contact_neighbor_m=0.15)
    assert sample_weights(obs, d).tolist() == [1.0, 14.0, 4.0]
    assert sample_weights(obs, DaggerConfig(contact_weight=2.0, contact_tof_m=0.35)).tolist() == [1.0, 3.0, 1.0]
    import torch

    raw = torch.tensor([[1.0, 0, 0, 0], [0.0, 0, 0, 0]])
    w = torch.tensor([1.0, 3.0])
    assert float(imitation_loss(raw, torch.zeros(2, 4), "mse", w)) == pytest.approx(0.25 * 1 / 4)


def test_warm_start_records_init_and_keeps_normalization(tmp_path):
    from learn_hil.policy.checkpoint import fresh_actor, load_checkpoint, save_checkpoint
    from learn_hil.train.trainer import train

    init = fresh_actor(seed=5)
    mean = np.linspace(-1, 1, 62).astype(np.float32)
    std = np.full(62, 0.7, np.float32)
    init.set_normalization(mean, std)
    init_hash = save_checkpoint(tmp_path / "init.pt", init, meta={"seed": 5})
    cfg_path = tmp_path / "warm.yaml"
    cfg_path.write_text(f"seed: 4\ninit_checkpoint: init.pt\ninit_checkpoint_hash: {init_hash}\n"
                        "dagger: {iterations: 1, worlds: 1, drones: 3, sample_every: 2, epochs: 1, batch_size: 128,\n"
                        "         beta0: 0.5, proximity_weight: 2.0, reservoir_samples: 50, max_samples: 100}\n"
                        "scenarios: {weights: {straight-line: 1.0}}\n")
    cfg = load_config(cfg_path)  # the relative path resolves against the config's folder
    train(cfg, tmp_path / "run", max_steps=40, evaluate=False)
    actor, meta = load_checkpoint(tmp_path / "run" / "best.pt")
    assert meta["init_hash"] == init_hash and meta["init_checkpoint"] == "init.pt"
    assert meta["hash"] != init_hash  # it trained
    np.testing.assert_allclose(actor.obs_mean.numpy(), mean)
    np.testing.assert_allclose(actor.obs_std.numpy(), std)
    cfg_path.write_text("init_checkpoint: init.pt\ninit_checkpoint_hash: deadbeef\n")
    with pytest.raises(TrainConfigError, match="init_checkpoint_hash"):
        train(load_config(cfg_path), tmp_path / "run2", max_steps=5, evaluate=False)
    cfg_path.write_text("init_checkpoint: missing.pt\n")
    with pytest.raises(TrainConfigError, match="init_checkpoint"):
        load_config(cfg_path)


def test_expert_override_keys_checked():
    from learn_hil.train.config import expert_config

    cfg = config_from_dict({"expert": {"safety_distance_m": 0.2}}, "e.yaml")
    assert expert_config(cfg).safety_distance_m == pytest.approx(0.2)
    with pytest.raises(TrainConfigError, match="expert.safty"):
        config_from_dict({"expert": {"safty": 0.2}}, "e.yaml")
    assert expert_config(config_from_dict({"expert": {"tof_view_only": True}}, "e.yaml")).tof_view_only is True
    with pytest.raises(TrainConfigError, match="expert.tof_view_only: expected true or false, got 1"):
        config_from_dict({"expert": {"tof_view_only": 1}}, "e.yaml")
    with pytest.raises(TrainConfigError, match="expert.safety_distance_m: expected a number, got True"):
        config_from_dict({"expert": {"safety_distance_m": True}}, "e.yaml")


def test_hover_select_margin_parsed():
    cfg = config_from_dict({"evaluation": {"hover_select_m": 0.05}}, "h.yaml")
    assert cfg.evaluation.hover_select_m == pytest.approx(0.05)
    with pytest.raises(TrainConfigError, match="evaluation.hover_select_m"):
        config_from_dict({"evaluation": {"hover_select_m": "tight"}}, "h.yaml")


def test_tilt_weight_weighs_the_roll_and_pitch_modes_of_the_rotor_error():
    import torch

    from learn_hil.train.dagger import ROTOR_MODES, imitation_loss

    target = torch.zeros((1, 4))
    roll = torch.tensor(ROTOR_MODES[1:2] * 0.2, dtype=torch.float32)  # error only in the roll mode
    collective = torch.tensor(ROTOR_MODES[0:1] * 0.2, dtype=torch.float32)
    plain = imitation_loss(roll, target, "mse")
    assert float(plain) == pytest.approx(0.04 / 4)  # |e|^2 = 0.04 spread over 4 rotors
    assert float(imitation_loss(roll, target, "mse", tilt_weight=4.0)) == pytest.approx(4 * float(plain))
    assert float(imitation_loss(collective, target, "mse", tilt_weight=4.0)) == pytest.approx(float(plain))
    rnd = torch.randn((64, 4))
    assert float(imitation_loss(rnd, target, "mse-clip", tilt_weight=1.0)) == pytest.approx(
        float(torch.mean(rnd ** 2)))
    with pytest.raises(TrainConfigError, match="dagger.tilt_weight"):
        config_from_dict({"dagger": {"tilt_weight": 0.0}}, "t.yaml")


def test_the_huber_loss_is_quadratic_up_to_its_delta_and_linear_beyond():
    import torch

    from learn_hil.train.dagger import imitation_loss

    target = torch.zeros((1, 4))
    small = torch.tensor([[0.05, -0.02, 0.0, 0.08]])
    assert float(imitation_loss(small, target, "huber-clip", huber_delta=0.1)) == pytest.approx(
        float(imitation_loss(small, target, "mse-clip")))
    big = torch.tensor([[0.5, 0.0, 0.0, 0.0]])  # 0.1 * (2 * 0.5 - 0.1) = 0.09 against 0.25 squared
    assert float(imitation_loss(big, target, "huber-clip", huber_delta=0.1)) == pytest.approx(0.09 / 4)
    # the saturation rule of mse-clip still holds: beyond a saturated target costs nothing
    assert float(imitation_loss(torch.tensor([[1.7, 0, 0, 0]]), torch.tensor([[1.0, 0, 0, 0]]), "huber-clip")) == 0.0
    with pytest.raises(TrainConfigError, match="dagger.huber_delta"):
        config_from_dict({"dagger": {"huber_delta": 0.0}}, "h.yaml")
    with pytest.raises(TrainConfigError, match="dagger.loss"):
        config_from_dict({"dagger": {"loss": "l1"}}, "h.yaml")


def test_mirrored_fitting_trains_on_mirror_images_and_stays_reproducible():
    """With dagger.mirror, fitting a left-right biased dataset also teaches its mirror image: a net fitted on
    one-sided samples with the mirror predicts the mirrored label for the mirrored input; without it, it does not."""
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.dagger import fit
    from learn_hil.train.mirror import mirror_observation, mirror_thrusts

    rng = np.random.default_rng(0)
    obs = rng.normal(size=(2048, 62)).astype(np.float32)
    obs[:, 1] = np.abs(obs[:, 1])  # every sample has its position error to the left
    target = np.tanh(np.stack([obs[:, 1], -obs[:, 1], 0.5 * obs[:, 1], 0 * obs[:, 1]], 1)).astype(np.float32)
    probe = mirror_observation(obs[:256])
    want = mirror_thrusts(target[:256])
    errs = {}
    for mirror in (False, True):
        actor = fresh_actor(seed=1)
        actor.set_normalization(np.zeros(62, np.float32), np.ones(62, np.float32))
        torch.manual_seed(0)
        fit(actor, obs, target, epochs=30, batch_size=256, lr=3e-3, weight_decay=0.0, loss_kind="mse",
            rng=np.random.default_rng(1), mirror=mirror)
        with torch.no_grad():
            raw, _ = actor(torch.from_numpy(probe))
        errs[mirror] = float(np.mean((raw.numpy() - want) ** 2))
    assert errs[True] < 0.5 * errs[False], errs


def _warm_averaged_run(tmp_path, dagger_extra: str) -> dict:
    """A 3-iteration warm-started run (init.pt: a fresh actor with a fitted-looking normalisation)
    averaging iterations 1-2 into tmp_path/run/average.pt; `dagger_extra`: more dagger keys."""
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint
    from learn_hil.train.trainer import train

    init = fresh_actor(seed=6)
    init.set_normalization(np.zeros(62, np.float32), np.full(62, 0.9, np.float32))
    save_checkpoint(tmp_path / "init.pt", init)
    cfg_path = tmp_path / "avg.yaml"
    cfg_path.write_text("seed: 2\ninit_checkpoint: init.pt\n"
                        "dagger: {iterations: 3, worlds: 1, drones: 3, sample_every: 2, batch_size: 128,\n"
                        f"         beta0: 0.5, average_from: 1, {dagger_extra}}}\n"
                        "scenarios: {weights: {straight-line: 1.0}}\n")
    return train(load_config(cfg_path), tmp_path / "run", max_steps=30, evaluate=False)


def test_warm_run_averages_its_late_iterations(tmp_path):
    """dagger.average_from: out/average.pt holds the mean weights of the named iterations' checkpoints."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint, policy_hash

    summary = _warm_averaged_run(tmp_path, "epochs: 1")
    avg, meta = load_checkpoint(tmp_path / "run" / "average.pt")
    assert meta["averaged_iterations"] == [1, 2] and meta["init_checkpoint"] == "init.pt"
    assert summary["average"]["hash"] == meta["hash"] == policy_hash(avg)
    one, two = (load_checkpoint(tmp_path / "run" / f"dagger_00{i}.pt")[0] for i in (1, 2))
    assert policy_hash(one) != policy_hash(two) != meta["hash"]
    for name, value in avg.state_dict().items():
        torch.testing.assert_close(value, (one.state_dict()[name] + two.state_dict()[name]) / 2)


def _train_tiny_from_scratch(tmp_path, *, iterations: int, average_from: int):
    """A few-second run from scratch into tmp_path/run: its summary and every iteration's actor."""
    from learn_hil.policy.checkpoint import load_checkpoint
    from learn_hil.train.trainer import train

    cfg_path = tmp_path / "scratch.yaml"
    cfg_path.write_text("seed: 3\n"
                        f"dagger: {{iterations: {iterations}, worlds: 1, drones: 3, sample_every: 2, batch_size: 128,\n"
                        f"         beta0: 0.5, epochs: 1, average_from: {average_from}}}\n"
                        "scenarios: {weights: {straight-line: 1.0}}\n")
    summary = train(load_config(cfg_path), tmp_path / "run", max_steps=30, evaluate=False)
    return summary, [load_checkpoint(tmp_path / "run" / f"dagger_{i:03d}.pt")[0] for i in range(iterations)]


def test_run_from_scratch_freezes_its_normalisation_where_averaging_starts(tmp_path):
    """From scratch the normalisation follows the data until dagger.average_from, then stays, so the
    averaged iterations share it and out/average.pt is written (it used to fail at the end of the run)."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint

    summary, its = _train_tiny_from_scratch(tmp_path, iterations=4, average_from=2)
    assert not torch.equal(its[0].obs_mean, its[1].obs_mean)  # still following the data
    for late in its[2:]:
        assert torch.equal(late.obs_mean, its[1].obs_mean) and torch.equal(late.obs_std, its[1].obs_std)
    avg, meta = load_checkpoint(tmp_path / "run" / "average.pt")
    assert meta["averaged_iterations"] == [2, 3] and summary["average"]["hash"] == meta["hash"]
    for name, value in avg.state_dict().items():
        torch.testing.assert_close(value, (its[2].state_dict()[name] + its[3].state_dict()[name]) / 2)


def test_run_from_scratch_averaging_from_iteration_0_still_fits_a_normalisation(tmp_path):
    """dagger.average_from: 0 from scratch: the normalisation comes from iteration 0's data (not the
    identity of an empty normaliser) and then stays for every averaged iteration."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint

    _, its = _train_tiny_from_scratch(tmp_path, iterations=2, average_from=0)
    assert not torch.equal(its[0].obs_std, torch.ones(62))
    assert torch.equal(its[1].obs_mean, its[0].obs_mean) and torch.equal(its[1].obs_std, its[0].obs_std)
    assert load_checkpoint(tmp_path / "run" / "average.pt")[1]["averaged_iterations"] == [0, 1]


def test_epoch_averaging_takes_every_fitting_epoch(tmp_path):
    """dagger.average_epochs: average.pt is the mean over every epoch's weights of the averaged iterations
    (out/epochs/); an iteration's last epoch is its checkpoint."""
    import torch

    from learn_hil.policy.checkpoint import load_checkpoint, policy_hash
    from learn_hil.train.trainer import epoch_path

    run = tmp_path / "run"
    summary = _warm_averaged_run(tmp_path, "epochs: 2, average_epochs: true")
    assert sorted(p.name for p in (run / "epochs").iterdir()) == [
        f"dagger_00{i}_e0{e}.pt" for i in (1, 2) for e in (0, 1)]
    snaps = [load_checkpoint(epoch_path(run, i, e))[0] for i in (1, 2) for e in (0, 1)]
    assert policy_hash(snaps[3]) == policy_hash(load_checkpoint(run / "dagger_002.pt")[0])
    assert policy_hash(snaps[0]) != policy_hash(snaps[1])
    avg, meta = load_checkpoint(run / "average.pt")
    assert summary["average"]["snapshots"] == 4 and summary["average"]["hash"] == meta["hash"]
    for name, value in avg.state_dict().items():
        torch.testing.assert_close(value, sum(s.state_dict()[name] for s in snaps) / 4)


def test_averaging_refuses_checkpoints_of_different_normalisation(tmp_path):
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint
    from learn_hil.train.averaging import average_actor

    a, b = fresh_actor(seed=1), fresh_actor(seed=2)
    b.set_normalization(np.ones(62, np.float32), np.ones(62, np.float32))
    save_checkpoint(tmp_path / "a.pt", a)
    save_checkpoint(tmp_path / "b.pt", b)
    with pytest.raises(LearnHilError, match="normalisation"):
        average_actor([tmp_path / "a.pt", tmp_path / "b.pt"])


def test_samples_right_after_a_collision_can_be_dropped():
    """dagger.drop_after_collision_s: the same flight (a perturbed policy that collides) stored twice; with a
    0.5 s window some samples go, and the ones kept are the full run's samples, in order."""
    import torch

    from learn_hil.train.config import expert_config
    from learn_hil.train.rollout import collect_dagger, sample_batch

    torch.set_num_threads(1)
    cfg = config_from_dict({"expert": {"tof_view_only": True}, "scenarios": {"weights": {"swap-goal": 1.0}},
                            "dagger": {"drop_after_collision_s": 0.5}}, "drop")
    actor = _perturbed_trained_actor()
    runs = []
    for drop_s in (0.0, cfg.dagger.drop_after_collision_s):
        rng = np.random.default_rng(0)
        batch = sample_batch(rng, 2, 8, cfg.scenarios, cfg.randomization)
        runs.append(collect_dagger(actor, batch, beta=0.0, rng=rng, sample_every=3, settle_s=0.0, mix_segment_steps=50,
                                   max_steps=400, expert_config=expert_config(cfg), drop_after_collision_s=drop_s))
    full, dropped = runs
    assert full.stats["qo"] + full.stats["qq"] > 0  # the flight has collisions
    assert 0 < len(dropped.obs) < len(full.obs)
    rows = {r.tobytes(): i for i, r in enumerate(full.obs)}
    at = [rows[r.tobytes()] for r in dropped.obs]
    assert at == sorted(at)
    assert np.array_equal(full.target[at], dropped.target)
    # run_dagger reads the key from the recipe: its first batch is this one (same seed, same draws)
    from learn_hil.train.dagger import run_dagger

    d = {**cfg.to_dict()["dagger"], "iterations": 1, "worlds": 2, "drones": 8, "batches_per_iteration": 1,
         "beta0": 0.0, "sample_every": 3, "settle_s": 0.0, "mix_segment_steps": 50, "epochs": 1}
    records = []
    run_dagger(config_from_dict({**cfg.to_dict(), "seed": 0, "dagger": d}, "drop"), _perturbed_trained_actor(),
               max_steps=400, warm=True, on_iteration=records.append)
    assert records[0]["samples_new"] == len(dropped.obs)
    with pytest.raises(TrainConfigError, match="drop_after_collision_s"):
        config_from_dict({"dagger": {"drop_after_collision_s": -1.0}}, "bad")


def test_action_noise_perturbs_the_flight_not_the_labels():
    """dagger.action_noise (DART): the flown thrusts get a held per-rotor offset, so the states drift from the clean
    flight's; the labels stay the expert's clean thrusts (at step 0, where the states still agree, they are equal)."""
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.config import expert_config
    from learn_hil.train.rollout import collect_dagger, sample_batch

    torch.set_num_threads(1)
    cfg = config_from_dict({"scenarios": {"weights": {"straight-line": 1.0}},
                            "dagger": {"action_noise": 0.05, "action_noise_hold_s": 0.1}}, "noise")
    runs = []
    for noise in (0.0, cfg.dagger.action_noise):
        rng = np.random.default_rng(0)
        batch = sample_batch(rng, 1, 8, cfg.scenarios, cfg.randomization)
        runs.append(collect_dagger(fresh_actor(seed=0), batch, beta=1.0, rng=rng, sample_every=3, settle_s=0.0,
                                   mix_segment_steps=50, max_steps=150, expert_config=expert_config(cfg),
                                   action_noise=noise, action_noise_hold_s=cfg.dagger.action_noise_hold_s))
    clean, noisy = runs
    assert len(clean.obs) == len(noisy.obs) > 8
    np.testing.assert_array_equal(clean.obs[:8], noisy.obs[:8])  # step 0: the same states
    np.testing.assert_array_equal(clean.target[:8], noisy.target[:8])  # and the same (clean) labels
    drift = np.abs(clean.obs[-8:] - noisy.obs[-8:]).max()
    assert drift > 1e-2, drift
    # run_dagger reads the keys from the recipe: its first batch is the noisy one (same seed, same draws)
    from learn_hil.train.dagger import run_dagger

    d = {**cfg.to_dict()["dagger"], "iterations": 1, "worlds": 1, "drones": 8, "batches_per_iteration": 1,
         "beta0": 1.0, "sample_every": 3, "settle_s": 0.0, "mix_segment_steps": 50, "epochs": 1}
    got = run_dagger(config_from_dict({**cfg.to_dict(), "seed": 0, "dagger": d}, "noise"), fresh_actor(seed=0),
                     max_steps=150, warm=True)
    np.testing.assert_array_equal(got["dataset"].obs[0], noisy.obs)
    for bad in ({"action_noise": -0.1}, {"action_noise": 0.6}, {"action_noise_hold_s": 0.0}):
        with pytest.raises(TrainConfigError, match=f"dagger.{next(iter(bad))}"):
            config_from_dict({"dagger": bad}, "bad")


def test_dense_sampling_adds_every_step_near_contact():
    """dagger.dense_tof_m / dense_neighbor_m: between the sample_every-th steps, the states of drones within range
    are stored too. The flight is the same (no extra draws), so the plain run's samples are all there, and every
    extra one is near an obstacle or neighbor; run_dagger reads the keys."""
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.config import expert_config
    from learn_hil.train.dagger import run_dagger
    from learn_hil.train.rollout import collect_dagger, encounter_mask, sample_batch

    torch.set_num_threads(1)
    cfg = config_from_dict({"scenarios": {"weights": {"swap-goal": 1.0}},
                            "dagger": {"dense_tof_m": 0.49, "dense_neighbor_m": 0.0}}, "dense")
    runs = []
    for tof_m, nbr_m in ((0.0, 0.0), (cfg.dagger.dense_tof_m, cfg.dagger.dense_neighbor_m)):
        rng = np.random.default_rng(0)
        batch = sample_batch(rng, 1, 8, cfg.scenarios, cfg.randomization)
        runs.append(collect_dagger(fresh_actor(seed=0), batch, beta=0.5, rng=rng, sample_every=3, settle_s=0.0,
                                   mix_segment_steps=50, max_steps=150, expert_config=expert_config(cfg),
                                   dense_tof_m=tof_m, dense_neighbor_m=nbr_m))
    plain, dense = runs
    assert plain.stats["dense_samples"] == 0
    extra = dense.stats["dense_samples"]
    assert extra > 0 and len(dense.obs) == len(plain.obs) + extra
    rows = {r.tobytes() for r in plain.obs}
    added = np.array([r for r in dense.obs if r.tobytes() not in rows])
    assert {r.tobytes() for r in dense.obs} >= rows  # the same flight: every plain sample is there
    assert len(added) == extra and encounter_mask(added, 0.49, 0.0).all()
    assert not encounter_mask(plain.obs, 0.49, 0.0).all()  # the range selects: not every state is near
    d = {**cfg.to_dict()["dagger"], "iterations": 2, "worlds": 1, "drones": 8, "batches_per_iteration": 1,
         "beta0": 0.5, "beta_decay": 1.0, "sample_every": 3, "settle_s": 0.0, "mix_segment_steps": 50, "epochs": 1}
    got = run_dagger(config_from_dict({**cfg.to_dict(), "seed": 0, "dagger": d}, "dense"), fresh_actor(seed=0),
                     max_steps=150, warm=True)
    np.testing.assert_array_equal(got["dataset"].obs[0], dense.obs)
    for bad in ({"dense_tof_m": -0.1}, {"dense_neighbor_m": 3.0}):
        with pytest.raises(TrainConfigError, match=f"dagger.{next(iter(bad))}"):
            config_from_dict({"dagger": bad}, "bad")


def test_parallel_rollouts_give_the_same_run(tmp_path):
    """train(workers=2) flies each iteration's rollout batches in two processes; everything random is drawn before
    (rollout.plan_rollout), so every iteration's weights hash the same as the one-process run's, with action noise
    (its draws are interleaved with the mixing draws) and from scratch (the normalisation follows the data)."""
    from learn_hil.train.trainer import train

    cfg_path = tmp_path / "par.yaml"
    cfg_path.write_text("seed: 5\n"
                        "dagger: {iterations: 2, worlds: 1, drones: 3, batches_per_iteration: 3, sample_every: 2,\n"
                        "         batch_size: 128, beta0: 0.5, epochs: 1, action_noise: 0.03, mix_segment_steps: 10}\n"
                        "scenarios: {weights: {straight-line: 0.5, swap-goal: 0.5}}\n")
    cfg = load_config(cfg_path)
    hashes = []
    for workers in (1, 2):
        summary = train(cfg, tmp_path / f"w{workers}", max_steps=40, evaluate=False, workers=workers)
        hashes.append([h["samples_new"] for h in summary["dagger"]] +
                      [read_hash(tmp_path / f"w{workers}" / f"dagger_{i:03d}.pt") for i in range(2)])
    assert hashes[0] == hashes[1]
    assert hashes[0][2] != hashes[0][3]  # and the run trains: the two iterations differ


def test_the_held_out_evaluation_does_not_change_the_weights(tmp_path):
    """The per-iteration evaluation draws from its own seed, so `--no-eval` trains the same weights (and saves its
    time): every iteration's checkpoint and the average hash the same either way, and the evaluated run did evaluate."""
    import csv

    from learn_hil.train.trainer import train

    cfg_path = tmp_path / "ev.yaml"
    cfg_path.write_text("seed: 3\n"
                        "dagger: {iterations: 2, worlds: 1, drones: 3, sample_every: 2, batch_size: 128, beta0: 0.5,\n"
                        "         epochs: 1, average_from: 1}\n"
                        "scenarios: {weights: {straight-line: 1.0}}\nevaluation: {worlds: 1, drones: 3}\n")
    cfg = load_config(cfg_path)
    runs = {flag: train(cfg, tmp_path / str(flag), max_steps=30, evaluate=flag) for flag in (True, False)}
    assert [h["hash"] for h in runs[True]["dagger"]] == [h["hash"] for h in runs[False]["dagger"]]
    assert runs[True]["average"]["hash"] == runs[False]["average"]["hash"]
    rows = {flag: list(csv.DictReader((tmp_path / str(flag) / "curves.csv").open())) for flag in (True, False)}
    assert all(row["eval_score"] for row in rows[True]) and "eval_score" not in rows[False][0]


def read_hash(path):
    from learn_hil.policy.checkpoint import load_checkpoint

    return load_checkpoint(path)[1]["hash"]


def test_drop_infeasible_leaves_out_the_labels_of_an_infeasible_expert_qp():
    """dagger.drop_infeasible: a sample whose expert QP had no solution at that step (relaxed neighbor rows or
    the last safe acceleration held) is not stored; the flight is the same, so the rest are the plain run's."""
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.config import expert_config
    from learn_hil.train.dagger import run_dagger
    from learn_hil.train.rollout import collect_dagger, sample_batch

    torch.set_num_threads(1)
    cfg = config_from_dict({"scenarios": {"weights": {"swap-goal": 1.0}}, "dagger": {"drop_infeasible": True}}, "inf")
    runs = []
    for drop, repeat in ((False, 1), (True, 1), (False, 3)):
        rng = np.random.default_rng(0)
        batch = sample_batch(rng, 1, 8, cfg.scenarios, cfg.randomization)
        runs.append(collect_dagger(fresh_actor(seed=0), batch, beta=0.5, rng=rng, sample_every=3, settle_s=0.0,
                                   mix_segment_steps=50, max_steps=150, expert_config=expert_config(cfg),
                                   drop_infeasible=drop, infeasible_repeat=repeat))
    plain, dropped, repeated = runs
    n = dropped.stats["infeasible_dropped"]
    assert plain.stats["infeasible_dropped"] == 0 and n > 0
    assert len(dropped.obs) == len(plain.obs) - n
    assert {r.tobytes() for r in dropped.obs} < {r.tobytes() for r in plain.obs}
    # dagger.infeasible_repeat 3: those same samples stored three times
    assert repeated.stats["infeasible_repeated"] == 2 * n and len(repeated.obs) == len(plain.obs) + 2 * n
    assert {r.tobytes() for r in repeated.obs} == {r.tobytes() for r in plain.obs}
    d = {**cfg.to_dict()["dagger"], "iterations": 2, "worlds": 1, "drones": 8, "batches_per_iteration": 1,
         "beta0": 0.5, "beta_decay": 1.0, "sample_every": 3, "settle_s": 0.0, "mix_segment_steps": 50, "epochs": 1}
    got = run_dagger(config_from_dict({**cfg.to_dict(), "seed": 0, "dagger": d}, "inf"), fresh_actor(seed=0),
                     max_steps=150, warm=True)
    np.testing.assert_array_equal(got["dataset"].obs[0], dropped.obs)
    with pytest.raises(TrainConfigError, match="dagger.drop_infeasible"):
        config_from_dict({"dagger": {"drop_infeasible": 1}}, "bad")
    with pytest.raises(TrainConfigError, match="dagger.infeasible_repeat"):
        config_from_dict({"dagger": {"infeasible_repeat": 0}}, "bad")
    with pytest.raises(TrainConfigError, match="dagger.infeasible_repeat.*drop_infeasible"):
        config_from_dict({"dagger": {"infeasible_repeat": 3, "drop_infeasible": True}}, "bad")


def test_fit_bench_runs_the_same_fit_on_one_thread_and_on_fit_threads():
    """`learn-hil bench fit`: both runs start from the same weights and see the same minibatches, so their losses
    agree but for the threads' rounding, and the fit restores the caller's torch thread count."""
    import torch

    from learn_hil.train.bench import run_fit_bench
    from learn_hil.train.dagger import FIT_THREADS

    before = torch.get_num_threads()
    out = run_fit_bench(steps=3, rounds=1)
    assert torch.get_num_threads() == before
    assert out["fit_threads"] == FIT_THREADS >= 2
    assert out["one_thread_loss"] > 0
    assert out["fit_threads_loss"] == pytest.approx(out["one_thread_loss"], rel=1e-4)
    assert out["one_thread_ms_per_step"] > 0 and out["fit_threads_ms_per_step"] > 0
    # 3 minibatches of samples: the recipe's minibatch and twice it fit in them, four times it does not
    assert sorted(out["us_per_sample"]) == [out["batch_size"], 2 * out["batch_size"]]
    assert all(us > 0 for us in out["us_per_sample"].values())
    # the actor kernel against torch's autograd: both fits see the same minibatches from the same weights
    assert sorted(out["kernel"]) == sorted({1, FIT_THREADS})
    for ab in out["kernel"].values():
        assert ab["kernel_loss"] == pytest.approx(ab["reference_loss"], rel=1e-4)
        assert ab["speedup"] == ab["reference_ms_per_step"] / ab["kernel_ms_per_step"] > 0


def test_rollout_bench_flies_the_same_samples_both_ways():
    """`learn-hil bench rollouts`: the parallel run gives the one-process run's samples (and times both)."""
    from learn_hil.train.bench import run_rollout_bench

    out = run_rollout_bench(batches=2, workers=2, max_steps=20)
    assert out["same_samples"] is True and out["samples"] > 0
    assert out["sequential_s"] > 0 and out["parallel_s"] > 0 and out["speedup"] == out["sequential_s"] / out["parallel_s"]
    st = out["student"]  # and the one-process run once more with torch's module as the student (the baseline)
    assert st["kernel_s"] == out["sequential_s"] and st["torch_s"] > 0 and st["speedup"] == st["torch_s"] / st["kernel_s"]
    assert 0 < st["kernel_student_s"] < st["kernel_s"] and 0 < st["torch_student_s"] < st["torch_s"]


def test_hover_worlds_near_walls_put_goals_close_to_walls_at_every_heading():
    from learn_hil.mission import validate_mission
    from learn_hil.train.rollout import hover_mission

    rng = np.random.default_rng(0)
    margins, yaws = [], []
    for k in range(50):
        m = hover_mission(8, rng, k, speed_mps=0.4, height_m=0.8, near_walls=True)
        validate_mission(m)
        wps = np.abs([w[:2] for d in m.fleet for w in d.waypoints_m])
        margins.append(np.asarray(m.world.room_size_m[:2]) / 2 - wps.max(axis=0))
        yaws += [d.start_yaw_rad for d in m.fleet]
    margins = np.array(margins)
    assert margins.min() >= 0.4 - 1e-9 and margins.max() <= 0.9 + 1e-9
    assert np.ptp(yaws) > 5.5  # any heading
    open_room = hover_mission(8, np.random.default_rng(0), 0, speed_mps=0.4, height_m=0.8)
    assert open_room.world.room_size_m[0] == 10.4 and {d.start_yaw_rad for d in open_room.fleet} == {0.0}

