"""The LEARN actor (what flies onboard) and the asymmetric critic used in training.

Actor math (the C core implements exactly this, float32; `nn.Linear` computes y = W x + b with
W stored (out, in) row-major):

    x     = (obs - mean) / (std + 1e-6)                       obs (62,), per layout
    e_s   = tanh(W_s x[0:18]  + b_s)                          18 -> H
    e_n   = tanh(W_n x[18:30] + b_n)                          12 -> H
    e_o   = tanh(W_o x[30:62] + b_o)                          32 -> H
    X     = [e_s; e_n; e_o]                                   (3, H), token order self, nbr, obs
    Q = X Wq^T, K = X Wk^T, V = X Wv^T                        (3, H), no bias
    S     = Q K^T / sqrt(H)                                   (3, 3), row = query
    A     = softmax(S) row-wise (max subtracted first)        (3, 3)
    Y     = (A V) Wo^T                                        (3, H), no bias
    Z_t   = LayerNorm(X_t + Y_t)  per token t                 mean, biased variance over H,
                                                              (u - mean) / sqrt(var + 1e-6) * gamma + beta
    h     = tanh(W_1 [Z_0, Z_1, Z_2, e_s] + b_1)              4H -> H
    a     = W_2 h + b_2                                       H -> 4 (raw output)
    u     = 0.5 * (clip(a, -1, 1) + 1)                        normalised rotor thrusts in [0, 1]

The attention output is A (3 x 3, row-major, query = row). The DAgger and PPO fits run the same equations, with
their gradient, as one compiled kernel (`learn_hil.policy.fit_kernel`), and the DAgger rollouts its forward. The split methods
(`encode_self`, `encode_neighbors`, `encode_obstacles`, `head`) let the onboard loop recompute
each embedding only when its input changed; `forward` is their composition.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout

HIDDEN_CHOICES = (16, 32, 64)  # the widths the project builds and measures; any H >= 1 works here
NORM_EPS = 1e-6  # (x - mean) / (std + NORM_EPS)
LAYERNORM_EPS = 1e-6
CRITIC_SDF_DIM = 9  # privileged 3 x 3 signed-distance grid around the drone (row-major)
CRITIC_OBS_DIM = layout.SELF_DIM + layout.NEIGHBOR_DIM + CRITIC_SDF_DIM  # 39


def thrust_from_raw(raw: torch.Tensor) -> torch.Tensor:
    """Raw outputs (..., 4) -> normalised rotor thrusts u = 0.5 (clip(a, -1, 1) + 1) in [0, 1]."""
    return 0.5 * (torch.clamp(raw, -1.0, 1.0) + 1.0)


class LearnActor(nn.Module):
    """The actor of the paper's final design, width `hidden` (16, 32 default, or 64).

    Input normalisation lives in the buffers `obs_mean`, `obs_std` (62,) (defaults 0 and 1) so a
    checkpoint carries it; set them with `set_normalization`.
    """

    def __init__(self, hidden: int = 32):
        super().__init__()
        if not isinstance(hidden, int) or isinstance(hidden, bool) or hidden < 1:
            raise PolicyError(f"hidden width must be a positive int (16, 32 or 64 for the C core), "
                              f"got {hidden!r}")
        self.hidden = hidden
        h = hidden
        self.self_encoder = nn.Linear(layout.SELF_DIM, h)
        self.neighbor_encoder = nn.Linear(layout.NEIGHBOR_DIM, h)
        self.obstacle_encoder = nn.Linear(layout.TOF_DIM, h)
        self.query = nn.Linear(h, h, bias=False)
        self.key = nn.Linear(h, h, bias=False)
        self.value = nn.Linear(h, h, bias=False)
        self.attn_out = nn.Linear(h, h, bias=False)
        self.norm = nn.LayerNorm(h, eps=LAYERNORM_EPS, elementwise_affine=True)
        self.head1 = nn.Linear(4 * h, h)
        self.head2 = nn.Linear(h, layout.ACTION_DIM)
        self.register_buffer("obs_mean", torch.zeros(layout.OBS_DIM, dtype=torch.float32))
        self.register_buffer("obs_std", torch.ones(layout.OBS_DIM, dtype=torch.float32))

    # --- normalisation --------------------------------------------------------------------
    def set_normalization(self, mean, std) -> None:
        """Set the input normalisation, `mean` and `std` array-likes of shape (62,)."""
        mean_t = torch.as_tensor(mean, dtype=torch.float32).reshape(-1)
        std_t = torch.as_tensor(std, dtype=torch.float32).reshape(-1)
        if mean_t.shape != (layout.OBS_DIM,) or std_t.shape != (layout.OBS_DIM,):
            raise PolicyError(f"normalization mean/std must have shape ({layout.OBS_DIM},); "
                              f"got {tuple(mean_t.shape)} and {tuple(std_t.shape)}")
        with torch.no_grad():
            self.obs_mean.copy_(mean_t.to(self.obs_mean.device))
            self.obs_std.copy_(std_t.to(self.obs_std.device))

    def _normalize(self, x: torch.Tensor, part: slice) -> torch.Tensor:
        return (x - self.obs_mean[part]) / (self.obs_std[part] + NORM_EPS)

    def normalize(self, obs: torch.Tensor) -> torch.Tensor:
        """obs (..., 62) -> (obs - mean) / (std + 1e-6)."""
        return (obs - self.obs_mean) / (self.obs_std + NORM_EPS)

    # --- encoders (each takes the RAW, un-normalised slice of the observation) -------------
    def encode_self(self, obs_self: torch.Tensor) -> torch.Tensor:
        """obs_self (..., 18) raw -> e_s (..., H)."""
        return torch.tanh(self.self_encoder(self._normalize(obs_self, layout.SELF_SLICE)))

    def encode_neighbors(self, obs_neighbors: torch.Tensor) -> torch.Tensor:
        """obs_neighbors (..., 12) raw -> e_n (..., H)."""
        return torch.tanh(self.neighbor_encoder(self._normalize(obs_neighbors, layout.NEIGHBOR_SLICE)))

    def encode_obstacles(self, obs_tof: torch.Tensor) -> torch.Tensor:
        """obs_tof (..., 32) raw ranges in metres -> e_o (..., H)."""
        return torch.tanh(self.obstacle_encoder(self._normalize(obs_tof, layout.TOF_SLICE)))

    def head(self, e_self: torch.Tensor, e_nbr: torch.Tensor, e_obs: torch.Tensor
             ) -> tuple[torch.Tensor, torch.Tensor]:
        """Attention + feed-forward head. e_* (B, H) -> (raw (B, 4), attention (B, 3, 3))."""
        tokens = torch.stack((e_self, e_nbr, e_obs), dim=-2)  # (B, 3, H)
        q = self.query(tokens)
        k = self.key(tokens)
        v = self.value(tokens)
        scores = q @ k.transpose(-1, -2) / math.sqrt(self.hidden)  # (B, 3, 3)
        attention = torch.softmax(scores, dim=-1)
        attended = self.attn_out(attention @ v)
        z = self.norm(tokens + attended)  # (B, 3, H)
        flat = torch.cat((z.flatten(-2), e_self), dim=-1)  # (B, 4H): Z_0, Z_1, Z_2, e_s
        raw = self.head2(torch.tanh(self.head1(flat)))
        return raw, attention

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """obs (B, 62) raw -> (raw (B, 4), attention (B, 3, 3))."""
        e_s = self.encode_self(obs[..., layout.SELF_SLICE])
        e_n = self.encode_neighbors(obs[..., layout.NEIGHBOR_SLICE])
        e_o = self.encode_obstacles(obs[..., layout.TOF_SLICE])
        return self.head(e_s, e_n, e_o)

    @staticmethod
    def thrust(raw: torch.Tensor) -> torch.Tensor:
        """raw (..., 4) -> thrusts 0.5 (clip(raw, -1, 1) + 1) in [0, 1]."""
        return thrust_from_raw(raw)

    def architecture(self) -> dict:
        """What a checkpoint records to rebuild this module."""
        return {"class": "LearnActor", "hidden": self.hidden, "obs_dim": layout.OBS_DIM,
                "action_dim": layout.ACTION_DIM, "tokens": layout.ATTENTION_TOKENS}


def parameter_count(module: nn.Module) -> int:
    """Number of trainable scalars (normalisation buffers excluded)."""
    return sum(p.numel() for p in module.parameters())


class LearnCritic(nn.Module):
    """Asymmetric value function on privileged observations (training only, never exported).

    Input (B, 39) = self (18) + neighbors (12) + a 3 x 3 signed-distance grid around the drone
    (9, metres, row-major, centred on the drone). Three tokens (self, neighbors, SDF) are
    encoded to `hidden`, mixed by `heads`-head self-attention with a residual and LayerNorm,
    flattened, optionally passed through a GRU core, then an MLP gives the value (B,).
    """

    def __init__(self, hidden: int = 64, heads: int = 4, recurrent: bool = False,
                 obs_dim: int = CRITIC_OBS_DIM):
        super().__init__()
        if hidden % heads:
            raise PolicyError(f"critic hidden {hidden} must be divisible by heads {heads}")
        self.hidden = hidden
        self.heads = heads
        self.recurrent = recurrent
        self.obs_dim = obs_dim
        sdf_dim = obs_dim - layout.SELF_DIM - layout.NEIGHBOR_DIM
        if sdf_dim <= 0:
            raise PolicyError(f"critic obs_dim {obs_dim} leaves no room for the SDF part")
        self.sdf_dim = sdf_dim
        self.self_encoder = nn.Sequential(nn.Linear(layout.SELF_DIM, hidden), nn.Tanh())
        self.neighbor_encoder = nn.Sequential(nn.Linear(layout.NEIGHBOR_DIM, hidden), nn.Tanh())
        self.sdf_encoder = nn.Sequential(nn.Linear(sdf_dim, hidden), nn.Tanh())
        self.attention = nn.MultiheadAttention(hidden, heads, batch_first=True)
        self.norm = nn.LayerNorm(hidden, eps=LAYERNORM_EPS)
        core_in = 3 * hidden
        self.core = nn.GRU(core_in, core_in, batch_first=True) if recurrent else None
        self.value_head = nn.Sequential(nn.Linear(core_in, hidden), nn.Tanh(), nn.Linear(hidden, 1))
        self.register_buffer("obs_mean", torch.zeros(obs_dim, dtype=torch.float32))
        self.register_buffer("obs_std", torch.ones(obs_dim, dtype=torch.float32))

    def initial_state(self, batch: int, device=None) -> torch.Tensor | None:
        """GRU hidden state (1, B, 3*hidden) of zeros, or None when not recurrent."""
        if self.core is None:
            return None
        return torch.zeros(1, batch, 3 * self.hidden, device=device)

    def forward(self, obs: torch.Tensor, state: torch.Tensor | None = None
                ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """obs (B, 39) or (B, T, 39) for the recurrent core -> (value (B,) or (B, T), new state)."""
        x = (obs - self.obs_mean) / (self.obs_std + NORM_EPS)
        s0 = layout.SELF_DIM
        s1 = s0 + layout.NEIGHBOR_DIM
        tokens = torch.stack((self.self_encoder(x[..., :s0]), self.neighbor_encoder(x[..., s0:s1]),
                              self.sdf_encoder(x[..., s1:])), dim=-2)  # (..., 3, H)
        lead = tokens.shape[:-2]
        flat_tokens = tokens.reshape(-1, 3, self.hidden)
        attended, _ = self.attention(flat_tokens, flat_tokens, flat_tokens, need_weights=False)
        z = self.norm(flat_tokens + attended).reshape(*lead, 3 * self.hidden)
        if self.core is not None:
            seq = z if z.dim() == 3 else z.unsqueeze(1)
            out, state = self.core(seq, state)
            z = out if z.dim() == 3 else out.squeeze(1)
        return self.value_head(z).squeeze(-1), state

    def architecture(self) -> dict:
        return {"class": "LearnCritic", "hidden": self.hidden, "heads": self.heads,
                "recurrent": self.recurrent, "obs_dim": self.obs_dim}
