"""Wire formats shared by the drone side (virtual Crazyflie, firmware app) and the ground side.

One definition of each: the onboard app's log groups and params, and the P2P neighbor packet.
`firmware_app/src/learn_app.c` declares the same groups with LOG_ADD/PARAM_ADD; a test checks
that names and types agree.

Log groups of the app, and what they hold. Everything the policy consumed at a control step is
logged from one snapshot taken right after that step, so a recording can be replayed exactly:
    learnSt   estimator state given to the policy (float): p, v, quaternion xyzw, omega body
    learnGoal the goal given to the policy (float): p, v, a, omega, yaw
    learnNbr  the neighbor observation fed to the encoder (float): dp0, dv0, dp1, dv1
    learnTof  the latest ToF frame in millimetres (int16), flat index 8 * sensor + zone
    learnOut  the policy output (float): thrusts m1..m4 in [0, 1], attention 3 x 3 row-major
    learnInfo step counter, policy hash, ToF frame age, neighbor count, mode
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

# cflib log type names (LogConfig.add_variable) and their struct codes / sizes.
LOG_TYPES = {
    "uint8_t": ("B", 1), "uint16_t": ("H", 2), "uint32_t": ("I", 4),
    "int8_t": ("b", 1), "int16_t": ("h", 2), "int32_t": ("i", 4),
    "float": ("f", 4), "FP16": ("e", 2),
}
LOG_BLOCK_MAX_BYTES = 26
LOG_MAX_BLOCKS = 16
LOG_MAX_VARIABLES = 128


@dataclass(frozen=True)
class LogVar:
    group: str
    name: str
    ctype: str  # a key of LOG_TYPES

    @property
    def full_name(self) -> str:
        return f"{self.group}.{self.name}"

    @property
    def size(self) -> int:
        return LOG_TYPES[self.ctype][1]


def _group(group: str, ctype: str, names: list[str]) -> tuple[LogVar, ...]:
    return tuple(LogVar(group, n, ctype) for n in names)


APP_LOG_GROUPS: dict[str, tuple[LogVar, ...]] = {
    "learnSt": _group("learnSt", "float", ["px", "py", "pz", "vx", "vy", "vz",
                                           "qx", "qy", "qz", "qw", "wx", "wy", "wz"]),
    "learnGoal": _group("learnGoal", "float", ["px", "py", "pz", "vx", "vy", "vz",
                                               "ax", "ay", "az", "wx", "wy", "wz", "yaw"]),
    "learnNbr": _group("learnNbr", "float", [f"{k}{i}" for i in range(2)
                                             for k in ("dx", "dy", "dz", "vx", "vy", "vz")]),
    "learnTof": _group("learnTof", "int16_t", [f"r{i}" for i in range(32)]),
    "learnOut": _group("learnOut", "float", ["m1", "m2", "m3", "m4"]
                       + [f"a{q}{k}" for q in range(3) for k in range(3)]),
    "learnInfo": (LogVar("learnInfo", "step", "uint32_t"), LogVar("learnInfo", "hash", "uint32_t"),
                  LogVar("learnInfo", "tofAge", "uint16_t"), LogVar("learnInfo", "nbrCount", "uint8_t"),
                  LogVar("learnInfo", "mode", "uint8_t")),
}

# Telemetry group names used in missions -> the log groups they pull.
TELEMETRY_GROUPS = {
    "state": ("learnSt",),
    "goal": ("learnGoal",),
    "neighbors": ("learnNbr",),
    "tof": ("learnTof",),
    "output": ("learnOut",),
    "info": ("learnInfo",),
}

# Params of the app (group "learn") with cflib param type names; and firmware params we set.
APP_PARAMS: dict[str, str] = {
    "learn.enable": "uint8_t",  # 1: the policy flies when stabilizer.controller = 6
    "learn.thrustOff": "float",  # added to every normalised thrust before clipping
    "learn.ablateNbr": "uint8_t",  # 1: feed the placeholder instead of neighbors
    "learn.ctrlHz": "uint16_t",  # policy rate (divides the 1 kHz stabilizer loop)
    "learn.nbrHz": "uint16_t",  # own-state P2P broadcast rate
    "learn.tofAlpha": "float",  # exponential filter on ToF ranges; 1.0 = off
    "learn.staleMs": "uint16_t",  # ToF or neighbors older than this: safe behaviour
    "learn.hash": "uint32_t",  # read-only: hash of the weights compiled in
}
CONTROLLER_LEARN = 6  # stabilizer.controller value of the out-of-tree controller
CONTROLLER_PID = 1  # stock controller (in the virtual fleet: the SBC/tracking controller)

# Mode codes reported in learnInfo.mode.
MODE_IDLE, MODE_LEARN, MODE_CLASSIC, MODE_STALE_HOLD, MODE_EMERGENCY = 0, 1, 2, 3, 4

# P2P neighbor broadcast: {uint8 id; float x, y, z, vx, vy, vz}, world frame, metres.
P2P_PORT = 0
P2P_NEIGHBOR = struct.Struct("<B6f")


def pack_neighbor(drone_id: int, pos_m, vel_mps) -> bytes:
    return P2P_NEIGHBOR.pack(drone_id, *pos_m, *vel_mps)


def unpack_neighbor(data: bytes) -> tuple[int, tuple[float, float, float], tuple[float, float, float]]:
    drone_id, x, y, z, vx, vy, vz = P2P_NEIGHBOR.unpack(data[: P2P_NEIGHBOR.size])
    return drone_id, (x, y, z), (vx, vy, vz)
