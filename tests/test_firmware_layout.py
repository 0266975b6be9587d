"""firmware_app/src/learn_layout.h mirrors learn_hil/onboard/layout.py."""

from __future__ import annotations

import re

from learn_hil import wire
from learn_hil.firmware.build import SRC_DIR
from learn_hil.onboard import layout


def _defines() -> dict[str, str]:
    text = (SRC_DIR / "learn_layout.h").read_text()
    return {m.group(1): m.group(2) for m in re.finditer(r"#define\s+(LEARN_\w+)\s+([^\s/]+)", text)}


def _num(text: str) -> float:
    return float(text.rstrip("uUfF"))


def test_layout_header_matches_layout_py():
    d = _defines()
    expected = {
        "LEARN_SELF_DIM": layout.SELF_DIM, "LEARN_NEIGHBOR_K": layout.NEIGHBOR_K,
        "LEARN_NEIGHBOR_FEATURES": layout.NEIGHBOR_FEATURES, "LEARN_NEIGHBOR_DIM": layout.NEIGHBOR_DIM,
        "LEARN_TOF_SENSORS": layout.TOF_SENSORS, "LEARN_TOF_ZONES": layout.TOF_ZONES,
        "LEARN_TOF_DIM": layout.TOF_DIM, "LEARN_OBS_DIM": layout.OBS_DIM,
        "LEARN_SELF_OFFSET": layout.SELF_SLICE.start, "LEARN_NEIGHBOR_OFFSET": layout.NEIGHBOR_SLICE.start,
        "LEARN_TOF_OFFSET": layout.TOF_SLICE.start, "LEARN_GOAL_DIM": layout.GOAL_DIM,
        "LEARN_STATE_DIM": layout.STATE_DIM, "LEARN_ACTION_DIM": layout.ACTION_DIM,
        "LEARN_ATTENTION_TOKENS": layout.ATTENTION_TOKENS, "LEARN_ATTENTION_DIM": layout.ATTENTION_DIM,
        "LEARN_GOAL_POS_ERROR_CLIP_M": layout.GOAL_POS_ERROR_CLIP_M,
        "LEARN_NEIGHBOR_POS_CLIP_M": layout.NEIGHBOR_POS_CLIP_M,
        "LEARN_NEIGHBOR_VEL_CLIP_MPS": layout.NEIGHBOR_VEL_CLIP_MPS,
        "LEARN_NEIGHBOR_PLACEHOLDER_DP_X_M": layout.NEIGHBOR_PLACEHOLDER_DP_M[0],
        "LEARN_NEIGHBOR_PLACEHOLDER_DP_Y_M": layout.NEIGHBOR_PLACEHOLDER_DP_M[1],
        "LEARN_NEIGHBOR_PLACEHOLDER_DP_Z_M": layout.NEIGHBOR_PLACEHOLDER_DP_M[2],
        "LEARN_NEIGHBOR_TIMEOUT_MS": layout.NEIGHBOR_TIMEOUT_S * 1000,
        "LEARN_TOF_MAX_RANGE_M": layout.TOF_MAX_RANGE_M,
        "LEARN_TOF_VALID_STATUS_A": layout.TOF_VALID_STATUS[0],
        "LEARN_TOF_VALID_STATUS_B": layout.TOF_VALID_STATUS[1],
        "LEARN_TOF_RATE_HZ": layout.TOF_RATE_HZ, "LEARN_CONTROL_RATE_HZ": layout.CONTROL_RATE_HZ,
        "LEARN_NEIGHBOR_BROADCAST_HZ": layout.NEIGHBOR_BROADCAST_HZ,
        "LEARN_MODE_IDLE": wire.MODE_IDLE, "LEARN_MODE_LEARN": wire.MODE_LEARN,
        "LEARN_MODE_CLASSIC": wire.MODE_CLASSIC, "LEARN_MODE_STALE_HOLD": wire.MODE_STALE_HOLD,
        "LEARN_MODE_EMERGENCY": wire.MODE_EMERGENCY,
    }
    for name, value in expected.items():
        assert name in d, f"{name} missing from learn_layout.h"
        assert _num(d[name]) == float(value), f"{name}: header {d[name]} != layout.py {value}"
