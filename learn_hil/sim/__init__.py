"""The multi-quadrotor simulator (vectorised over worlds x drones; inner loops in learn_hil/native)."""

from learn_hil.sim.params import CF21, MIXER, MIXER_INV, QuadParams, hover_thrust_normalized
from learn_hil.sim.radio import RadioConfig
from learn_hil.sim.simulator import Simulator

__all__ = ["CF21", "MIXER", "MIXER_INV", "QuadParams", "RadioConfig", "Simulator", "hover_thrust_normalized"]
