"""Checkpoint format: round trip, weights_only loading, bad files, hash, normaliser."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
import torch

from learn_hil.errors import PolicyError
from learn_hil.policy.checkpoint import (
    EXPORT_ORDER,
    checkpoint_dict,
    default_checkpoint_path,
    fresh_actor,
    load_checkpoint,
    load_critic,
    policy_hash,
    save_checkpoint,
    weights_for_export,
)
from learn_hil.policy.model import LearnCritic
from learn_hil.policy.normalization import RunningNormalizer, normalize


def test_round_trip_keeps_weights_normalization_meta_and_hash(tmp_path):
    actor = fresh_actor(seed=7, hidden=16)
    actor.set_normalization(np.linspace(-1, 1, 62), np.linspace(0.5, 2, 62))
    path = tmp_path / "p.pt"
    digest = save_checkpoint(path, actor, meta={"seed": 7, "config": {"lr": 3e-4, "stages": [1, 2]},
                                                "np": np.float32(0.5)})
    loaded, meta = load_checkpoint(path)
    assert loaded.hidden == 16
    assert meta["seed"] == 7 and meta["config"]["stages"] == [1, 2] and meta["np"] == 0.5
    assert "created" in meta and meta["hash"] == digest == policy_hash(actor) == policy_hash(loaded)
    obs = torch.randn(5, 62)
    torch.testing.assert_close(loaded(obs)[0], actor(obs)[0], atol=0, rtol=0)
    torch.testing.assert_close(loaded.obs_std, actor.obs_std)


def test_file_is_plain_data_loadable_with_weights_only(tmp_path):
    path = tmp_path / "p.pt"
    save_checkpoint(path, fresh_actor(0))
    raw = torch.load(path, weights_only=True)
    assert raw["format"] == "learn-hil-policy" and raw["version"] == 1
    assert raw["architecture"]["hidden"] == 32
    assert set(raw["normalization"]) == {"mean", "std"}
    assert "obs_mean" not in raw["state_dict"]  # normalisation stored once
    assert all(isinstance(v, torch.Tensor) for v in raw["state_dict"].values())


def test_missing_file(tmp_path):
    with pytest.raises(PolicyError, match="not found"):
        load_checkpoint(tmp_path / "nope.pt")


def test_garbage_file(tmp_path):
    path = tmp_path / "junk.pt"
    path.write_bytes(b"this is not a checkpoint")
    with pytest.raises(PolicyError, match="junk.pt: not a loadable"):
        load_checkpoint(path)


def test_code_executing_pickle_is_refused(tmp_path):
    class Evil:
        def __reduce__(self):
            return (print, ("pwned",))

    path = tmp_path / "evil.pt"
    torch.save({"format": "learn-hil-policy", "x": Evil()}, path)
    with pytest.raises(PolicyError, match="not a loadable"):
        load_checkpoint(path)


def test_wrong_format_and_version(tmp_path):
    path = tmp_path / "other.pt"
    torch.save({"format": "something-else"}, path)
    with pytest.raises(PolicyError, match="format: expected 'learn-hil-policy'"):
        load_checkpoint(path)
    ckpt = checkpoint_dict(fresh_actor(0))
    ckpt["version"] = 99
    torch.save(ckpt, path)
    with pytest.raises(PolicyError, match="version: expected 1, found 99"):
        load_checkpoint(path)


def test_tampered_weights_fail_the_hash_check(tmp_path):
    ckpt = checkpoint_dict(fresh_actor(0))
    ckpt["state_dict"]["head2.bias"][0] += 0.01
    path = tmp_path / "t.pt"
    torch.save(ckpt, path)
    with pytest.raises(PolicyError, match="hash"):
        load_checkpoint(path)


def test_wrong_shapes_are_reported(tmp_path):
    ckpt = checkpoint_dict(fresh_actor(0, hidden=16))
    ckpt["architecture"]["hidden"] = 32
    path = tmp_path / "s.pt"
    torch.save(ckpt, path)
    with pytest.raises(PolicyError, match="does not match a LearnActor"):
        load_checkpoint(path)


def test_policy_hash_is_crc32_over_export_order():
    actor = fresh_actor(3, hidden=16)
    arrays = weights_for_export(actor)
    assert [n for n, _ in arrays] == [n for n, _ in EXPORT_ORDER]
    assert arrays[0][0] == "obs_mean" and arrays[-1][0] == "head2_b"
    assert all(a.dtype == np.float32 and a.flags.c_contiguous for _, a in arrays)
    blob = b"".join(a.astype("<f4").tobytes() for _, a in arrays)
    assert policy_hash(actor) == f"{zlib.crc32(blob):08x}"
    assert len(policy_hash(actor)) == 8
    assert policy_hash(actor) == policy_hash(fresh_actor(3, hidden=16))  # stable


def test_hash_changes_with_any_weight_or_normalization():
    actor = fresh_actor(0)
    before = policy_hash(actor)
    with torch.no_grad():
        actor.norm.bias[5] += 1e-3
    after_weight = policy_hash(actor)
    actor.set_normalization(np.zeros(62), np.full(62, 2.0))
    assert len({before, after_weight, policy_hash(actor)}) == 3


def test_critic_travels_with_the_checkpoint(tmp_path):
    critic = LearnCritic(hidden=32, heads=4, recurrent=True)
    path = tmp_path / "c.pt"
    save_checkpoint(path, fresh_actor(0), critic=critic)
    loaded = load_critic(path)
    obs = torch.randn(3, critic.obs_dim)
    torch.testing.assert_close(loaded(obs)[0], critic(obs)[0])
    save_checkpoint(path, fresh_actor(0))
    assert load_critic(path) is None


def test_default_checkpoint_path_is_none_or_a_loadable_file():
    path = default_checkpoint_path()
    if path is not None:
        load_checkpoint(path)


def test_unstorable_meta_is_rejected(tmp_path):
    with pytest.raises(PolicyError, match="meta.bad"):
        save_checkpoint(tmp_path / "m.pt", fresh_actor(0), meta={"bad": object()})


def test_running_normalizer_matches_numpy():
    rng = np.random.default_rng(0)
    data = rng.normal(loc=3.0, scale=2.0, size=(1000, 62))
    data[:, 10] = 1.0  # constant feature -> floored std
    norm = RunningNormalizer(min_std=0.05)
    for chunk in np.array_split(data, 7):
        norm.update(chunk)
    np.testing.assert_allclose(norm.mean, data.mean(0), rtol=1e-5, atol=1e-5)
    expected_std = np.maximum(data.std(0), 0.05)
    np.testing.assert_allclose(norm.std, expected_std, rtol=1e-5)
    assert norm.std[10] == pytest.approx(0.05)
    restored = RunningNormalizer.from_state_dict(norm.state_dict())
    np.testing.assert_array_equal(restored.mean, norm.mean)
    actor = fresh_actor(0, hidden=16)
    norm.apply_to(actor)
    x = data[:4].astype(np.float32)
    np.testing.assert_allclose(actor.normalize(torch.from_numpy(x)).numpy(), normalize(x, norm.mean, norm.std),
                               rtol=1e-6, atol=1e-6)
