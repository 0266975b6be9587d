"""THE observation builder: estimator state + goal + neighbor table output + ToF -> obs (62,).

Simulation, training, replay and the Python onboard loop all call `build_observation`; the C core
(`firmware_app/src/learn_core.c`) mirrors every operation below in float32, in this order.
All arithmetic is float32: inputs are cast to float32 first, then:

The observation is in the drone's heading frame: the world frame turned about z by the goal yaw
psi (the min-snap trajectory's yaw), so a drone flying any heading with yaw psi sees what a drone
flying the same scene turned to psi = 0 sees (ToF and body rates are in the body frame already; the
neighbor table turns dp and dv the same way, `learn_hil.onboard.neighbors` rule 8). With psi = 0
every value is the world-frame one, bit for bit. Turning a world vector u into the heading frame:
    turn(u)    = (c*u0 + s*u1, c*u1 - s*u0, u2),   c, s = cos(psi), sin(psi)

Self part (18), from state13 = [p(3), v(3), q xyzw(4), omega(3)] and
goal13 = [p(3), v(3), a(3), omega(3), yaw(1)] (see `learn_hil.onboard.layout`):
    d          = p - p_goal;  n_d = sqrt(d0*d0 + d1*d1 + d2*d2)   (summed left to right)
    d          = d * (C / n_d) if n_d > C else d          C = GOAL_POS_ERROR_CLIP_M (1.0 m)
    obs[0:3]   = turn(d)
    obs[3:6]   = turn(v - v_goal)
    n          = sqrt(qx*qx + qy*qy + qz*qz + qw*qw)      (summed left to right)
    if n < 1e-6: q = (0, 0, 0, 1)  else: q = q / n        (each component divided by n)
    R          = [[1 - 2(y*y + z*z), 2(x*y - z*w),     2(x*z + y*w)],
                  [2(x*y + z*w),     1 - 2(x*x + z*z), 2(y*z - x*w)],
                  [2(x*z - y*w),     2(y*z + x*w),     1 - 2(x*x + y*y)]]   (body -> world)
    R_h        = Rz(-psi) R: rows (c*R0 + s*R1, c*R1 - s*R0, R2)   (body -> heading frame)
    obs[6:15]  = (R_h - I) flattened row-major (R_goal = Rz(psi) is the identity in the heading frame)
    obs[15:18] = omega - omega_goal                       (body frame)
Neighbors (12): passed through unchanged (they are already the neighbor table's output:
    nearest first, dp and dv in the heading frame, clipped, placeholder).
ToF (32): obs[30:62] = clip(tof_m, 0, 2.0), flat index 8 * sensor + zone.

`tof_mm_to_m` turns a sensor frame (int16 millimetres + status) into metres and
`filter_tof` is the optional onboard exponential filter.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout

QUAT_MIN_NORM = 1e-6


class _NumpyOps:
    @staticmethod
    def f32(x):
        return np.asarray(x, dtype=np.float32)

    sqrt = staticmethod(np.sqrt)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    where = staticmethod(np.where)

    @staticmethod
    def stack(xs):
        return np.stack(xs, axis=-1)

    @staticmethod
    def cat(xs):
        return np.concatenate(xs, axis=-1)

    @staticmethod
    def clip(x, lo, hi):
        return np.clip(x, np.float32(lo), np.float32(hi))

    @staticmethod
    def const(value, like):
        return np.full_like(like, value, dtype=np.float32)

    @staticmethod
    def broadcast(*xs):
        lead = np.broadcast_shapes(*(x.shape[:-1] for x in xs))
        return [np.broadcast_to(x, lead + x.shape[-1:]) for x in xs]


class _TorchOps:
    def __init__(self, torch, device):
        self.torch = torch
        self.device = device

    def f32(self, x):
        return self.torch.as_tensor(x, dtype=self.torch.float32, device=self.device)

    def sqrt(self, x):
        return self.torch.sqrt(x)

    def cos(self, x):
        return self.torch.cos(x)

    def sin(self, x):
        return self.torch.sin(x)

    def where(self, c, a, b):
        return self.torch.where(c, a, b)

    def stack(self, xs):
        return self.torch.stack(xs, dim=-1)

    def cat(self, xs):
        return self.torch.cat(xs, dim=-1)

    def clip(self, x, lo, hi):
        return self.torch.clamp(x, lo, hi)

    def const(self, value, like):
        return self.torch.full_like(like, value)

    def broadcast(self, *xs):
        lead = self.torch.broadcast_shapes(*(x.shape[:-1] for x in xs))
        return [x.expand(*lead, x.shape[-1]) for x in xs]


def _check_last_dim(name: str, x, size: int) -> None:
    if x.shape[-1:] != (size,):
        raise PolicyError(f"build_observation: {name} must have last dimension {size}, "
                          f"got shape {tuple(x.shape)}")


def quat_to_rotation(q, ops: Any = _NumpyOps) -> Any:
    """Quaternions (..., 4) xyzw, body -> world -> rotation matrices (..., 3, 3), float32.

    The quaternion is normalised first (identity when its norm is below 1e-6).
    """
    q = ops.f32(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    n = ops.sqrt(x * x + y * y + z * z + w * w)
    small = n < QUAT_MIN_NORM
    safe_n = ops.where(small, ops.const(1.0, n), n)
    x = ops.where(small, ops.const(0.0, x), x / safe_n)
    y = ops.where(small, ops.const(0.0, y), y / safe_n)
    z = ops.where(small, ops.const(0.0, z), z / safe_n)
    w = ops.where(small, ops.const(1.0, w), w / safe_n)
    one, two = 1.0, 2.0
    rows = [
        one - two * (y * y + z * z), two * (x * y - z * w), two * (x * z + y * w),
        two * (x * y + z * w), one - two * (x * x + z * z), two * (y * z - x * w),
        two * (x * z - y * w), two * (y * z + x * w), one - two * (x * x + y * y),
    ]
    flat = ops.stack(rows)  # (..., 9) row-major
    return flat.reshape(*flat.shape[:-1], 3, 3)


def _clip_norm(d, max_norm: float, ops) -> Any:
    """d (..., 3) scaled down to norm `max_norm` where it is longer (direction kept), float32."""
    n = ops.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2])
    one = ops.const(1.0, n)
    over = n > max_norm
    scale = ops.where(over, ops.const(max_norm, n) / ops.where(over, n, one), one)
    return d * scale[..., None]


def _turn(u0, u1, u2, c, s) -> list:
    """Components of a world vector turned into the heading frame of cosine c, sine s: Rz(-psi) u."""
    return [c * u0 + s * u1, c * u1 - s * u0, u2]


def heading_to_world(u: np.ndarray, heading_rad: np.ndarray) -> np.ndarray:
    """Vectors u (..., 3) given in the heading frame of heading_rad (...) back in world axes: Rz(psi) u."""
    c, s = np.cos(heading_rad), np.sin(heading_rad)
    return np.stack(_turn(u[..., 0], u[..., 1], u[..., 2], c, -s), axis=-1)


def _build(state13, goal13, neighbor_obs12, tof_m32, ops) -> Any:
    state = ops.f32(state13)
    goal = ops.f32(goal13)
    nbr = ops.f32(neighbor_obs12)
    tof = ops.f32(tof_m32)
    _check_last_dim("state13", state, layout.STATE_DIM)
    _check_last_dim("goal13", goal, layout.GOAL_DIM)
    _check_last_dim("neighbor_obs12", nbr, layout.NEIGHBOR_DIM)
    _check_last_dim("tof_m32", tof, layout.TOF_DIM)
    state, goal, nbr, tof = ops.broadcast(state, goal, nbr, tof)
    yaw = goal[..., 12]
    c = ops.cos(yaw)
    s = ops.sin(yaw)
    d = _clip_norm(state[..., 0:3] - goal[..., 0:3], layout.GOAL_POS_ERROR_CLIP_M, ops)
    dp = ops.stack(_turn(d[..., 0], d[..., 1], d[..., 2], c, s))
    v = state[..., 3:6] - goal[..., 3:6]
    dv = ops.stack(_turn(v[..., 0], v[..., 1], v[..., 2], c, s))
    rot = quat_to_rotation(state[..., 6:10], ops)
    cols = [_turn(rot[..., 0, j], rot[..., 1, j], rot[..., 2, j], c, s) for j in range(3)]  # R_h by columns
    dr = ops.stack([cols[j][i] - (1.0 if i == j else 0.0) for i in range(3) for j in range(3)])
    domega = state[..., 10:13] - goal[..., 9:12]
    tof_clipped = ops.clip(tof, 0.0, layout.TOF_MAX_RANGE_M)
    return ops.cat([dp, dv, dr, domega, nbr, tof_clipped])


def build_observation(state13, goal13, neighbor_obs12, tof_m32) -> np.ndarray:
    """Observation (..., 62) float32 from state (..., 13), goal (..., 13), neighbor_obs (..., 12)
    and ToF ranges in metres (..., 32). Leading dimensions broadcast. See the module docstring
    for the exact order of operations.
    """
    return _build(state13, goal13, neighbor_obs12, tof_m32, _NumpyOps)


def build_observation_torch(state13, goal13, neighbor_obs12, tof_m32, device=None):
    """Same as `build_observation` (same code path) on torch tensors: returns (..., 62) float32."""
    import torch

    return _build(state13, goal13, neighbor_obs12, tof_m32, _TorchOps(torch, device))


def self_observation(state13, goal13) -> np.ndarray:
    """Only the self part (..., 18) of the observation (what the onboard loop recomputes each step)."""
    lead = np.broadcast_shapes(np.shape(state13)[:-1], np.shape(goal13)[:-1])
    nbr = np.zeros(lead + (layout.NEIGHBOR_DIM,), np.float32)
    tof = np.zeros(lead + (layout.TOF_DIM,), np.float32)
    return build_observation(state13, goal13, nbr, tof)[..., layout.SELF_SLICE]


def tof_valid_mask(status) -> np.ndarray:
    """Zone status (..., 32) -> bool (..., 32): True where the status is 5 or 9 (valid)."""
    status = np.asarray(status)
    return np.isin(status, layout.TOF_VALID_STATUS)


def tof_mm_to_m(tof_mm, status=None) -> np.ndarray:
    """ToF frame (..., 32) integer millimetres (+ optional status (..., 32)) -> metres float32.

    Order: m = float32(mm) / 1000; zones whose status is not 5 or 9 read 2.0; then
    clip(m, 0, 2.0). Without a status every zone counts as valid.
    """
    m = np.asarray(tof_mm).astype(np.float32) / np.float32(1000.0)
    if status is not None:
        m = np.where(tof_valid_mask(status), m, np.float32(layout.TOF_MAX_RANGE_M))
    return np.clip(m, np.float32(0.0), np.float32(layout.TOF_MAX_RANGE_M)).astype(np.float32)


def filter_tof(prev_m, new_m, alpha: float) -> np.ndarray:
    """Exponential filter on ranges (..., 32) metres: alpha * new + (1 - alpha) * prev, float32.

    alpha = 1 turns it off (returns `new` exactly); `prev_m` None (first frame) returns `new`.
    Order of operations: a = float32(alpha); b = 1 - a; out = a * new + b * prev.
    """
    new = np.asarray(new_m, dtype=np.float32)
    if prev_m is None:
        return new.copy()
    a = np.float32(alpha)
    if not (0.0 < a <= 1.0):
        raise PolicyError(f"ToF filter alpha must be in (0, 1], got {alpha!r}")
    b = np.float32(1.0) - a
    return (a * new + b * np.asarray(prev_m, dtype=np.float32)).astype(np.float32)
