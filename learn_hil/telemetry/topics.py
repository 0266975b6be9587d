"""Topics, frames, schemas and the per-sample columns of a recording: defined once, here.

MCAP layout (protobuf everywhere; Foxglove's well-known schemas where one fits):

    topic               schema                         rate
    /cfNN/telemetry     learn_hil.DroneSample          every sample of drone NN
    /tf                 foxglove.FrameTransforms       every sample (frame world -> cfNN)
    /scene/obstacles    foxglove.SceneUpdate           once at t = 0 (cylinders + room box)
    /cfNN/plan          foxglove.PosesInFrame          once per trajectory upload
    /log                foxglove.Log                   events

Message log_time = the sample's flight time in ns (negative times clamp to 0); every Foxglove
message's own `timestamp` equals it. Frames: root `world` (ENU, metres), children `cf01`...
named by `Mission.fleet[i].name` (fallback `drone_frame(id)`).

Sample columns (`FlightRecorder.add_samples` keys, leading dimension n samples). Floats are
stored as float32 (what the drone logs), time as float64; reading gives back these dtypes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learn_hil.onboard import layout

SCHEMA_VERSION = "1"
PACKAGE = "learn_hil"
SAMPLE_MESSAGE = "DroneSample"
SAMPLE_SCHEMA = f"{PACKAGE}.{SAMPLE_MESSAGE}"
PROTO_FILE_NAME = "learn_hil/telemetry/proto/learn_hil_telemetry.proto"

WORLD_FRAME = "world"
TOPIC_TF = "/tf"
TOPIC_OBSTACLES = "/scene/obstacles"
TOPIC_LOG = "/log"

SCHEMA_FRAME_TRANSFORMS = "foxglove.FrameTransforms"
SCHEMA_SCENE_UPDATE = "foxglove.SceneUpdate"
SCHEMA_POSES_IN_FRAME = "foxglove.PosesInFrame"
SCHEMA_LOG = "foxglove.Log"

# Metadata record names and attachment names of every recording.
METADATA_RECORDING = "learn_hil.recording"
ATTACH_MISSION_YAML = "mission.yaml"
ATTACH_MISSION_JSON = "mission.json"
ATTACH_TRAJECTORIES = "trajectories.json"

LOG_LEVELS = {"debug": 1, "info": 2, "warning": 3, "warn": 3, "error": 4, "fatal": 5}
LOG_LEVEL_NAMES = {1: "debug", 2: "info", 3: "warning", 4: "error", 5: "fatal", 0: "unknown"}


def drone_frame(drone_id: int) -> str:
    """Default frame id / topic prefix of a drone: cf01, cf02, ..."""
    return f"cf{drone_id:02d}"


def telemetry_topic(frame: str) -> str:
    return f"/{frame}/telemetry"


def plan_topic(frame: str) -> str:
    return f"/{frame}/plan"


@dataclass(frozen=True)
class Column:
    """One per-sample column: its key, protobuf field, storage dtype and width (0: scalar)."""

    key: str
    field: str
    number: int
    dtype: str  # numpy storage dtype (little-endian)
    width: int  # 0 for a scalar
    unit: str
    doc: str

    @property
    def proto_type(self) -> str:
        return {"<f8": "double", "<f4": "float", "<u4": "fixed32", "<i4": "sfixed32"}[self.dtype]


# Field 1 is a bit mask of the columns a sample carries (bit i = COLUMNS[i]); field 2 the drone.
FIELD_MASK_NUMBER = 1
FIELD_DRONE_NUMBER = 2
COLUMNS: tuple[Column, ...] = (
    Column("t_s", "time_s", 3, "<f8", 0, "s", "flight time (MCAP log time)"),
    Column("onboard_ms", "onboard_ms", 4, "<u4", 0, "ms", "the drone's own timestamp"),
    Column("pos_m", "position_m", 5, "<f4", 3, "m", "estimated position, world"),
    Column("vel_mps", "velocity_mps", 6, "<f4", 3, "m/s", "estimated velocity, world"),
    Column("quat_xyzw", "quat_xyzw", 7, "<f4", 4, "", "attitude quaternion body->world x, y, z, w"),
    Column("omega_radps", "omega_radps", 8, "<f4", 3, "rad/s", "body rates"),
    Column("tof_mm", "tof_mm", 9, "<i4", layout.TOF_DIM, "mm", "ToF ranges, flat index 8*sensor+zone"),
    Column("goal", "goal", 10, "<f4", layout.GOAL_DIM, "", "goal p, v, a, omega, yaw"),
    Column("neighbor_obs", "neighbor_obs", 11, "<f4", layout.NEIGHBOR_DIM, "", "neighbor obs fed (dp0, dv0, dp1, dv1)"),
    Column("thrust", "thrust", 12, "<f4", layout.ACTION_DIM, "", "normalised rotor thrusts m1..m4"),
    Column("attention", "attention", 13, "<f4", layout.ATTENTION_DIM, "", "attention 3x3 row-major"),
    Column("battery_v", "battery_v", 14, "<f4", 0, "V", "battery voltage"),
    Column("link_quality", "link_quality", 15, "<f4", 0, "", "link quality 0..1"),
    Column("mode", "mode", 16, "<u4", 0, "", "learnInfo.mode code (wire.MODE_*)"),
    Column("step", "step", 17, "<u4", 0, "", "policy step counter"),
)
COLUMN_BY_KEY = {c.key: c for c in COLUMNS}
# dtypes handed back by read_recording (what add_samples documents).
OUTPUT_DTYPES = {
    "t_s": np.float64, "onboard_ms": np.uint32, "tof_mm": np.int16, "mode": np.uint8, "step": np.uint32,
}


# key -> (output dtype, width): the fast lookup add_samples uses.
COLUMN_SPEC = {c.key: (np.dtype(OUTPUT_DTYPES.get(c.key, np.float32)), c.width) for c in COLUMNS}


def output_dtype(key: str) -> np.dtype:
    return np.dtype(OUTPUT_DTYPES.get(key, np.float32))


def column_shape(key: str, n: int) -> tuple[int, ...]:
    width = COLUMN_BY_KEY[key].width
    return (n,) if width == 0 else (n, width)
