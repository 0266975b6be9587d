"""Telemetry: every flight into a self-describing MCAP (protobuf, Foxglove schemas) and Rerun.

`FlightRecorder` writes; `read_recording` reads back (recovering truncated files);
`learn_hil.telemetry.convert` turns an MCAP into an .rrd with the default blueprint.
Importing this package does not import rerun (the sink loads it when it is used).
"""

from learn_hil.telemetry.mcap_reader import Event, Recording, read_recording
from learn_hil.telemetry.recorder import FlightRecorder, default_log_path

__all__ = ["Event", "FlightRecorder", "Recording", "default_log_path", "read_recording"]
