"""`learn_hil.policy.widen` and `learn-hil policy widen`: a wider actor that computes the same thrusts."""

from __future__ import annotations

import json

import pytest
import torch

from learn_hil.cli import main
from learn_hil.errors import PolicyError
from learn_hil.policy.checkpoint import DEFAULT_POLICY_FILE, load_checkpoint, policy_hash
from learn_hil.policy.widen import widen_actor


def _observations(actor, n=4000, seed=0):
    g = torch.Generator().manual_seed(seed)
    return actor.obs_mean + actor.obs_std * 2.0 * torch.randn(n, 62, generator=g)


@pytest.mark.parametrize("factor", [2, 3])
def test_widened_shipped_policy_computes_the_same_thrusts_and_attention(factor):
    actor, _ = load_checkpoint(DEFAULT_POLICY_FILE)
    wide = widen_actor(actor, factor * actor.hidden, seed=factor)
    obs = _observations(actor)
    with torch.no_grad():
        raw, attention = actor(obs)
        raw_w, attention_w = wide(obs)
    assert wide.hidden == factor * actor.hidden
    assert raw.abs().max() > 0.1  # the comparison is not between two near-zero outputs
    assert torch.allclose(raw_w, raw, atol=5e-6, rtol=0)
    assert torch.allclose(attention_w, attention, atol=5e-6, rtol=0)


def test_the_copies_of_a_unit_read_with_different_weights_so_training_can_separate_them():
    actor, _ = load_checkpoint(DEFAULT_POLICY_FILE)
    h = actor.hidden
    wide = widen_actor(actor, 2 * h, seed=0)
    w2 = wide.head2.weight.detach()
    assert torch.equal(wide.head1.weight[:h], wide.head1.weight[h:])  # the copies are made equal ...
    assert (w2[:, :h] - w2[:, h:]).abs().max() > 1e-3  # ... but read unequally
    assert torch.allclose(w2[:, :h] + w2[:, h:], actor.head2.weight.detach(), atol=1e-6)
    # One gradient step on the same loss moves the two copies of a head unit differently.
    obs = _observations(actor, n=256)
    raw, _ = wide(obs)
    raw.square().mean().backward()
    grad = wide.head1.weight.grad
    assert (grad[:h] - grad[h:]).abs().max() > 1e-6


@pytest.mark.parametrize("hidden", [48, 16, 0, True])
def test_a_width_that_is_not_a_multiple_is_refused(hidden):
    actor, _ = load_checkpoint(DEFAULT_POLICY_FILE)
    with pytest.raises(PolicyError, match="multiple of the actor's width 32"):
        widen_actor(actor, hidden)


def test_cli_writes_a_loadable_wider_checkpoint(tmp_path, capsys):
    out = tmp_path / "w.pt"
    main(["policy", "widen", str(DEFAULT_POLICY_FILE), "--hidden", "64", "--seed", "0", "--out", str(out), "--json"])
    report = json.loads(capsys.readouterr().out)
    wide, meta = load_checkpoint(out)
    shipped, shipped_meta = load_checkpoint(DEFAULT_POLICY_FILE)
    assert wide.hidden == 64 and report["hidden"] == 64
    assert report["hash"] == meta["hash"] == policy_hash(wide)
    assert meta["widened_from"] == shipped_meta["hash"]


def test_cli_bad_width_is_one_line_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["policy", "widen", str(DEFAULT_POLICY_FILE), "--hidden", "48", "--out", str(tmp_path / "w.pt")])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert "hidden must be a multiple" in err and err.count("\n") == 1
    assert not (tmp_path / "w.pt").exists()


def test_each_committed_widened_warm_start_is_what_widen_makes_of_a_committed_policy():
    """A widened checkpoint in learn_hil/policies/ rebuilds from committed inputs: its source (by hash) is
    committed there, and widening it with the recorded seed gives the same weights."""
    policies = DEFAULT_POLICY_FILE.parent
    by_hash = {}
    widened = []
    for path in sorted(policies.glob("*.pt")):
        actor, meta = load_checkpoint(path)
        by_hash[meta["hash"]] = actor
        if "widened_from" in meta:
            widened.append((path, actor, meta))
    assert widened, "no widened warm start committed (widen64_*.pt)"
    for path, actor, meta in widened:
        source = by_hash.get(meta["widened_from"])
        assert source is not None, f"{path.name}: its source {meta['widened_from']} is not committed"
        rebuilt = widen_actor(source, actor.hidden, seed=meta["widen_seed"])
        assert policy_hash(rebuilt) == meta["hash"], f"{path.name}: widening its source gives other weights"
