"""THE observation builder on hand-made inputs; ToF conversion and filter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from learn_hil.errors import PolicyError
from learn_hil.onboard import layout
from learn_hil.onboard.observation import (
    build_observation,
    build_observation_torch,
    filter_tof,
    quat_to_rotation,
    self_observation,
    tof_mm_to_m,
)


def yaw_quat(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def make_state(p=(0, 0, 0), v=(0, 0, 0), q=(0, 0, 0, 1), w=(0, 0, 0)) -> np.ndarray:
    return np.array([*p, *v, *q, *w], np.float64)


def make_goal(p=(0, 0, 0), v=(0, 0, 0), a=(0, 0, 0), w=(0, 0, 0), yaw=0.0) -> np.ndarray:
    return np.array([*p, *v, *a, *w, yaw], np.float64)


NBR = np.arange(12, dtype=np.float32) * 0.1
TOF = np.linspace(-0.5, 3.0, 32).astype(np.float32)


def test_layout_and_goal_relative_parts():
    state = make_state(p=(1, 2, 1.5), v=(0.5, -0.5, 0.1), w=(0.1, 0.2, 0.3))
    goal = make_goal(p=(0.5, 2.5, 1), v=(0.5, 0.5, 0), a=(9, 9, 9), w=(0.1, 0.0, -0.3))
    obs = build_observation(state, goal, NBR, TOF)
    assert obs.shape == (62,) and obs.dtype == np.float32
    np.testing.assert_allclose(obs[0:3], [0.5, -0.5, 0.5], atol=1e-6)  # norm 0.87 m: under the cap
    np.testing.assert_allclose(obs[3:6], [0.0, -1.0, 0.1], atol=1e-6)
    np.testing.assert_allclose(obs[6:15], np.zeros(9), atol=1e-7)  # identity vs yaw 0
    np.testing.assert_allclose(obs[15:18], [0.0, 0.2, 0.6], atol=1e-6)
    np.testing.assert_array_equal(obs[layout.NEIGHBOR_SLICE], NBR)  # passed through
    np.testing.assert_allclose(obs[layout.TOF_SLICE], np.clip(TOF, 0, 2.0))
    assert obs[layout.TOF_SLICE].min() == 0.0 and obs[layout.TOF_SLICE].max() == 2.0


@pytest.mark.parametrize("dp", [(3.0, -4.0, 0.0), (0.0, 0.0, -1.5), (1.0, 1.0, 1.0)])
def test_long_position_error_is_capped_with_its_direction_kept(dp):
    goal = make_goal(p=(0.2, -0.1, 1.0))
    state = make_state(p=np.add(goal[:3], dp))
    obs = build_observation(state, goal, NBR, TOF)
    dp = np.asarray(dp)
    assert np.linalg.norm(obs[0:3]) == pytest.approx(layout.GOAL_POS_ERROR_CLIP_M, rel=1e-6)
    np.testing.assert_allclose(obs[0:3], dp / np.linalg.norm(dp) * layout.GOAL_POS_ERROR_CLIP_M, atol=1e-6)
    # just under the cap: unchanged
    short = dp / np.linalg.norm(dp) * 0.99 * layout.GOAL_POS_ERROR_CLIP_M
    obs = build_observation(make_state(p=np.add(goal[:3], short)), goal, NBR, TOF)
    np.testing.assert_allclose(obs[0:3], short, atol=1e-6)


def test_identity_attitude_against_goal_yaw_of_90_degrees():
    obs = build_observation(make_state(), make_goal(yaw=math.pi / 2), NBR, TOF)
    # R = I seen in the heading frame of yaw 90: Rz(-90) = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]; minus I row-major
    np.testing.assert_allclose(obs[6:15], [-1, 1, 0, -1, -1, 0, 0, 0, 0], atol=1e-6)


@pytest.mark.parametrize("yaw", [0.3, -2.0, math.pi, 3.5])
def test_matching_yaw_gives_zero_rotation_error(yaw):
    obs = build_observation(make_state(q=yaw_quat(yaw)), make_goal(yaw=yaw), NBR, TOF)
    np.testing.assert_allclose(obs[6:15], np.zeros(9), atol=2e-6)


def test_yaw_offset_rotation_error():
    yaw, yaw_goal = 0.4, -0.2
    obs = build_observation(make_state(q=yaw_quat(yaw)), make_goal(yaw=yaw_goal), NBR, TOF)

    def rz(t):
        return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])

    np.testing.assert_allclose(obs[6:15], (rz(yaw - yaw_goal) - np.eye(3)).reshape(-1), atol=2e-6)


def _turn(u, t):
    c, s = math.cos(t), math.sin(t)
    u = np.array(u, np.float64)
    return np.stack([c * u[..., 0] - s * u[..., 1], s * u[..., 0] + c * u[..., 1], u[..., 2]], axis=-1)


def _quat_mul(a, b):  # xyzw
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz], axis=-1)


@pytest.mark.parametrize("turn_rad", [0.7, math.pi / 2, -2.4, math.pi])
def test_a_scene_turned_about_z_with_the_goal_yaw_gives_the_same_observation(turn_rad):
    # the heading frame: a drone flying the scene turned by t with goal yaw + t sees what it saw before
    rng = np.random.default_rng(7)
    n = 50
    state = np.concatenate([rng.normal(0, 1, (n, 6)), rng.normal(size=(n, 4)), rng.normal(0, 1, (n, 3))], axis=1)
    goal = np.concatenate([rng.normal(0, 1, (n, 12)), rng.uniform(-3, 3, (n, 1))], axis=1)
    turned_state, turned_goal = state.copy(), goal.copy()
    for a in (0, 3):
        turned_state[:, a:a + 3] = _turn(state[:, a:a + 3], turn_rad)
        turned_goal[:, a:a + 3] = _turn(goal[:, a:a + 3], turn_rad)
    turned_state[:, 6:10] = _quat_mul(np.array([0, 0, math.sin(turn_rad / 2), math.cos(turn_rad / 2)]), state[:, 6:10])
    turned_goal[:, 12] += turn_rad
    before = self_observation(state, goal)
    after = self_observation(turned_state, turned_goal)
    np.testing.assert_allclose(after, before, atol=1e-5)
    world = self_observation(turned_state, np.concatenate([turned_goal[:, :12], goal[:, 12:]], axis=1))
    assert np.abs(world[:, 0:2] - before[:, 0:2]).max() > 0.1  # without the goal's turn the view differs


def test_at_goal_yaw_zero_the_observation_is_the_world_frame_bit_for_bit():
    rng = np.random.default_rng(8)
    state = rng.normal(size=(200, 13)).astype(np.float32)
    goal = rng.normal(size=(200, 13)).astype(np.float32)
    goal[:, 12] = 0.0
    obs = self_observation(state, goal)
    d = state[:, 0:3] - goal[:, 0:3]
    n = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    scale = np.where(n > 1.0, np.float32(1.0) / np.where(n > 1.0, n, 1), np.float32(1.0))
    np.testing.assert_array_equal(obs[:, 0:3], d * scale[:, None])
    np.testing.assert_array_equal(obs[:, 3:6], state[:, 3:6] - goal[:, 3:6])
    r = quat_to_rotation(state[:, 6:10]).reshape(-1, 9)
    np.testing.assert_array_equal(obs[:, 6:15], r - np.eye(3, dtype=np.float32).reshape(9))


def test_the_neighbor_table_turns_dp_and_dv_into_the_heading_frame():
    from learn_hil.onboard.neighbors import NeighborTable

    rng = np.random.default_rng(9)
    b, s = 40, 5
    self_pos, self_vel = rng.normal(0, 2, (b, 3)), rng.normal(0, 0.5, (b, 3))  # inside the clips
    table = NeighborTable(b, np.arange(s))
    table.pos[:] = rng.normal(0, 2, (b, s, 3))
    table.vel[:] = rng.normal(0, 0.5, (b, s, 3))
    table.valid[:] = rng.random((b, s)) < 0.5
    heading = rng.uniform(-3, 3, b)
    world, count = table.observation(self_pos, self_vel)
    zero, _ = table.observation(self_pos, self_vel, heading_rad=np.zeros(b))
    np.testing.assert_array_equal(zero, world)  # heading 0: the world axes, bit for bit
    turned, count_t = table.observation(self_pos, self_vel, heading_rad=heading)
    np.testing.assert_array_equal(count_t, count)  # the selection is the same
    for k in range(layout.NEIGHBOR_K):
        real = k < count
        for part in (0, 3):
            a = 6 * k + part
            want = np.stack([_turn(world[i, a:a + 3], -heading[i]) for i in range(b)])
            np.testing.assert_allclose(turned[real, a:a + 3], want[real], atol=1e-5)
            np.testing.assert_array_equal(turned[~real, a:a + 3], world[~real, a:a + 3])  # placeholders stay


def test_rotation_matches_scipy_and_normalises_the_quaternion():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(1)
    q = rng.normal(size=(20, 4))
    q_unit = q / np.linalg.norm(q, axis=1, keepdims=True)
    expected = Rotation.from_quat(q_unit).as_matrix()  # scipy uses xyzw too
    np.testing.assert_allclose(quat_to_rotation(q * 3.7), expected, atol=2e-6)
    np.testing.assert_allclose(quat_to_rotation(np.zeros(4)), np.eye(3))  # degenerate -> identity


def test_vectorised_over_leading_dims_equals_per_element():
    rng = np.random.default_rng(2)
    w, n = 3, 4
    state = rng.normal(size=(w, n, 13))
    goal = rng.normal(size=(w, n, 13))
    nbr = rng.normal(size=(w, n, 12))
    tof = rng.uniform(-1, 3, size=(w, n, 32))
    batch = build_observation(state, goal, nbr, tof)
    assert batch.shape == (w, n, 62) and batch.dtype == np.float32
    for i in range(w):
        for j in range(n):
            np.testing.assert_array_equal(batch[i, j], build_observation(state[i, j], goal[i, j], nbr[i, j], tof[i, j]))
    np.testing.assert_array_equal(self_observation(state, goal), batch[..., :18])


def test_broadcasts_a_shared_goal():
    rng = np.random.default_rng(3)
    state = rng.normal(size=(5, 13))
    goal = rng.normal(size=13)
    out = build_observation(state, goal, np.zeros(12), np.ones(32))
    assert out.shape == (5, 62)
    np.testing.assert_array_equal(out[2], build_observation(state[2], goal, np.zeros(12), np.ones(32)))


def test_torch_variant_equals_numpy():
    import torch

    rng = np.random.default_rng(4)
    args = [rng.normal(size=(6, d)) for d in (13, 13, 12, 32)]
    out_np = build_observation(*args)
    out_t = build_observation_torch(*[torch.as_tensor(a) for a in args])
    assert out_t.dtype == torch.float32
    np.testing.assert_allclose(out_t.numpy(), out_np, atol=1e-6)


def test_bad_shapes_name_the_argument():
    with pytest.raises(PolicyError, match="goal13"):
        build_observation(make_state(), np.zeros(12), NBR, TOF)
    with pytest.raises(PolicyError, match="tof_m32"):
        build_observation(make_state(), make_goal(), NBR, np.zeros(31))


def test_tof_mm_to_m_invalid_zones_and_clipping():
    mm = np.array([0, 150, 1999, 2000, 4000, -5, 700, 800] * 4, dtype=np.int16)
    status = np.array([5, 9, 5, 5, 5, 5, 0, 255] * 4)
    m = tof_mm_to_m(mm, status)
    assert m.dtype == np.float32 and m.shape == (32,)
    np.testing.assert_allclose(m[:8], [0.0, 0.15, 1.999, 2.0, 2.0, 0.0, 2.0, 2.0], atol=1e-7)
    np.testing.assert_allclose(tof_mm_to_m(mm)[6:8], [0.7, 0.8], atol=1e-7)  # no status: all valid
    frames = np.stack([mm, mm])
    assert tof_mm_to_m(frames, np.stack([status, status])).shape == (2, 32)


def test_filter_tof():
    prev = np.full(32, 1.0, np.float32)
    new = np.full(32, 2.0, np.float32)
    np.testing.assert_array_equal(filter_tof(prev, new, 1.0), new)  # alpha 1 = off
    np.testing.assert_allclose(filter_tof(prev, new, 0.25), np.full(32, 1.25))
    np.testing.assert_array_equal(filter_tof(None, new, 0.25), new)  # first frame
    with pytest.raises(PolicyError, match="alpha"):
        filter_tof(prev, new, 0.0)
