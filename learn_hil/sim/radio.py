"""P2P radio: each drone broadcasts its estimated (p, v); receivers fill their neighbor tables.

Vectorised over (W worlds, N drones). Drone i broadcasts at `rate_hz` with its own phase (drawn
once, uniform over one period); broadcasts happen at control steps (the first control step at or
after the due time). A broadcast is delivered `latency_s` later (at the first control step at or
after send time + latency; latency 0 = the same step) to every other drone of its world,
independently lost with probability `loss` per receiver. Delivery updates the receivers'
`learn_hil.onboard.neighbors.NeighborTable`; the neighbor observation is rebuilt only for drones
whose table changed (rule 3 there).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from learn_hil.errors import SimulationError
from learn_hil.native import contiguous, kernels, ptr
from learn_hil.onboard import layout
from learn_hil.onboard.neighbors import NeighborTable


@dataclass(frozen=True)
class RadioConfig:
    rate_hz: float = layout.NEIGHBOR_BROADCAST_HZ  # own-state broadcast rate per drone
    latency_s: float = 0.0  # delivery delay
    loss: float = 0.0  # probability that one receiver misses one broadcast
    ablate_neighbors: bool = False  # feed the placeholder only (learn.ablateNbr)

    def __post_init__(self) -> None:
        if not self.rate_hz > 0:
            raise SimulationError(f"radio rate_hz must be > 0, got {self.rate_hz}")
        if self.latency_s < 0:
            raise SimulationError(f"radio latency_s must be >= 0, got {self.latency_s}")
        if not 0.0 <= self.loss <= 1.0:
            raise SimulationError(f"radio loss must be in [0, 1], got {self.loss}")


class Radio:
    """Broadcast scheduler, in-flight packets and the neighbor tables of W x N drones.

    Cheap when nothing happens: the earliest due broadcast and a lower bound of the oldest
    table entry are kept as scalars, so a control step without a broadcast, a delivery or an
    expiry costs a few comparisons.
    """

    def __init__(self, n_worlds: int, n_drones: int, ids: np.ndarray, config: RadioConfig,
                 rng: np.random.Generator):
        self.w, self.n = n_worlds, n_drones
        self.config = config
        self.period_s = 1.0 / config.rate_hz
        self.rng = rng
        self.next_send_s = rng.uniform(0.0, self.period_s, size=(n_worlds, n_drones))
        ids = np.asarray(ids).reshape(n_worlds, n_drones)
        self.table = NeighborTable(n_worlds * n_drones, np.repeat(ids, n_drones, axis=0))
        self._not_self = ~np.eye(n_drones, dtype=bool)[None]  # (1, N_recv, N_send)
        self._in_flight: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = deque()
        self.obs = np.zeros((n_worlds, n_drones, layout.NEIGHBOR_DIM), dtype=np.float32)
        self.obs[:] = self.table.observation(np.zeros((n_worlds * n_drones, 3)),
                                             np.zeros((n_worlds * n_drones, 3)),
                                             ablate=True)[0].reshape(n_worlds, n_drones, -1)
        self.count = np.zeros((n_worlds, n_drones), dtype=np.int64)
        self.obs_heading_rad = np.zeros((n_worlds, n_drones))  # the heading each row of `obs` was built in
        self._out_ptrs = (ptr(self.obs), ptr(self.count))
        self.sent_total = 0
        self.delivered_total = 0
        self._next_send_min = float(self.next_send_s.min())
        self._next_min = np.zeros(1)
        self._next_send_ptr = ptr(self.next_send_s)  # (kept: updated in place)
        self._next_min_ptr = ptr(self._next_min)
        self._oldest_heard_s = np.inf  # <= every valid entry's heard time (entries only get newer)

    def update(self, now_s: float, est_pos: np.ndarray, est_vel: np.ndarray,
               heading_rad: np.ndarray | None = None) -> np.ndarray:
        """One control step at `now_s` with the drones' estimates (W, N, 3) and headings (W, N) (their goal
        yaw: the frame of a rebuilt observation, `learn_hil.onboard.neighbors` rule 8; None: world axes);
        returns new (W, N)."""
        eps = 1e-9
        k = kernels()
        if self._next_send_min <= now_s + eps:
            sent = np.empty((self.w, self.n), dtype=np.bool_)
            count = k.radioDue(self.w * self.n, self._next_send_ptr, now_s, self.period_s, eps, ptr(sent),
                               self._next_min_ptr)
            self._next_send_min = float(self._next_min[0])
            lat = self.config.latency_s
            self._in_flight.append((now_s + lat, est_pos.copy() if lat > 0 else est_pos,
                                    est_vel.copy() if lat > 0 else est_vel, sent))
            self.sent_total += count
        changed = None
        while self._in_flight and self._in_flight[0][0] <= now_s + eps:
            _, pos, vel, sent = self._in_flight.popleft()
            loss = self.config.loss
            if "receive" in vars(self.table):  # receive was wrapped (the virtual fleet thins and records)
                heard = sent[:, None, :] & self._not_self  # (W, recv, send)
                if loss > 0:
                    heard &= self.rng.random(heard.shape) >= loss
                self.delivered_total += int(np.count_nonzero(heard))
                got = self.table.receive(heard.reshape(self.w * self.n, self.n), np.repeat(pos, self.n, axis=0),
                                         np.repeat(vel, self.n, axis=0), now_s)
            else:  # every receiver of a world hears the same packets (native/radio.c: radioDeliver)
                got = np.zeros(self.w * self.n, dtype=np.bool_)
                draws = self.rng.random((self.w, self.n, self.n)) if loss > 0 else None
                p_pos, p_vel, p_heard, p_valid = self.table.pointers()
                pos_c, vel_c = contiguous(pos), contiguous(vel)  # held in names until the call returns
                self.delivered_total += k.radioDeliver(
                    self.w, self.n, ptr(sent), loss, ptr(draws), ptr(pos_c), ptr(vel_c), now_s,
                    p_pos, p_vel, p_heard, p_valid, ptr(got))
            changed = got if changed is None else changed | got
            self._oldest_heard_s = min(self._oldest_heard_s, now_s)
        if now_s - self._oldest_heard_s > self.table.timeout_s + eps:
            stale = self.table.expire(now_s)
            changed = stale if changed is None else changed | stale
            heard_s = self.table.heard_s[self.table.valid]
            self._oldest_heard_s = float(heard_s.min()) if heard_s.size else np.inf
        if changed is None:
            return np.zeros((self.w, self.n), dtype=bool)
        if changed.any():  # rebuild the observation of the changed rows only, in place (rule 3)
            self.table.observe_into(self.obs, self.count, changed, est_pos.reshape(-1, 3), est_vel.reshape(-1, 3),
                                    heading_rad=heading_rad, ablate=self.config.ablate_neighbors,
                                    out_ptrs=self._out_ptrs)
            if heading_rad is not None:
                np.copyto(self.obs_heading_rad, np.asarray(heading_rad).reshape(self.w, self.n),
                          where=changed.reshape(self.w, self.n))
        return changed.reshape(self.w, self.n)
