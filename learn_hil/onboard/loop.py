"""Python reference of the onboard policy loop for one drone (the C core is tested against it).

One control step (`OnboardLoop.step(state13, goal13, now_ms)`), in this order:

1. ToF: if a frame arrived since the last step (`set_tof_frame` / `set_tof_m`), the obstacle
   embedding e_o = encode_obstacles(tof_m) is recomputed and the frame time is `now_ms`
   of this step. Before the first frame the ranges read TOF_MAX_RANGE_M (2.0 m) everywhere.
   A frame in millimetres goes through `tof_mm_to_m` (invalid zones -> 2.0 m, clip) and then
   `filter_tof(prev, new, tof_alpha)` (alpha = 1: off).
2. Neighbors: the neighbor observation (12,) is recomputed (in the heading frame of the step's
   goal yaw, `learn_hil.onboard.neighbors` rule 8), and e_n with it, only when the table
   changed: a P2P packet arrived (`neighbor_update`, which goes to `learn_hil.onboard.neighbors`),
   an entry aged out, the ablation flag toggled, or the caller set the observation directly
   (`set_neighbor_obs`, what the simulator delivers). With `ablate_neighbors` the observation
   is the placeholder (dp = (5, 5, 5), dv = 0, twice).
3. Stale ToF (no frame for more than `stale_ms`, 0 = never stale): mode MODE_STALE_HOLD; the
   goal is replaced by a hover at the position and goal yaw of the first stale step
   (p_hold, v = a = omega = 0, yaw_hold) until a frame arrives; the last e_o stays in use.
4. Every step: self observation from (state, goal) per `build_observation`, e_s =
   encode_self, (raw, A) = head(e_s, e_n, e_o);
   thrust u = clip(0.5 * (clip(raw, -1, 1) + 1) + thrust_offset, 0, 1).

Outputs: thrust (4,), attention (9,) row-major, and the neighbor observation (12,) actually
fed to the encoder (all float32), plus the mode code of `learn_hil.wire`.

`EncoderCache` is the batched torch part (cached embeddings with per-row refresh masks), shared
with `learn_hil.policy.torch_controller.LearnController` so the simulator runs the same logic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil import wire
from learn_hil.errors import PolicyError
from learn_hil.onboard import layout
from learn_hil.onboard.neighbors import NeighborTable
from learn_hil.onboard.observation import build_observation, filter_tof, tof_mm_to_m

PLACEHOLDER_NEIGHBOR_OBS = np.tile(
    np.array([*layout.NEIGHBOR_PLACEHOLDER_DP_M, 0.0, 0.0, 0.0], np.float32), layout.NEIGHBOR_K)  # (12,)
EMPTY_TOF_M = np.full(layout.TOF_DIM, layout.TOF_MAX_RANGE_M, np.float32)
DEFAULT_STALE_MS = 500
MAX_RADIO_IDS = 256  # neighbor ids are the low byte of the radio address


def apply_thrust_offset(raw, thrust_offset: float = 0.0):
    """raw (..., 4) -> clip(0.5 (clip(raw, -1, 1) + 1) + offset, 0, 1); numpy or torch."""
    if hasattr(raw, "clamp"):
        u = 0.5 * (raw.clamp(-1.0, 1.0) + 1.0)
        return (u + thrust_offset).clamp(0.0, 1.0) if thrust_offset else u
    raw = np.asarray(raw, np.float32)
    u = np.float32(0.5) * (np.clip(raw, np.float32(-1), np.float32(1)) + np.float32(1))
    if thrust_offset:
        u = np.clip(u + np.float32(thrust_offset), np.float32(0), np.float32(1))
    return u.astype(np.float32)


class EncoderCache:
    """Cached e_s/e_n/e_o (B, H) of an actor for B drones, refreshed row-wise by masks."""

    def __init__(self, actor, batch: int):
        import torch

        self.actor = actor
        self.batch = batch
        param = next(actor.parameters())
        self.device = param.device
        self.e_nbr = torch.zeros(batch, actor.hidden, device=self.device)
        self.e_obs = torch.zeros(batch, actor.hidden, device=self.device)
        self.valid_nbr = torch.zeros(batch, dtype=torch.bool, device=self.device)
        self.valid_obs = torch.zeros(batch, dtype=torch.bool, device=self.device)

    def _as_mask(self, mask):
        import torch

        if mask is None:
            return torch.ones(self.batch, dtype=torch.bool, device=self.device)
        return torch.as_tensor(np.asarray(mask, bool).reshape(-1), device=self.device)

    def _refresh(self, cache, valid, encode, x, mask) -> None:
        import torch

        rows = self._as_mask(mask) | ~valid
        if not bool(rows.any()):
            return
        idx = torch.nonzero(rows, as_tuple=True)[0]
        xt = torch.as_tensor(x, dtype=torch.float32, device=self.device).reshape(self.batch, -1)
        cache[idx] = encode(xt[idx])
        valid[idx] = True

    def update_obstacles(self, tof_m, mask=None) -> None:
        """tof_m (B, 32) metres; rows where `mask` (B,) is True (or never encoded) re-encoded."""
        self._refresh(self.e_obs, self.valid_obs, self.actor.encode_obstacles, tof_m, mask)

    def update_neighbors(self, neighbor_obs, mask=None) -> None:
        """neighbor_obs (B, 12); rows where `mask` is True (or never encoded) re-encoded."""
        self._refresh(self.e_nbr, self.valid_nbr, self.actor.encode_neighbors, neighbor_obs, mask)

    def step(self, obs_self):
        """obs_self (B, 18) -> (raw (B, 4), attention (B, 3, 3)) torch tensors."""
        import torch

        if not (bool(self.valid_obs.all()) and bool(self.valid_nbr.all())):
            raise RuntimeError("EncoderCache.step before every row had ToF and neighbor embeddings")
        xs = torch.as_tensor(obs_self, dtype=torch.float32, device=self.device).reshape(self.batch, -1)
        e_s = self.actor.encode_self(xs)
        return self.actor.head(e_s, self.e_nbr, self.e_obs)


@dataclass
class StepOutput:
    thrust: np.ndarray  # (4,) float32 in [0, 1]
    attention: np.ndarray  # (9,) float32, row-major (query, key)
    neighbor_obs: np.ndarray  # (12,) float32 fed to the neighbor encoder
    raw: np.ndarray  # (4,) float32 raw network output
    mode: int  # wire.MODE_*
    tof_age_ms: int  # ms since the frame in use arrived (65535 before the first)
    neighbor_count: int  # real (non-placeholder) neighbors in neighbor_obs


class OnboardLoop:
    """The onboard policy loop of ONE drone (see the module docstring for the exact order)."""

    def __init__(self, actor, *, thrust_offset: float = 0.0, ablate_neighbors: bool = False,
                 tof_alpha: float = 1.0, stale_ms: int = DEFAULT_STALE_MS, own_id: int | None = None,
                 neighbor_table: NeighborTable | None = None):
        self.actor = actor.eval()
        self.thrust_offset = float(thrust_offset)
        self.ablate_neighbors = bool(ablate_neighbors)
        self.tof_alpha = float(tof_alpha)
        self.stale_ms = int(stale_ms)
        self.own_id = own_id
        self._table_given = neighbor_table
        self.reset()

    def reset(self) -> None:
        self._cache = EncoderCache(self.actor, 1)
        self._tof_m = EMPTY_TOF_M.copy()
        self._tof_filtered: np.ndarray | None = None
        self._tof_pending = True  # encode the empty frame on the first step
        self._tof_time_ms: int | None = None
        self._nbr_obs = PLACEHOLDER_NEIGHBOR_OBS.copy()
        self._nbr_direct: np.ndarray | None = None
        self._nbr_dirty = True
        self._ablated_last = self.ablate_neighbors
        self._hold_goal: np.ndarray | None = None
        self._table = self._table_given
        self.neighbor_count = 0
        self.last: StepOutput | None = None

    def set_params(self, *, thrust_offset=None, ablate_neighbors=None, tof_alpha=None, stale_ms=None) -> None:
        """Mirror of the app's params (learn.thrustOff, learn.ablateNbr, learn.tofAlpha, learn.staleMs)."""
        if thrust_offset is not None:
            self.thrust_offset = float(thrust_offset)
        if ablate_neighbors is not None:
            self.ablate_neighbors = bool(ablate_neighbors)
        if tof_alpha is not None:
            self.tof_alpha = float(tof_alpha)
        if stale_ms is not None:
            self.stale_ms = int(stale_ms)

    # --- inputs ---------------------------------------------------------------------------
    def set_tof_frame(self, tof_mm, status=None) -> None:
        """A new frame (32,) int16 millimetres (+ status (32,)); encoded at the next step."""
        self.set_tof_m(tof_mm_to_m(np.asarray(tof_mm).reshape(layout.TOF_DIM),
                                   None if status is None else np.asarray(status).reshape(layout.TOF_DIM)))

    def set_tof_m(self, tof_m) -> None:
        """A new frame already in metres (32,) (the simulator's `tof_m`); filtered, then encoded."""
        new = np.clip(np.asarray(tof_m, np.float32).reshape(layout.TOF_DIM), 0.0, layout.TOF_MAX_RANGE_M)
        self._tof_filtered = filter_tof(self._tof_filtered, new, self.tof_alpha)
        self._tof_m = self._tof_filtered
        self._tof_pending = True

    def neighbor_update(self, neighbor_id: int, pos_m, vel_mps, now_ms: int) -> None:
        """A P2P packet from `neighbor_id` (world position and velocity) into the neighbor table.

        Packets carrying this drone's own id are ignored (a drone never stores itself).
        """
        neighbor_id = int(neighbor_id)
        if not 0 <= neighbor_id < MAX_RADIO_IDS:
            raise PolicyError(f"neighbor id {neighbor_id} outside 0..{MAX_RADIO_IDS - 1}")
        if self.own_id is not None and neighbor_id == self.own_id:
            return
        table = self._neighbor_table()
        mask = np.zeros((1, MAX_RADIO_IDS), bool)
        mask[0, neighbor_id] = True
        pos = np.zeros((1, MAX_RADIO_IDS, 3))
        vel = np.zeros((1, MAX_RADIO_IDS, 3))
        pos[0, neighbor_id] = np.asarray(pos_m, np.float32).reshape(3)
        vel[0, neighbor_id] = np.asarray(vel_mps, np.float32).reshape(3)
        table.receive(mask, pos, vel, now_ms / 1000.0)
        self._nbr_dirty = True

    def set_neighbor_obs(self, neighbor_obs12) -> None:
        """Feed the neighbor observation (12,) directly (the simulator's neighbor table output)."""
        self._nbr_direct = np.asarray(neighbor_obs12, np.float32).reshape(layout.NEIGHBOR_DIM).copy()
        self._nbr_dirty = True

    def _neighbor_table(self):
        if self._table is None:
            # one table whose slot s is radio id s (the C core finds slots by id; the selection
            # does not depend on where an entry sits)
            self._table = NeighborTable(1, np.arange(MAX_RADIO_IDS))
        return self._table

    # --- the step -------------------------------------------------------------------------
    def step(self, state13, goal13, now_ms: int) -> StepOutput:
        import torch

        state = np.asarray(state13, np.float32).reshape(layout.STATE_DIM)
        goal = np.asarray(goal13, np.float32).reshape(layout.GOAL_DIM)
        with torch.no_grad():
            if self._tof_pending:
                self._cache.update_obstacles(self._tof_m[None], None)
                if self._tof_time_ms is not None or self._tof_filtered is not None:
                    self._tof_time_ms = int(now_ms)
                self._tof_pending = False
            if self._table is not None and self._nbr_direct is None:
                if bool(self._table.expire(now_ms / 1000.0).any()):
                    self._nbr_dirty = True
            if self.ablate_neighbors != self._ablated_last:
                self._nbr_dirty = True
                self._ablated_last = self.ablate_neighbors
            if self._nbr_dirty:
                self._nbr_obs = self._current_neighbor_obs(state, float(goal[12]))
                self._cache.update_neighbors(self._nbr_obs[None], None)
                self._nbr_dirty = False
            tof_age = (2**16 - 1) if self._tof_time_ms is None else int(now_ms) - self._tof_time_ms
            mode = wire.MODE_LEARN
            if self.stale_ms > 0 and tof_age > self.stale_ms:
                mode = wire.MODE_STALE_HOLD
                if self._hold_goal is None:
                    self._hold_goal = np.zeros(layout.GOAL_DIM, np.float32)
                    self._hold_goal[0:3] = state[0:3]
                    self._hold_goal[12] = goal[12]
                goal = self._hold_goal
            else:
                self._hold_goal = None
            obs_self = build_observation(state, goal, self._nbr_obs, self._tof_m)[layout.SELF_SLICE]
            raw, attention = self._cache.step(obs_self[None])
        raw_np = raw[0].cpu().numpy().astype(np.float32)
        out = StepOutput(thrust=apply_thrust_offset(raw_np, self.thrust_offset),
                         attention=attention[0].reshape(-1).cpu().numpy().astype(np.float32),
                         neighbor_obs=self._nbr_obs.copy(), raw=raw_np, mode=mode,
                         tof_age_ms=min(tof_age, 2**16 - 1), neighbor_count=self.neighbor_count)
        self.last = out
        return out

    def _current_neighbor_obs(self, state: np.ndarray, heading_rad: float) -> np.ndarray:
        if self.ablate_neighbors:
            self.neighbor_count = 0
            return PLACEHOLDER_NEIGHBOR_OBS.copy()
        if self._nbr_direct is not None:
            dp = self._nbr_direct.reshape(layout.NEIGHBOR_K, 6)[:, 0:3]  # placeholder = its dp
            self.neighbor_count = int(np.sum(np.any(dp != PLACEHOLDER_NEIGHBOR_OBS[0:3], axis=1)))
            return self._nbr_direct.copy()
        if self._table is None:
            self.neighbor_count = 0
            return PLACEHOLDER_NEIGHBOR_OBS.copy()
        obs, count = self._table.observation(state[None, 0:3].astype(np.float64),
                                             state[None, 3:6].astype(np.float64), heading_rad=np.array([heading_rad]))
        self.neighbor_count = int(count[0])
        return np.asarray(obs[0], np.float32)
