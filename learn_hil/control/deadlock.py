"""Deadlock resolution for the SBC: a consistent right-hand bias of the desired acceleration.

A barrier-certificate QP only projects a_des onto the safe set, so a drone whose reference runs
straight through a cylinder (or a neighbor) stops in front of it where a_des is (nearly) opposite
to the barrier normal, or creeps through a pinch between two cylinders: with the cubic class-K
term gamma h^3 the approach rate to a surface goes to zero, so a gap only slightly wider than the
safety distance takes minutes to traverse. Both are the equilibria that Wang et al. (2017) break
with perturbations and Grover et al. ("Deadlock analysis and resolution for multi-robot systems",
2020) resolve by a consistent turn: here a drone that is BLOCKED (one of its obstacle/neighbor rows
binding at the last step, slower than `deadlock_speed_mps`, further than `deadlock_error_m` from
its reference) gets a_des capped to `deadlock_cap_mps2` (the far reference must not press it into
the surface) plus a horizontal bias of `deadlock_bias_mps2` along z x n, n the unit sum of the
binding normals: its right hand, the same rule for every drone, so two drones meeting head-on
both turn right and pass. The state is held for `deadlock_hold_s` after the last blocked step
(hysteresis: the drone keeps turning until it is clear). The QP still gets the last word: the
bias only changes a_des, never a constraint, so the barrier guarantees are untouched.
"""

from __future__ import annotations

import numpy as np

_Z = np.array([0.0, 0.0, 1.0])


def blocked_mask(
    speed_mps: np.ndarray, error_m: np.ndarray, binding: np.ndarray, speed_max_mps: float, error_min_m: float
) -> np.ndarray:
    """(B,) drones slower than speed_max, further than error_min from the reference, a row binding.

    speed_mps, error_m (B,); binding (B, r) bool over the obstacle and neighbor rows."""
    return binding.any(axis=1) & (speed_mps < speed_max_mps) & (error_m > error_min_m)


def right_hand_direction(g: np.ndarray, binding: np.ndarray) -> np.ndarray:
    """(B, 3) horizontal unit vector z x n, n the unit sum of the binding normals (zero if none).

    g (B, r, 3) rows G a <= b (G = -normal), binding (B, r) bool."""
    normal = -np.einsum("brk,br->bk", g, binding.astype(float))
    normal[:, 2] = 0.0
    norm = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(norm > 1e-9, normal / np.maximum(norm, 1e-9), 0.0)
    return np.cross(np.broadcast_to(_Z, normal.shape), normal)


def biased_acceleration(
    a_des: np.ndarray, direction: np.ndarray, on: np.ndarray, cap_mps2: float, bias_mps2: float
) -> np.ndarray:
    """a_des (B, 3) -> where on: a_des scaled to at most cap in norm, plus bias * direction."""
    norm = np.linalg.norm(a_des, axis=1, keepdims=True)
    capped = a_des * np.minimum(1.0, cap_mps2 / np.maximum(norm, 1e-9))
    return np.where(on[:, None], capped + bias_mps2 * direction, a_des)
