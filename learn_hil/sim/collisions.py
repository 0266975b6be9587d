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

from learn_hil.sim.dynamics import RigidBodyState
from learn_hil.sim.params import CF21, QuadParams

FLOOR_FRICTION = 0.6  # -, facts
QQ_SPIN_RADPS = (10 * np.pi, 20 * np.pi)  # paper section Scenario design
QO_SPIN_RADPS = (np.pi / 2, np.pi)  # paper section Scenario design
WALL_SPIN_RADPS = (np.pi / 2, np.pi)  # our choice: like an obstacle
SPEED_FACTOR = (0.2, 0.8)  # paper: speed reduced by 20-80 %
VEL_NOISE_RATIO = 0.1  # our choice: the paper says "random noise"


def _norm(v: np.ndarray) -> np.ndarray:
    """(K, D) -> (K, 1) Euclidean norms."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]


def _random_spin(rng: np.random.Generator, n: int, lo_hi: tuple[float, float]) -> np.ndarray:
    d = rng.standard_normal((n, 3))
    d *= rng.uniform(lo_hi[0], lo_hi[1], size=(n, 1)) / (_norm(d) + 1e-12)
    return d


def _perturb(v: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    noise = rng.standard_normal(v.shape)
    noise *= VEL_NOISE_RATIO * _norm(v)
    v = v + noise
    v *= rng.uniform(SPEED_FACTOR[0], SPEED_FACTOR[1], size=(v.shape[0], 1))
    return v


class Collisions:
    """Contact state and counters for W worlds x N drones x O obstacle slots.

    Counters (int, (W, N)): qq_collisions, qo_collisions, wall_collisions, floor_collisions;
    qq_pair_collisions (W, N, N) symmetric; crashed (W, N) bool (touched the floor);
    collided (W, N) bool: any quad-quad, quad-obstacle, wall or floor event so far.

    Each check is a vectorised broad phase (distance matrices, box bounds) that ends in one
    `any`; the per-contact response runs only for the drones in contact.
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
        self.qq_collisions = np.zeros((w, n), dtype=int)
        self.qq_pair_collisions = np.zeros((w, n, n), dtype=int)
        self.qo_collisions = np.zeros((w, n), dtype=int)
        self.wall_collisions = np.zeros((w, n), dtype=int)
        self.floor_collisions = np.zeros((w, n), dtype=int)
        self.crashed = np.zeros((w, n), dtype=bool)
        self.collided = np.zeros((w, n), dtype=bool)
        self._eye = np.eye(n, dtype=bool)[None]
        self._not_eye = ~self._eye
        arm = params.arm_m
        qq = 2.0 * arm
        self._qq_d2 = qq * qq + 1e-15
        reach = obstacle_r + arm
        self._obstacle_planes = np.ascontiguousarray(obstacle_xy.transpose(2, 0, 1))  # (2, W, O)
        self._qo_reach2 = np.where(obstacle_mask, reach * reach, -1.0)[:, None, :]  # (W, 1, O); -1: no slot
        # box of the drone centres without a wall / ceiling contact; the floor is z <= 0, i.e.
        # z < the smallest positive float
        self._upper = np.concatenate([self.room[:, :2] / 2.0 - arm, self.room[:, 2:3] - arm], axis=1)[:, None, :]
        self._lower = np.concatenate([-(self.room[:, :2] / 2.0 - arm), np.full((w, 1), np.nextafter(0.0, 1.0))],
                                     axis=1)[:, None, :]
        self._qq_any = False  # a contact of the previous check (the onset bookkeeping needs the update)
        self._qo_any = False
        self._box_any = False

    def apply(self, st: RigidBodyState, rng: np.random.Generator, dt_s: float) -> None:
        """Detect contacts, count onsets and apply the responses to `st` in place."""
        w, n = self.w, self.n
        pos = st.pos.reshape(w, n, 3)
        vel = st.vel.reshape(w, n, 3)
        omega = st.omega.reshape(w, n, 3)
        arm = self.params.arm_m
        event = False
        if n > 1:
            event |= self._quad_quad(pos, vel, omega, rng)
        if self.obstacle_xy.shape[1]:
            event |= self._quad_obstacle(pos, vel, omega, rng, arm)
        event |= self._walls(pos, vel, omega, rng, arm, dt_s)
        if event:
            self.collided |= (self.qq_collisions > 0) | (self.qo_collisions > 0) | (
                self.wall_collisions > 0) | self.crashed

    def _quad_quad(self, pos, vel, omega, rng) -> bool:
        # coordinate planes (3, W, N): the pair differences then have N contiguous values innermost
        pt = np.ascontiguousarray(pos.transpose(2, 0, 1))
        sq = pt[:, :, :, None] - pt[:, :, None, :]  # (3, W, N, N): i - j
        sq *= sq
        d2 = sq[0] + sq[1]
        d2 += sq[2]  # (W, N, N), summed in the order of |dp|^2 = dx^2 + dy^2 + dz^2
        contact = d2 <= self._qq_d2
        contact &= self._not_eye
        if not contact.any():
            if self._qq_any:
                self.qq_contact = contact
                self._qq_any = False
            return False
        self._qq_any = True
        onset = contact & ~self.qq_contact
        self.qq_contact = contact
        event = bool(onset.any())
        if event:
            self.qq_collisions += onset.sum(axis=2)
            self.qq_pair_collisions += onset
        hit = contact.any(axis=2)  # (W, N)
        wi, ii = np.nonzero(hit)
        d2[:, self._eye[0]] = np.inf
        jj = np.argmin(d2[wi, ii], axis=1)
        d = pos[wi, ii] - pos[wi, jj]
        normal = d / (_norm(d) + 1e-12)
        vrel = vel[wi, ii] - vel[wi, jj]
        vn = np.einsum("ij,ij->i", vrel, normal)
        go = vn < 0  # approaching
        if not go.any():
            return event
        wi, ii, normal, vn = wi[go], ii[go], normal[go], vn[go]
        new_v = vel[wi, ii] - vn[:, None] * normal  # exchange of normal components
        vel[wi, ii] = _perturb(new_v, rng)
        omega[wi, ii] = _random_spin(rng, len(wi), QQ_SPIN_RADPS)
        return event

    def _quad_obstacle(self, pos, vel, omega, rng, arm: float) -> bool:
        pt = np.ascontiguousarray(pos[:, :, :2].transpose(2, 0, 1))  # (2, W, N)
        sq = pt[:, :, :, None] - self._obstacle_planes[:, :, None, :]  # (2, W, N, O)
        sq *= sq
        hd2 = sq[0] + sq[1]  # (W, N, O) horizontal distance^2
        contact = hd2 <= self._qo_reach2
        if not contact.any():
            if self._qo_any:
                self.qo_contact = contact
                self._qo_any = False
            return False
        self._qo_any = True
        onset = contact & ~self.qo_contact
        self.qo_contact = contact
        event = bool(onset.any())
        if event:
            self.qo_collisions += onset.sum(axis=2)
        hit = contact.any(axis=2)
        wi, ii = np.nonzero(hit)
        reach_k = self.obstacle_r[wi] + arm  # (K, O)
        gap = np.where(contact[wi, ii], np.sqrt(hd2[wi, ii]) - reach_k, np.inf)
        kk = np.argmin(gap, axis=1)
        d = pos[wi, ii, :2] - self.obstacle_xy[wi, kk]
        dn = _norm(d)
        normal = np.where(dn > 1e-9, d / np.maximum(dn, 1e-12), np.array([1.0, 0.0]))
        r_out = reach_k[np.arange(len(kk)), kk][:, None] + 1e-6
        pos[wi, ii, :2] = self.obstacle_xy[wi, kk] + normal * r_out
        v = vel[wi, ii]
        vn = np.einsum("ij,ij->i", v[:, :2], normal)
        go = vn < 0
        if not go.any():
            return event
        wi, ii, normal, vn, v = wi[go], ii[go], normal[go], vn[go], v[go]
        v[:, :2] -= 2.0 * vn[:, None] * normal
        vel[wi, ii] = _perturb(v, rng)
        omega[wi, ii] = _random_spin(rng, len(wi), QO_SPIN_RADPS)
        return event

    def _walls(self, pos, vel, omega, rng, arm: float, dt_s: float) -> bool:
        outside = pos > self._upper
        outside |= pos < self._lower
        if not outside.any():  # fast path: nobody touches a wall, the ceiling or the floor
            if self._box_any:
                self.wall_contact = np.zeros_like(self.wall_contact)
                self.floor_contact = np.zeros_like(self.floor_contact)
                self._box_any = False
            return False
        self._box_any = True
        event = False
        half = self._upper[:, :, :2]  # (W, 1, 2)
        ceil = self._upper[:, :, 2]  # (W, 1)
        out_hi = outside[:, :, :2] & (pos[:, :, :2] > 0)
        out_lo = outside[:, :, :2] & (pos[:, :, :2] < 0)
        over = outside[:, :, 2] & (pos[:, :, 2] > 0)
        wall = out_hi.any(axis=2) | out_lo.any(axis=2) | over
        onset = wall & ~self.wall_contact
        self.wall_contact = wall
        if wall.any():
            if onset.any():
                event = True
                self.wall_collisions += onset
            outward = (out_hi & (vel[:, :, :2] > 0)) | (out_lo & (vel[:, :, :2] < 0))
            up = over & (vel[:, :, 2] > 0)
            flip = np.concatenate([outward, up[:, :, None]], axis=2)  # (W, N, 3)
            pos[:, :, :2] = np.clip(pos[:, :, :2], -half, half)
            pos[:, :, 2] = np.minimum(pos[:, :, 2], ceil)
            bounced = flip.any(axis=2)
            if bounced.any():
                wi, ii = np.nonzero(bounced)
                v = np.where(flip[wi, ii], -vel[wi, ii], vel[wi, ii])
                vel[wi, ii] = v * rng.uniform(SPEED_FACTOR[0], SPEED_FACTOR[1], size=(len(wi), 1))
                omega[wi, ii] = _random_spin(rng, len(wi), WALL_SPIN_RADPS)
        floor = pos[:, :, 2] <= 0.0
        onset = floor & ~self.floor_contact
        self.floor_contact = floor
        if floor.any():
            event = True  # crashed is set (again) while on the floor
            self.floor_collisions += onset
            self.crashed |= floor
            wi, ii = np.nonzero(floor)
            pos[wi, ii, 2] = 0.0
            v = vel[wi, ii]
            v[:, 2] = np.maximum(v[:, 2], 0.0)
            speed = _norm(v[:, :2])
            decel = FLOOR_FRICTION * self.params.gravity_mps2 * dt_s
            v[:, :2] *= np.maximum(0.0, 1.0 - decel / np.maximum(speed, 1e-12))
            vel[wi, ii] = v
            omega[wi, ii] = 0.0
        return event
