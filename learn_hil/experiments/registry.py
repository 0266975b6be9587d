"""The experiment families: which scenario, which conditions, which controllers (the paper's tables).

Each family lists conditions (a label and the trial parameters that vary); a sweep runs every
(condition, controller, trial index). Scenarios come from `learn_hil.sim.world.make_scenario`
(all families named by the paper exist there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from learn_hil.errors import SimulationError


@dataclass(frozen=True)
class Condition:
    label: str  # the table's row label
    scenario: str
    params: dict = field(default_factory=dict)  # n_drones, gap_m, density, radio_rate_hz


@dataclass(frozen=True)
class Family:
    name: str
    title: str  # the paper's table
    conditions: tuple[Condition, ...]
    controllers: tuple[str, ...] = ("learn", "sbc")  # default for --controller both
    bins: str | None = None  # "traversability": rows are traversability bins, not conditions


def _c(label: str, scenario: str, **params) -> Condition:
    return Condition(label, scenario, params)


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("straight-line", "Table main_comparison: Straight Line (8 quads)", (_c("straight-line", "straight-line",
                                                                                n_drones=8),)),
    Family("swap-goal", "Table main_comparison: Swap Goal (8 quads)", (_c("swap-goal", "swap-goal", n_drones=8),)),
    Family("comm-frequency", "Table comm_freq: neighbor broadcast rate (Straight Line, 8 quads)",
           tuple(_c(f"{hz} Hz", "straight-line", n_drones=8, radio_rate_hz=float(hz)) for hz in (50, 45, 35, 25, 15, 5)),
           controllers=("learn",)),
    Family("scaling", "Scaling: 8 to 24 quads (Straight Line and Swap Goal)",
           tuple(_c(f"{s} {n}", s, n_drones=n) for s in ("straight-line", "swap-goal") for n in (8, 12, 16, 24))),
    Family("gap", "Gap test: one quad through gaps 0.6 to 0.2 m",
           tuple(_c(f"gap {g:.1f} m", "gap", n_drones=1, gap_m=g) for g in (0.6, 0.5, 0.4, 0.3, 0.2))),
    Family("unilateral-swap", "Unilateral swap (4 quads) through a wall",
           tuple(_c(f"gap {g:.1f} m", "unilateral-swap", n_drones=4, gap_m=g) for g in (0.5, 0.4, 0.3))),
    Family("bilateral-swap", "Bilateral swap (4 quads) along the diagonals, 0.5 m gaps",
           (_c("gap 0.5 m", "bilateral-swap", n_drones=4, gap_m=0.5),)),
    Family("high-conflict", "High conflict (3 quads, triangular obstacles)",
           (_c("high-conflict", "high-conflict", n_drones=3),)),
    Family("traversability", "Success against traversability bins (Straight Line, 8 quads, densities 0.1-1.0)",
           tuple(_c(f"density {d:.1f}", "straight-line", n_drones=8, density=d) for d in (0.1, 0.3, 0.5, 0.7, 1.0)),
           bins="traversability"),
)}


def get_family(name: str) -> Family:
    try:
        return FAMILIES[name]
    except KeyError:
        raise SimulationError(f"unknown experiment {name!r}; expected one of {', '.join(FAMILIES)}") from None


def controllers_for(family: Family, choice: str) -> tuple[str, ...]:
    """--controller learn | sbc | both (both: the family's default rows)."""
    if choice == "both":
        return family.controllers if len(family.controllers) > 1 else ("learn", "sbc")
    if choice in ("learn", "sbc", "tracking"):
        return (choice,)
    raise SimulationError(f"--controller {choice!r}: expected learn, sbc, tracking or both")
