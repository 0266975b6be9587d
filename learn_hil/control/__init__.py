"""Classical control: geometric attitude loop, tracking PD, and the SBC safety filter baseline."""

from learn_hil.control.attitude import AttitudeGains, acceleration_to_thrusts, geometric_wrench
from learn_hil.control.sbc import SafetyFilter, SBCConfig
from learn_hil.control.sbc_controller import SBCController, SingleDroneSBC, sbc_thrusts_single
from learn_hil.control.tracking import TrackingController, tracking_acceleration

__all__ = [
    "AttitudeGains",
    "SBCConfig",
    "SBCController",
    "SafetyFilter",
    "SingleDroneSBC",
    "TrackingController",
    "acceleration_to_thrusts",
    "geometric_wrench",
    "sbc_thrusts_single",
    "tracking_acceleration",
]
