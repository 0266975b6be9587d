"""Torch and the C core (host, and the Cortex-M4 ELF under unicorn) are one policy."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from learn_hil.policy.checkpoint import fresh_actor
from learn_hil.policy.parity import TOLERANCE, run_parity

needs_arm = pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None,
                               reason="arm-none-eabi-gcc not installed (CI installs gcc-arm-none-eabi)")


@pytest.fixture(scope="module")
def actor():
    a = fresh_actor(seed=11, hidden=32)
    rng = np.random.default_rng(11)
    a.set_normalization(rng.normal(0, 0.5, 62), rng.uniform(0.3, 3.0, 62))
    return a


def test_host_parity_random_inputs(actor):
    r = run_parity(actor=actor, n_random=3000, sequences=False)
    s = r["random"]
    assert s["max_abs_thrust"] <= TOLERANCE, s
    assert s["max_abs_attention"] <= TOLERANCE, s
    assert s["max_abs_observation"] <= 1e-5, s


def test_host_parity_asynchronous_sequences(actor):
    r = run_parity(actor=actor, n_random=0, sequences=True, n_seq=4, seq_steps=250)
    s = r["sequences"]
    assert s["n_steps"] == 1000
    assert 3 in s["modes_seen"] and 1 in s["modes_seen"], "the sequence must reach the stale hold and leave it"
    assert s["max_abs_thrust"] <= TOLERANCE and s["max_abs_attention"] <= TOLERANCE, s
    assert s["max_abs_neighbor_obs"] <= 1e-5, s


@pytest.mark.parametrize("hidden", [16, 64])
def test_host_parity_other_widths(hidden):
    r = run_parity(actor=fresh_actor(seed=hidden, hidden=hidden), n_random=500, sequences=False)
    assert r["random"]["max_abs_thrust"] <= TOLERANCE and r["random"]["max_abs_attention"] <= TOLERANCE


@needs_arm
def test_mcu_parity_under_unicorn(actor):
    r = run_parity(actor=actor, n_random=0, sequences=False, emulate=True, n_emulate=200)
    s = r["mcu"]
    assert s["n"] == 200
    assert s["max_abs_thrust"] <= TOLERANCE and s["max_abs_attention"] <= TOLERANCE, s


def test_parity_detects_a_different_policy(actor):
    """The check can fail: a C core built for other weights disagrees with torch."""
    from learn_hil.onboard.ccore import CorePolicy
    from learn_hil.policy import parity

    inp = parity.random_inputs(50, seed=3)
    py = parity.python_reference(actor, inp)
    other = CorePolicy(50, weights=fresh_actor(seed=12, hidden=32))
    c = parity.c_random(other, inp)
    assert np.max(np.abs(py["thrust"] - c["thrust"])) > 1e-3
