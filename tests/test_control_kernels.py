"""The SBC's rows, obstacle selection and ToF view (native/sbc.c) and the attitude loop (native/attitude.c) against
numpy written out here in the expressions the vectorised implementation used, with libm's pow, asin and atan2 (what
numpy calls without AVX-512): the same bits, so a recipe's labels (and the policies trained on them) did not change
when the expert moved into C; and `learn_hil.native.libm` against Python's math."""

from __future__ import annotations

import math

import numpy as np
import pytest

from learn_hil.control.active_set import OPTIMAL, ActiveSetQP, solve_active_set
from learn_hil.control.attitude import (
    AttitudeGains,
    acceleration_to_thrusts,
    geometric_wrench,
    wrench_to_normalized,
)
from learn_hil.control.sbc import SBCConfig, all_rows, in_tof_view, nearest_obstacles
from learn_hil.onboard import layout
from learn_hil.sim.params import CF21, mixer_matrix


def libm(fn, *args) -> np.ndarray:
    """`fn` of Python's math (libm) elementwise over broadcast arrays."""
    return np.frompyfunc(fn, len(args), 1)(*args).astype(float)


def same_bits(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a, b)


# --- numpy references ------------------------------------------------------------------------------------------

def ref_barrier(normal, dist, safe, alpha_sum, share, dv, curvature, cfg):
    s = np.einsum("...i,...i->...", normal, dv)
    gap = dist - safe
    h = np.sqrt(2.0 * alpha_sum * np.maximum(gap, 0.0)) + s
    root = np.sqrt(2.0 * alpha_sum * np.maximum(gap, cfg.min_gap_m))
    c = alpha_sum * s / root + curvature * (np.einsum("...i,...i->...", dv, dv) - s * s)
    class_k = cfg.class_k_gain * np.sign(h) * libm(math.pow, np.abs(h), float(cfg.class_k_power))
    return -normal, share * (c + class_k), h


def ref_unit(v):
    norm = np.linalg.norm(v, axis=-1)
    return v / np.maximum(norm, 1e-9)[..., None], norm


def ref_all_rows(pos, vel, nbr_pos, nbr_vel, nbr_mask, obs_xy, obs_r, obs_mask, room, cfg):
    normal, dist = ref_unit(pos[:, None, :] - nbr_pos)
    dv = vel[:, None, :] - nbr_vel
    alpha = cfg.alpha_max_mps2
    nb = ref_barrier(normal, dist, cfg.safety_distance_m, 2 * alpha, 0.5, dv, 1.0 / np.maximum(dist, 1e-9), cfg)
    n_act = nbr_mask & (dist <= cfg.sensing_range_m)
    delta = np.zeros(obs_xy.shape[:-1] + (3,))
    delta[..., :2] = pos[:, None, :2] - obs_xy
    normal, dist = ref_unit(delta)
    dv = np.zeros_like(delta)
    dv[..., :2] = vel[:, None, :2]
    ob = ref_barrier(normal, dist, cfg.obstacle_distance_m + obs_r, alpha, 1.0, dv, 1.0 / np.maximum(dist, 1e-9), cfg)
    o_act = obs_mask & (dist - obs_r <= cfg.sensing_range_m)
    room = np.broadcast_to(room, pos.shape)
    lo = np.stack([-room[:, 0] / 2, -room[:, 1] / 2, np.zeros(len(room))], axis=-1)
    hi = np.stack([room[:, 0] / 2, room[:, 1] / 2, room[:, 2]], axis=-1)
    eye = np.eye(3)
    normal = np.concatenate([eye, -eye], axis=0)[[0, 3, 1, 4, 2, 5]]
    dist = np.stack([pos[:, 0] - lo[:, 0], hi[:, 0] - pos[:, 0], pos[:, 1] - lo[:, 1], hi[:, 1] - pos[:, 1],
                     pos[:, 2] - lo[:, 2], hi[:, 2] - pos[:, 2]], axis=-1)
    normal = np.broadcast_to(normal, dist.shape + (3,))
    wb = ref_barrier(normal, dist, cfg.wall_distance_m, alpha, 1.0, np.broadcast_to(vel[:, None, :], normal.shape),
                     0.0, cfg)
    parts = [(*nb, n_act), (*ob, o_act), (*wb, np.ones(dist.shape, bool))]
    return tuple(np.concatenate([p[i] for p in parts], axis=1) for i in range(4))


def ref_nearest_obstacles(pos, obs_xy, obs_r, obs_mask, cfg):
    w, n = pos.shape[:2]
    mo = cfg.max_obstacles
    out_xy, out_r, out_mask = np.full((w, n, mo, 2), 1e3), np.zeros((w, n, mo)), np.zeros((w, n, mo), bool)
    surface = np.linalg.norm(pos[:, :, None, :2] - obs_xy[:, None, :, :], axis=-1) - obs_r[:, None, :]
    surface = np.where(obs_mask[:, None, :], surface, np.inf)
    take = min(mo, obs_xy.shape[1])
    idx = np.argsort(surface, axis=-1)[..., :take]
    wi = np.arange(w)[:, None, None]
    out_xy[..., :take, :] = obs_xy[wi, idx]
    out_r[..., :take] = obs_r[wi, idx]
    out_mask[..., :take] = np.take_along_axis(surface, idx, axis=-1) <= cfg.sensing_range_m
    return out_xy, out_r, out_mask


def ref_tof_view(pos, yaw, xy, r, mask):
    d = xy - pos[:, :, None, :2]
    dist = np.sqrt(np.einsum("wnmi,wnmi->wnm", d, d))
    half = libm(math.asin, np.minimum(1.0, r / np.maximum(dist, 1e-9)))
    rel = libm(math.atan2, d[..., 1], d[..., 0]) - yaw[:, :, None]
    off = rel[..., None] - layout.TOF_SENSOR_YAW_RAD
    off = np.abs((off + np.pi) % (2 * np.pi) - np.pi)
    seen = (off <= layout.TOF_FOV_RAD / 2 + half[..., None]).any(axis=-1)
    return mask & seen & (dist - r <= layout.TOF_MAX_RANGE_M)


def ref_thrusts(acc_des, yaw, rot, omega, omega_des, vel, params=CF21, gains=AttitudeGains()):
    g = params.gravity_mps2
    acc = np.array(acc_des, dtype=float, copy=True)
    acc[..., 2] = np.maximum(acc[..., 2], gains.min_vertical_acc_mps2)
    horizontal = np.linalg.norm(acc[..., :2], axis=-1)
    max_horizontal = math.tan(gains.max_tilt_rad) * (acc[..., 2] + g)
    acc[..., :2] *= np.where(horizontal > max_horizontal, max_horizontal / np.maximum(horizontal, 1e-12), 1.0)[..., None]
    acc[..., 2] += g
    force = params.mass_kg * acc + params.drag_coeff_kgps * vel
    z_b = force / np.maximum(np.linalg.norm(force, axis=-1, keepdims=True), 1e-9)
    x_c = np.stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)], axis=-1)
    y_b = np.cross(z_b, x_c)
    fallback = np.cross(z_b, np.broadcast_to([0.0, 0.0, 1.0], z_b.shape))
    y_b = np.where(np.linalg.norm(y_b, axis=-1, keepdims=True) > 1e-6, y_b, fallback)
    y_b /= np.maximum(np.linalg.norm(y_b, axis=-1, keepdims=True), 1e-12)
    rot_des = np.stack([np.cross(y_b, z_b), y_b, z_b], axis=-1)
    collective = np.maximum(np.einsum("...i,...i->...", force, rot[..., :, 2]), 0.0)
    m = np.einsum("...ji,...jk->...ik", rot_des, rot)
    e_rot = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1)
    e_omega = omega - np.einsum("...ij,...j->...i", np.swapaxes(m, -1, -2), omega_des)
    inertia = np.asarray(params.inertia_kgm2)
    wn = np.array([gains.roll_pitch_natural_radps] * 2 + [gains.yaw_natural_radps])
    zeta = np.array([gains.roll_pitch_damping] * 2 + [gains.yaw_damping])
    k_rot, k_omega = inertia * wn**2, inertia * 2.0 * zeta * wn
    torque = -k_rot * e_rot - k_omega * e_omega + np.cross(omega, inertia * omega)
    f_max = params.max_rotor_thrust_n
    rotor = np.clip(collective, 0.0, 4.0 * f_max)[..., None] / 4.0 + torque @ np.linalg.inv(mixer_matrix(params))[:, 1:].T
    over, under = np.max(rotor, axis=-1) - f_max, -np.min(rotor, axis=-1)
    centred = 0.5 * (f_max - np.max(rotor, axis=-1) - np.min(rotor, axis=-1))
    shift = np.where(over > 0.0, -np.minimum(over, -under), np.minimum(under, -over))
    shift = np.where((over <= 0.0) & (under <= 0.0), 0.0, shift)
    shift = np.where((over > 0.0) & (under > 0.0), centred, shift)
    return collective, torque, np.clip((rotor + shift[..., None]) / f_max, 0.0, 1.0)


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], axis=1)


# --- the tests -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("cfg", [SBCConfig(), SBCConfig(class_k_gain=1.0, obstacle_margin_m=0.08, class_k_power=1)])
def test_rows_are_numpys_bit_for_bit(cfg):
    rng = np.random.default_rng(0)
    b, k, mo = 3000, cfg.neighbor_k, cfg.max_obstacles
    pos = rng.uniform([-4, -4, -0.2], [4, 4, 3.2], (b, 3))
    vel = rng.normal(0, 1.0, (b, 3))
    nbr_pos = pos[:, None, :] + rng.normal(0, 0.3, (b, k, 3)) * rng.choice([0.1, 1.0, 10.0], (b, k, 1))
    nbr_pos[::7, 0] = pos[::7]  # a neighbor on the drone itself (distance 0)
    nbr_vel = rng.normal(0, 1.0, (b, k, 3))
    nbr_mask = rng.random((b, k)) < 0.8
    obs_xy = pos[:, None, :2] + rng.normal(0, 1.0, (b, mo, 2))
    obs_r = rng.uniform(0.05, 0.5, (b, mo))
    obs_mask = rng.random((b, mo)) < 0.7
    room = rng.uniform([6, 6, 2.5], [9, 9, 3.5], (b, 3))
    with np.errstate(all="ignore"):
        want = ref_all_rows(pos, vel, nbr_pos, nbr_vel, nbr_mask, obs_xy, obs_r, obs_mask, room, cfg)
        got = all_rows(pos, vel, nbr_pos, nbr_vel, nbr_mask, obs_xy, obs_r, obs_mask, room, cfg)
    for name, w, g in zip(("G", "b", "h", "active"), want, got, strict=True):
        assert same_bits(w, g), f"{name}: {np.count_nonzero(w != g)} of {w.size} differ"
    assert got[3].dtype == bool


def test_nearest_obstacles_and_tof_view_are_numpys_bit_for_bit():
    rng = np.random.default_rng(1)
    cfg = SBCConfig()
    w, n, o = 20, 8, 30
    grid = np.stack(np.meshgrid(np.arange(-2.5, 3.0, 1.0), np.arange(-2.5, 3.0, 1.0)), -1).reshape(-1, 2)
    obs_xy = np.broadcast_to(grid[:o], (w, o, 2)).copy()
    obs_xy[10:] += rng.normal(0, 0.2, (10, o, 2))
    obs_r = np.where(np.arange(w)[:, None] < 10, 0.2, rng.uniform(0.1, 0.4, (w, o)))  # equal distances in worlds 0-9
    obs_mask = rng.random((w, o)) < 0.8
    pos = np.concatenate([rng.uniform(-3, 3, (w, n, 2)), rng.uniform(0, 3, (w, n, 1))], -1)
    pos[:5, :4, :2] = np.round(pos[:5, :4, :2])  # on grid points: ties
    want = ref_nearest_obstacles(pos, obs_xy, obs_r, obs_mask, cfg)
    got = nearest_obstacles(pos, obs_xy, obs_r, obs_mask, cfg)
    for name, a, b in zip(("xy", "r", "mask"), want, got, strict=True):
        assert same_bits(a, b), name
    yaw = rng.uniform(-4, 4, (w, n))
    assert same_bits(ref_tof_view(pos, yaw, *want), in_tof_view(pos, yaw, *got))
    few = nearest_obstacles(pos, obs_xy[:, :3], obs_r[:, :3], obs_mask[:, :3], cfg)  # fewer than max_obstacles
    assert np.all(few[0][:, :, 3:] == 1e3) and not few[2][:, :, 3:].any()


def test_attitude_kernels_are_numpys_bit_for_bit():
    rng = np.random.default_rng(2)
    n = 4000
    acc = rng.normal(0, 4.0, (n, 3)) * rng.choice([0.1, 1.0, 5.0], (n, 1))  # the tilt and free-fall limits too
    acc[::9, :2] = 0.0  # thrust straight up
    yaw = rng.uniform(-4, 4, n)
    rot = random_rotations(rng, n)
    omega = rng.normal(0, 3.0, (n, 3)) * rng.choice([0.1, 1.0, 20.0], (n, 1))  # mixer saturation both ways
    omega_des, vel = rng.normal(0, 1.0, (n, 3)), rng.normal(0, 1.0, (n, 3))
    collective, torque, thrust = ref_thrusts(acc, yaw, rot, omega, omega_des, vel)
    got_c, got_t = geometric_wrench(acc, yaw, rot, omega, omega_des, vel_mps=vel)
    assert same_bits(collective, got_c) and same_bits(torque, got_t)
    assert same_bits(thrust, acceleration_to_thrusts(acc, yaw, rot, omega, omega_des, vel_mps=vel))
    assert same_bits(thrust, wrench_to_normalized(got_c, got_t))
    assert 0.0 < np.mean(thrust == 1.0) < 0.5 and 0.0 < np.mean(thrust == 0.0) < 0.5  # saturation was exercised
    # leading dimensions broadcast: (W, N) with one rotation
    u = acceleration_to_thrusts(acc[:6].reshape(2, 3, 3), yaw[:6].reshape(2, 3), rot[0], omega[:6].reshape(2, 3, 3))
    assert u.shape == (2, 3, 4)
    _, _, want = ref_thrusts(acc[:6], yaw[:6], np.broadcast_to(rot[0], (6, 3, 3)), omega[:6], np.zeros((6, 3)),
                             np.zeros((6, 3)))
    np.testing.assert_allclose(u.reshape(6, 4), want, atol=1e-12)


def test_active_set_solves_every_problem_as_the_screen_would():
    """ActiveSetQP hands every problem to the kernel; problems whose clipped a_des meets every row come back as
    that point (what the screen before it returned), the others as the kernel solves them alone."""
    rng = np.random.default_rng(3)
    b, m = 2000, 10
    g = rng.normal(size=(b, m, 3))
    g /= np.linalg.norm(g, axis=2, keepdims=True)
    rhs = rng.normal(0.5, 1.5, (b, m))
    active = rng.random((b, m)) < 0.5
    a_des = rng.normal(0, 2.0, (b, 3))
    x, feasible = ActiveSetQP(b, m, 2.0).solve(a_des, g, rhs, active)
    clipped = np.clip(a_des, -2.0, 2.0)
    easy = ~np.any(active & (np.einsum("bmi,bi->bm", g, clipped) - rhs > 0.0), axis=1)
    assert 0.1 < easy.mean() < 0.9
    assert same_bits(x[easy], clipped[easy]) and feasible[easy].all()
    hard = np.flatnonzero(~easy)
    xh, status, _, _ = solve_active_set(a_des[hard], g[hard], rhs[hard], active[hard], 2.0)
    assert same_bits(x[hard], xh) and np.array_equal(feasible[hard], status == OPTIMAL)


def test_libm_power_and_arctan2_are_maths_elementwise():
    from learn_hil.native.libm import arctan2, power

    rng = np.random.default_rng(5)
    x, y = rng.uniform(0.0, 4.0, (300, 1)), rng.normal(0, 2.0, (1, 40))
    assert same_bits(power(x, np.arange(8)), libm(math.pow, x, np.arange(8.0)))
    assert same_bits(power(x, y), libm(math.pow, x, y))
    assert same_bits(power(2.5, -np.arange(8)), libm(math.pow, 2.5, -np.arange(8.0)))
    assert same_bits(arctan2(y, x), libm(math.atan2, y, x))
    assert power(np.float64(3.0), 2).shape == ()
