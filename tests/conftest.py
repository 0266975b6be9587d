"""Session-wide fixtures: the flights that several test files reuse (flown ONCE per session).

`bilateral_flight`: `missions/bilateral_swap.yaml` flown on the virtual fleet through the real
cflib with the SBC baseline (~20 s; `policy.controller: sbc`, so that the fleet, analysis and replay
tests see a contact-free flight every time).
`bilateral_learn_flight`: the same mission as shipped, flown by the LEARN policy in the C core (the
README's first command).
`ccore_hover_flight`: a short hover flown by the C-core policy (a fresh exported actor named in
the mission's `policy.checkpoint`), so that replay parity can be checked on a real flight log.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

MISSIONS = Path(__file__).resolve().parents[1] / "missions"


@dataclasses.dataclass
class FlownMission:
    mission: object
    summary: object  # learn_hil.fleet.FlightSummary
    log_path: Path
    checkpoint: Path | None = None


@pytest.fixture(scope="session")
def bilateral_flight(tmp_path_factory) -> FlownMission:
    from learn_hil.fleet import run_mission
    from learn_hil.mission import load_mission

    path = MISSIONS / "bilateral_swap.yaml"
    tmp = tmp_path_factory.mktemp("bilateral")
    mission = load_mission(path)
    mission = dataclasses.replace(mission, policy=dataclasses.replace(mission.policy, controller="sbc"))
    summary = run_mission(mission, backend="virtual", out_dir=tmp, progress=False, base_port=19620,
                          cache_dir=tmp / "toc")
    return FlownMission(mission, summary, Path(summary.log_path))


@pytest.fixture(scope="session")
def bilateral_learn_flight(tmp_path_factory) -> FlownMission:
    from learn_hil.fleet import run_mission
    from learn_hil.mission import load_mission

    tmp = tmp_path_factory.mktemp("bilateral_learn")
    mission = load_mission(MISSIONS / "bilateral_swap.yaml")
    summary = run_mission(mission, backend="virtual", out_dir=tmp, progress=False, base_port=19670,
                          cache_dir=tmp / "toc")
    return FlownMission(mission, summary, Path(summary.log_path))


@pytest.fixture(scope="session")
def ccore_hover_flight(tmp_path_factory) -> FlownMission:
    """hover.yaml shortened (1 s take-off, 0.3 s holds) with a fresh policy flying in the C core."""
    from learn_hil.fleet import run_mission
    from learn_hil.mission import load_mission
    from learn_hil.policy.checkpoint import fresh_actor, save_checkpoint

    tmp = tmp_path_factory.mktemp("ccore_hover")
    ckpt = tmp / "fresh.pt"
    save_checkpoint(ckpt, fresh_actor(7))
    text = (MISSIONS / "hover.yaml").read_text()
    text = text.replace("takeoff: {height_m: 0.8, duration_s: 2.0}", "takeoff: {height_m: 0.8, duration_s: 1.0}")
    text = text.replace("hover_before_s: 1.0, hover_after_s: 5.0", "hover_before_s: 0.3, hover_after_s: 0.3")
    text += f"\npolicy: {{controller: learn, checkpoint: '{ckpt}'}}\n"
    path = tmp / "hover_ccore.yaml"
    path.write_text(text)
    m = load_mission(path)
    assert m.takeoff.duration_s == 1.0 and m.policy.checkpoint == str(ckpt)
    summary = run_mission(m, backend="virtual", out_dir=tmp, progress=False, base_port=19640, cache_dir=tmp / "toc")
    return FlownMission(m, summary, Path(summary.log_path), ckpt)
