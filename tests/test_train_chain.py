"""Chain recipes (`learn_hil/train/chain.py`): legs run in turn, each from the previous leg's average."""

from __future__ import annotations

import json

import numpy as np
import pytest

from learn_hil.train.config import load_config

TINY_DAGGER = ("dagger: {{iterations: 2, worlds: 1, drones: 3, sample_every: 2, batch_size: 128, beta0: 0.5, "
               "epochs: 1, average_from: 1}}\nscenarios: {{weights: {{straight-line: 1.0}}}}\nseed: {seed}\n")


def _write_legs(tmp_path, leg2_start: str = "leg1_alone/average.pt", leg2_hash: str | None = None):
    (tmp_path / "leg1.yaml").write_text(TINY_DAGGER.format(seed=3))
    named = f"init_checkpoint_hash: '{leg2_hash}'\n" if leg2_hash else ""
    (tmp_path / "leg2.yaml").write_text(TINY_DAGGER.format(seed=4) + f"init_checkpoint: {leg2_start}\n" + named)
    (tmp_path / "chain.yaml").write_text("# two tiny legs\nchain: [leg1.yaml, leg2.yaml]\n")


def test_a_chain_rebuilds_its_legs_trained_one_by_one(tmp_path):
    """Leg 2 of the chain starts from leg 1's average and gives the same weights as leg 2 trained by itself
    from leg 1 trained by itself; the chain says so, and copies the last average to out/average.pt."""
    from learn_hil.policy.checkpoint import load_checkpoint
    from learn_hil.train.chain import train_chain
    from learn_hil.train.trainer import train

    _write_legs(tmp_path)
    one = train(load_config(tmp_path / "leg1.yaml"), tmp_path / "leg1_alone", max_steps=30, evaluate=False)
    _write_legs(tmp_path, leg2_hash=one["average"]["hash"])
    two = train(load_config(tmp_path / "leg2.yaml"), tmp_path / "leg2_alone", max_steps=30, evaluate=False)
    assert two["average"]["hash"] != one["average"]["hash"]

    result = train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    legs = result["legs"]
    assert [leg["hash"] for leg in legs] == [one["average"]["hash"], two["average"]["hash"]]
    assert legs[0]["start"] == "scratch" and legs[1]["start"] == one["average"]["hash"]
    assert legs[1]["same_as_recipe"] is True
    _, meta = load_checkpoint(tmp_path / "out" / "leg2" / "average.pt")
    assert meta["init_hash"] == one["average"]["hash"]
    assert meta["init_checkpoint"] == str((tmp_path / "out" / "leg1" / "average.pt").resolve())
    assert load_checkpoint(tmp_path / "out" / "average.pt")[1]["hash"] == two["average"]["hash"] == result["hash"]
    assert json.loads((tmp_path / "out" / "chain.json").read_text())["legs"][1]["hash"] == two["average"]["hash"]


def test_a_chain_that_carries_the_dataset_starts_each_later_leg_with_the_samples_the_leg_before_ended_with(tmp_path):
    """With carry_dataset, leg 2 fits leg 1's final samples from its first iteration on (and so ends elsewhere
    than the same chain without it); chain.json says how many samples each leg started with."""
    import csv

    from learn_hil.train.chain import train_chain

    _write_legs(tmp_path)
    plain = train_chain(tmp_path / "chain.yaml", tmp_path / "plain", evaluate=False, max_steps=30)
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\n")
    carried = train_chain(tmp_path / "chain.yaml", tmp_path / "carried", evaluate=False, max_steps=30)

    def first_rows(out):
        return [next(csv.DictReader((tmp_path / out / leg / "curves.csv").open())) for leg in ("leg1", "leg2")]

    leg1_end = list(csv.DictReader((tmp_path / "carried" / "leg1" / "curves.csv").open()))[-1]
    plain_rows, carried_rows = first_rows("plain"), first_rows("carried")
    assert plain["carry_dataset"] is False and carried["carry_dataset"] is True
    assert [leg["carried_samples"] for leg in plain["legs"]] == [0, 0]
    assert [leg["carried_samples"] for leg in carried["legs"]] == [0, int(leg1_end["dataset"])]
    assert carried["legs"][0]["hash"] == plain["legs"][0]["hash"]  # leg 1 is the same either way
    new = int(carried_rows[1]["samples_new"])
    assert int(plain_rows[1]["dataset"]) == new
    assert int(carried_rows[1]["dataset"]) == int(leg1_end["dataset"]) + new
    assert carried["legs"][1]["hash"] != plain["legs"][1]["hash"]


def test_a_stopped_carry_chain_resumes_where_it_ended_bit_for_bit(tmp_path):
    """A carry chain stopped in leg 2 and run again with resume keeps leg 1 (not trained again: its files are
    untouched), starts leg 2 with the samples leg 1 ended with (out/leg1/dataset.npz) and ends at the same hash as the
    chain run in one go; chain.json is written after every leg."""
    from learn_hil.train.chain import train_chain

    _write_legs(tmp_path)
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\n")
    whole = train_chain(tmp_path / "chain.yaml", tmp_path / "whole", evaluate=False, max_steps=30)
    assert (tmp_path / "whole" / "leg2" / "dataset.npz").is_file()  # only the latest leg's samples stay
    assert not (tmp_path / "whole" / "leg1" / "dataset.npz").exists()

    def stop_in_leg_2(leg, event, record):
        if leg == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, progress=stop_in_leg_2)
    stopped = json.loads((tmp_path / "out" / "chain.json").read_text())
    assert [leg["hash"] for leg in stopped["legs"]] == [whole["legs"][0]["hash"]] and "hash" not in stopped
    (tmp_path / "out").rename(tmp_path / "moved")  # a run directory may move between the two
    leg1_file = tmp_path / "moved" / "leg1" / "average.pt"
    written = leg1_file.stat().st_mtime_ns
    events = []
    resumed = train_chain(tmp_path / "chain.yaml", tmp_path / "moved", evaluate=False, max_steps=30, resume=True,
                          progress=lambda leg, event, record: events.append((leg, event)))
    assert events[0] == (1, "kept") and all(leg == 2 for leg, event in events[1:])
    assert leg1_file.stat().st_mtime_ns == written
    assert [leg["hash"] for leg in resumed["legs"]] == [leg["hash"] for leg in whole["legs"]]
    assert resumed["hash"] == whole["hash"]
    assert resumed["legs"][1]["carried_samples"] == whole["legs"][1]["carried_samples"] > 0


def test_resume_refuses_another_recipe_a_lost_dataset_or_a_lost_average(tmp_path):
    """resume keeps a leg only if it was trained from the same resolved recipe, started with the leg before's
    samples where this chain's carry_dataset says, its average still hashes as recorded, and (carrying) its
    dataset.npz holds its samples."""
    from learn_hil.train.chain import train_chain
    from learn_hil.train.config import TrainConfigError
    from learn_hil.train.dagger import Dataset

    _write_legs(tmp_path)
    (tmp_path / "one.yaml").write_text("chain: [leg1.yaml]\ncarry_dataset: true\n")
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\n")
    train_chain(tmp_path / "one.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    (tmp_path / "dataset.npz").write_bytes((tmp_path / "out" / "leg1" / "dataset.npz").read_bytes())
    (tmp_path / "out" / "leg1" / "dataset.npz").unlink()
    with pytest.raises(TrainConfigError, match="dataset.npz: not found"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    (tmp_path / "dataset.npz").replace(tmp_path / "out" / "leg1" / "dataset.npz")
    Dataset(10).save(tmp_path / "out" / "leg1" / "dataset.npz", leg=1, hash="0badcafe")
    with pytest.raises(TrainConfigError, match="holds the samples of leg 1 \\(0badcafe\\)"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    saved = (tmp_path / "out" / "chain.json").read_text()
    record = json.loads(saved)
    (tmp_path / "leg1.yaml").write_text(TINY_DAGGER.format(seed=5))
    with pytest.raises(TrainConfigError, match="leg 1 was trained from another recipe"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    del record["legs"][0]["recipe_digest"]
    (tmp_path / "out" / "chain.json").write_text(json.dumps(record))
    with pytest.raises(TrainConfigError, match="leg 1 has no recipe_digest"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    (tmp_path / "out" / "chain.json").write_text(saved)
    (tmp_path / "leg1.yaml").write_text(TINY_DAGGER.format(seed=3))
    (tmp_path / "out" / "leg1" / "average.pt").unlink()
    with pytest.raises(TrainConfigError, match="leg 1's average .* is missing or no longer hashes to"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)


def test_a_chain_can_carry_into_some_legs_and_end_with_a_leg_of_its_own_samples(tmp_path):
    """carry_dataset: [2]: leg 2 starts with leg 1's samples, leg 3 with none, and leg 3 is the same weights as
    leg 3 trained alone from the chain's leg 2; resume checks each kept leg's carrying against the recipe's, so a
    carried chain's legs 1-2 are kept under [2] and refused where the recipe says leg 2 was not carried."""
    from learn_hil.train.chain import train_chain
    from learn_hil.train.config import TrainConfigError
    from learn_hil.train.trainer import train

    _write_legs(tmp_path)
    (tmp_path / "two.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\n")
    two = train_chain(tmp_path / "two.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    (tmp_path / "three.yaml").write_text("chain: [leg1.yaml, leg2.yaml, leg2.yaml]\ncarry_dataset: [2]\n")
    whole = train_chain(tmp_path / "three.yaml", tmp_path / "whole", evaluate=False, max_steps=30)
    assert whole["carry_dataset"] == [2]
    assert [leg["hash"] for leg in whole["legs"][:2]] == [leg["hash"] for leg in two["legs"]]
    assert whole["legs"][1]["carried_samples"] > 0 and whole["legs"][2]["carried_samples"] == 0
    assert not any((tmp_path / "whole" / f"leg{k}" / "dataset.npz").exists() for k in (1, 2, 3))
    (tmp_path / "leg3.yaml").write_text(TINY_DAGGER.format(seed=4) + "init_checkpoint: whole/leg2/average.pt\n")
    alone = train(load_config(tmp_path / "leg3.yaml"), tmp_path / "leg3_alone", max_steps=30, evaluate=False)
    assert whole["legs"][2]["hash"] == alone["average"]["hash"] != whole["legs"][1]["hash"]

    resumed = train_chain(tmp_path / "three.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    assert [leg["hash"] for leg in resumed["legs"]] == [leg["hash"] for leg in whole["legs"]]
    (tmp_path / "plain.yaml").write_text("chain: [leg1.yaml, leg2.yaml, leg2.yaml]\n")
    with pytest.raises(TrainConfigError, match="leg 2 started with leg 1's samples"):
        train_chain(tmp_path / "plain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)


def test_a_chain_that_carries_the_optimizer_goes_on_with_the_adam_state_the_leg_before_ended_with(tmp_path):
    """With carry_optimizer, leg 2's Adam takes up leg 1's step count and moments (its final step count is leg 1's
    plus its own minibatches, counted from curves.csv), so leg 2 ends elsewhere than without it; a carry chain
    stopped in leg 2 resumes from leg 1's optimizer.pt bit for bit, and refuses a lost or foreign one."""
    import csv
    import math

    import torch

    from learn_hil.train.chain import train_chain
    from learn_hil.train.config import TrainConfigError

    def steps(out, leg):  # minibatches of 128 (TINY_DAGGER), one epoch an iteration
        rows = csv.DictReader((tmp_path / out / leg / "curves.csv").open())
        return sum(math.ceil(int(row["dataset"]) / 128) for row in rows)

    def adam_step(out, leg):
        saved = torch.load(tmp_path / out / leg / "optimizer.pt", weights_only=True)
        assert saved["leg"] == int(leg[-1])
        return {float(s["step"]) for s in saved["state"]["state"].values()}

    _write_legs(tmp_path)
    plain = train_chain(tmp_path / "chain.yaml", tmp_path / "plain", evaluate=False, max_steps=30)
    assert not (tmp_path / "plain" / "leg1" / "optimizer.pt").exists()
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_optimizer: true\n")
    whole = train_chain(tmp_path / "chain.yaml", tmp_path / "whole", evaluate=False, max_steps=30)
    assert whole["carry_optimizer"] is True and whole["legs"][0]["hash"] == plain["legs"][0]["hash"]
    assert [leg["carried_optimizer"] for leg in whole["legs"]] == [False, True]
    assert adam_step("whole", "leg1") == {steps("whole", "leg1")}
    assert adam_step("whole", "leg2") == {steps("whole", "leg1") + steps("whole", "leg2")}
    assert whole["legs"][1]["hash"] != plain["legs"][1]["hash"]

    def stop_in_leg_2(leg, event, record):
        if leg == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, progress=stop_in_leg_2)
    (tmp_path / "plain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\n")
    with pytest.raises(TrainConfigError, match="carry_optimizer is True, this chain's is False"):
        train_chain(tmp_path / "plain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    kept = tmp_path / "out" / "leg1" / "optimizer.pt"
    kept.rename(tmp_path / "optimizer.pt")
    with pytest.raises(TrainConfigError, match="optimizer.pt: not found; leg 2 carries leg 1's optimiser state"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    (tmp_path / "whole" / "leg2" / "optimizer.pt").replace(kept)  # another leg's
    with pytest.raises(TrainConfigError, match="holds the optimiser state of leg 2"):
        train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    (tmp_path / "optimizer.pt").replace(kept)
    resumed = train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    assert [leg["hash"] for leg in resumed["legs"]] == [leg["hash"] for leg in whole["legs"]]


def test_a_carried_optimizer_keeps_the_moments_and_takes_the_new_recipes_weight_decay():
    import torch

    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.train.config import DaggerConfig
    from learn_hil.train.dagger import carried_optimizer

    actor = fresh_actor(seed=1, hidden=8)
    before = torch.optim.Adam(actor.parameters(), lr=1e-3, weight_decay=0.0)
    actor(torch.ones(3, 62))[0].sum().backward()
    before.step()
    after = carried_optimizer(fresh_actor(seed=2, hidden=8), before.state_dict(), DaggerConfig(weight_decay=1e-4))
    assert after.param_groups[0]["weight_decay"] == 1e-4
    got, want = after.state_dict()["state"], before.state_dict()["state"]
    assert got.keys() == want.keys() and len(got) > 0
    for k in want:
        assert float(got[k]["step"]) == 1.0 and torch.equal(got[k]["exp_avg"], want[k]["exp_avg"])
        assert torch.equal(got[k]["exp_avg_sq"], want[k]["exp_avg_sq"]) and want[k]["exp_avg_sq"].abs().sum() > 0


def test_a_saved_dataset_loads_back_the_same_samples_and_eviction_state(tmp_path):
    from learn_hil.train.dagger import Dataset

    rng = np.random.default_rng(0)
    data = Dataset(100, 30, seed=7)
    for n in (40, 50, 60, 45):
        data.add(rng.random((n, 5), dtype=np.float32), rng.random((n, 2), dtype=np.float32))
    data.save(tmp_path / "d.npz", leg=2, hash="0badcafe")
    back, meta = Dataset.load(tmp_path / "d.npz")
    assert meta == {"leg": 2, "hash": "0badcafe"}
    assert (back.max_samples, back.reservoir, back.seed, back.seen_evicted) == (100, 30, 7, data.seen_evicted) != 0
    assert [len(o) for o in back.obs] == [len(o) for o in data.obs]
    for got, want in zip(back.arrays(), data.arrays(), strict=True):
        np.testing.assert_array_equal(got, want)
    more = rng.random((70, 5), dtype=np.float32), rng.random((70, 2), dtype=np.float32)
    data.add(*more)
    back.add(*more)  # evicts the same way
    np.testing.assert_array_equal(back.res_obs, data.res_obs)
    empty, _ = Dataset.load((Dataset(10).save(tmp_path / "e.npz"), tmp_path / "e.npz")[1])
    assert len(empty) == 0 and empty.obs == [] and empty.res_obs is None


def test_a_carried_dataset_keeps_every_sample_under_the_new_caps():
    from learn_hil.train.dagger import Dataset

    def chunk(start, n):
        return np.arange(start, start + n, dtype=np.float32)[:, None].repeat(2, 1), np.zeros((n, 4), np.float32)

    old = Dataset(max_samples=300, reservoir=100, seed=1)
    for k in range(5):
        old.add(*chunk(100 * k, 100))
    assert old.recent == 300 and len(old.res_obs) == 100
    same = old.carried(300, 100, seed=2)
    assert np.array_equal(same.arrays()[0], old.arrays()[0])
    smaller = old.carried(100, 50, seed=2)  # two chunks more evicted, into a reservoir half the size
    obs, _ = smaller.arrays()
    assert smaller.recent == 100 and len(smaller.res_obs) == 50 and len(obs) == 150
    assert np.array_equal(obs[:100, 0], np.arange(400, 500))  # the newest chunk stays in the window
    assert set(obs[100:, 0]) <= set(old.arrays()[0][:, 0])  # the reservoir holds only earlier samples
    assert smaller.seen_evicted == old.seen_evicted + 200


def test_a_chain_says_when_a_leg_starts_elsewhere_than_its_recipe_named(tmp_path):
    from learn_hil.train.chain import train_chain

    _write_legs(tmp_path, leg2_hash="0badcafe")  # the recipe's own warm start need not exist: the chain's is used
    result = train_chain(tmp_path / "chain.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    assert result["legs"][1]["same_as_recipe"] is False and result["legs"][1]["recipe_start_hash"] == "0badcafe"


def test_the_committed_from_scratch_chain_names_the_committed_legs():
    from learn_hil.policy.checkpoint import DEFAULT_POLICY_FILE
    from learn_hil.train.chain import load_chain

    legs = load_chain(DEFAULT_POLICY_FILE.parent / "scratchchain_train.yaml")
    assert legs[0].init_checkpoint is None  # from nothing
    for before, leg in zip(legs, legs[1:], strict=False):
        # each later leg's recipe names the committed average of the leg before it
        assert leg.init_checkpoint is not None and before.dagger.average_from is not None
        assert leg.init_checkpoint_hash in str(leg.init_checkpoint)


@pytest.mark.parametrize("chain, leg1, match", [
    ("chain: [leg1.yaml]\nseed: 3\n", None, "seed: a chain recipe holds only `chain:`"),
    ("chain: []\n", None, "chain: expected a non-empty list"),
    ("chain: [leg1.yaml]\ncarry_dataset: 1\n", None, "carry_dataset: expected true, false or a list of leg numbers"),
    ("chain: [leg1.yaml, leg1.yaml]\ncarry_dataset: [1]\n", None, "each once, from 2 to 2 (the chain's legs are"),
    ("chain: [leg1.yaml, leg1.yaml]\ncarry_dataset: [3]\n", None, "from 2 to 2 (the chain's legs are numbered"),
    ("chain: [leg1.yaml, leg1.yaml]\ncarry_dataset: [2, 2]\n", None, "each once, from 2 to 2"),
    ("chain: [leg1.yaml, leg1.yaml]\ncarry_dataset: []\n", None, "carry_dataset: expected true, false or a list"),
    ("chain: [leg1.yaml]\ncarry_optimizer: yes please\n", None, "carry_optimizer: expected true or false, got"),
    ("chain: [nope.yaml]\n", None, "leg 1 nope.yaml not found"),
    ("chain: [leg1.yaml, leg1.yaml]\n", "seed: 3\ndagger: {iterations: 2}\n", "dagger.average_from: leg 1 of"),
])
def test_bad_chain_recipes_exit_2_naming_the_file_and_key(tmp_path, capsys, chain, leg1, match):
    from learn_hil.cli import main

    (tmp_path / "chain.yaml").write_text(chain)
    (tmp_path / "leg1.yaml").write_text(leg1 or TINY_DAGGER.format(seed=3))
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "chain.yaml"), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_chain_takes_no_seed_override_and_shows_each_leg(tmp_path, capsys):
    from learn_hil.cli import main

    _write_legs(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "chain.yaml"), "--seed", "5"])
    assert exc.value.code == 2 and "--seed" in capsys.readouterr().err
    main(["train", str(tmp_path / "chain.yaml"), "--show-config"])
    shown = capsys.readouterr().out
    assert "# leg 1: " in shown and "# leg 2: " in shown and "seed: 4" in shown


def test_a_seed_offset_draws_the_chain_again_and_resume_keeps_only_that_draw(tmp_path, capsys, monkeypatch):
    """--seed-offset K adds K to every leg's seed: leg 1 is its recipe trained alone with seed + K, every leg differs
    from the chain's own draw, chain.json records K, and --resume keeps the legs only under the same offset."""
    import functools

    import learn_hil.train.chain as chain
    from learn_hil.cli import main
    from learn_hil.train.config import with_seed
    from learn_hil.train.trainer import train

    _write_legs(tmp_path)
    monkeypatch.setattr(chain, "train_chain", functools.partial(chain.train_chain, max_steps=30))  # short flights
    args = ["train", str(tmp_path / "chain.yaml"), "--no-eval", "--workers", "1"]
    main(args + ["--out", str(tmp_path / "own")])
    main(args + ["--out", str(tmp_path / "drawn"), "--seed-offset", "10"])
    own = json.loads((tmp_path / "own" / "chain.json").read_text())
    drawn = json.loads((tmp_path / "drawn" / "chain.json").read_text())
    assert [leg["seed"] for leg in own["legs"]] == [3, 4] and [leg["seed"] for leg in drawn["legs"]] == [13, 14]
    assert own["seed_offset"] == 0 and drawn["seed_offset"] == 10
    assert all(a["hash"] != b["hash"] for a, b in zip(own["legs"], drawn["legs"], strict=True))
    leg1 = with_seed(load_config(tmp_path / "leg1.yaml"), 13, named="leg1.yaml")
    alone = train(leg1, tmp_path / "alone", max_steps=30, evaluate=False)
    assert alone["average"]["hash"] == drawn["legs"][0]["hash"]
    capsys.readouterr()
    main(args + ["--out", str(tmp_path / "drawn"), "--seed-offset", "10", "--resume"])
    assert f"[leg 2] kept from {tmp_path / 'drawn'}: {drawn['hash']}" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(args + ["--out", str(tmp_path / "drawn"), "--resume"])  # the chain's own draw: nothing to keep
    assert exc.value.code == 2 and "another recipe" in capsys.readouterr().err
    main(["train", str(tmp_path / "chain.yaml"), "--show-config", "--seed-offset", "10"])
    assert "seed: 14" in capsys.readouterr().out
    main(["train", str(tmp_path / "leg1.yaml"), "--show-config", "--seed-offset", "2"])  # a plain recipe too
    assert "seed: 5" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:  # leg 1's seed is 3
        main(args + ["--out", str(tmp_path / "below"), "--seed-offset", "-4"])
    assert exc.value.code == 2 and "leg 1 leg1.yaml's seed 3 would be -1" in capsys.readouterr().err
    assert not (tmp_path / "below").exists()


def test_cli_trains_a_chain_and_reports_each_leg(tmp_path, capsys, monkeypatch):
    import functools

    import learn_hil.train.chain as chain
    from learn_hil.cli import main

    _write_legs(tmp_path, leg2_hash="0badcafe")
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\ncarry_optimizer: true\n")
    monkeypatch.setattr(chain, "train_chain", functools.partial(chain.train_chain, max_steps=30))  # short flights
    main(["train", str(tmp_path / "chain.yaml"), "--out", str(tmp_path / "out"), "--no-eval", "--workers", "1"])
    out = capsys.readouterr().out
    legs = json.loads((tmp_path / "out" / "chain.json").read_text())["legs"]
    assert legs[1]["carried_samples"] > 0
    assert f"leg 1 leg1.yaml: from scratch -> {legs[0]['hash']}" in out
    assert (f"leg 2 leg2.yaml: from {legs[0]['hash']} (its recipe names 0badcafe) with {legs[1]['carried_samples']} "
            f"carried samples and the carried optimiser -> {legs[1]['hash']}") in out
    assert f"(hash {legs[1]['hash']})" in out


def test_cli_resume_keeps_a_finished_chain_and_refuses_a_plain_recipe(tmp_path, capsys, monkeypatch):
    import functools

    import learn_hil.train.chain as chain
    from learn_hil.cli import main

    _write_legs(tmp_path)
    (tmp_path / "chain.yaml").write_text("chain: [leg1.yaml, leg2.yaml]\ncarry_dataset: true\n")
    monkeypatch.setattr(chain, "train_chain", functools.partial(chain.train_chain, max_steps=30))  # short flights
    args = ["train", str(tmp_path / "chain.yaml"), "--out", str(tmp_path / "out"), "--no-eval", "--workers", "1"]
    main(args)
    first = json.loads((tmp_path / "out" / "chain.json").read_text())
    capsys.readouterr()
    main(args + ["--resume"])
    out = capsys.readouterr().out
    assert f"[leg 1] kept from {tmp_path / 'out'}: {first['legs'][0]['hash']}" in out
    assert f"[leg 2] kept from {tmp_path / 'out'}: {first['hash']}" in out and "dagger" not in out
    assert json.loads((tmp_path / "out" / "chain.json").read_text())["legs"] == first["legs"]
    real = chain.train_chain

    def stopped_in(stop_leg):
        def run(*args, progress, **kwargs):
            def stop(leg, event, record):
                if leg == stop_leg:
                    raise KeyboardInterrupt
                progress(leg, event, record)
            return real(*args, progress=stop, **kwargs)
        return run

    monkeypatch.setattr(chain, "train_chain", stopped_in(2))
    with pytest.raises(SystemExit) as exc:
        main(args[:3] + [str(tmp_path / "again")] + args[4:])
    assert exc.value.code == 130
    assert (f"interrupted in leg 2; `learn-hil train {tmp_path / 'chain.yaml'} --out {tmp_path / 'again'} --resume`"
            in capsys.readouterr().err)
    monkeypatch.setattr(chain, "train_chain", stopped_in(1))  # a new run into out: the finished chain's record goes
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 130 and "interrupted in leg 1;" in capsys.readouterr().err
    assert not (tmp_path / "out" / "chain.json").exists()
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "leg1.yaml"), "--out", str(tmp_path / "plain"), "--resume"])
    assert exc.value.code == 2 and "--resume: " in capsys.readouterr().err
    assert not (tmp_path / "plain").exists()
