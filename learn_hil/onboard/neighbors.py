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
   unclipped, Euclidean in 3-D, compared as |dp|^2 like the C core), nearest first; ties go to the
   lower id.
5. Features per selected neighbor: dp (3), dv = v_neighbor - v_self (3); each dp component is
   clipped to +-NEIGHBOR_POS_CLIP_M (8 m), each dv component to +-NEIGHBOR_VEL_CLIP_MPS (4 m/s).
6. Missing (fewer than K valid): dp = NEIGHBOR_PLACEHOLDER_DP_M (5, 5, 5), dv = 0, filling the
   slots after the real neighbors. `ablate` (param learn.ablateNbr) feeds placeholders only.
7. Output is float32, layout [dp0, dv0, dp1, dv1] (12).
8. Frame: dp and dv are expressed in the receiver's heading frame, the world frame turned by the
   goal yaw psi of the rebuild step (x' = cos psi x + sin psi y, y' = cos psi y - sin psi x, z' = z,
   before the clip of rule 5; placeholders are not turned). The policy's observation is
   heading-invariant (see `learn_hil.onboard.observation`); psi = 0 gives world axes.
"""

from __future__ import annotations

import numpy as np

from learn_hil.native import PointerCache, contiguous, kernels, ptr
from learn_hil.onboard import layout

K = layout.NEIGHBOR_K
_PLACEHOLDER_DP = np.array(layout.NEIGHBOR_PLACEHOLDER_DP_M, dtype=np.float64)
_PLACEHOLDER_PTR = ptr(_PLACEHOLDER_DP)
_TABLE_DTYPES = (np.float64, np.float64, np.float64, np.bool_)


_ROW_VIEW = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}


def rows_any(mask: np.ndarray) -> np.ndarray:
    """(B, S) bool -> (B,) any over each row (a byte view for short contiguous rows)."""
    view = _ROW_VIEW.get(mask.shape[1])
    if view is not None and mask.dtype == np.bool_ and mask.flags.c_contiguous:
        return mask.view(view).reshape(-1) != 0
    return mask.any(axis=1)


def neighbor_observation(self_pos: np.ndarray, self_vel: np.ndarray, nbr_pos: np.ndarray,
                         nbr_vel: np.ndarray, valid: np.ndarray, nbr_id: np.ndarray,
                         *, heading_rad: np.ndarray | None = None, ablate: bool = False
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Select the K nearest valid entries (rules 4-8).

    self_pos, self_vel (B, 3); nbr_pos, nbr_vel (B, S, 3); valid (B, S) bool; nbr_id (B, S) or (S,)
    integer ids (tie-break); heading_rad (B,) the receivers' goal yaw (None: world axes).
    Returns (obs (B, 12) float32, count (B,) int of real neighbors used).
    """
    b = valid.shape[0]
    obs = np.empty((b, 6 * K), dtype=np.float32)
    count = np.empty(b, dtype=np.int64)
    neighbor_observation_into(obs, count, None, self_pos, self_vel, nbr_pos, nbr_vel, valid, nbr_id,
                              heading_rad=heading_rad, ablate=ablate)
    return obs, count


def neighbor_observation_into(obs: np.ndarray, count: np.ndarray, select: np.ndarray | None, self_pos: np.ndarray,
                              self_vel: np.ndarray, nbr_pos: np.ndarray, nbr_vel: np.ndarray, valid: np.ndarray,
                              nbr_id: np.ndarray, *, heading_rad: np.ndarray | None = None,
                              ablate: bool = False) -> None:
    """`neighbor_observation` written in place into obs (B, 12) float32 and count (B,) int64 (both
    C-contiguous), only for the rows where `select` (B,) bool is set (None: every row)."""
    b, s = np.shape(valid)
    if obs.shape != (b, 6 * K) or obs.dtype != np.float32 or not obs.flags.c_contiguous:
        raise ValueError(f"obs must be a C-contiguous float32 array of shape {(b, 6 * K)}")
    if count.shape != (b,) or count.dtype != np.int64 or not count.flags.c_contiguous:
        raise ValueError(f"count must be a C-contiguous int64 array of shape {(b,)}")
    ids = contiguous(np.asarray(nbr_id), np.int64)
    # converted copies held in names until the call returns (a temporary's memory is freed once ptr() returns)
    pos, vel, ok = contiguous(nbr_pos), contiguous(nbr_vel), contiguous(valid, np.bool_)
    _select(b, s, self_pos, self_vel, ptr(pos), ptr(vel), ptr(ok), ids, select, heading_rad, ablate, ptr(obs),
            ptr(count))


def _select(b: int, s: int, self_pos: np.ndarray, self_vel: np.ndarray, p_pos: int, p_vel: int, p_valid: int,
            ids: np.ndarray, select: np.ndarray | None, heading_rad: np.ndarray | None, ablate: bool, p_obs: int,
            p_count: int) -> None:
    """Rules 4-8 in one compiled loop (`learn_hil/native/neighbors.c: nbrObservation`): per row a
    scan of the S slots that keeps the K best by (|dp|^2, id), then the turned, clipped features and
    the placeholders. ids: int64 (S,) or (B, S); heading_rad (B,) or None (world axes, also when
    every heading is 0: the same values)."""
    sel_a = None if select is None else contiguous(select, np.bool_)
    pos, vel = contiguous(self_pos), contiguous(self_vel)  # held until the call returns
    heading = None
    if heading_rad is not None:
        heading = contiguous(np.asarray(heading_rad).reshape(b))
        if not heading.any():
            heading = None
    kernels().nbrObservation(
        b, s, K, ptr(pos), ptr(vel), p_pos, p_vel, p_valid, ptr(ids), int(ids.ndim == 2), ptr(sel_a), ptr(heading),
        layout.NEIGHBOR_POS_CLIP_M, layout.NEIGHBOR_VEL_CLIP_MPS, _PLACEHOLDER_PTR, int(bool(ablate or s == 0)),
        p_obs, p_count)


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
        self._ids64 = contiguous(ids, np.int64)  # the tie-break ids as the kernels take them
        self._pointers = PointerCache()

    def pointers(self) -> tuple[int, ...]:
        """Addresses of pos, vel, heard_s, valid for the compiled kernels (taken again when an
        array was replaced)."""
        return self._pointers.of((self.pos, self.vel, self.heard_s, self.valid), _TABLE_DTYPES)

    def observe_into(self, obs: np.ndarray, count: np.ndarray, select: np.ndarray, self_pos: np.ndarray,
                     self_vel: np.ndarray, *, heading_rad: np.ndarray | None = None, ablate: bool = False,
                     out_ptrs: tuple[int, int] | None = None) -> None:
        """`neighbor_observation_into` of these tables (rows where `select` (B,) bool is set), with
        the tables' addresses cached; `out_ptrs`: the addresses of obs and count when known."""
        b, s = self.valid.shape
        p_pos, p_vel, _, p_valid = self.pointers()
        o_obs, o_count = out_ptrs if out_ptrs is not None else (ptr(obs), ptr(count))
        _select(b, s, self_pos, self_vel, p_pos, p_vel, p_valid, self._ids64, select, heading_rad, ablate, o_obs,
                o_count)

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

    def expire(self, now_s: float) -> np.ndarray:
        """Drop entries older than the timeout; returns (B,) bool: an entry was dropped."""
        stale = self.valid & (now_s - self.heard_s > self.timeout_s + 1e-9)
        self.valid &= ~stale
        return rows_any(stale)

    def age_s(self, now_s: float) -> np.ndarray:
        """(B, S) age of each entry (inf where never heard)."""
        return now_s - self.heard_s

    def observation(self, self_pos: np.ndarray, self_vel: np.ndarray, *, heading_rad: np.ndarray | None = None,
                    ablate: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(B, 12) float32 observation and (B,) neighbor count (rules 4-8)."""
        return neighbor_observation(self_pos, self_vel, self.pos, self.vel, self.valid, self.ids,
                                    heading_rad=heading_rad, ablate=ablate)
