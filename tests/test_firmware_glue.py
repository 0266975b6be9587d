"""The firmware glue declares exactly wire.py's log groups and params; the app layout files exist."""

from __future__ import annotations

import re

from learn_hil import wire
from learn_hil.firmware.build import FIRMWARE_APP, SRC_DIR

LOG_TYPE = {"LOG_FLOAT": "float", "LOG_INT16": "int16_t", "LOG_UINT32": "uint32_t", "LOG_UINT16": "uint16_t",
            "LOG_UINT8": "uint8_t", "LOG_INT8": "int8_t", "LOG_INT32": "int32_t", "LOG_FP16": "FP16"}
PARAM_TYPE = {"PARAM_FLOAT": "float", "PARAM_UINT8": "uint8_t", "PARAM_UINT16": "uint16_t",
              "PARAM_UINT32": "uint32_t", "PARAM_INT8": "int8_t", "PARAM_INT16": "int16_t", "PARAM_INT32": "int32_t"}


def _app_text() -> str:
    return (SRC_DIR / "learn_app.c").read_text()


def test_log_groups_match_wire():
    text = _app_text()
    groups: dict[str, list[tuple[str, str]]] = {}
    for m in re.finditer(r"LOG_GROUP_START\((\w+)\)(.*?)LOG_GROUP_STOP\(\1\)", text, re.S):
        groups[m.group(1)] = [(name, LOG_TYPE[t]) for t, name in
                              re.findall(r"LOG_ADD\((\w+),\s*(\w+),", m.group(2))]
    expected = {g: [(v.name, v.ctype) for v in vs] for g, vs in wire.APP_LOG_GROUPS.items()}
    assert groups == expected
    for g, vs in groups.items():
        for name, _ in vs:
            assert len(g) + len(name) <= 24, f"{g}.{name} longer than the firmware allows"


def test_params_match_wire():
    text = _app_text()
    block = re.search(r"PARAM_GROUP_START\(learn\)(.*?)PARAM_GROUP_STOP\(learn\)", text, re.S).group(1)
    found = {}
    for types, name in re.findall(r"PARAM_ADD\(([\w |]+),\s*(\w+),", block):
        base = [t.strip() for t in types.split("|") if t.strip() != "PARAM_RONLY"][0]
        found[f"learn.{name}"] = PARAM_TYPE[base]
    assert found == wire.APP_PARAMS
    assert re.search(r"PARAM_UINT32\s*\|\s*PARAM_RONLY,\s*hash", block), "learn.hash must be read-only"


def test_glue_uses_force_mode_supervisor_and_rate():
    text = _app_text()
    for needle in ("controlModeForce", "normalizedForces", "supervisorAreMotorsAllowedToRun()",
                   "RATE_DO_EXECUTE", "p2pRegisterCB", "radiolinkSendP2PPacketBroadcast", "void appMain(void)",
                   "controllerOutOfTree(control_t *control"):
        assert needle in text, f"learn_app.c lacks {needle}"
    # the P2P packet is wire.P2P_NEIGHBOR: id byte + 6 floats = 25 bytes
    assert wire.P2P_NEIGHBOR.size == 25 and "pk.size = 25" in text


def test_core_has_no_firmware_headers():
    core = (SRC_DIR / "learn_core.c").read_text() + (SRC_DIR / "learn_core.h").read_text()
    includes = set(re.findall(r'#include\s+[<"]([\w./]+)[>"]', core))
    assert includes <= {"learn_core.h", "learn_layout.h", "learn_weights.h", "math.h", "stddef.h", "string.h",
                        "stdint.h"}, includes
    assert "malloc" not in core and "double" not in core


def test_out_of_tree_app_layout():
    make = (FIRMWARE_APP / "Makefile").read_text()
    assert "CRAZYFLIE_BASE ?=" in make and "OOT_CONFIG" in make and "tools/make/oot.mk" in make
    assert (FIRMWARE_APP / "Kbuild").read_text().strip() == "obj-y += src/"
    src_kbuild = (SRC_DIR / "Kbuild").read_text()
    for obj in ("learn_core.o", "learn_app.o", "learn_tof_deck.o"):
        assert f"obj-y += {obj}" in src_kbuild
    config = (FIRMWARE_APP / "app-config").read_text()
    for line in ("CONFIG_APP_ENABLE=y", "CONFIG_CONTROLLER_OOT=y", "CONFIG_APP_PRIORITY=", "CONFIG_APP_STACKSIZE="):
        assert line in config
