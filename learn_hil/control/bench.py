"""`learn-hil bench sbc`: the SBC's QP solve time per control step and the closed-loop speed.

Both solvers see the SAME problems: one closed-loop run (active-set solver) records every
control step's QP inputs; each solver then replays that sequence in order (so OSQP's warm start
works as in flight) and is timed. The closed-loop real-time factor is measured separately for
each solver on the same missions. Straight-line scenario (paper benchmark, random field).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from learn_hil.control.sbc import SafetyFilter
from learn_hil.control.sbc_controller import SBCController

SOLVERS = ("active-set", "osqp-batch")


class _Recorder(SafetyFilter):
    """A SafetyFilter that keeps a copy of every call's inputs."""

    def __init__(self, *args: Any, **kw: Any) -> None:
        super().__init__(*args, **kw)
        self.calls: list[tuple[np.ndarray, ...]] = []

    def filter(self, a_des, g, b, h, active):  # type: ignore[override]
        self.calls.append(tuple(np.array(v) for v in (a_des, g, b, h, active)))
        return super().filter(a_des, g, b, h, active)


def _missions(n_worlds: int, n_drones: int, seed: int, density: float) -> list:
    from learn_hil.sim.world import make_scenario

    return [make_scenario("straight-line", n_drones, seed=seed + w, density=density) for w in range(n_worlds)]


def _closed_loop(missions: list, solver: str, duration_s: float, seed: int,
                 record: bool = False) -> tuple[float, float, SBCController]:
    """-> (wall s, simulated s, controller)."""
    from learn_hil.sim.simulator import Simulator

    sim = Simulator(missions, seed=seed)
    ctl = SBCController(solver=solver)
    ctl.reset(sim)
    if record:
        w, n = sim.pos.shape[:2]
        ctl.filter = _Recorder(w * n, ctl.config, solver=solver)
    t0 = time.perf_counter()
    while sim.t_s < duration_s - 1e-9:
        sim.step(ctl.act(sim))
    return time.perf_counter() - t0, float(sim.t_s), ctl


def _replay(calls: list, solver: str, n_drones: int, repeats: int) -> tuple[float, int]:
    """Best-of-repeats seconds per control step and the infeasible drone-steps of one pass."""
    best = np.inf
    infeasible = 0
    for _ in range(repeats):
        filt = SafetyFilter(n_drones, solver=solver)
        t0 = time.perf_counter()
        for a_des, g, b, h, active in calls:
            filt.filter(a_des, g, b, h, active)
        best = min(best, (time.perf_counter() - t0) / len(calls))
        infeasible = filt.infeasible_count
    return best, infeasible


def run_bench(duration_s: float = 3.0, *, repeats: int = 3, seed: int = 0, density: float = 0.5,
              configs: tuple[tuple[int, int], ...] = ((1, 8), (64, 8))) -> dict[str, Any]:
    """QP ms per control step (replayed, best of `repeats`) and closed-loop rtf per solver."""
    rows = []
    for n_worlds, n_drones in configs:
        missions = _missions(n_worlds, n_drones, seed, density)
        _, _, rec = _closed_loop(missions, "active-set", duration_s, seed, record=True)
        calls = rec.filter.calls  # type: ignore[union-attr]
        row: dict[str, Any] = {"worlds": n_worlds, "drones": n_drones, "steps": len(calls)}
        for solver in SOLVERS:
            per_step, infeasible = _replay(calls, solver, n_worlds * n_drones, repeats)
            row[f"{solver}_qp_ms"] = per_step * 1e3
            row[f"{solver}_infeasible"] = infeasible
        for solver in SOLVERS:
            wall = np.inf
            for _ in range(max(1, repeats - 1)):
                w_s, sim_s, _ = _closed_loop(missions, solver, duration_s, seed)
                wall = min(wall, w_s)
            row[f"{solver}_rtf"] = sim_s / wall
        row["qp_speedup"] = row["osqp-batch_qp_ms"] / row["active-set_qp_ms"]
        row["rtf_speedup"] = row["active-set_rtf"] / row["osqp-batch_rtf"]
        rows.append(row)
    return {"scenario": "straight-line", "density": density, "duration_s": duration_s,
            "baseline": "osqp-batch", "rows": rows}
