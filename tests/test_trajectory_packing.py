"""Crazyflie trajectory memory formats: poly4d layout, compressed format, memory limits."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from learn_hil.errors import TrajectoryError
from learn_hil.trajectory import (
    TRAJECTORY_MEMORY_BYTES,
    check_fits,
    pack_compressed,
    pack_poly4d,
    plan_min_snap,
    unpack_compressed,
    unpack_poly4d,
)


def _traj(seed: int, n_waypoints: int):
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.normal(size=(n_waypoints, 3)), axis=0) * 0.5
    return plan_min_snap(pts, yaw_rad=np.cumsum(rng.normal(size=n_waypoints)) * 0.5)


def test_poly4d_layout_is_33_floats_with_duration_last():
    traj = _traj(0, 4)
    data = pack_poly4d(traj)
    assert len(data) == 132 * traj.n_pieces
    first = struct.unpack_from("<33f", data, 132)  # piece 1
    np.testing.assert_allclose(first[:8], traj.coeffs[1, 0], rtol=1e-6)  # x c0..c7
    np.testing.assert_allclose(first[24:32], traj.coeffs[1, 3], rtol=1e-6)  # yaw
    assert first[32] == pytest.approx(traj.durations_s[1], rel=1e-7)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 32))
def test_poly4d_round_trip_is_byte_exact(seed, n):
    data = pack_poly4d(_traj(seed, n))
    back = unpack_poly4d(data, n - 1)
    assert pack_poly4d(back) == data


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 40))
def test_compressed_round_trip_is_byte_exact_and_within_the_documented_bound(seed, n):
    traj = _traj(seed, n)
    data = pack_compressed(traj)
    back = unpack_compressed(data, traj.n_pieces)
    assert pack_compressed(back) == data
    t = np.linspace(0, traj.total_duration_s, 2000)
    err = np.abs(back.evaluate(t) - traj.evaluate(t))
    # the documented bound per axis: 1 mm / 0.1 deg (rounded control points, linear-format pieces)
    # + |rate| x 0.5 ms (end times rounded to the ms); the random walks here reach several m/s, so the
    # rate term uses the axis' peak rate
    rate_peak = np.abs(traj.derivatives(t, 1)[:, 1, :]).max(axis=0)  # m/s for x, y, z; rad/s for yaw
    assert np.all(err[:, :3].max(axis=0) <= 1e-3 + 0.5e-3 * rate_peak[:3] + 1e-6)
    assert err[:, 3].max() <= np.radians(0.1) + 0.5e-3 * rate_peak[3] + 1e-6
    assert abs(back.total_duration_s - traj.total_duration_s) <= 0.0005


def test_compressed_uses_constant_and_linear_formats_when_it_can():
    hover = plan_min_snap(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]))  # everything constant
    data = pack_compressed(hover)
    assert len(data) == 8 + 3
    assert struct.unpack_from("<hhhhBH", data) == (0, 0, 1000, 0, 0, int(round(hover.durations_s[0] * 1000)))
    planar = plan_min_snap(np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 0.0, 1.0]]))
    body = pack_compressed(planar)
    formats = body[8]
    assert formats & 0b11 == 3 and (formats >> 2) & 0b11 == 3 and (formats >> 4) & 0b11 == 0
    assert len(body) == 8 + 2 * (3 + 2 * 7 * 2)


def test_unpack_compressed_reads_cubic_segments():
    # start (0, 0, 1000 mm, 0); one 2 s segment: x cubic Bezier 0 -> 1000 mm, others constant.
    data = struct.pack("<hhhh", 0, 0, 1000, 0) + struct.pack("<BH", 0b10, 2000) + struct.pack("<3h", 0, 1000, 1000)
    traj = unpack_compressed(data, 1)
    assert traj.evaluate(0.0)[0] == pytest.approx(0.0)
    assert traj.evaluate(2.0)[0] == pytest.approx(1.0)
    assert traj.evaluate(1.0)[0] == pytest.approx(0.5)
    assert traj.evaluate(0.0, 1)[0] == pytest.approx(0.0)  # cps 0, 0: starts at rest
    assert traj.evaluate(1.0)[2] == pytest.approx(1.0)


def test_truncated_data_is_a_trajectory_error():
    data = pack_compressed(_traj(1, 5))
    with pytest.raises(TrajectoryError, match="ends"):
        unpack_compressed(data[:-3], 4)
    with pytest.raises(TrajectoryError, match="need"):
        unpack_poly4d(b"\0" * 200, 2)


def test_memory_limit_names_the_drone_the_size_and_what_fits():
    traj = _traj(2, 33)  # 32 pieces
    with pytest.raises(TrajectoryError) as err:
        check_fits(traj, "poly4d", drone="drone 7 (cf07)")
    msg = str(err.value)
    assert "drone 7 (cf07)" in msg and "4224 B" in msg and f"{TRAJECTORY_MEMORY_BYTES} B" in msg
    assert "at most 31 poly4d pieces" in msg and "compressed" in msg
    assert check_fits(traj, "compressed") < TRAJECTORY_MEMORY_BYTES
    assert check_fits(_traj(2, 32), "poly4d") == 31 * 132
