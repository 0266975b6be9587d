"""Widen a trained actor to H' = k H without changing what it computes (a warm start with more room).

Every hidden unit j of the old actor becomes k copies (new units j, j + H, ..., j + (k-1) H) holding
the same value. What each layer does with the copies:

- encoders: the rows of W and b are tiled, so e' = [e, e, ...];
- a layer that reads copies (Wq, Wk, Wv, Wo, head1 columns, head2 columns) gives copy c of input
  unit j the share s_c[j] of the old weight, with the shares of each unit summing to 1, so the sum
  over the copies is the old sum. The shares are random (`seed`): copies with different outgoing
  weights get different gradients, so training can pull them apart (equal shares never would);
- layers that make copies (Wq, Wk, Wv, Wo, head1 rows) tile their rows;
- Q' K'^T sums k equal copies of each product, k Q K^T, and 1/sqrt(H') takes back only sqrt(k) of
  it, so Wq is divided by sqrt(k);
- LayerNorm over k equal copies has the old mean and biased variance; gamma and beta are tiled.

The widened actor's raw outputs and attention equal the old ones to float32 rounding.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from learn_hil.errors import PolicyError
from learn_hil.policy.model import LearnActor


def _shares(k: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """(k, n) positive shares, each column summing to 1 (uniform on the simplex, kept >= 0.1 / k)."""
    raw = rng.dirichlet(np.ones(k), size=n).T  # (k, n)
    floor = 0.1 / k
    return floor + (1.0 - k * floor) * raw


def _split_columns(w: np.ndarray, h: int, k: int, shares: np.ndarray) -> np.ndarray:
    """(out, blocks * h) -> (out, blocks * k * h): each block's column j becomes k columns, copy c
    weighted by shares[c, j]."""
    out_dim, in_dim = w.shape
    blocks = in_dim // h
    w = w.reshape(out_dim, blocks, 1, h)
    return (w * shares[None, None, :, :]).reshape(out_dim, blocks * k * h)


def _tile_rows(w: np.ndarray, k: int) -> np.ndarray:
    return np.concatenate([w] * k, axis=0)


def widen_actor(actor: LearnActor, hidden: int, seed: int = 0) -> LearnActor:
    """A LearnActor of width `hidden` (a multiple k >= 1 of actor.hidden) computing what `actor` does."""
    h = actor.hidden
    if not isinstance(hidden, int) or isinstance(hidden, bool) or hidden < h or hidden % h:
        raise PolicyError(f"widen: hidden must be a multiple of the actor's width {h}, got {hidden!r}")
    k = hidden // h
    rng = np.random.default_rng(seed)
    old = {name: p.detach().cpu().double().numpy() for name, p in actor.state_dict().items()}
    new: dict[str, np.ndarray] = {"obs_mean": old["obs_mean"], "obs_std": old["obs_std"]}
    for enc in ("self_encoder", "neighbor_encoder", "obstacle_encoder"):
        new[f"{enc}.weight"] = _tile_rows(old[f"{enc}.weight"], k)
        new[f"{enc}.bias"] = _tile_rows(old[f"{enc}.bias"], k)
    token_shares = _shares(k, h, rng)  # how each reader of the token units splits its weight
    for name in ("query", "key", "value", "attn_out"):
        new[f"{name}.weight"] = _tile_rows(_split_columns(old[f"{name}.weight"], h, k, token_shares), k)
    new["query.weight"] = new["query.weight"] / math.sqrt(k)
    new["norm.weight"] = _tile_rows(old["norm.weight"], k)
    new["norm.bias"] = _tile_rows(old["norm.bias"], k)
    new["head1.weight"] = _tile_rows(_split_columns(old["head1.weight"], h, k, _shares(k, h, rng)), k)
    new["head1.bias"] = _tile_rows(old["head1.bias"], k)
    new["head2.weight"] = _split_columns(old["head2.weight"], h, k, _shares(k, h, rng))
    new["head2.bias"] = old["head2.bias"]
    wide = LearnActor(hidden=hidden)
    wide.load_state_dict({name: torch.as_tensor(v, dtype=torch.float32) for name, v in new.items()}, strict=True)
    return wide.eval()
