"""Collisions as the paper simulates them (training keeps flying through them).

Checked once per control step on the flat state of W x N drones (a contact is at most one
control period, 10 ms, late: < 1 cm at 1 m/s). A collision *event* is the onset of a contact
(counted once per contact, per drone and per pair); the response is applied while the bodies are
in contact and approaching, so it cannot repeat while they separate.

quad-quad   |dp| <= 2 arm (0.092 m). Each drone takes the partner nearest to it: the relative
            velocity's component along the line between them is reversed (equal masses: the
            normal components are exchanged), noise N(0, (0.1 |v|)^2) per axis is added, the
            speed is scaled by U[0.2, 0.8], and omega becomes a random 3-D direction with
            |omega| ~ U[10 pi, 20 pi] (then clipped per axis by the dynamics).
quad-obst.  horizontal distance <= arm + r. The velocity is reflected about the obstacle normal
            (horizontal, from the axis to the drone), noise added, speed x U[0.2, 0.8], omega a
            random direction with |omega| ~ U[pi/2, pi]; the drone is put back on the surface.
walls/ceil. centre closer than arm to a wall or the ceiling: the outward velocity component is
            reversed, speed x U[0.2, 0.8], spin kick U[pi/2, pi]; put back inside.
floor       z <= 0 (body centre): z = 0, no downward velocity, Coulomb friction mu = 0.6 on the
            horizontal velocity, omega zeroed. Touching the floor is a crash (`crashed`).
"""

from __future__ import annotations

import numpy as np

from learn_hil.native import PointerCache, kernels, ptr
from learn_hil.sim.dynamics import RigidBodyState
from learn_hil.sim.params import CF21, QuadParams

FLOOR_FRICTION = 0.6  # -, facts
QQ_SPIN_RADPS = (10 * np.pi, 20 * np.pi)  # paper section Scenario design
QO_SPIN_RADPS = (np.pi / 2, np.pi)  # paper section Scenario design
WALL_SPIN_RADPS = (np.pi / 2, np.pi)  # our choice: like an obstacle
SPEED_FACTOR = (0.2, 0.8)  # paper: speed reduced by 20-80 %
VEL_NOISE_RATIO = 0.1  # our choice: the paper says "random noise"
_OWN_DTYPES = (np.float64,) * 4 + (np.bool_,) * 6 + (np.int64,) * 5


class Collisions:
    """Contact state and counters for W worlds x N drones x O obstacle slots.

    Counters (int64, (W, N)): qq_collisions, qo_collisions, wall_collisions, floor_collisions;
    qq_pair_collisions (W, N, N) symmetric; crashed (W, N) bool (touched the floor);
    collided (W, N) bool: any quad-quad, quad-obstacle, wall or floor event so far.
    Contact state (bool): qq_contact (W, N, N), qo_contact (W, N, O), wall_contact, floor_contact (W, N).

    One compiled pass per check (`native/collisions.c: simCollide`) does the detection, the onsets and the
    responses; the random draws come from pools of standard normals and U[0, 1) numbers drawn
    from the simulator's generator in blocks.
    """

    def __init__(self, n_worlds: int, n_drones: int, obstacle_xy: np.ndarray, obstacle_r: np.ndarray,
                 obstacle_mask: np.ndarray, room_size_m: np.ndarray, params: QuadParams = CF21):
        self.w, self.n = n_worlds, n_drones
        self.params = params
        self.obstacle_xy = obstacle_xy  # (W, O, 2)
        self.obstacle_r = obstacle_r  # (W, O)
        self.obstacle_mask = obstacle_mask  # (W, O)
        self.room = np.asarray(room_size_m, dtype=float)  # (W, 3)
        w, n, o = n_worlds, n_drones, obstacle_xy.shape[1]
        self.qq_contact = np.zeros((w, n, n), dtype=bool)
        self.qo_contact = np.zeros((w, n, o), dtype=bool)
        self.wall_contact = np.zeros((w, n), dtype=bool)
        self.floor_contact = np.zeros((w, n), dtype=bool)
        self.qq_collisions = np.zeros((w, n), dtype=np.int64)
        self.qq_pair_collisions = np.zeros((w, n, n), dtype=np.int64)
        self.qo_collisions = np.zeros((w, n), dtype=np.int64)
        self.wall_collisions = np.zeros((w, n), dtype=np.int64)
        self.floor_collisions = np.zeros((w, n), dtype=np.int64)
        self.crashed = np.zeros((w, n), dtype=bool)
        self.collided = np.zeros((w, n), dtype=bool)
        arm = params.arm_m
        qq = 2.0 * arm
        self._obstacle_xy = np.ascontiguousarray(obstacle_xy, dtype=float)
        self._reach = np.ascontiguousarray(np.where(obstacle_mask, obstacle_r + arm, -1.0), dtype=float)  # -1: no slot
        # box of the drone centres without a wall / ceiling contact; the floor is z <= 0, i.e.
        # z < the smallest positive float
        self._upper = np.ascontiguousarray(np.concatenate([self.room[:, :2] / 2.0 - arm, self.room[:, 2:3] - arm],
                                                          axis=1))  # (W, 3)
        self._lower = np.ascontiguousarray(np.concatenate(
            [-(self.room[:, :2] / 2.0 - arm), np.full((w, 1), np.nextafter(0.0, 1.0))], axis=1))
        self._geo = np.array([qq * qq + 1e-15, arm, 0.0, *QQ_SPIN_RADPS, *QO_SPIN_RADPS, *WALL_SPIN_RADPS,
                              *SPEED_FACTOR, VEL_NOISE_RATIO])
        self._scratch = np.zeros(4 * max(n, 1))
        self._normals = np.zeros(0)
        self._uniforms = np.zeros(0)
        self._used = np.zeros(2, dtype=np.int64)  # normals, uniforms taken from the pools
        self._geo_ptr, self._scratch_ptr = ptr(self._geo), ptr(self._scratch)
        self._pool_ptrs = (0, 0)
        self._own = PointerCache()  # addresses of the geometry, contact state and counters

    def apply(self, st: RigidBodyState, rng: np.random.Generator, dt_s: float) -> None:
        """Detect contacts, count onsets and apply the responses to `st` in place."""
        w, n = self.w, self.n
        need_n, need_u = 15 * w * n, 6 * w * n  # the most one check can take
        if len(self._normals) - self._used[0] < need_n or len(self._uniforms) - self._used[1] < need_u:
            # 8 checks' worst case: a refill only after many contacts (contacts take a few numbers each)
            self._normals = rng.standard_normal(8 * max(need_n, 512))
            self._uniforms = rng.random(8 * max(need_u, 256))
            self._used[:] = 0
            self._pool_ptrs = (ptr(self._normals), ptr(self._uniforms))
        if self._geo[2] != FLOOR_FRICTION * self.params.gravity_mps2 * dt_s:
            self._geo[2] = FLOOR_FRICTION * self.params.gravity_mps2 * dt_s
        own = self._own.of((self._obstacle_xy, self._reach, self._upper, self._lower, self.qq_contact,
                            self.qo_contact, self.wall_contact, self.floor_contact, self.crashed, self.collided,
                            self.qq_collisions, self.qo_collisions, self.wall_collisions, self.floor_collisions,
                            self.qq_pair_collisions), _OWN_DTYPES)
        pos, vel, _, omega, _, _ = st.pointers()
        used = ptr(self._used)
        kernels().simCollide(w, n, self._reach.shape[1], self._geo_ptr, pos, vel, omega, *own,
                             self._pool_ptrs[0], used, self._pool_ptrs[1], used + 8, self._scratch_ptr)
