"""Scripted, seeded sweeps reproducing the paper's evaluations in the simulator.

`registry` names the families and their conditions, `trial.run_trial` is the one pure trial
function (inline, process pool or Ray), `sweep.run_experiment` runs/resumes a sweep and writes
its tables.
"""

from learn_hil.experiments.registry import FAMILIES, get_family
from learn_hil.experiments.sweep import run_experiment

__all__ = ["FAMILIES", "get_family", "run_experiment"]
