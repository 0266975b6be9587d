"""`LearnController`: the torch actor flying every drone of a `Simulator`, as onboard.

It reads only `sim.observe()` (what each drone sees), builds the observation with THE builder
(`learn_hil.onboard.observation`), and runs the actor over all W * N drones in one batch with
the onboard loop's asynchronous encoders (`learn_hil.onboard.loop.EncoderCache`): e_o is
re-encoded only for drones whose `tof_new` flag is set, e_n only where `neighbor_new` is set,
attention and head every control step. float32, under torch.no_grad.

Expected `observe()` keys (arrays with leading (W, N)): "estimate" (13), "goal" (13),
"tof_m" (32), "neighbor_obs" (12), "tof_new" (bool), "neighbor_new" (bool).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout
from learn_hil.onboard.loop import PLACEHOLDER_NEIGHBOR_OBS, EncoderCache, apply_thrust_offset
from learn_hil.onboard.observation import build_observation, filter_tof

_ALIASES = {
    "estimate": ("estimate", "state"),
    "goal": ("goal",),
    "tof_m": ("tof_m",),
    "neighbor_obs": ("neighbor_obs", "neighbors"),
    "tof_new": ("tof_new",),
    "neighbor_new": ("neighbor_new",),
}


def _take(obs: dict, key: str):
    for name in _ALIASES[key]:
        if name in obs:
            return obs[name]
    raise PolicyError(f"Simulator.observe() lacks {key!r} (have {sorted(obs)}); LearnController needs "
                      f"{sorted(_ALIASES)}")


def observation_from_sim(obs: dict) -> np.ndarray:
    """A `Simulator.observe()` dict -> observations (W, N, 62) float32 (no ToF filter, no ablation)."""
    return build_observation(_take(obs, "estimate"), _take(obs, "goal"), _take(obs, "neighbor_obs"),
                             _take(obs, "tof_m"))


class LearnController:
    """The LEARN policy as a `Controller` (see TEAM.md): act(sim) -> thrusts (W, N, 4) in [0, 1].

    After each `act`, `last_attention` (W, N, 3, 3), `last_raw` (W, N, 4) and
    `last_observation` (W, N, 62) (what the actor consumed, with the cached ToF/neighbor parts)
    hold the step's values for logging and training.
    """

    name = "learn"

    def __init__(self, checkpoint: str | Path | None = None, *, actor=None, device: str = "cpu",
                 thrust_offset: float = 0.0, ablate_neighbors: bool = False, tof_alpha: float = 1.0,
                 name: str | None = None):
        import torch

        if device == "cpu":
            # A ~10k-weight network: extra threads only contend (measured 40x slower with 2 threads
            # on a loaded 2-core machine), one thread per process is the fast setting.
            torch.set_num_threads(1)
        if actor is None:
            from learn_hil.policy.checkpoint import resolve_actor

            actor, meta, source = resolve_actor(checkpoint)
        else:
            from learn_hil.policy.checkpoint import policy_hash

            meta, source = {"hash": policy_hash(actor)}, "actor"
        self.actor = actor.to(device=torch.device(device), dtype=torch.float32).eval()
        self.meta = meta
        self.source = source
        self.policy_hash = meta.get("hash")
        self.thrust_offset = float(thrust_offset)
        self.ablate_neighbors = bool(ablate_neighbors)
        self.tof_alpha = float(tof_alpha)
        if name is not None:
            self.name = name
        self._cache: EncoderCache | None = None
        self._shape: tuple[int, int] | None = None
        self.last_attention: np.ndarray | None = None
        self.last_raw: np.ndarray | None = None
        self.last_observation: np.ndarray | None = None

    def reset(self, sim=None) -> None:
        """Forget cached embeddings; the next `act` encodes everything."""
        self._cache = None
        self._shape = None
        self._tof_m = None
        self._nbr = None

    def act(self, sim) -> np.ndarray:
        return self.act_on_observation(sim.observe())

    def act_on_observation(self, obs: dict) -> np.ndarray:
        """One control step from an `observe()` dict -> thrusts (W, N, 4) float32."""
        import torch

        state = np.asarray(_take(obs, "estimate"), np.float32)
        lead = state.shape[:-1]
        if len(lead) != 2:
            raise PolicyError(f"LearnController: expected observations with leading (W, N), got {state.shape}")
        batch = int(np.prod(lead))
        tof_new = np.asarray(_take(obs, "tof_new"), bool).reshape(batch)
        nbr_new = np.asarray(_take(obs, "neighbor_new"), bool).reshape(batch)
        tof_in = np.asarray(_take(obs, "tof_m"), np.float32).reshape(batch, layout.TOF_DIM)
        tof_in = np.clip(tof_in, 0.0, layout.TOF_MAX_RANGE_M)
        nbr_in = np.asarray(_take(obs, "neighbor_obs"), np.float32).reshape(batch, layout.NEIGHBOR_DIM)
        if self.ablate_neighbors:
            nbr_in = np.broadcast_to(PLACEHOLDER_NEIGHBOR_OBS, nbr_in.shape)
        if self._cache is None or self._shape != lead:
            self._cache = EncoderCache(self.actor, batch)
            self._shape = lead
            self._tof_m = tof_in.copy()
            self._nbr = nbr_in.copy()
            tof_new = np.ones(batch, bool)
            nbr_new = np.ones(batch, bool)
        else:
            if tof_new.any():
                self._tof_m[tof_new] = filter_tof(self._tof_m[tof_new], tof_in[tof_new], self.tof_alpha)
            self._nbr[nbr_new] = nbr_in[nbr_new]
        goal = np.asarray(_take(obs, "goal"), np.float32).reshape(batch, layout.GOAL_DIM)
        full = build_observation(state.reshape(batch, layout.STATE_DIM), goal, self._nbr, self._tof_m)
        with torch.no_grad():
            self._cache.update_obstacles(self._tof_m, tof_new)
            self._cache.update_neighbors(self._nbr, nbr_new)
            raw, attention = self._cache.step(full[:, layout.SELF_SLICE])
        raw_np = raw.cpu().numpy().astype(np.float32)
        self.last_raw = raw_np.reshape(*lead, layout.ACTION_DIM)
        self.last_attention = attention.cpu().numpy().astype(np.float32).reshape(*lead, 3, 3)
        self.last_observation = full.reshape(*lead, layout.OBS_DIM)
        return apply_thrust_offset(self.last_raw, self.thrust_offset)
