"""Physics of the simulator: hover, free fall, yaw torque, SO(3), ToF, collisions, seeding."""

from __future__ import annotations

import numpy as np
import pytest

from learn_hil.mission import Cylinder, Drone, Mission, World
from learn_hil.onboard import layout
from learn_hil.sim import tof
from learn_hil.sim.dynamics import Dynamics, RigidBodyState, quat_xyzw_to_rotation, rotation_to_quat_xyzw
from learn_hil.sim.params import CF21, MIXER, MIXER_INV, hover_thrust_normalized, wrench_to_thrusts
from learn_hil.sim.simulator import Simulator


def _mission(starts, goals, obstacles=(), room=(8.0, 8.0, 3.0)) -> Mission:
    fleet = tuple(Drone(id=i, name=f"cf{i}", uri=None, start_m=(s[0], s[1], 0.0), start_yaw_rad=0.0,
                        waypoints_m=(tuple(g),)) for i, (s, g) in enumerate(zip(starts, goals, strict=True)))
    return Mission(name="t", fleet=fleet, world=World(room_size_m=room, obstacles=tuple(obstacles)))


def test_hover_thrust_equals_weight():
    u = hover_thrust_normalized()
    assert 4 * u * CF21.max_rotor_thrust_n == pytest.approx(CF21.weight_n, rel=1e-12)
    assert CF21.max_rotor_thrust_n == pytest.approx(0.2272, abs=2e-4)
    st = RigidBodyState.hovering(np.array([[0.0, 0.0, 1.0]]), np.zeros(1))
    dyn = Dynamics()
    sq = np.full((1, 4), np.sqrt(u))
    for _ in range(400):
        dyn.integrate(st, sq, None)
    assert np.abs(st.pos[0] - [0, 0, 1]).max() < 1e-9
    assert np.abs(st.vel).max() < 1e-9


def test_free_fall_matches_gravity_with_drag():
    st = RigidBodyState.hovering(np.array([[0.0, 0.0, 2.0]]), np.zeros(1))
    st.motor_sqrt[:] = 0.0
    dyn = Dynamics(dt_s=0.001)
    for _ in range(500):
        dyn.integrate(st, np.zeros((1, 4)), None)
    c = CF21.drag_coeff_kgps / CF21.mass_kg
    t = 0.5
    vz = -CF21.gravity_mps2 / c * (1 - np.exp(-c * t))  # linear drag solution
    assert st.vel[0, 2] == pytest.approx(vz, rel=2e-3)
    g = CF21.gravity_mps2
    assert st.pos[0, 2] == pytest.approx(2.0 - g / c * t + g / c**2 * (1 - np.exp(-c * t)), abs=3e-3)
    assert st.pos[0, 2] > 2.0 - 0.5 * g * t**2  # drag slows the fall
    assert np.abs(st.vel[0, :2]).max() == 0.0


def test_mixer_inverse_and_signs():
    assert np.allclose(MIXER @ MIXER_INV, np.eye(4))
    f = wrench_to_thrusts(np.array([CF21.weight_n, 0.0, 0.0, 1e-4]))
    assert np.allclose(MIXER @ f, [CF21.weight_n, 0, 0, 1e-4])
    assert f[1] > f[0] and f[3] > f[2]  # +yaw: clockwise rotors m2, m4 spin up
    f = wrench_to_thrusts(np.array([CF21.weight_n, 1e-4, 0.0, 0.0]))
    assert f[2] > f[1] and f[3] > f[0]  # +roll: left motors up


def test_pure_yaw_torque_changes_only_yaw_rate():
    st = RigidBodyState.hovering(np.array([[0.0, 0.0, 1.0]]), np.zeros(1))
    dyn = Dynamics()
    f = wrench_to_thrusts(np.array([CF21.weight_n, 0.0, 0.0, 2e-4]))
    sq = np.sqrt(f / CF21.max_rotor_thrust_n)[None]
    st.motor_sqrt[:] = sq
    for _ in range(100):
        dyn.integrate(st, sq, None)
    assert st.omega[0, 2] == pytest.approx(2e-4 / CF21.inertia_kgm2[2] * 0.5, rel=1e-6)
    assert np.abs(st.omega[0, :2]).max() < 1e-12
    assert np.abs(st.pos[0] - [0, 0, 1]).max() < 1e-9
    assert abs(st.rot[0, 2, 2] - 1.0) < 1e-12


def test_rotation_stays_orthonormal_over_1e5_steps():
    rng = np.random.default_rng(3)
    m = 16  # 16 drones, each integrated for 1e5 steps while tumbling at up to the rate clip
    st = RigidBodyState.hovering(np.zeros((m, 3)), rng.uniform(-3, 3, m))
    dyn = Dynamics()
    sq = np.sqrt(rng.uniform(0.0, 1.0, size=(m, 4)))
    for k in range(100_000):
        if k % 5000 == 0:
            sq = np.sqrt(rng.uniform(0.0, 1.0, size=(m, 4)))
        dyn.integrate(st, sq, rng)
        st.pos[:] = 0.0
        st.vel[:] = 0.0
    assert np.abs(st.omega).max() > 1.0  # it did rotate
    err = np.abs(np.swapaxes(st.rot, 1, 2) @ st.rot - np.eye(3)).max()
    assert err < 1e-12
    assert np.allclose(np.linalg.det(st.rot), 1.0)


def test_quaternion_round_trip():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(100, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q *= np.sign(q[:, 3:4])
    assert np.allclose(rotation_to_quat_xyzw(quat_xyzw_to_rotation(q)), q, atol=1e-9)


@pytest.mark.parametrize("sensor,zone", [(0, 3), (1, 5), (2, 0), (3, 7)])
def test_tof_cylinder_at_known_bearing(sensor, zone):
    yaw_body = 0.4
    bearing = yaw_body + layout.TOF_SENSOR_YAW_RAD[sensor] + layout.TOF_ZONE_OFFSET_RAD[zone]
    dist, r = 1.2, 0.2
    centre = np.array([np.cos(bearing), np.sin(bearing)]) * (dist + r)
    ranges = tof.cast_rays(np.zeros((1, 2)), np.array([yaw_body]), centre[None, None], np.array([[r]]),
                           np.array([[True]]), np.array([[10.0, 10.0]]))
    k = 8 * sensor + zone
    assert ranges[0, k] == pytest.approx(dist, abs=1e-9)
    far = np.abs(np.arange(32) - k) > 2
    far &= np.abs(np.arange(32) - k) < 30
    assert np.all(ranges[0, far] == layout.TOF_MAX_RANGE_M)


def test_tof_wall_reads_correctly():
    # room 4 x 4: wall at x = +2; drone at x = 0.8, yaw 0 -> front rays read 1.2 / cos(offset)
    ranges = tof.cast_rays(np.array([[0.8, 0.0]]), np.zeros(1), np.zeros((1, 0, 2)), np.zeros((1, 0)),
                           np.zeros((1, 0), bool), np.array([[2.0, 2.0]]))
    expected = 1.2 / np.cos(layout.TOF_ZONE_OFFSET_RAD)
    assert np.allclose(ranges[0, :8], expected)
    assert np.all(ranges[0, 8:] == 2.0)  # left/right walls at 2 m, back wall at 2.8 m -> clipped
    mm = tof.quantize_mm(ranges)
    assert mm.dtype == np.int16 and mm[0, 3] == round(1000 * expected[3])


def test_simulator_tof_sees_mission_cylinder_and_holds_at_15hz():
    m = _mission([(0.0, 0.0)], [(0.0, 0.0, 0.8)], obstacles=[Cylinder(1.0, 0.0, 0.25)])
    sim = Simulator(m, seed=1, noise=False)
    front = sim.tof_mm[0, 0, 3:5]
    assert np.all(np.abs(front - 750) <= 6)  # zones 3, 4 look 2.8 deg off the axis
    u = np.full((1, 1, 4), hover_thrust_normalized())
    new = []
    for _ in range(100):
        sim.step(u)
        new.append(bool(sim.tof_new[0, 0]))
    assert sum(new) == 15  # 1 s at 15 Hz


def test_quad_quad_collision_at_exactly_two_arms():
    d = 2 * CF21.arm_m
    for gap, hit in ((d + 1e-4, False), (d, True)):
        m = _mission([(0.0, 0.0), (gap, 0.0)], [(0.0, 0.0, 1.0), (gap, 0.0, 1.0)])
        sim = Simulator(m, seed=0, noise=False, tof=False)
        sim.contacts.apply(sim.state, sim.rng, sim.control_dt_s)
        assert bool(sim.qq_collisions[0, 0]) == hit and bool(sim.qq_collisions[0, 1]) == hit
        assert sim.contacts.qq_pair_collisions[0, 0, 1] == int(hit)


def test_head_on_collision_reflects_and_spins():
    m = _mission([(-0.2, 0.0), (0.2, 0.0)], [(-0.2, 0.0, 1.0), (0.2, 0.0, 1.0)])
    sim = Simulator(m, seed=0, noise=False, tof=False)
    sim.state.vel[:] = [[1.0, 0, 0], [-1.0, 0, 0]]
    u = np.full((1, 2, 4), hover_thrust_normalized())
    for _ in range(30):
        sim.step(u)
        if sim.qq_collisions.any():
            break
    assert sim.qq_collisions[0].tolist() == [1, 1]
    assert sim.vel[0, 0, 0] < 0 < sim.vel[0, 1, 0]
    assert np.all(np.linalg.norm(sim.vel[0], axis=1) < 0.95)
    assert np.all(np.linalg.norm(sim.omega[0], axis=1) > 20)
    assert sim.collided.all()


def test_obstacle_collision_counts_and_pushes_out():
    m = _mission([(0.0, 0.0)], [(0.0, 0.0, 1.0)], obstacles=[Cylinder(0.4, 0.0, 0.2)])
    sim = Simulator(m, seed=0, noise=False, tof=False)
    sim.state.vel[:] = [[1.0, 0, 0]]
    u = np.full((1, 1, 4), hover_thrust_normalized())
    for _ in range(40):
        sim.step(u)
    assert sim.qo_collisions[0, 0] == 1
    assert np.hypot(sim.pos[0, 0, 0] - 0.4, sim.pos[0, 0, 1]) >= 0.2 + CF21.arm_m - 1e-9


def test_floor_is_a_crash():
    m = _mission([(0.0, 0.0)], [(0.0, 0.0, 0.5)])
    sim = Simulator(m, seed=0, noise=False, tof=False)
    for _ in range(60):
        sim.step(np.zeros((1, 1, 4)))
    assert sim.contacts.crashed[0, 0] and sim.pos[0, 0, 2] == 0.0 and sim.collided[0, 0]


def test_same_seed_same_run():
    from learn_hil.sim.world import make_scenario

    m = make_scenario("swap-goal", 4, seed=2)

    def run(seed):
        sim = Simulator([m, m], seed=seed)
        rng = np.random.default_rng(5)
        for _ in range(50):
            sim.step(hover_thrust_normalized() + 0.01 * rng.standard_normal((2, 4, 4)))
        return sim.pos.copy(), sim.tof_mm.copy(), sim.neighbor_obs.copy()

    a, b, c = run(7), run(7), run(8)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    assert not np.array_equal(a[0], c[0])


def test_wall_and_ceiling_bounce_back_inside_slower_and_spinning():
    m = _mission([(0.0, 0.0), (1.0, 0.0)], [(0.0, 0.0, 1.0), (1.0, 0.0, 1.0)])
    sim = Simulator(m, seed=3, noise=False, tof=False)
    half_x = sim.room_size_m[0, 0] / 2 - CF21.arm_m
    ceiling = sim.room_size_m[0, 2] - CF21.arm_m
    sim.state.pos[:] = [[half_x + 0.01, 0.0, 1.0], [1.0, 0.0, ceiling + 0.01]]
    sim.state.vel[:] = [[1.0, 0.3, 0.0], [0.0, 0.0, 1.0]]
    sim.contacts.apply(sim.state, sim.rng, sim.control_dt_s)
    assert sim.contacts.wall_collisions[0].tolist() == [1, 1]
    assert sim.pos[0, 0, 0] == half_x and sim.pos[0, 1, 2] == ceiling  # put back on the box
    assert sim.vel[0, 0, 0] < 0 < sim.vel[0, 0, 1] and sim.vel[0, 1, 2] < 0  # outward part reversed
    ratio = np.linalg.norm(sim.vel[0], axis=1) / np.array([np.hypot(1.0, 0.3), 1.0])
    assert np.all((ratio >= 0.2) & (ratio <= 0.8))  # speed x U[0.2, 0.8]
    spin = np.linalg.norm(sim.omega[0], axis=1)
    assert np.all((spin >= np.pi / 2 - 1e-9) & (spin <= np.pi + 1e-9))
    sim.contacts.apply(sim.state, sim.rng, sim.control_dt_s)  # still touching: not a new event
    assert sim.contacts.wall_collisions[0].tolist() == [1, 1] and sim.collided[0].all()
    assert not sim.contacts.crashed[0].any()


def test_bench_sim_reports_rows_ratios_and_goals():
    from learn_hil.sim.bench import run_bench

    out = run_bench(control_steps=20, repeats=1)
    assert [(r["worlds"], r["drones"]) for r in out["rows"]] == [(1, 1), (1, 8), (1, 24), (64, 8)]
    for r in out["rows"]:
        assert r["physics_steps_per_s"] > 0 and r["loop_physics_steps_per_s"] > 0
        assert r["speedup_vs_loop"] == pytest.approx(r["physics_steps_per_s"] / r["loop_physics_steps_per_s"])
        assert r["world_rtf"] == pytest.approx(r["worlds"] * r["rtf"])
    assert len(out["goals"]) == 2 and all(isinstance(v, bool) for v in out["goals"].values())
