"""Soup recipes (`learn_hil/train/soup.py`): members trained as their recipes say, their averages averaged."""

from __future__ import annotations

import json

import pytest
import torch

from learn_hil.train.config import TrainConfigError, load_config

TINY_DAGGER = ("dagger: {{iterations: 2, worlds: 1, drones: 3, sample_every: 2, batch_size: 128, beta0: 0.5, "
               "epochs: 1, average_from: 1}}\nscenarios: {{weights: {{straight-line: 1.0}}}}\nseed: {seed}\n")


def _write(tmp_path, start: str = "alone1/average.pt", named: str | None = None, soup: str | None = None):
    (tmp_path / "base.yaml").write_text(TINY_DAGGER.format(seed=3))
    hash_line = f"init_checkpoint_hash: '{named}'\n" if named else ""
    for name, seed in (("leg_a.yaml", 4), ("leg_b.yaml", 5)):
        (tmp_path / name).write_text(TINY_DAGGER.format(seed=seed) + f"init_checkpoint: {start}\n" + hash_line)
    (tmp_path / "soup.yaml").write_text(soup or "soup: [base.yaml, {recipe: leg_a.yaml, from: 1}, "
                                                "{recipe: leg_b.yaml, from: 1}]\n")


def test_a_soup_is_the_mean_of_its_members_trained_one_by_one(tmp_path):
    """Members 2 and 3 start from member 1's average and give the weights they give trained by themselves from
    member 1 trained by itself; the soup's average is the mean of the three averages' weights."""
    from learn_hil.policy.checkpoint import load_checkpoint
    from learn_hil.train.averaging import average_actor
    from learn_hil.train.soup import train_soup
    from learn_hil.train.trainer import train

    _write(tmp_path)
    one = train(load_config(tmp_path / "base.yaml"), tmp_path / "alone1", max_steps=30, evaluate=False)
    _write(tmp_path, named=one["average"]["hash"])
    alone = [one] + [train(load_config(tmp_path / name), tmp_path / f"alone_{name}", max_steps=30, evaluate=False)
                     for name in ("leg_a.yaml", "leg_b.yaml")]
    hashes = [run["average"]["hash"] for run in alone]
    assert len(set(hashes)) == 3

    result = train_soup(tmp_path / "soup.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    members = result["members"]
    assert [m["hash"] for m in members] == hashes
    assert members[0]["start"] == "scratch" and members[1]["start"] == members[2]["start"] == hashes[0]
    assert members[1]["same_as_recipe"] is True and "same_as_recipe" not in members[0]
    soup, meta = load_checkpoint(tmp_path / "out" / "average.pt")
    mean = average_actor([run["average"]["path"] for run in alone])
    assert all(torch.equal(a, b) for a, b in zip(soup.state_dict().values(), mean.state_dict().values(), strict=True))
    assert meta["hash"] == result["hash"] not in hashes and meta["members"] == hashes
    assert json.loads((tmp_path / "out" / "soup.json").read_text())["hash"] == result["hash"]


def test_a_soup_given_more_members_trains_only_the_new_ones_on_resume(tmp_path):
    from learn_hil.train.soup import train_soup

    _write(tmp_path, soup="soup: [base.yaml, {recipe: leg_a.yaml, from: 1}]\n")
    first = train_soup(tmp_path / "soup.yaml", tmp_path / "out", evaluate=False, max_steps=30)
    _write(tmp_path)
    whole = train_soup(tmp_path / "soup.yaml", tmp_path / "whole", evaluate=False, max_steps=30)
    (tmp_path / "out" / "member1" / "dagger_000.pt").unlink()  # a kept member is not trained again
    resumed = train_soup(tmp_path / "soup.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)
    assert not (tmp_path / "out" / "member1" / "dagger_000.pt").exists()
    assert [m["hash"] for m in resumed["members"]][:2] == [m["hash"] for m in first["members"]]
    assert resumed["hash"] == whole["hash"] != first["hash"]

    (tmp_path / "leg_a.yaml").write_text(TINY_DAGGER.format(seed=9) + "init_checkpoint: alone1/average.pt\n")
    with pytest.raises(TrainConfigError, match="member 2 was trained from another recipe"):
        train_soup(tmp_path / "soup.yaml", tmp_path / "out", evaluate=False, max_steps=30, resume=True)


@pytest.mark.parametrize("soup, match", [
    ("soup: [base.yaml]\n", "soup: expected a list of at least two member recipes"),
    ("soup: [base.yaml, base.yaml]\nseed: 3\n", "seed: a soup recipe holds only `soup:`"),
    ("soup: [base.yaml, {recipe: leg_a.yaml, from: 2}]\n", "member 2: from: expected an earlier member's number (1 to 1)"),
    ("soup: [base.yaml, {recipe: leg_a.yaml, start: 1}]\n", "member 2: expected a recipe file or {recipe: FILE, from"),
    ("soup: [base.yaml, nope.yaml]\n", "member 2 nope.yaml not found"),
    ("soup: [base.yaml, leg_a.yaml]\n", "init_checkpoint"),  # leg_a's own warm start does not exist
])
def test_bad_soup_recipes_exit_2_naming_the_file_and_key(tmp_path, capsys, soup, match):
    from learn_hil.cli import main

    _write(tmp_path, soup=soup)
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "soup.yaml"), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_cli_trains_a_soup_and_shows_its_members(tmp_path, capsys, monkeypatch):
    import functools

    import learn_hil.train.soup as soup
    from learn_hil.cli import main

    _write(tmp_path, named="0badcafe")
    main(["train", str(tmp_path / "soup.yaml"), "--show-config"])
    shown = capsys.readouterr().out
    assert "# member 1: " in shown and "# member 3: " in shown and "(from member 1's average)" in shown
    with pytest.raises(SystemExit) as exc:
        main(["train", str(tmp_path / "soup.yaml"), "--seed", "5"])
    assert exc.value.code == 2 and "--seed" in capsys.readouterr().err
    monkeypatch.setattr(soup, "train_soup", functools.partial(soup.train_soup, max_steps=30))  # short flights
    main(["train", str(tmp_path / "soup.yaml"), "--out", str(tmp_path / "out"), "--no-eval", "--workers", "1"])
    out = capsys.readouterr().out
    record = json.loads((tmp_path / "out" / "soup.json").read_text())
    members = record["members"]
    assert f"member 1 base.yaml: from scratch -> {members[0]['hash']}" in out
    assert f"member 2 leg_a.yaml: from {members[0]['hash']} (its recipe names 0badcafe) -> {members[1]['hash']}" in out
    assert f"the mean of 3 members' weights, hash {record['hash']})" in out


def test_cli_ctrl_c_in_a_soup_exits_130_and_resume_keeps_the_finished_members(tmp_path, capsys, monkeypatch):
    import functools

    import learn_hil.train.soup as soup
    from learn_hil.cli import main

    _write(tmp_path)
    real = functools.partial(soup.train_soup, max_steps=30)

    def stopped_in_member_2(*args, progress, **kwargs):
        def stop(k, event, record):
            if k == 2:
                raise KeyboardInterrupt
            progress(k, event, record)
        return real(*args, progress=stop, **kwargs)

    args = ["train", str(tmp_path / "soup.yaml"), "--out", str(tmp_path / "out"), "--no-eval", "--workers", "1"]
    monkeypatch.setattr(soup, "train_soup", stopped_in_member_2)
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 130
    err = capsys.readouterr().err
    assert f"interrupted; `learn-hil train {tmp_path / 'soup.yaml'} --out {tmp_path / 'out'} --resume`" in err
    first = json.loads((tmp_path / "out" / "soup.json").read_text())["members"]
    assert [m["member"] for m in first] == [1]
    monkeypatch.setattr(soup, "train_soup", real)
    main(args + ["--resume"])
    out = capsys.readouterr().out
    assert f"[member 1] kept from {tmp_path / 'out'}: {first[0]['hash']}" in out
    assert len(json.loads((tmp_path / "out" / "soup.json").read_text())["members"]) == 3
