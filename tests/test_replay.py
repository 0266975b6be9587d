"""Replay: a recording made with policy P replays through P with zero divergence (Python and C),
and through a perturbed P the divergence appears at the right drone and time."""

from __future__ import annotations

import json

import numpy as np
import pytest

from learn_hil.errors import PolicyError

DURATION_S = 1.0
PERTURB_DRONE, PERTURB_T = 1, 0.5


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint
    from learn_hil.replay.synthetic import fly_and_record, perturbed_actor
    from learn_hil.sim.world import make_scenario

    tmp = tmp_path_factory.mktemp("replay")
    mission = make_scenario("high-conflict")
    actor = fresh_actor(0)
    other = perturbed_actor(actor)
    rec_py = fly_and_record(mission, actor, tmp / "py.mcap", duration_s=DURATION_S, impl="python")
    rec_c = fly_and_record(mission, actor, tmp / "c.mcap", duration_s=DURATION_S, impl="c", seed=1)
    rec_pert = fly_and_record(mission, actor, tmp / "pert.mcap", duration_s=DURATION_S, impl="c",
                              perturb=(PERTURB_DRONE, PERTURB_T, other))
    ckpt_other = tmp / "other.pt"
    save_checkpoint(ckpt_other, other)
    return {"tmp": tmp, "actor": actor, "other": other, "py": rec_py, "c": rec_c, "pert": rec_pert,
            "ckpt_other": ckpt_other}


@pytest.mark.parametrize("which", ["py", "c"])
def test_replay_through_same_policy_matches(setup, which):
    from learn_hil.replay import replay_recording

    rep = replay_recording(setup[which])
    assert rep["policy_matches_recording"] is True
    assert set(rep["drones"]) == {"0", "1", "2"}
    for impl in ("python", "c"):
        assert rep["verdict"][impl]["verdict"] == "match"
        for e in rep["drones"].values():
            assert e[impl]["max_abs"] <= 1e-5
            assert e[impl]["attention"]["max_abs"] <= 1e-5  # attention compared, not skipped
            assert e[impl]["mode_mismatches"] == 0
            assert e["samples"] == int(round(DURATION_S / 0.01))
    assert rep["match"] is True


def test_perturbed_policy_diverges_at_the_right_drone_and_time(setup):
    from learn_hil.replay import replay_recording

    rep = replay_recording(setup["pert"])
    assert rep["match"] is False
    for impl in ("python", "c"):
        assert rep["verdict"][impl]["verdict"] == "diverged"
        for d, e in rep["drones"].items():
            if int(d) == PERTURB_DRONE:
                assert e[impl]["max_abs"] > 1e-3
                assert e[impl]["first_above_tol_t_s"] == pytest.approx(PERTURB_T, abs=0.0101)
                assert all(x["t_s"] >= PERTURB_T - 0.0101 for x in e[impl]["largest"])
            else:
                assert e[impl]["max_abs"] <= 1e-5


def test_what_if_policy(setup):
    """--policy: replaying the clean recording through the other policy diverges everywhere from t = 0."""
    from learn_hil.replay import replay_recording

    rep = replay_recording(setup["c"], setup["ckpt_other"])
    assert rep["policy_matches_recording"] is False
    assert rep["verdict"]["python"]["verdict"] == "diverged"
    for e in rep["drones"].values():
        assert e["python"]["first_above_tol_t_s"] == pytest.approx(0.0, abs=1e-9)
        assert e["python_vs_c_max_abs"] <= 1e-5  # both implementations agree on the what-if


def test_batched_equals_naive_loops(setup):
    from learn_hil.onboard.ccore import CorePolicy
    from learn_hil.replay.openloop import recording_params, replay_inputs
    from learn_hil.replay.policies import replay_c, replay_c_naive, replay_python, replay_python_naive
    from learn_hil.telemetry import read_recording

    rec = read_recording(setup["py"])
    params = recording_params(rec)
    inputs, _ = replay_inputs(rec, params)
    inp = inputs[0]
    fast = replay_python(setup["actor"], inp, **params)
    slow = replay_python_naive(setup["actor"], inp, **params)
    assert np.abs(fast["thrust"] - slow["thrust"]).max() <= 1e-6
    assert np.array_equal(fast["mode"], slow["mode"])
    seg = replay_c(lambda m: CorePolicy(m, weights=setup["actor"]), [inp], segments_per_drone=8, threads=4,
                   **params)[0]  # 8 segments on 4 threads
    one = replay_c_naive(CorePolicy(1, weights=setup["actor"]), inp, **params)
    assert np.array_equal(seg["thrust"], one["thrust"])  # segmenting is exact, bit for bit
    assert np.array_equal(seg["attention"], one["attention"])


def test_stale_tof_hold_is_reproduced():
    """Frames stop for 0.8 s: the Python replay enters the hover hold where the onboard loop did."""
    from learn_hil.onboard.loop import OnboardLoop
    from learn_hil.policy.checkpoint import fresh_actor
    from learn_hil.replay.inputs import DroneInputs, tof_feed_flags
    from learn_hil.replay.policies import replay_python

    actor = fresh_actor(3)
    loop = OnboardLoop(actor)
    rng = np.random.default_rng(0)
    n = 150
    ms = np.arange(n) * 10
    state = np.zeros((n, 13), np.float32)
    state[:, 0:3] = rng.normal(0, 0.1, (n, 3))
    state[:, 9] = 1
    goal = np.zeros((n, 13), np.float32)
    goal[:, 0] = np.linspace(0, 1, n)
    nbr = np.tile(np.array([5, 5, 5, 0, 0, 0], np.float32), 2)[None].repeat(n, 0)
    tof = rng.integers(300, 2000, (n, 32)).astype(np.int16)
    fresh = (ms % 70 == 0) & ((ms < 300) | (ms >= 1100))
    for k in range(1, n):
        if not fresh[k]:
            tof[k] = tof[k - 1]
    thrust, att, mode = [], [], []
    for k in range(n):
        if fresh[k]:
            loop.set_tof_frame(tof[k])
        if k == 0:
            loop.set_neighbor_obs(nbr[k])
        out = loop.step(state[k], goal[k], int(ms[k]))
        thrust.append(out.thrust)
        att.append(out.attention)
        mode.append(out.mode)
    mode = np.array(mode, np.uint8)
    assert (mode == 3).any()  # the loop did hold
    new = tof_feed_flags(tof, ms, mode)
    nbr_new = np.zeros(n, bool)
    nbr_new[0] = True
    inp = DroneInputs(0, ms / 1000.0, ms, state, goal, nbr, tof, new, nbr_new, np.array(thrust),
                      np.array(att), mode)
    out = replay_python(actor, inp)
    assert np.array_equal(out["mode"], mode)
    assert np.abs(out["thrust"] - inp.thrust).max() <= 1e-5


def test_truncated_recording_replays(setup):
    from learn_hil.replay import replay_recording
    from learn_hil.telemetry import FlightRecorder, read_recording

    rec = read_recording(setup["py"])
    chunked = setup["tmp"] / "chunked.mcap"
    with FlightRecorder(chunked, rec.mission, trajectories=rec.trajectories, backend="sim",
                        policy_hash=rec.info["policy_hash"], rrd=False) as out:
        for a in range(0, 100, 10):  # ten flushed chunks, as a live flight writes them
            for i, cols in rec.drones.items():
                out.add_samples(i, {k: v[a:a + 10] for k, v in cols.items()})
            out.flush()
    data = chunked.read_bytes()
    cut = setup["tmp"] / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    rep = replay_recording(cut)
    assert rep["recovered"] is True
    assert rep["match"] is True
    assert 0 < max(e["samples"] for e in rep["drones"].values()) < int(round(DURATION_S / 0.01))


def test_unknown_policy_hash_needs_policy_flag(setup, tmp_path):
    from learn_hil.replay import replay_recording
    from learn_hil.replay.synthetic import fly_and_record
    from learn_hil.sim.world import make_scenario

    path = fly_and_record(make_scenario("gap"), setup["other"], tmp_path / "o.mcap", duration_s=0.2)
    with pytest.raises(PolicyError, match="--policy"):
        replay_recording(path)
    assert replay_recording(path, setup["ckpt_other"])["match"] is True


def test_closed_loop_resimulation(setup):
    from learn_hil.replay.closedloop import resimulate

    out = resimulate(setup["c"], "learn", seed=1)
    assert out["trajectory_offset_s"] == 0.0
    for e in out["per_drone"].values():
        # the same policy, world and seed as flown: the sim-to-sim gap is estimator noise only
        assert e["path_deviation_max_m"] < 0.05
    assert set(out["flown_minus_sim"]) >= {"quad_success", "qq_collision", "distance_m"}


def test_cli_replay_json_and_errors(setup, capsys):
    from learn_hil.cli import main

    main(["replay", str(setup["py"]), "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert rep["match"] is True
    main(["replay", str(setup["pert"])])
    text = capsys.readouterr().out
    assert "DIVERGED" in text and "verdict c" in text
    with pytest.raises(SystemExit) as exc:
        main(["replay", str(setup["tmp"] / "missing.mcap")])
    assert exc.value.code == 2


def test_replay_of_the_bilateral_swap_flight(bilateral_flight, capsys):
    """`learn-hil replay` on what `fly missions/bilateral_swap.yaml` leaves: while the fleet flies its
    classical controller the replay says so (no parity claimed) and still compares the policy."""
    from learn_hil.cli import main
    from learn_hil.replay import replay_recording

    rep = replay_recording(bilateral_flight.log_path)
    assert set(rep["drones"]) == {"1", "2", "3", "4"} and not rep["skipped"]
    for e in rep["drones"].values():
        assert e["samples"] > 1500
        assert sum(e["flown_by"].values()) == e["samples"]
    if rep["flown_by_policy"]:  # a trained default policy is shipped: the C core flew
        assert rep["match"] is True
    else:
        assert all(v["verdict"] == "not flown by the policy" for v in rep["verdict"].values())
        for e in rep["drones"].values():
            assert e["flown_by"]["classic"] > 1000 and e["compared_rows"] == 0
            for impl in ("python", "c"):
                assert e["policy_vs_classic"][impl]["max_abs"] > 1e-3  # what the policy would have done
            assert e["python_vs_c_max_abs"] <= 1e-5  # both implementations agree on the what-if
        assert "classical controller" in rep["summary"]
    main(["replay", str(bilateral_flight.log_path)])
    out = capsys.readouterr().out
    assert "flown by" in out and "verdict c" in out


def test_replay_of_a_c_core_flight_matches_in_both_implementations(ccore_hover_flight):
    """A flight with the C core in charge (virtual fleet, real cflib log blocks) replays exactly."""
    from learn_hil.replay import replay_recording

    rep = replay_recording(ccore_hover_flight.log_path)
    assert rep["flown_by_policy"] is True and rep["policy_matches_recording"] is True
    e = rep["drones"]["1"]
    assert e["compared_rows"] > 100
    for impl in ("python", "c"):
        assert rep["verdict"][impl]["verdict"] == "match"
        assert e[impl]["max_abs"] <= 1e-5 and e[impl]["attention"]["max_abs"] <= 1e-5
        assert e[impl]["mode_mismatches"] == 0
    # through another policy the same log diverges (the comparison is not vacuous)
    rep2 = replay_recording(ccore_hover_flight.log_path, setup_other_checkpoint(ccore_hover_flight))
    assert rep2["verdict"]["c"]["verdict"] == "diverged"


def setup_other_checkpoint(flight):
    from learn_hil.policy.checkpoint import load_checkpoint, save_checkpoint
    from learn_hil.replay.synthetic import perturbed_actor

    path = flight.checkpoint.with_name("other.pt")
    if not path.exists():
        save_checkpoint(path, perturbed_actor(load_checkpoint(flight.checkpoint)[0]))
    return path


def test_sim_record_replays_exactly(tmp_path, capsys):
    """`learn-hil sim --controller learn --record` logs what each drone saw and did, for every
    trial (trial k > 0 in its own file), and replays through the same policy within 1e-5."""
    from learn_hil.cli import main
    from learn_hil.replay import replay_recording
    from learn_hil.telemetry import read_recording

    path = tmp_path / "hc.mcap"
    main(["sim", "high-conflict", "--controller", "learn", "--duration-s", "1", "--trials", "2",
          "--record", str(path), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["recordings"] == [str(path), str(tmp_path / "hc_trial001.mcap")]
    for p in out["recordings"]:
        rec = read_recording(p)
        cols = rec.drones[min(rec.drones)]
        assert {"quat_xyzw", "omega_radps", "goal", "tof_mm", "neighbor_obs", "attention", "mode"} <= set(cols)
        assert np.all(cols["onboard_ms"] == np.arange(len(cols["t_s"])) * 10)
        rep = replay_recording(p)
        assert rep["match"] is True and rep["flown_by_policy"] is True
        for e in rep["drones"].values():
            assert e["samples"] == 100 and e["compared_rows"] == 100
            for impl in ("python", "c"):
                assert e[impl]["max_abs"] <= 1e-5 and e[impl]["attention"]["max_abs"] <= 1e-5
