"""The torch actor: shapes, softmax, a hand-computed tiny network, an independent reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout
from learn_hil.policy.checkpoint import fresh_actor, weights_for_export
from learn_hil.policy.model import LearnActor, LearnCritic, parameter_count, thrust_from_raw


def reference_forward(weights: dict[str, np.ndarray], obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The documented actor math in plain Python scalars (float64), one observation (62,)."""
    mean, std = weights["obs_mean"], weights["obs_std"]
    x = [(float(obs[i]) - float(mean[i])) / (float(std[i]) + 1e-6) for i in range(62)]

    def linear(w, b, v):
        return [sum(float(w[i, j]) * v[j] for j in range(len(v))) + (float(b[i]) if b is not None else 0.0)
                for i in range(w.shape[0])]

    e_s = [math.tanh(u) for u in linear(weights["self_w"], weights["self_b"], x[0:18])]
    e_n = [math.tanh(u) for u in linear(weights["nbr_w"], weights["nbr_b"], x[18:30])]
    e_o = [math.tanh(u) for u in linear(weights["tof_w"], weights["tof_b"], x[30:62])]
    tokens = [e_s, e_n, e_o]
    h = len(e_s)
    q = [linear(weights["wq"], None, t) for t in tokens]
    k = [linear(weights["wk"], None, t) for t in tokens]
    v = [linear(weights["wv"], None, t) for t in tokens]
    attn = []
    for i in range(3):
        s = [sum(q[i][c] * k[j][c] for c in range(h)) / math.sqrt(h) for j in range(3)]
        m = max(s)
        e = [math.exp(u - m) for u in s]
        attn.append([u / sum(e) for u in e])
    z_all = []
    for i in range(3):
        av = [sum(attn[i][j] * v[j][c] for j in range(3)) for c in range(h)]
        y = linear(weights["wo"], None, av)
        u = [tokens[i][c] + y[c] for c in range(h)]
        mu = sum(u) / h
        var = sum((a - mu) ** 2 for a in u) / h
        z_all += [(a - mu) / math.sqrt(var + 1e-6) * float(g) + float(b)
                  for a, g, b in zip(u, weights["ln_gamma"], weights["ln_beta"], strict=True)]
    hid = [math.tanh(u) for u in linear(weights["head1_w"], weights["head1_b"], z_all + e_s)]
    raw = linear(weights["head2_w"], weights["head2_b"], hid)
    return np.array(raw), np.array(attn)


def test_shapes_and_softmax_rows_sum_to_one():
    actor = fresh_actor(seed=1, hidden=32)
    obs = torch.randn(7, layout.OBS_DIM) * 2
    raw, attention = actor(obs)
    assert raw.shape == (7, 4) and raw.dtype == torch.float32
    assert attention.shape == (7, 3, 3)
    assert torch.all(attention >= 0)
    torch.testing.assert_close(attention.sum(-1), torch.ones(7, 3), atol=1e-6, rtol=0)
    thrust = actor.thrust(raw)
    assert torch.all((thrust >= 0) & (thrust <= 1))


def test_thrust_mapping_clips_and_scales():
    raw = torch.tensor([-3.0, -1.0, 0.0, 0.5, 1.0, 7.0])
    expected = torch.tensor([0.0, 0.0, 0.5, 0.75, 1.0, 1.0])
    torch.testing.assert_close(thrust_from_raw(raw), expected)


@pytest.mark.parametrize("hidden", [16, 32, 64])
def test_parameter_count_matches_the_architecture(hidden):
    h = hidden
    expected = (18 * h + h) + (12 * h + h) + (32 * h + h) + 4 * h * h + 2 * h + (4 * h * h + h) + (4 * h + 4)
    actor = fresh_actor(seed=0, hidden=hidden)
    assert parameter_count(actor) == expected
    assert sum(a.size for _, a in weights_for_export(actor)) == expected + 2 * layout.OBS_DIM


def test_known_tiny_network_by_hand():
    """H = 2 with hand-set weights; every value below follows from the math on paper.

    Encoders have zero weights and biases atanh(0.5), so the tokens are e_s = (0.5, 0),
    e_n = (0, 0.5), e_o = (0.5, 0.5). Q = K = V = out = identity, LayerNorm gamma 1, beta 0.
    Scores row 0: (0.25, 0, 0.25) / sqrt(2) -> softmax (a, 1, a) / (2a + 1) with a = e^(0.25/sqrt 2).
    """
    actor = LearnActor(hidden=2)
    b = math.atanh(0.5)
    with torch.no_grad():
        for p in actor.parameters():
            p.zero_()
        actor.self_encoder.bias[:] = torch.tensor([b, 0.0])
        actor.neighbor_encoder.bias[:] = torch.tensor([0.0, b])
        actor.obstacle_encoder.bias[:] = torch.tensor([b, b])
        for lin in (actor.query, actor.key, actor.value, actor.attn_out):
            lin.weight[:] = torch.eye(2)
        actor.norm.weight[:] = 1.0
        actor.head1.weight[0, 0] = 1.0  # h0 = tanh(Z_0[0])
        actor.head1.weight[1, 6] = 1.0  # h1 = tanh(e_s[0]) = tanh(0.5)
        actor.head2.weight[0, 0] = 1.0
        actor.head2.weight[1, 1] = 1.0
        actor.head2.weight[2, 0] = -1.0
        actor.head2.bias[3] = 0.25
    raw, attention = actor(torch.randn(1, 62) * 10)  # input irrelevant: encoder weights are 0

    a = math.exp(0.25 / math.sqrt(2))
    c = math.exp(0.5 / math.sqrt(2))
    expected_attention = [[a / (2 * a + 1), 1 / (2 * a + 1), a / (2 * a + 1)],
                          [1 / (2 * a + 1), a / (2 * a + 1), a / (2 * a + 1)],
                          [a / (2 * a + c), a / (2 * a + c), c / (2 * a + c)]]
    np.testing.assert_allclose(attention[0].detach().numpy(), expected_attention, atol=1e-6)
    # token 0 after the residual: u = (0.5 + a/(2a+1), (0.5 + 0.5a)/(2a+1)); LayerNorm of a 2-vector
    # is (+d/2, -d/2) / sqrt(d^2/4 + eps) with d = u0 - u1.
    d = 0.5 + a / (2 * a + 1) - (0.5 + 0.5 * a) / (2 * a + 1)
    z00 = (d / 2) / math.sqrt(d * d / 4 + 1e-6)
    h0, h1 = math.tanh(z00), math.tanh(0.5)
    np.testing.assert_allclose(raw[0].detach().numpy(), [h0, h1, -h0, 0.25], atol=1e-6)


def test_matches_independent_reference_with_normalization():
    actor = fresh_actor(seed=5, hidden=16)
    rng = np.random.default_rng(0)
    actor.set_normalization(rng.normal(size=62), rng.uniform(0.2, 3.0, size=62))
    with torch.no_grad():
        actor.norm.weight.mul_(1.5).add_(0.1)  # non-trivial affine LayerNorm
        actor.norm.bias.add_(0.2)
    weights = dict(weights_for_export(actor))
    for _ in range(3):
        obs = rng.normal(size=62).astype(np.float32) * 2
        raw, attention = actor(torch.from_numpy(obs[None]))
        ref_raw, ref_attention = reference_forward(weights, obs)
        np.testing.assert_allclose(raw[0].detach().numpy(), ref_raw, atol=2e-5)
        np.testing.assert_allclose(attention[0].detach().numpy(), ref_attention, atol=2e-6)


def test_split_methods_compose_to_forward():
    actor = fresh_actor(seed=2, hidden=32)
    actor.set_normalization(torch.linspace(-1, 1, 62), torch.linspace(0.5, 2, 62))
    obs = torch.randn(11, 62)
    e_s = actor.encode_self(obs[:, layout.SELF_SLICE])
    e_n = actor.encode_neighbors(obs[:, layout.NEIGHBOR_SLICE])
    e_o = actor.encode_obstacles(obs[:, layout.TOF_SLICE])
    raw_split, att_split = actor.head(e_s, e_n, e_o)
    raw, att = actor(obs)
    torch.testing.assert_close(raw_split, raw, atol=0, rtol=0)
    torch.testing.assert_close(att_split, att, atol=0, rtol=0)


def test_normalization_is_applied_inside_the_module():
    actor = fresh_actor(seed=3, hidden=16)
    obs = torch.randn(4, 62)
    mean = torch.randn(62)
    std = torch.rand(62) + 0.5
    actor.set_normalization(mean, std)
    torch.testing.assert_close(actor.normalize(obs), (obs - mean) / (std + 1e-6))
    shifted = fresh_actor(seed=3, hidden=16)  # same weights, identity-ish normalisation
    shifted.set_normalization(torch.zeros(62), torch.full((62,), 1.0 - 1e-6))
    torch.testing.assert_close(actor(obs)[0], shifted((obs - mean) / (std + 1e-6))[0], atol=1e-5, rtol=0)
    with pytest.raises(PolicyError, match="shape"):
        actor.set_normalization(torch.zeros(61), torch.ones(62))


def test_fresh_actor_is_deterministic_and_seed_dependent():
    a, b, c = fresh_actor(0), fresh_actor(0), fresh_actor(1)
    obs = torch.randn(3, 62)
    torch.testing.assert_close(a(obs)[0], b(obs)[0], atol=0, rtol=0)
    assert not torch.allclose(a(obs)[0], c(obs)[0])


def test_bad_hidden_is_a_policy_error():
    with pytest.raises(PolicyError, match="hidden"):
        LearnActor(hidden=0)


@pytest.mark.parametrize("recurrent", [False, True])
def test_critic_shapes_and_gradients(recurrent):
    critic = LearnCritic(hidden=32, heads=4, recurrent=recurrent)
    obs = torch.randn(5, critic.obs_dim)
    value, state = critic(obs, critic.initial_state(5))
    assert value.shape == (5,)
    assert (state is not None) == recurrent
    value.sum().backward()
    assert critic.sdf_encoder[0].weight.grad is not None
    assert critic.sdf_encoder[0].weight.grad.abs().sum() > 0
    if recurrent:
        seq_value, _ = critic(torch.randn(5, 6, critic.obs_dim), critic.initial_state(5))
        assert seq_value.shape == (5, 6)


def test_critic_rejects_bad_heads():
    with pytest.raises(PolicyError, match="divisible"):
        LearnCritic(hidden=30, heads=4)
