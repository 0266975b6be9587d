"""Fleet backends: which drones a flight talks to, and how they come to exist.

- `radio`: the mission's URIs as they are (radio:// through a Crazyradio, or udp:// to a fleet
  someone else runs, e.g. `learn-hil fleet up`). Every drone needs a URI; radio:// needs a
  Crazyradio plugged in.
- `virtual`: starts `learn_hil.vcf.VirtualFleet(mission)` and flies its URIs: in a child process
  by default (`learn_hil.fleet.fleetproc.ChildFleet`: the simulator and cflib get a GIL each, so
  24 drones keep real time on 2 cores), or in this process with `fleet_process=False` (faster to
  start; tests) or LEARN_HIL_FLEET_PROCESS=0.
- `auto`: `radio` when the mission has radio:// URIs and a Crazyradio is present, else `virtual`.

Both go through the same cflib flight loop; only this choice differs.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass

from learn_hil.errors import FleetError

BACKENDS = ("auto", "virtual", "radio")
CRAZYRADIO_VID, CRAZYRADIO_PID = 0x1915, 0x7777


def crazyradio_present() -> bool:
    """True when a Crazyradio (1915:7777) is on the USB bus (pyusb scan; no backend = none)."""
    try:
        import usb.core
    except ImportError:
        return False
    try:
        return usb.core.find(idVendor=CRAZYRADIO_VID, idProduct=CRAZYRADIO_PID) is not None
    except Exception:  # noqa: BLE001 - pyusb raises NoBackendError (no libusb) and USB errors
        return False


def resolve_backend(mission, backend: str, *, radio_present: bool | None = None) -> str:
    """The backend to fly (`virtual` or `radio`); raises FleetError for impossible choices."""
    if backend not in BACKENDS:
        raise FleetError(f"--backend {backend!r} is unknown; expected one of {', '.join(BACKENDS)}")
    uris = [d.uri for d in mission.fleet]
    has_radio_uri = any(u is not None and u.startswith("radio://") for u in uris)
    if radio_present is None:
        radio_present = crazyradio_present() if has_radio_uri or backend == "radio" else False
    if backend == "auto":
        return "radio" if has_radio_uri and radio_present else "virtual"
    if backend == "radio":
        missing = [d.name for d in mission.fleet if d.uri is None]
        if missing:
            raise FleetError(f"--backend radio: drones {', '.join(missing)} have no uri in the mission")
        if has_radio_uri and not radio_present:
            raise FleetError("--backend radio: the mission has radio:// URIs but no Crazyradio (USB 1915:7777) "
                             "was found; plug one in, or fly --backend virtual")
    return backend


@dataclass
class FleetTarget:
    backend: str
    uris: list[str]
    fleet: object | None = None  # the VirtualFleet (or its ChildFleet proxy) when virtual


@contextlib.contextmanager
def fleet_process_default() -> bool:
    """Run the virtual fleet in a child process unless LEARN_HIL_FLEET_PROCESS is 0/false/no."""
    return os.environ.get("LEARN_HIL_FLEET_PROCESS", "1").strip().lower() not in ("0", "false", "no", "off")


@contextlib.contextmanager
def open_backend(mission, backend: str, *, faults=None, base_port: int | None = None,
                 fleet_process: bool | None = None, sim_speed: float = 1.0) -> Iterator[FleetTarget]:
    """Context manager yielding the URIs to fly (starting and stopping the virtual fleet).
    sim_speed: the virtual fleet's simulated seconds per wall second (radio: 1 only)."""
    if backend == "radio":
        if sim_speed != 1.0:
            raise FleetError(f"--sim-speed {sim_speed:g} is for the virtual fleet: real drones fly in real time")
        yield FleetTarget("radio", [d.uri for d in mission.fleet])
        return
    if fleet_process is None:
        fleet_process = fleet_process_default()
    try:
        if fleet_process:
            from learn_hil.fleet.fleetproc import ChildFleet as VirtualFleet
        else:
            from learn_hil.vcf import VirtualFleet
    except ImportError as exc:
        raise FleetError(f"the virtual fleet is not available ({exc})") from exc
    kwargs = {}
    if faults is not None:
        kwargs["faults"] = faults
    if sim_speed != 1.0:
        from learn_hil.vcf.fleet import check_speed

        check_speed(sim_speed)
        kwargs["speed"] = sim_speed
    if base_port is None and os.environ.get("LEARN_HIL_VCF_BASE_PORT"):
        base_port = int(os.environ["LEARN_HIL_VCF_BASE_PORT"])
    if base_port is not None:
        kwargs["base_port"] = base_port
    with VirtualFleet(mission, **kwargs) as fleet:
        uris = list(fleet.uris)
        if len(uris) != len(mission.fleet):
            raise FleetError(f"the virtual fleet offers {len(uris)} URIs for {len(mission.fleet)} drones")
        yield FleetTarget("virtual", uris, fleet)
