"""Trajectory memory formats of the Crazyflie high-level commander.

Uncompressed poly4d (`define_trajectory(..., type=0)`): per piece 33 little-endian float32,
x c0..c7, y c0..c7, z c0..c7, yaw c0..c7 (rad), then the duration (s): 132 bytes, so 31 pieces
fit the 4096-byte memory.

Compressed (type 1): an 8-byte start `<hhhh` (x, y, z in mm, yaw in 1/10 degree), then per
piece `<BH` (axis formats, 2 bits each from bit 0: x, y, z, yaw; 0 constant, 1 linear, 2 cubic
Bezier, 3 7th-degree Bezier; duration in ms) followed by the control points of each axis in the
order x, y, z, yaw, omitting the first (the previous piece's last point). Pieces use 3..59 bytes.

Approximation of the compressed format: control points are rounded to 1 mm (0.1 degree), so by
the convex-hull property of Bezier curves each piece's position is off by at most 0.5 mm
(0.05 degree) for its own duration; a piece stored in the linear format (its rounded control
points lie on the rounded line) by at most 1 mm (0.1 degree). Durations are rounded so that the piece *end times* are the
nearest millisecond (no drift accumulates), which shifts the timing by at most 0.5 ms, another
<= v * 0.5 ms (0.25 mm at 0.5 m/s). C0 is exact; velocity and higher derivatives stay continuous
up to these roundings. The packer emits formats 0, 1 and 3; the unpacker reads all four.
"""

from __future__ import annotations

import struct
from math import comb, pi

import numpy as np

from learn_hil.errors import TrajectoryError
from learn_hil.native.libm import power
from learn_hil.trajectory.piecewise import N_COEFFS, PiecewisePolynomial

TRAJECTORY_MEMORY_BYTES = 4096
POLY4D_PIECE_BYTES = 33 * 4
COMPRESSED_START_BYTES = 8
FORMAT_CONSTANT, FORMAT_LINEAR, FORMAT_CUBIC, FORMAT_FULL = 0, 1, 2, 3
_FORMAT_DEGREE = {FORMAT_CONSTANT: 0, FORMAT_LINEAR: 1, FORMAT_CUBIC: 3, FORMAT_FULL: 7}
# Quantisation per axis: x, y, z in millimetres, yaw in tenths of a degree.
_AXIS_SCALE = np.array([1000.0, 1000.0, 1000.0, 1800.0 / pi])
_INT16 = (-32768, 32767)


def pack_poly4d(traj: PiecewisePolynomial) -> bytes:
    """The uncompressed poly4d bytes of `traj`: 132 bytes per piece."""
    rows = np.concatenate([traj.coeffs.reshape(traj.n_pieces, 32), traj.durations_s[:, None]], axis=1)
    return rows.astype("<f4").tobytes()


def unpack_poly4d(data: bytes, n_pieces: int) -> PiecewisePolynomial:
    """Read `n_pieces` poly4d pieces from the start of `data`."""
    need = n_pieces * POLY4D_PIECE_BYTES
    if n_pieces < 1 or len(data) < need:
        raise TrajectoryError(f"poly4d: {n_pieces} pieces need {need} bytes, got {len(data)}")
    rows = np.frombuffer(data, dtype="<f4", count=33 * n_pieces).reshape(n_pieces, 33).astype(float)
    return PiecewisePolynomial(rows[:, :32].reshape(n_pieces, 4, 8), rows[:, 32])


def _bezier_to_power_matrix(degree: int) -> np.ndarray:
    """M with normalised power coefficients a = M @ control points, ((degree + 1) x (degree + 1))."""
    m = np.zeros((degree + 1, degree + 1))
    for j in range(degree + 1):
        for i in range(j + 1):
            m[j, i] = comb(degree, j) * comb(j, i) * (-1) ** (j - i)
    return m


_B2P = {d: _bezier_to_power_matrix(d) for d in (0, 1, 3, 7)}
_P2B7 = np.linalg.inv(_B2P[7])
_LINEAR_WEIGHTS = np.arange(8) / 7.0


def _quantize(value: float, what: str) -> int:
    q = int(np.rint(value))
    if not _INT16[0] <= q <= _INT16[1]:
        raise TrajectoryError(f"compressed trajectory: {what} = {q} does not fit int16 "
                              "(positions within +-32.7 m, yaw within +-3276 degrees)")
    return q


def pack_compressed(traj: PiecewisePolynomial) -> bytes:
    """The compressed bytes of `traj` (see the module docstring for layout and error bounds)."""
    start = traj.coeffs[0, :, 0] * _AXIS_SCALE
    prev = [_quantize(v, f"start axis {i}") for i, v in enumerate(start)]
    out = [struct.pack("<hhhh", *prev)]
    ends_ms = np.rint(np.cumsum(traj.durations_s) * 1000.0).astype(np.int64)
    durations_ms = np.diff(np.concatenate([[0], ends_ms]))
    # Control points in quantised units: cp = P2B7 @ (c_j T^j) * scale, per piece and axis.
    powers = power(traj.durations_s[:, None], np.arange(N_COEFFS))
    control = np.einsum("ij,paj->pai", _P2B7, traj.coeffs * powers[:, None, :]) * _AXIS_SCALE[None, :, None]
    for p in range(traj.n_pieces):
        ms = int(durations_ms[p])
        if not 1 <= ms <= 65535:
            raise TrajectoryError(f"compressed trajectory: piece {p} lasts {ms} ms, must be 1..65535 ms")
        formats = 0
        body: list[int] = []
        for axis in range(4):
            q = [prev[axis]] + [_quantize(v, f"piece {p} axis {axis}") for v in control[p, axis, 1:]]
            if all(v == q[0] for v in q):
                fmt = FORMAT_CONSTANT
            elif all(int(np.rint(q[0] + (q[7] - q[0]) * w)) == v for w, v in zip(_LINEAR_WEIGHTS, q, strict=True)):
                fmt = FORMAT_LINEAR
                body.append(q[7])
            else:
                fmt = FORMAT_FULL
                body.extend(q[1:])
            formats |= fmt << (2 * axis)
            prev[axis] = q[7] if fmt != FORMAT_CONSTANT else q[0]
        out.append(struct.pack("<BH", formats, ms))
        out.append(struct.pack(f"<{len(body)}h", *body))
    return b"".join(out)


def unpack_compressed(data: bytes, n_pieces: int) -> PiecewisePolynomial:
    """Read a compressed trajectory of `n_pieces` pieces from the start of `data`."""
    if n_pieces < 1 or len(data) < COMPRESSED_START_BYTES:
        raise TrajectoryError(f"compressed: need the 8-byte start and >= 1 piece, got {len(data)} bytes")
    prev = list(struct.unpack_from("<hhhh", data, 0))
    offset = COMPRESSED_START_BYTES
    coeffs = np.zeros((n_pieces, 4, N_COEFFS))
    durations = np.zeros(n_pieces)
    for p in range(n_pieces):
        if offset + 3 > len(data):
            raise TrajectoryError(f"compressed: data ends in the header of piece {p} (byte {offset})")
        formats, ms = struct.unpack_from("<BH", data, offset)
        offset += 3
        if ms == 0:
            raise TrajectoryError(f"compressed: piece {p} has a zero duration")
        duration = ms / 1000.0
        durations[p] = duration
        for axis in range(4):
            degree = _FORMAT_DEGREE[(formats >> (2 * axis)) & 3]
            if offset + 2 * degree > len(data):
                raise TrajectoryError(f"compressed: data ends in piece {p} axis {axis} (byte {offset})")
            points = [prev[axis], *struct.unpack_from(f"<{degree}h", data, offset)]
            offset += 2 * degree
            normalised = _B2P[degree] @ np.array(points, dtype=float)
            coeffs[p, axis, : degree + 1] = normalised / power(duration, np.arange(degree + 1)) / _AXIS_SCALE[axis]
            prev[axis] = points[-1]
    return PiecewisePolynomial(coeffs, durations)


def compressed_size(traj: PiecewisePolynomial) -> int:
    return len(pack_compressed(traj))


def trajectory_bytes(traj: PiecewisePolynomial, fmt: str = "poly4d") -> int:
    """Bytes `traj` takes in the trajectory memory in format "poly4d" or "compressed"."""
    if fmt == "poly4d":
        return traj.n_pieces * POLY4D_PIECE_BYTES
    if fmt == "compressed":
        return compressed_size(traj)
    raise TrajectoryError(f"unknown trajectory format {fmt!r}, expected 'poly4d' or 'compressed'")


def pack(traj: PiecewisePolynomial, fmt: str = "poly4d") -> bytes:
    """Pack in the named format ("poly4d" or "compressed")."""
    if fmt == "poly4d":
        return pack_poly4d(traj)
    if fmt == "compressed":
        return pack_compressed(traj)
    raise TrajectoryError(f"unknown trajectory format {fmt!r}, expected 'poly4d' or 'compressed'")


def check_fits(traj: PiecewisePolynomial, fmt: str = "poly4d", *, drone: str = "trajectory",
               memory_bytes: int = TRAJECTORY_MEMORY_BYTES) -> int:
    """Bytes used; raises TrajectoryError naming the drone, the size and what would fit."""
    used = trajectory_bytes(traj, fmt)
    if used <= memory_bytes:
        return used
    if fmt == "poly4d":
        fit = memory_bytes // POLY4D_PIECE_BYTES
        compressed = compressed_size(traj)
        hint = (f"at most {fit} poly4d pieces of {POLY4D_PIECE_BYTES} B fit; use fewer waypoints"
                + (f", or trajectory.format: compressed ({compressed} B)" if compressed <= memory_bytes else ""))
    else:
        hint = f"at most {memory_bytes - COMPRESSED_START_BYTES} B of compressed pieces fit; use fewer waypoints"
    raise TrajectoryError(f"{drone}: trajectory of {traj.n_pieces} pieces needs {used} B in {fmt} format "
                          f"but the trajectory memory holds {memory_bytes} B ({hint})")
