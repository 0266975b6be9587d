"""Recording a `learn-hil sim` run so that replay and analysis can use it like a flight log.

`RecordingController(inner)` wraps any simulator `Controller` and, at every control step, keeps
what each drone of every world consumed and produced, exactly as the onboard log groups do:
the estimator state (pos, vel, quat, omega), the goal, the latest ToF frame (int16 mm), the
neighbor observation FED (updated only where `neighbor_new` is set, as the encoder cache does),
the thrust commanded, the attention (`inner.last_attention`, NaN for controllers without one),
the mode (LEARN for the policy, CLASSIC for SBC / tracking) and onboard_ms = control step x 10 ms.
`write_recordings` writes world 0 to PATH and, with several trials, world k to
`PATH.stem + "_trial{k:03d}.mcap"` (one self-describing file per trial, each with its own mission:
obstacles are re-drawn per trial).

Not recorded (FlightRecorder has no column for it): the simulator's TRUE positions; `pos_m` is the
estimate the controller saw, which is what a real flight log holds too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from learn_hil import wire
from learn_hil.onboard import layout


class RecordingController:
    """A `Controller` that records its inner controller's inputs and outputs (all worlds)."""

    def __init__(self, inner):
        self.inner = inner
        self.name = getattr(inner, "name", type(inner).__name__)
        self.steps: list[dict[str, np.ndarray]] = []
        self.trajectories = None
        self._fed = None

    def __getattr__(self, item):  # infeasible_count, meta, policy_hash, ... of the inner controller
        if item == "inner":
            raise AttributeError(item)
        return getattr(self.inner, item)

    def reset(self, sim) -> None:
        self.inner.reset(sim)
        self.steps = []
        self._fed = None
        self.trajectories = getattr(sim, "trajectories", None)

    def act(self, sim) -> np.ndarray:
        obs = sim.observe()
        est = np.array(obs["estimate"], np.float32)
        goal = np.array(obs["goal"], np.float32)
        tof_mm = np.array(obs["tof_mm"], np.int16)
        nbr = np.asarray(obs["neighbor_obs"], np.float32)
        new = np.asarray(obs["neighbor_new"], bool)
        if self._fed is None:
            self._fed = nbr.copy()
        else:
            self._fed[new] = nbr[new]
        t_s = float(sim.t_s)
        u = np.asarray(self.inner.act(sim))
        att = getattr(self.inner, "last_attention", None)
        w, n = est.shape[:2]
        att = (np.full((w, n, layout.ATTENTION_DIM), np.nan, np.float32) if att is None
               else np.asarray(att, np.float32).reshape(w, n, layout.ATTENTION_DIM).copy())
        self.steps.append({"t_s": t_s, "estimate": est, "goal": goal, "tof_mm": tof_mm, "neighbor_obs": self._fed.copy(),
                           "thrust": np.array(u, np.float32).reshape(w, n, layout.ACTION_DIM), "attention": att})
        return u

    def columns(self, world: int, drone: int) -> dict[str, np.ndarray]:
        """FlightRecorder.add_samples columns of one drone of one world (T rows)."""
        s = self.steps
        est = np.stack([x["estimate"][world, drone] for x in s])
        t_s = np.array([x["t_s"] for x in s])
        mode = wire.MODE_LEARN if self.name == "learn" else wire.MODE_CLASSIC
        return {
            "t_s": t_s, "onboard_ms": np.round(t_s * 1000.0).astype(np.uint32),
            "pos_m": est[:, 0:3], "vel_mps": est[:, 3:6], "quat_xyzw": est[:, 6:10], "omega_radps": est[:, 10:13],
            "goal": np.stack([x["goal"][world, drone] for x in s]),
            "tof_mm": np.stack([x["tof_mm"][world, drone] for x in s]),
            "neighbor_obs": np.stack([x["neighbor_obs"][world, drone] for x in s]),
            "thrust": np.stack([x["thrust"][world, drone] for x in s]),
            "attention": np.stack([x["attention"][world, drone] for x in s]),
            "mode": np.full(len(s), mode, np.uint8), "step": np.arange(len(s), dtype=np.uint32),
        }


def trial_path(path: Path, k: int) -> Path:
    """World 0 -> `path`; world k > 0 -> `<stem>_trialKKK.mcap` beside it."""
    path = Path(path)
    return path if k == 0 else path.with_name(f"{path.stem}_trial{k:03d}{path.suffix or '.mcap'}")


def write_recordings(path: str | Path, missions: list, rec: RecordingController, *,
                     all_trials: bool = True) -> list[Path]:
    """Write the recorded worlds (world 0 only unless `all_trials`) -> the paths written."""
    from learn_hil.policy.checkpoint import policy_hash as hash_of
    from learn_hil.telemetry import FlightRecorder
    from learn_hil.trajectory import plan_mission

    h = getattr(rec.inner, "policy_hash", None)
    actor = getattr(rec.inner, "actor", None)
    if h is None and actor is not None:
        h = hash_of(actor)
    out = []
    for k, mission in enumerate(missions if all_trials else missions[:1]):
        trajs = None
        if rec.trajectories is not None and len(rec.trajectories) > k:
            trajs = rec.trajectories[k]
        if not trajs:
            trajs = plan_mission(mission)
        p = trial_path(Path(path), k)
        p.parent.mkdir(parents=True, exist_ok=True)
        extra = {"thrust_offset": str(float(getattr(rec.inner, "thrust_offset", 0.0))),
                 "tof_alpha": str(float(getattr(rec.inner, "tof_alpha", 1.0))), "stale_ms": "500",
                 "flight_controller": rec.name, "trial": str(k), "trials": str(len(missions)),
                 "pos_m": "estimate the controller saw (true positions are not recorded)"}
        with FlightRecorder(p, mission, trajectories=trajs, backend="sim", policy_hash=h if rec.name == "learn" else None,
                            rrd=False, extra_metadata=extra) as fr:
            for i, drone in enumerate(mission.fleet):
                fr.add_samples(drone.id, rec.columns(k, i))
        out.append(p)
    return out
