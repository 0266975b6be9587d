"""Faults a virtual drone can be given, for tests and experiments, and its battery model.

`FaultState` is read by the protocol thread (latency, silence, log loss) and the world thread
(battery). Set through `VirtualFleet.inject(i, fault, **kw)` or the `vcf.*` params.
"""

from __future__ import annotations

from dataclasses import dataclass

from learn_hil.errors import FleetError

FAULTS = ("latency", "log_loss", "silent", "low_battery", "clear")


@dataclass
class FaultState:
    latency_ms: float = 0.0  # added to everything the drone sends (replies and log data)
    log_loss: float = 0.0  # probability that one log data packet is dropped
    silent: bool = False  # the drone ignores every datagram and sends nothing
    vbat_drop_v: float = 0.0  # subtracted from the battery model's voltage

    def apply(self, fault: str, **kw: float) -> None:
        if fault == "latency":
            self.latency_ms = _number(kw, "ms", 0.0, 5000.0, fault)
        elif fault == "log_loss":
            self.log_loss = _number(kw, "p", 0.0, 1.0, fault)
        elif fault == "silent":
            self.silent = bool(kw.get("on", True))
        elif fault == "low_battery":
            if "vbat" in kw:
                self.vbat_drop_v = max(0.0, BatteryModel.FULL_V - _number(kw, "vbat", 2.5, 4.3, fault))
            else:
                self.vbat_drop_v = _number(kw, "drop_v", 0.0, 2.0, fault)
        elif fault == "clear":
            self.latency_ms, self.log_loss, self.silent, self.vbat_drop_v = 0.0, 0.0, False, 0.0
        else:
            raise FleetError(f"unknown fault {fault!r}: expected one of {', '.join(FAULTS)}")


def _number(kw: dict, key: str, lo: float, hi: float, fault: str) -> float:
    if key not in kw:
        raise FleetError(f"fault {fault!r} needs {key}= (a number in [{lo}, {hi}])")
    value = float(kw[key])
    if not lo <= value <= hi:
        raise FleetError(f"fault {fault!r}: {key}={value} is outside [{lo}, {hi}]")
    return value


class BatteryModel:
    """A 250 mAh 1S LiPo: open-circuit voltage from charge, sag proportional to thrust.

    Flying at hover (mean normalised thrust ~0.4) drains it in about 7 minutes.
    """

    FULL_V = 4.2
    CAPACITY_AS = 0.25 * 3600.0
    INTERNAL_OHM = 0.15
    FILTER_S = 0.5  # the voltage reading is low-pass filtered (like the firmware's pm)

    def __init__(self) -> None:
        self.charge = 1.0
        self.current_a = 0.0

    def step(self, dt_s: float, mean_thrust: float) -> None:
        draw = 0.1 + 5.0 * max(0.0, mean_thrust) ** 1.5  # electronics + 4 motors, A
        self.current_a += (draw - self.current_a) * min(1.0, dt_s / self.FILTER_S)  # pm's low-pass
        self.charge = max(0.0, self.charge - self.current_a * dt_s / self.CAPACITY_AS)

    def voltage(self) -> float:
        ocv = 3.0 + 1.2 * self.charge
        return ocv - self.INTERNAL_OHM * self.current_a

    def level_percent(self, vbat: float) -> int:
        return int(min(100, max(0, (vbat - 3.0) / 1.2 * 100)))
