"""Replay recorded flights: open loop through both policy implementations, closed loop in the sim.

`replay_recording` (open loop, `learn_hil.replay.openloop`) and `resimulate` (closed loop,
`learn_hil.replay.closedloop`); `learn_hil.replay.bench` measures replay speed.
"""

from learn_hil.replay.compare import MATCH_TOL, divergence
from learn_hil.replay.openloop import replay_recording, resolve_policy

__all__ = ["MATCH_TOL", "divergence", "replay_recording", "resolve_policy"]
