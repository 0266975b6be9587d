"""The fused / bulk code paths of the simulator equal the plain step-by-step equations (no timing)."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.onboard.neighbors import neighbor_observation, rows_any
from learn_hil.sim import tof
from learn_hil.sim.dynamics import Dynamics, OUThrustNoise, RigidBodyState, rodrigues, rotation_to_quat_xyzw
from learn_hil.sim.params import CF21, mixer_matrix


def _reference_step(st: dict, sqrt_cmd: np.ndarray, factor: np.ndarray, dt: float) -> None:
    """One physics step of the module docstring's equations, one drone, plain numpy vectors."""
    p = CF21
    st["s"] = st["s"] + (sqrt_cmd - st["s"]) * (dt / p.motor_tau_s)
    f = p.max_rotor_thrust_n * st["s"] ** 2 * factor
    wrench = mixer_matrix(p) @ f
    acc = st["rot"][:, 2] * wrench[0] / p.mass_kg - p.drag_coeff_kgps / p.mass_kg * st["vel"]
    acc[2] -= p.gravity_mps2
    st["vel"] = st["vel"] + dt * acc
    st["pos"] = st["pos"] + dt * st["vel"]
    j = np.array(p.inertia_kgm2)
    w = st["omega"] + dt * (wrench[1:] - np.cross(st["omega"], j * st["omega"])) / j
    st["omega"] = np.clip(w, -p.max_body_rate_radps, p.max_body_rate_radps)
    st["rot"] = st["rot"] @ rodrigues((st["omega"] * dt)[None])[0]


@pytest.mark.parametrize("n_steps", [1, 2, 3])
def test_fused_substeps_equal_step_by_step_equations(n_steps):
    rng = np.random.default_rng(4)
    m = 6
    st = RigidBodyState.hovering(rng.normal(size=(m, 3)), rng.uniform(-3, 3, m))
    st.omega[:] = rng.normal(size=(m, 3)) * 8.0
    st.vel[:] = rng.normal(size=(m, 3))
    ref = [{"pos": st.pos[i].copy(), "vel": st.vel[i].copy(), "rot": st.rot[i].copy(),
            "omega": st.omega[i].copy(), "s": st.motor_sqrt[i].copy()} for i in range(m)]
    dyn = Dynamics(reortho_every=0)
    for _ in range(20):
        sq = np.sqrt(rng.uniform(0.0, 1.0, size=(m, 4)))
        factor = 1.0 + 0.01 * rng.standard_normal((n_steps, m, 4))
        dyn.advance(st, sq, n_steps, factor)
        for i, r in enumerate(ref):
            for k in range(n_steps):
                _reference_step(r, sq[i], factor[k, i], dyn.dt_s)
    for i, r in enumerate(ref):
        assert np.allclose(st.pos[i], r["pos"], atol=1e-10)
        assert np.allclose(st.vel[i], r["vel"], atol=1e-9)
        assert np.allclose(st.omega[i], r["omega"], atol=1e-8)
        assert np.allclose(st.rot[i], r["rot"], atol=1e-9)
    assert np.allclose(st.thrust_n[0], CF21.max_rotor_thrust_n * ref[0]["s"] ** 2 * factor[-1, 0])


def test_bulk_ou_thrust_noise_statistics_and_state():
    dyn = Dynamics()
    st = RigidBodyState.hovering(np.zeros((200, 3)), np.zeros(200))
    ou = OUThrustNoise(dyn, np.random.default_rng(0), block_steps=64)
    rows = np.concatenate([ou.take(st, 2) for _ in range(600)])  # 1200 steps, several blocks
    assert np.array_equal(st.thrust_noise + 1.0, rows[-1])
    n = rows[200:] - 1.0  # past the start-up from zero
    assert n.std() == pytest.approx(CF21.thrust_noise_ratio, rel=0.05)
    lag1 = np.mean(n[1:] * n[:-1]) / np.mean(n * n)
    assert lag1 == pytest.approx(dyn.noise_a, abs=0.02)
    st.thrust_noise = np.full_like(st.thrust_noise, 0.5)  # replaced from outside: restart from it
    assert np.allclose(ou.take(st, 1)[0] - 1.0, 0.5 * dyn.noise_a, atol=0.1)


def test_cast_rays_matches_ray_marching():
    rng = np.random.default_rng(1)
    b, o = 40, 6
    origin = rng.uniform(-2.5, 2.5, (b, 2))
    yaw = rng.uniform(-np.pi, np.pi, b)
    centres = rng.uniform(-3.0, 3.0, (b, o, 2))
    radii = rng.uniform(0.1, 0.4, (b, o))
    mask = rng.random((b, o)) < 0.7
    half = np.full((b, 2), 3.0)
    got = tof.cast_rays(origin, yaw, centres, radii, mask, half)
    ang = yaw[:, None] + tof.RAY_YAW_BODY_RAD
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)  # (B, 32, 2)
    t = np.linspace(0.0, 2.0, 2001)
    pts = origin[:, None, None, :] + t[None, None, :, None] * d[:, :, None, :]  # (B, 32, T, 2)
    blocked = (np.abs(pts) > half[:, None, None, :]).any(-1)
    for k in range(o):
        dist = np.linalg.norm(pts - centres[:, None, None, k, :], axis=-1)
        blocked |= (dist <= radii[:, None, None, k]) & mask[:, None, None, k]
    first = np.where(blocked.any(-1), t[np.argmax(blocked, axis=-1)], 2.0)
    assert np.abs(got - first).max() <= 1.5e-3


def test_quaternion_matches_scipy():
    from scipy.spatial.transform import Rotation

    rot = Rotation.random(300, random_state=2)
    q = rotation_to_quat_xyzw(rot.as_matrix())
    ref = rot.as_quat()  # x, y, z, w
    ref *= np.sign(ref[:, 3:4])
    assert np.allclose(q, ref, atol=1e-12)
    assert rotation_to_quat_xyzw(np.eye(3)[None, None]).shape == (1, 1, 4)


def test_single_valid_neighbor_is_not_selected_twice():
    obs, count = neighbor_observation(np.zeros((1, 3)), np.zeros((1, 3)), np.array([[[1.0, 0, 0], [2.0, 0, 0]]]),
                                      np.zeros((1, 2, 3)), np.array([[True, False]]), np.arange(2))
    assert count[0] == 1
    assert np.allclose(obs[0, :3], [1, 0, 0]) and np.allclose(obs[0, 6:9], [5, 5, 5])


@pytest.mark.parametrize("s", [1, 2, 3, 8, 9])
def test_rows_any(s):
    m = np.random.default_rng(s).random((50, s)) < 0.1
    assert np.array_equal(rows_any(m), m.any(axis=1))
