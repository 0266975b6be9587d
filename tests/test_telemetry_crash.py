"""A recorder killed with SIGKILL loses at most ~0.5 s of flight; the rest is recovered."""

from __future__ import annotations

from learn_hil.telemetry.bench import measure_kill_loss


def test_sigkill_loses_at_most_half_a_second(tmp_path):
    res = measure_kill_loss(tmp_path, n_drones=8, rate_hz=100.0, run_s=1.5, pace=1.0, timeout_s=60)
    assert res["recovered"]  # no summary: the stream was cut
    assert res["fed_until_s"] > 1.0
    assert res["samples_recovered"] > 0
    assert res["lost_s"] <= 0.5, res
