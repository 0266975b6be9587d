"""Flight controllers of the onboard loop: what turns (state, goal) into rotor thrusts.

`KinematicFlight` pairs with the kinematic stand-in world (no dynamics). The controllers for the
real simulator (C-core policy, SBC/tracking) are in `simworld.py`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil import wire
from learn_hil.onboard import layout


@dataclass
class FlightOut:
    thrust: np.ndarray  # (N, 4) normalised
    attention: np.ndarray  # (N, 9)
    neighbor_obs: np.ndarray  # (N, 12)
    tof_mm: np.ndarray  # (N, 32)
    tof_age_ms: np.ndarray  # (N,)
    nbr_count: np.ndarray  # (N,)
    mode: np.ndarray  # (N,) wire.MODE_*

    @classmethod
    def empty(cls, n: int) -> FlightOut:
        nbr = np.tile(np.concatenate([layout.NEIGHBOR_PLACEHOLDER_DP_M, np.zeros(3)]), (n, layout.NEIGHBOR_K))
        return cls(np.zeros((n, 4)), np.zeros((n, 9)), nbr, np.full((n, 32), 2000.0), np.zeros(n),
                   np.zeros(n), np.full(n, wire.MODE_CLASSIC))


class KinematicFlight:
    name = "kinematic"
    policy_hash = 0

    def __init__(self, n: int, hover_thrust: float = 0.4):
        self.out = FlightOut.empty(n)
        self.hover = hover_thrust
        self._last_tof_ms = np.zeros(n)

    def act(self, loop, est: np.ndarray, t_ms: int) -> FlightOut:
        world = loop.world
        self.out.thrust[:] = self.hover
        self._last_tof_ms[world.tof_new] = t_ms
        self.out.tof_mm[:] = world.tof_mm
        self.out.tof_age_ms[:] = t_ms - self._last_tof_ms
        return self.out
