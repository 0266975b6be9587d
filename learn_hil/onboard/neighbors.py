"""The onboard neighbor table and the neighbor observation (vectorised; the C core mirrors it).

Each drone keeps a table of the neighbors it has heard over P2P: per entry the sender id, the
broadcast position and velocity (world frame, from the sender's estimator) and the receive time.
This module holds B independent tables (B = receivers, flattened) with S slots each.

Rules (identical in `firmware_app/src/learn_core.c`):

1. Receive: a packet from id j overwrites j's entry (position, velocity, heard time = now).
   A drone never stores itself. In the simulator slot s is the s-th drone of the world
   (dense, S = fleet size); the C core uses a fixed array of slots found by id (a new id takes
   a free slot, else the slot heard longest ago) - the selection below does not depend on where
   an entry sits, only on its id.
2. Ageing: an entry is valid while now - heard <= NEIGHBOR_TIMEOUT_S (0.5 s); older entries are
   dropped at the next control step (`expire`).
3. The table "changed" at a control step when a packet arrived or an entry was dropped. Only then
   is the neighbor observation rebuilt (the neighbor encoder runs asynchronously), and it uses the
   drone's own estimate (p, v) *at that control step*; between changes the last observation is
   held unchanged.
4. Selection: the K = 2 valid entries with the smallest |dp| = |p_neighbor - p_self| (float,
   unclipped, Euclidean in 3-D), nearest first; ties in |dp| go to the lower id.
5. Features per selected neighbor: dp (3), dv = v_neighbor - v_self (3); each dp component is
   clipped to +-NEIGHBOR_POS_CLIP_M (8 m), each dv component to +-NEIGHBOR_VEL_CLIP_MPS (4 m/s).
6. Missing (fewer than K valid): dp = NEIGHBOR_PLACEHOLDER_DP_M (5, 5, 5), dv = 0, filling the
   slots after the real neighbors. `ablate` (param learn.ablateNbr) feeds placeholders only.
7. Output is float32, layout [dp0, dv0, dp1, dv1] (12).
"""

from __future__ import annotations

import numpy as np

from learn_hil.onboard import layout

K = layout.NEIGHBOR_K
_PLACEHOLDER = np.array(layout.NEIGHBOR_PLACEHOLDER_DP_M + (0.0, 0.0, 0.0))
_PLACEHOLDER_ROW32 = np.tile(_PLACEHOLDER, K).astype(np.float32)
_CLIP = np.array([layout.NEIGHBOR_POS_CLIP_M] * 3 + [layout.NEIGHBOR_VEL_CLIP_MPS] * 3)


_ROW_VIEW = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}


def rows_any(mask: np.ndarray) -> np.ndarray:
    """(B, S) bool -> (B,) any over each row (a byte view for short contiguous rows)."""
    view = _ROW_VIEW.get(mask.shape[1])
    if view is not None and mask.dtype == np.bool_ and mask.flags.c_contiguous:
        return mask.view(view).reshape(-1) != 0
    return mask.any(axis=1)


def ids_ascending(nbr_id: np.ndarray) -> bool:
    """True when the slots of every table are sorted by strictly increasing id (fast selection)."""
    ids = np.asarray(nbr_id)
    return ids.shape[-1] <= 1 or bool(np.all(np.diff(ids, axis=-1) > 0))


def neighbor_observation(self_pos: np.ndarray, self_vel: np.ndarray, nbr_pos: np.ndarray,
                         nbr_vel: np.ndarray, valid: np.ndarray, nbr_id: np.ndarray,
                         *, ablate: bool = False, sorted_ids: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Select the K nearest valid entries (rules 4-7).

    self_pos, self_vel (B, 3); nbr_pos, nbr_vel (B, S, 3); valid (B, S) bool; nbr_id (B, S) or (S,)
    integer ids (tie-break); `sorted_ids` says the slots are in increasing id order (None: check).
    Returns (obs (B, 12) float32, count (B,) int of real neighbors used).
    """
    b, s = valid.shape
    if ablate or s == 0:
        return np.broadcast_to(_PLACEHOLDER_ROW32, (b, 6 * K)).copy(), np.zeros(b, dtype=int)
    dp = nbr_pos - self_pos[:, None, :]  # (B, S, 3)
    dist = np.sqrt(np.einsum("bsi,bsi->bs", dp, dp))
    np.copyto(dist, np.inf, where=~valid)
    if sorted_ids is None:
        sorted_ids = ids_ascending(nbr_id)
    picked = None
    if sorted_ids and K <= 3 and s >= 12:
        # K rounds of argmin (the first minimum = the lower slot = the lower id among equal |dp|),
        # each taking the chosen entry out: cheaper than a sort of all S for K = 2
        order = np.empty((b, K), dtype=np.intp)
        picked = np.empty((b, K), dtype=bool)  # a valid entry not picked before (dist < inf)
        rows = np.arange(b)
        work = dist if K == 1 else dist.copy()
        for k in range(K):
            col = np.argmin(work, axis=1)
            order[:, k] = col
            flat_k = rows * s + col
            picked[:, k] = work.reshape(-1)[flat_k] < np.inf
            if k + 1 < K:
                work.reshape(-1)[flat_k] = np.inf
    elif sorted_ids:  # a stable sort keeps the lower slot = the lower id first among equal |dp|
        order = np.argsort(dist, axis=1, kind="stable")[:, :K]
    else:
        ids = np.broadcast_to(nbr_id, (b, s))
        order = np.lexsort((ids, dist), axis=-1)[:, :K]  # nearest first, ties -> lower id
    kk = order.shape[1]
    flat = order + (np.arange(b) * s)[:, None]  # (B, kk) rows of the flattened (B * S) tables
    sel_valid = picked if picked is not None else valid.reshape(-1)[flat]
    feat = np.empty((b, kk, 6))
    np.take(dp.reshape(-1, 3), flat, axis=0, out=feat[:, :, 0:3])
    np.take(np.reshape(nbr_vel, (-1, 3)), flat, axis=0, out=feat[:, :, 3:6])
    feat[:, :, 3:6] -= self_vel[:, None, :]
    np.minimum(feat, _CLIP, out=feat)
    np.maximum(feat, -_CLIP, out=feat)
    np.copyto(feat, _PLACEHOLDER, where=~sel_valid[:, :, None])
    out = np.empty((b, 6 * K), dtype=np.float32)
    out[:, : 6 * kk] = feat.reshape(b, 6 * kk)
    if kk < K:
        out[:, 6 * kk:] = _PLACEHOLDER_ROW32[6 * kk:]
    return out, sel_valid.sum(axis=1)


class NeighborTable:
    """B neighbor tables of S slots (rules 1-3), arrays float64.

    pos, vel (B, S, 3); heard_s (B, S) receive time; valid (B, S) bool; ids (S,) or (B, S).
    """

    def __init__(self, n_tables: int, ids: np.ndarray, timeout_s: float = layout.NEIGHBOR_TIMEOUT_S):
        ids = np.asarray(ids)
        s = ids.shape[-1]
        self.ids = ids
        self.timeout_s = float(timeout_s)
        self.pos = np.zeros((n_tables, s, 3))
        self.vel = np.zeros((n_tables, s, 3))
        self.heard_s = np.full((n_tables, s), -np.inf)
        self.valid = np.zeros((n_tables, s), dtype=bool)

    def receive(self, mask: np.ndarray, pos: np.ndarray, vel: np.ndarray, now_s: float) -> np.ndarray:
        """Store packets: mask (B, S) which slots heard a packet now, pos/vel (B, S, 3) their contents.

        Returns (B,) bool: the table changed.
        """
        if mask.shape[1] and mask.any():
            m3 = np.repeat(mask[:, :, None], 3, axis=2)  # a full-shape mask: copyto is fastest with it
            np.copyto(self.pos, pos, where=m3)
            np.copyto(self.vel, vel, where=m3)
            np.copyto(self.heard_s, now_s, where=mask)
            self.valid |= mask
        return rows_any(mask)

    def receive_grouped(self, mask: np.ndarray, pos: np.ndarray, vel: np.ndarray, now_s: float) -> np.ndarray:
        """`receive` for G groups of R tables that all hear the same S senders (a world's broadcast).

        mask (G, R, S) bool with G * R = B; pos, vel (G, S, 3) the senders' packets (not repeated
        per receiver). Returns (B,) bool: the table changed.
        """
        g, r, s = mask.shape
        flat = mask.reshape(g * r, s)
        if s and mask.any():
            m3 = np.repeat(mask[..., None], 3, axis=3)
            np.copyto(self.pos.reshape(g, r, s, 3), pos[:, None], where=m3)
            np.copyto(self.vel.reshape(g, r, s, 3), vel[:, None], where=m3)
            np.copyto(self.heard_s, now_s, where=flat)
            self.valid |= flat
        return rows_any(flat)

    def expire(self, now_s: float) -> np.ndarray:
        """Drop entries older than the timeout; returns (B,) bool: an entry was dropped."""
        stale = self.valid & (now_s - self.heard_s > self.timeout_s + 1e-9)
        self.valid &= ~stale
        return rows_any(stale)

    def age_s(self, now_s: float) -> np.ndarray:
        """(B, S) age of each entry (inf where never heard)."""
        return now_s - self.heard_s

    def observation(self, self_pos: np.ndarray, self_vel: np.ndarray, *, ablate: bool = False
                    ) -> tuple[np.ndarray, np.ndarray]:
        """(B, 12) float32 observation and (B,) neighbor count (rules 4-7)."""
        return neighbor_observation(self_pos, self_vel, self.pos, self.vel, self.valid, self.ids,
                                    ablate=ablate)
