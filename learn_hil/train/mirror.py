"""The left-right mirror of a training sample: the reflection y -> -y of the world and the body.

The simulator, the ToF model and the SBC expert treat left and right alike, so a flight seen in a
mirror is another valid flight: its observation is a signed permutation of the original's and its
expert thrusts a permutation. `dagger.mirror` trains on both (each fitting sample is mirrored with
probability 1/2), which doubles the distinct encounters the student learns from near obstacles.

In the observation (`learn_hil.onboard.layout`), with M = diag(1, -1, 1):
- world vectors (position and velocity errors, neighbor dp and dv) flip their y;
- R - R_goal becomes M (R - R_goal) M: entry (i, j) times m_i m_j;
- body rates are a pseudo-vector, omega -> -M omega: x and z flip;
- ToF: the front and back sensors keep their place with their zones reversed (j -> 7 - j), the left
  and right sensors swap, zones reversed;
- a missing neighbor keeps the placeholder (it is not a position).
Rotors: m1 front-right <-> m4 front-left, m2 back-right <-> m3 back-left (the mirror also swaps the
spin directions, so the mirrored drone is the same airframe).
"""

from __future__ import annotations

import numpy as np

from learn_hil.onboard import layout
from learn_hil.sim.params import MIXER

_M = np.array([1.0, -1.0, 1.0])


def _rotor_map() -> np.ndarray:
    """The rotor permutation P with MIXER[:, P] = diag(1, -1, 1, -1) MIXER: the mirrored drone's roll and yaw
    torques are the negated ones, its collective and pitch the same (m1 <-> m4, m2 <-> m3)."""
    want = np.diag([1.0, -1.0, 1.0, -1.0]) @ MIXER
    return np.array([int(np.argmin(np.abs(MIXER - want[:, [i]]).sum(axis=0))) for i in range(4)])


def _tof_map() -> np.ndarray:
    """Ray k of the mirror image reads the ray whose body yaw is minus ray k's (`layout.tof_ray_yaw_body_rad`)."""
    yaw = layout.tof_ray_yaw_body_rad()
    gap = np.angle(np.exp(1j * (-yaw[:, None] - yaw[None, :])))
    return np.argmin(np.abs(gap), axis=1)


ACTION_INDEX = _rotor_map()


def _observation_map() -> tuple[np.ndarray, np.ndarray]:
    index = np.arange(layout.OBS_DIM)
    sign = np.ones(layout.OBS_DIM)
    sign[0:3] = _M
    sign[3:6] = _M
    sign[6:15] = np.outer(_M, _M).reshape(-1)
    sign[15:18] = -_M
    for k in range(layout.NEIGHBOR_K):
        base = layout.SELF_DIM + k * layout.NEIGHBOR_FEATURES
        sign[base:base + 3] = _M
        sign[base + 3:base + 6] = _M
    index[layout.TOF_SLICE] = layout.TOF_SLICE.start + _tof_map()
    return index, sign


OBS_INDEX, OBS_SIGN = _observation_map()
_PLACEHOLDER = np.array(layout.NEIGHBOR_PLACEHOLDER_DP_M, np.float32)


def mirror_observation(obs: np.ndarray) -> np.ndarray:
    """(..., 62) observations -> their mirror images (float32)."""
    import torch

    x = torch.from_numpy(np.ascontiguousarray(obs, np.float32).reshape(-1, layout.OBS_DIM))
    return TorchMirror(torch).observations(x).numpy().reshape(np.shape(obs))


def mirror_thrusts(u: np.ndarray) -> np.ndarray:
    """(..., 4) rotor thrusts (or raw outputs) -> those of the mirrored drone."""
    return np.asarray(u)[..., ACTION_INDEX]


class TorchMirror:
    """The mirror on torch tensors of one device: the fitting loop's, and `mirror_observation`'s."""

    def __init__(self, torch, device: str = "cpu"):
        self.torch = torch
        self.index = torch.as_tensor(OBS_INDEX, device=device)
        self.sign = torch.as_tensor(OBS_SIGN, dtype=torch.float32, device=device)
        self.action_index = torch.as_tensor(ACTION_INDEX, device=device)
        self.placeholder = torch.as_tensor(_PLACEHOLDER, device=device)

    def observations(self, x, out=None):
        """x (B, 62) -> its mirror images (a missing neighbor keeps the placeholder), written into `out` (B, 62)
        when given (the columns gathered whole: twice as fast as indexing, which goes element by element)."""
        torch = self.torch
        xm = torch.index_select(x, 1, self.index) if out is None else torch.index_select(x, 1, self.index, out=out)
        xm.mul_(self.sign)
        for k in range(layout.NEIGHBOR_K):
            base = layout.SELF_DIM + k * layout.NEIGHBOR_FEATURES
            missing = torch.all(x[:, base:base + 3] == self.placeholder, dim=1)
            xm[:, base + 1] = torch.where(missing, x[:, base + 1], xm[:, base + 1])
        return xm

    def thrusts(self, y):
        """y (B, 4) -> the mirror images' thrusts."""
        return y[:, self.action_index]
