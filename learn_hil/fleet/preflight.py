"""Pre-flight: set and verify params, then check every drone before anything moves.

Checks per drone (all must pass, or the flight does not start):
- the learn app is present (`learn.hash` exists) and reports the expected policy hash when the
  mission flies the learned policy and the hash of its checkpoint can be computed;
- the battery (`pm.vbat`) is at least `mission.safety.min_battery_v`;
- the estimator has converged: the position readings over the last 0.5 s are settled (spread
  standard deviation below `SETTLED_STD_M` per axis) and finite;
- the drone stands on its pad: within `PAD_TOLERANCE_M` of `drone.start_m` in x and y (catches
  swapped drones and wrong URIs).
"""

from __future__ import annotations

import time

import numpy as np

from learn_hil.errors import FleetError, PolicyError
from learn_hil.fleet.state import DroneState
from learn_hil.wire import CONTROLLER_LEARN, CONTROLLER_PID

SETTLED_STD_M = 0.02  # per axis; the firmware examples wait for Kalman variance < 1e-3 m^2
PAD_TOLERANCE_M = 0.3
SETTLE_WINDOW_S = 0.5


def expected_policy_hash(mission) -> tuple[str | None, str]:
    """(hash hex or None, why) of the policy the mission flies; None when it cannot be known."""
    if mission.policy.controller != "learn":
        return None, f"controller is {mission.policy.controller!r}: no policy hash to check"
    try:
        from learn_hil.policy import checkpoint as ckpt
    except ImportError:
        return None, "learn_hil.policy.checkpoint not available: policy hash not checked"
    path = mission.policy.checkpoint or ckpt.default_checkpoint_path()
    if path is None:
        return None, "no policy checkpoint shipped: the drones fly their fallback controller"
    try:
        actor, _meta = ckpt.load_checkpoint(path)
    except PolicyError:
        raise
    return ckpt.policy_hash(actor), f"checkpoint {path}"


def flight_params(mission) -> dict[str, float]:
    """Params the flight sets on every drone (only those the drone has are written)."""
    learn = mission.policy.controller == "learn"
    # With takeoff_landing "classic" the app flies the stock controller (learn.enable = 0) until the
    # flight loop engages the policy after take-off (`policy_handover_param`).
    engaged = learn and mission.policy.takeoff_landing == "policy"
    return {
        "commander.enHighLevel": 1,
        "stabilizer.controller": CONTROLLER_LEARN if learn else CONTROLLER_PID,
        "learn.enable": 1 if engaged else 0,
        "learn.ctrlHz": int(round(mission.policy.control_rate_hz)),
        "learn.nbrHz": int(round(mission.radio.neighbor_rate_hz)),
    }


def set_params(state: DroneState, params: dict[str, float], timeout_s: float) -> dict[str, str]:
    """Write each param the drone has and verify the echo; returns name -> value on the drone."""
    link = state.link
    out = {}
    for name, value in params.items():
        if not link.has_param(name):
            if name.startswith("learn."):
                raise FleetError(f"{link.name}: parameter {name} missing: is the learn app in the firmware?")
            continue
        echoed = link.set_param(name, value, timeout_s)
        if not np.isclose(float(echoed), float(value), rtol=1e-6, atol=1e-6):
            raise FleetError(f"{link.name}: parameter {name} set to {value} but the drone reports {echoed}")
        out[name] = echoed
    return out


def check_drone(state: DroneState, mission, expected_hash: str | None, *, timeout_s: float) -> dict:
    """Run every check on one drone (log blocks already started); raises FleetError on a failure."""
    link = state.link
    if not link.has_param("learn.hash"):
        raise FleetError(f"{link.name}: the learn app is not on this drone (no parameter learn.hash)")
    reported = int(float(link.get_param("learn.hash")))
    result = {"policy_hash": f"{reported:08x}"}
    if expected_hash is not None and reported != int(expected_hash, 16):
        raise FleetError(f"{link.name}: the drone flies policy {reported:08x}, the mission expects "
                         f"{int(expected_hash, 16):08x} (flash the firmware built from that checkpoint)")
    deadline = time.monotonic() + timeout_s
    while True:
        pts = state.recent_positions(SETTLE_WINDOW_S)
        settled = (len(pts) >= 3 and np.isfinite(pts).all()
                   and float(pts.std(axis=0).max()) < SETTLED_STD_M
                   and np.isfinite(state.battery_v))
        if settled:
            break
        if time.monotonic() > deadline:
            if len(pts) < 3:
                raise FleetError(f"{link.name}: no position readings within {timeout_s:g} s (log stream silent)")
            if not np.isfinite(state.battery_v):
                raise FleetError(f"{link.name}: no battery reading (pm.vbat) within {timeout_s:g} s")
            raise FleetError(f"{link.name}: estimator not converged: position std "
                             f"{float(pts.std(axis=0).max()):.3f} m over {SETTLE_WINDOW_S} s "
                             f"(needs < {SETTLED_STD_M} m)")
        time.sleep(0.05)
    pos = pts.mean(axis=0)
    result["battery_v"] = state.battery_v
    result["position_m"] = pos.tolist()
    if state.battery_v < mission.safety.min_battery_v:
        raise FleetError(f"{link.name}: battery {state.battery_v:.2f} V is below safety.min_battery_v "
                         f"{mission.safety.min_battery_v:.2f} V")
    pad = np.asarray(state.drone.start_m, dtype=float)
    off = float(np.hypot(*(pos[:2] - pad[:2])))
    if off > PAD_TOLERANCE_M:
        raise FleetError(f"{link.name}: stands at ({pos[0]:.2f}, {pos[1]:.2f}) but its pad is "
                         f"({pad[0]:.2f}, {pad[1]:.2f}) ({off:.2f} m away; wrong drone or URI?)")
    return result


def policy_handover(mission) -> bool:
    """True when the flight loop switches the policy on after take-off and off before landing."""
    return mission.policy.controller == "learn" and mission.policy.takeoff_landing == "classic"
