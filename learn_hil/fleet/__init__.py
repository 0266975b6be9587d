"""Flying a mission through cflib: connect, pre-flight, upload, fly, monitor, land, record.

`run_mission` is the one flight loop for real (radio://) and virtual (udp://) drones.
"""

from learn_hil.fleet.flight import DroneSummary, FlightSummary, run_mission

__all__ = ["DroneSummary", "FlightSummary", "run_mission"]
