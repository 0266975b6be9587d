"""Telemetry: MCAP round trips, Foxglove conventions, truncation recovery, Rerun output."""

from __future__ import annotations

import shutil
import struct
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

from learn_hil.errors import TelemetryError
from learn_hil.mission import Cylinder, Drone, Mission, World
from learn_hil.telemetry import FlightRecorder, read_recording, schema, topics
from learn_hil.telemetry.bench import synthetic_columns
from learn_hil.telemetry.mcap_reader import MAGIC, scan_mcap
from learn_hil.telemetry.payload import StoredTrajectory


def _mission(n: int = 3) -> Mission:
    fleet = tuple(Drone(id=i + 1, name=f"cf{i + 1:02d}", uri=None, start_m=(float(i), 0.0, 0.0),
                        start_yaw_rad=0.0, waypoints_m=((float(i), 2.0, 1.0),)) for i in range(n))
    return Mission(name="unit", fleet=fleet, world=World(obstacles=(Cylinder(0.5, 0.5, 0.2), Cylinder(-1, 1, 0.3))))


def _trajs(n: int = 3) -> dict:
    rng = np.random.default_rng(5)
    return {i + 1: StoredTrajectory(rng.normal(size=(2, 4, 8)), np.array([1.5, 2.5])) for i in range(n)}


def _expected(columns_list: list[dict]) -> dict:
    out = {}
    for key in columns_list[0]:
        out[key] = np.concatenate([np.asarray(c[key]) for c in columns_list]).astype(topics.output_dtype(key))
    return out


def _record(path: Path, *, n_drones=3, seconds=2.0, rrd=False, threads=False, **kw):
    fed = {i + 1: [] for i in range(n_drones)}
    with FlightRecorder(path, _mission(n_drones), trajectories=_trajs(n_drones), backend="virtual",
                        policy_hash="0badcafe", rrd=rrd, **kw) as rec:
        def feed(i, ks):
            for k in ks:
                t = k * 0.1 + np.arange(10) * 0.01
                cols = synthetic_columns(i, t, np.random.default_rng(i * 1000 + k))
                fed[i + 1].append(cols)
                rec.add_samples(i + 1, cols)
        steps = range(int(seconds * 10))
        if threads:
            ts = [threading.Thread(target=feed, args=(i, steps)) for i in range(n_drones)]
            [t.start() for t in ts]
            [t.join() for t in ts]
        else:
            for k in steps:
                for i in range(n_drones):
                    feed(i, [k])
        rec.add_event(0.5, "warning", "link quality low", drone_id=2)
        rec.add_event(0.1, "info", "takeoff")
    return fed


def test_round_trip_identical(tmp_path):
    path = tmp_path / "f.mcap"
    fed = _record(path, threads=True)
    rec = read_recording(path)
    assert not rec.recovered and rec.lost_bytes == 0
    assert sorted(rec.drones) == [1, 2, 3]
    assert rec.frames == {1: "cf01", 2: "cf02", 3: "cf03"}
    for drone, parts in fed.items():
        want = _expected(parts)
        got = rec.drones[drone]
        assert set(got) == set(want)
        for key in want:
            assert got[key].dtype == want[key].dtype, key
            np.testing.assert_array_equal(got[key], want[key], err_msg=key)
    assert [(e.t_s, e.level, e.text, e.name) for e in rec.events] == [
        (0.1, "info", "takeoff", "learn-hil"), (0.5, "warning", "link quality low", "cf02")]
    assert rec.info["backend"] == "virtual" and rec.info["policy_hash"] == "0badcafe"
    assert rec.metadata["learn_hil.versions"]["mcap"]
    assert rec.mission is not None and rec.mission.name == "unit"
    assert [d.name for d in rec.mission.fleet] == ["cf01", "cf02", "cf03"]
    assert "name: unit" in rec.mission_text
    for drone, traj in _trajs().items():
        np.testing.assert_array_equal(rec.trajectories[drone].coeffs, traj.coeffs)
        np.testing.assert_array_equal(rec.trajectories[drone].durations_s, traj.durations_s)
    np.testing.assert_array_equal(rec.obstacles, [[0.5, 0.5, 0.2], [-1, 1, 0.3]])


def test_foxglove_schemas_frames_and_timestamps(tmp_path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    path = tmp_path / "f.mcap"
    _record(path, seconds=0.5)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        names = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert names["/tf"] == "foxglove.FrameTransforms"
        assert names["/scene/obstacles"] == "foxglove.SceneUpdate"
        assert names["/cf01/plan"] == "foxglove.PosesInFrame"
        assert names["/log"] == "foxglove.Log"
        assert names["/cf03/telemetry"] == "learn_hil.DroneSample"
        assert all(summary.schemas[c.schema_id].encoding == "protobuf" for c in summary.channels.values())
        children, n_tf = set(), 0
        for _sch, ch, msg, dec in reader.iter_decoded_messages():
            if ch.topic == "/tf":
                for tr in dec.transforms:
                    assert tr.parent_frame_id == "world"
                    assert tr.timestamp.seconds * 10**9 + tr.timestamp.nanos == msg.log_time
                    children.add(tr.child_frame_id)
                n_tf += 1
            elif ch.topic == "/log":
                assert dec.timestamp.seconds * 10**9 + dec.timestamp.nanos == msg.log_time
            elif ch.topic == "/scene/obstacles":
                ent = {e.id: e for e in dec.entities}
                assert ent["obstacles"].frame_id == "world"
                assert [c.size.x for c in ent["obstacles"].cylinders] == pytest.approx([0.4, 0.6])
            elif ch.topic.endswith("/plan"):
                assert dec.frame_id == "world" and len(dec.poses) > 2
            elif ch.topic == "/cf02/telemetry":
                assert dec.drone_id == 2 and len(dec.tof_mm) == 32
                assert int(round(dec.time_s * 1e9)) == msg.log_time
        assert children == {"cf01", "cf02", "cf03"} and n_tf == 3 * 50


def test_proto_file_matches_runtime_schema():
    text = (Path(topics.__file__).parent / "proto" / "learn_hil_telemetry.proto").read_text()
    assert text == schema.proto_source()
    cls = schema.sample_message_class()
    assert cls.DESCRIPTOR.full_name == "learn_hil.DroneSample"
    assert [f.name for f in cls.DESCRIPTOR.fields][2:] == [c.field for c in topics.COLUMNS]


def test_fast_codec_is_plain_protobuf():
    cols = synthetic_columns(0, np.arange(5) * 0.01, np.random.default_rng(1))
    lay = schema.layout_for_mask(schema.mask_of(cols))
    blob = lay.encode(7, {k: np.asarray(v).astype(topics.COLUMN_BY_KEY[k].dtype) for k, v in cols.items()}, 5)
    msg = schema.sample_message_class().FromString(blob[lay.size:2 * lay.size])
    assert msg.drone_id == 7 and msg.time_s == pytest.approx(0.01)
    assert list(msg.tof_mm) == cols["tof_mm"][1].tolist()
    np.testing.assert_allclose(msg.position_m, cols["pos_m"][1], rtol=1e-6)
    # the slow path agrees with the fast one
    slow = schema.decode_with_protobuf([blob[i * lay.size:(i + 1) * lay.size] for i in range(5)])
    fast = lay.decode(blob)
    for key in lay.keys:
        np.testing.assert_array_equal(slow[key], fast[key])


def _chunk_spans(data: bytes) -> list[tuple[int, int]]:
    """(start, end) byte offsets of every top-level Chunk record."""
    spans, pos = [], len(MAGIC)
    while pos + 9 <= len(data):
        op, length = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        if op == 6:
            spans.append((pos, pos + 9 + length))
        if op == 15:
            break
        pos += 9 + length
    return spans


def test_truncated_file_recovers_every_complete_chunk(tmp_path):
    path = tmp_path / "f.mcap"
    _record(path, seconds=3.0, chunk_span_s=0.2)
    data = path.read_bytes()
    spans = _chunk_spans(data)
    assert len(spans) >= 10
    start, end = spans[len(spans) // 2]
    cut_mid = tmp_path / "mid.mcap"
    cut_mid.write_bytes(data[: (start + end) // 2])
    cut_edge = tmp_path / "edge.mcap"
    cut_edge.write_bytes(data[:start])
    mid, edge, full = read_recording(cut_mid), read_recording(cut_edge), read_recording(path)
    assert mid.recovered and mid.lost_bytes == (start + end) // 2 - start
    assert mid.chunks == len(spans) // 2 and "cut short" in mid.problem
    assert mid.mission is not None and mid.trajectories  # written before the data
    for drone, cols in edge.drones.items():
        n = len(cols["t_s"])
        assert 0 < n < len(full.drones[drone]["t_s"])
        for key, arr in cols.items():  # identical to the first n samples of the full file
            np.testing.assert_array_equal(mid.drones[drone][key], arr)
            np.testing.assert_array_equal(full.drones[drone][key][:n], arr)


def test_bad_input_is_a_telemetry_error(tmp_path):
    with FlightRecorder(tmp_path / "f.mcap", _mission(1), trajectories={}, backend="sim", policy_hash=None,
                        rrd=False) as rec:
        with pytest.raises(TelemetryError, match="unknown column 'posm'"):
            rec.add_samples(1, {"t_s": [0.0], "posm": [[0, 0, 0]]})
        with pytest.raises(TelemetryError, match="'tof_mm' has shape"):
            rec.add_samples(1, {"t_s": [0.0, 0.01], "tof_mm": np.zeros((2, 31))})
        with pytest.raises(TelemetryError, match="t_s"):
            rec.add_samples(1, {"pos_m": [[0, 0, 0]]})
        with pytest.raises(TelemetryError, match="event level"):
            rec.add_event(0.0, "loud", "x")
    with pytest.raises(TelemetryError, match="not an MCAP"):
        (tmp_path / "x.mcap").write_bytes(b"hello")
        read_recording(tmp_path / "x.mcap")


def test_partial_columns_are_filled(tmp_path):
    path = tmp_path / "f.mcap"
    with FlightRecorder(path, _mission(1), trajectories={}, backend="sim", policy_hash=None, rrd=False) as rec:
        rec.add_samples(1, {"t_s": [0.0, 0.01], "pos_m": np.ones((2, 3))})
        rec.add_samples(1, {"t_s": [0.02], "pos_m": np.ones((1, 3)), "mode": [3]})
    cols = read_recording(path).drones[1]
    np.testing.assert_array_equal(cols["t_s"], [0.0, 0.01, 0.02])
    np.testing.assert_array_equal(cols["mode"], [0, 0, 3])


def _rerun_cli():
    exe = shutil.which("rerun")
    assert exe is not None, "the rerun CLI (installed with rerun-sdk) is not on PATH"
    return exe


def test_rrd_written_with_blueprint_and_verifies(tmp_path):
    exe = _rerun_cli()
    path = tmp_path / "f.mcap"
    _record(path, seconds=1.0, rrd=True)
    rrd = path.with_suffix(".rrd")
    assert rrd.stat().st_size > 10_000
    out = subprocess.run([exe, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=60,
                         env={"RERUN_ANALYTICS": "0", "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    stats = subprocess.run([exe, "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=60)
    text = stats.stdout + stats.stderr
    for entity in ("/world/cf01", "/world/obstacles", "/plots/cf02/thrust", "/plots/cf03/tof_m",
                   "/world/trails/cf01", "/world/plans/cf02"):
        assert entity in text, entity
    assert "Blueprint" in text or "blueprint" in text


def test_blueprint_builds_and_saves(tmp_path):
    exe = _rerun_cli()
    from learn_hil.telemetry.blueprint import default_blueprint

    bp = default_blueprint(["cf01", "cf02"])
    out = tmp_path / "layout.rbl"
    bp.save("learn-hil", str(out))
    res = subprocess.run([exe, "rrd", "verify", str(out)], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr


def test_convert_mcap_to_rrd(tmp_path):
    exe = _rerun_cli()
    from learn_hil.telemetry.convert import convert_mcap

    path = tmp_path / "f.mcap"
    _record(path, seconds=1.0)
    rrd, rec = convert_mcap(path, tmp_path / "out.rrd")
    assert rrd.exists() and len(rec.drones) == 3
    res = subprocess.run([exe, "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and "/world/obstacles" in res.stdout + res.stderr


def test_tf_encoding_values(tmp_path):
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    from learn_hil.telemetry.mcap_writer import McapFlightWriter

    w = McapFlightWriter(tmp_path / "tf.mcap")
    pos = np.array([[1, 2, 3], [-1.5, 0, 2], [7, 8, 9.0]])
    w.write_samples(1, "cf01", {"t_s": np.array([0.0, 1.25, 3000.5]), "pos_m": pos,
                                "quat_xyzw": np.array([[0, 0, 0.6, 0.8]] * 3)})
    w.close()
    s = scan_mcap(tmp_path / "tf.mcap")
    got = [FrameTransforms.FromString(d).transforms[0] for cid, _ns, d in s.messages if s.channels[cid].topic == "/tf"]
    assert [(m.timestamp.seconds, m.timestamp.nanos) for m in got] == [(0, 0), (1, 250_000_000), (3000, 500_000_000)]
    np.testing.assert_array_equal([[m.translation.x, m.translation.y, m.translation.z] for m in got], pos)
    assert all((m.rotation.z, m.rotation.w, m.child_frame_id) == (0.6, 0.8, "cf01") for m in got)


def _check_mcap_structure(path: Path) -> int:
    """What `mcap doctor` checks, with the mcap library: -> message count."""
    import io

    import zstandard
    from mcap.reader import make_reader
    from mcap.records import Message, MessageIndex
    from mcap.stream_reader import StreamReader

    data = path.read_bytes()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        msgs = list(reader.iter_messages(log_time_order=True))
    stats = summary.statistics
    assert stats.message_count == len(msgs) > 0
    assert stats.chunk_count == len(summary.chunk_indexes)
    assert stats.channel_count == len(summary.channels) and stats.schema_count == len(summary.schemas)
    per_channel: dict[int, int] = {}
    for _s, ch, _m in msgs:
        per_channel[ch.id] = per_channel.get(ch.id, 0) + 1
    assert dict(stats.channel_message_counts) == per_channel
    assert stats.message_start_time == min(m.log_time for _s, _c, m in msgs)
    assert stats.message_end_time == max(m.log_time for _s, _c, m in msgs)
    assert [m.log_time for _s, _c, m in msgs] == sorted(m.log_time for _s, _c, m in msgs)
    n_indexed = 0
    for ci in summary.chunk_indexes:
        assert data[ci.chunk_start_offset] == 0x06
        body = data[ci.chunk_start_offset + 9:ci.chunk_start_offset + ci.chunk_length]
        start, end, usize = struct.unpack_from("<QQQ", body)
        assert (start, end, usize) == (ci.message_start_time, ci.message_end_time, ci.uncompressed_size)
        raw = zstandard.ZstdDecompressor().decompress(body[-ci.compressed_size:], max_output_size=usize)
        assert len(raw) == usize
        assert ci.message_index_offsets and all(o >= ci.chunk_start_offset + ci.chunk_length
                                                 for o in ci.message_index_offsets.values())
        for cid, off in ci.message_index_offsets.items():
            assert data[off] == 0x07
            (length,) = struct.unpack_from("<Q", data, off + 1)
            from mcap.data_stream import ReadDataStream

            mi = MessageIndex.read(ReadDataStream(io.BytesIO(data[off + 9:off + 9 + length])))
            assert mi.channel_id == cid and mi.records
            for log_time, rec_off in mi.records:
                assert raw[rec_off] == 0x05
                (rlen,) = struct.unpack_from("<Q", raw, rec_off + 1)
                m = Message.read(ReadDataStream(io.BytesIO(raw[rec_off + 9:rec_off + 9 + rlen])), rlen)
                assert (m.channel_id, m.log_time, m.publish_time) == (cid, log_time, log_time)
                assert start <= log_time <= end
            n_indexed += len(mi.records)
    assert n_indexed == len(msgs)
    streamed = [r for r in StreamReader(io.BytesIO(data)).records if isinstance(r, Message)]
    assert len(streamed) == len(msgs)
    seqs: dict[int, list[int]] = {}
    for m in streamed:
        seqs.setdefault(m.channel_id, []).append(m.sequence)
    assert all(s == list(range(len(s))) for s in seqs.values())
    return len(msgs)


def test_mcap_summary_and_indexes_are_consistent(tmp_path):
    path = tmp_path / "f.mcap"
    _record(path, seconds=1.5, chunk_span_s=0.2)
    n = _check_mcap_structure(path)
    # 3 drones x 150 samples x (telemetry + tf), 2 events, 1 scene, 3 plans
    assert n == 3 * 150 * 2 + 2 + 1 + 3
