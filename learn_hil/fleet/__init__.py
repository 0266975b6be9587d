"""Flying a mission through cflib: connect, pre-flight, upload, fly, monitor, land, record.

`run_mission` is the one flight loop for real (radio://) and virtual (udp://) drones.
"""

from learn_hil.fleet.flight import run_mission
from learn_hil.fleet.summary import DroneSummary, FlightSummary

__all__ = ["DroneSummary", "FlightSummary", "run_mission"]
