"""What a flight controller of the onboard loop hands back each step (`FlightOut`).

The controllers themselves (C-core policy, SBC/tracking) run on the real simulator in
`simworld.py`.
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
