"""Observation normalisation: running statistics for training, applied inside the actor.

The actor computes x = (obs - mean) / (std + 1e-6) with mean, std (62,) stored in its buffers
(and in the checkpoint's "normalization" entry). `RunningNormalizer` accumulates them from
batches of observations (parallel Welford / Chan et al., float64) during training.
"""

from __future__ import annotations

import numpy as np

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout

NORM_EPS = 1e-6


def normalize(obs, mean, std) -> np.ndarray:
    """obs (..., D) -> (obs - mean) / (std + 1e-6), float32, as the actor and the C core do."""
    obs = np.asarray(obs, dtype=np.float32)
    mean = np.asarray(mean, dtype=np.float32)
    std = np.asarray(std, dtype=np.float32)
    return (obs - mean) / (std + np.float32(NORM_EPS))


class RunningNormalizer:
    """Running mean and standard deviation over the leading dimensions of observation batches.

    `min_std` floors the reported std so that features constant in the data seen so far (e.g.
    the neighbor placeholder in single-drone runs) are not divided by ~1e-6 later.
    `fixed` marks features whose statistics are not learned (kept at mean 0, std 1).
    """

    def __init__(self, dim: int = layout.OBS_DIM, *, min_std: float = 1e-2,
                 fixed: np.ndarray | None = None):
        self.dim = dim
        self.min_std = float(min_std)
        self.count = 0.0
        self._mean = np.zeros(dim, np.float64)
        self._m2 = np.zeros(dim, np.float64)
        self.fixed = np.zeros(dim, bool) if fixed is None else np.asarray(fixed, bool)

    def update(self, batch) -> None:
        """Add a batch (..., dim) of observations."""
        x = np.asarray(batch, dtype=np.float64)
        if x.shape[-1:] != (self.dim,):
            raise PolicyError(f"RunningNormalizer.update: expected last dimension {self.dim}, "
                              f"got shape {x.shape}")
        x = x.reshape(-1, self.dim)
        n = x.shape[0]
        if n == 0:
            return
        batch_mean = x.mean(axis=0)
        batch_m2 = ((x - batch_mean) ** 2).sum(axis=0)
        total = self.count + n
        delta = batch_mean - self._mean
        self._mean = self._mean + delta * (n / total)
        self._m2 = self._m2 + batch_m2 + delta**2 * (self.count * n / total)
        self.count = total

    @property
    def mean(self) -> np.ndarray:
        """(dim,) float32; 0 for fixed features and before any update."""
        out = self._mean.astype(np.float32)
        out[self.fixed] = 0.0
        return out

    @property
    def std(self) -> np.ndarray:
        """(dim,) float32, floored at min_std; 1 for fixed features and before any update."""
        if self.count < 2:
            return np.ones(self.dim, np.float32)
        out = np.sqrt(self._m2 / self.count).astype(np.float32)
        out = np.maximum(out, np.float32(self.min_std))
        out[self.fixed] = 1.0
        return out

    def apply_to(self, actor) -> None:
        """Write the current statistics into an actor's normalisation buffers."""
        actor.set_normalization(self.mean, self.std)

    def state_dict(self) -> dict:
        return {"count": self.count, "mean": self._mean.tolist(), "m2": self._m2.tolist(),
                "min_std": self.min_std, "fixed": self.fixed.tolist()}

    @classmethod
    def from_state_dict(cls, state: dict) -> RunningNormalizer:
        mean = np.asarray(state["mean"], np.float64)
        norm = cls(mean.shape[0], min_std=state["min_std"], fixed=np.asarray(state["fixed"], bool))
        norm.count = float(state["count"])
        norm._mean = mean
        norm._m2 = np.asarray(state["m2"], np.float64)
        return norm
