"""ctypes binding to the host build of the C policy core: N independent drone contexts.

`CorePolicy(n_drones, checkpoint)` builds (or reuses from the cache) `liblearncore.so` compiled
with that checkpoint's weights (`learn_hil.firmware.build.build_host_library`), allocates one
`learn_ctx_t` per drone in a numpy buffer and steps them one by one (`step`) or all in one C
call (`step_batch`, used by replay and the virtual fleet). It runs exactly the code that flies:
`firmware_app/src/learn_core.c`.

Inputs and outputs follow `learn_hil.onboard.layout`: state (13,), goal (13,), ToF (32,) int16
mm, neighbor observation (12,); thrust (4,) in [0, 1], attention (9,) row-major; all float32.
"""

from __future__ import annotations

import ctypes
import threading
from pathlib import Path

import numpy as np

from learn_hil.errors import FirmwareError
from learn_hil.onboard import layout

_LIBS: dict[str, ctypes.CDLL] = {}
_LIBS_LOCK = threading.Lock()

_P = ctypes.c_void_p
_U8 = ctypes.c_uint8
_U16 = ctypes.c_uint16
_U32 = ctypes.c_uint32
_I32 = ctypes.c_int32
_F = ctypes.c_float

_SIGNATURES = {
    "learnCoreInit": (None, [_P]),
    "learnCoreConfigure": (None, [_P, _F, _U8, _F, _U16]),
    "learnCoreSetTofFrame": (None, [_P, _P, _P]),
    "learnCoreSetTofMeters": (None, [_P, _P]),
    "learnCoreNeighborUpdate": (None, [_P, _U8, _P, _P, _U32]),
    "learnCoreNeighborUpdateBatch": (None, [_P, _I32, _P, _P, _P, _P, _U32]),
    "learnCoreSetNeighborObs": (None, [_P, _P]),
    "learnCoreSetSelfId": (None, [_P, _I32]),
    "learnCoreStep": (_U8, [_P, _P, _P, _U32, _P, _P]),
    "learnCoreStepBatch": (None, [_P, _I32, _P, _P, _P, _P, _P, _P, _P, _P, _P, _P, _P]),
    "learnCoreStepSequence": (None, [_P, _I32, _P, _P, _P, _P, _P, _P, _P, _P, _P, _P, _P]),
    "learnCoreNeighborObs": (None, [_P, _P]),
    "learnCoreObservation": (None, [_P, _P]),
    "learnCoreNeighborCount": (_U8, [_P]),
    "learnCoreTofAgeMs": (_U32, [_P, _U32]),
    "learnCorePolicyHash": (_U32, []),
    "learnCoreHidden": (_I32, []),
    "learnCoreContextSize": (_I32, []),
}


def load_library(path: str | Path) -> ctypes.CDLL:
    """Load (once per process) a built liblearncore.so and declare its signatures."""
    key = str(path)
    with _LIBS_LOCK:
        lib = _LIBS.get(key)
        if lib is None:
            try:
                lib = ctypes.CDLL(key)
            except OSError as exc:
                raise FirmwareError(f"{path}: cannot load the host C core: {exc}") from None
            for name, (restype, argtypes) in _SIGNATURES.items():
                fn = getattr(lib, name, None)
                if fn is None:
                    raise FirmwareError(f"{path}: symbol {name} missing (stale build?)")
                fn.restype = restype
                fn.argtypes = argtypes
            _LIBS[key] = lib
    return lib


def _f32(x, size: int, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(x, dtype=np.float32).reshape(-1))
    if arr.size != size:
        raise FirmwareError(f"{name}: expected {size} values, got {arr.size}")
    return arr


def _ptr(arr: np.ndarray | None):
    return None if arr is None else arr.ctypes.data


class CorePolicy:
    """N independent onboard policy cores (one `learn_ctx_t` each) in this process."""

    def __init__(self, n_drones: int, checkpoint: str | Path | None = None, *, weights=None):
        """`checkpoint`: a policy file, or None for the shipped policy (a fresh H = 32 one while
        none is shipped). `weights`: a LearnActor or canonical arrays instead of a file."""
        from learn_hil.firmware.build import build_host_library

        if n_drones < 1:
            raise FirmwareError(f"CorePolicy: n_drones must be >= 1, got {n_drones}")
        build = build_host_library(weights if weights is not None else checkpoint)
        self.library_path = build.path
        self._lib = load_library(build.path)
        self.n_drones = int(n_drones)
        self.hidden = int(self._lib.learnCoreHidden())
        self.policy_hash = f"{self._lib.learnCorePolicyHash() & 0xFFFFFFFF:08x}"
        if self.policy_hash != build.policy_hash:
            raise FirmwareError(f"{build.path}: reports policy hash {self.policy_hash}, expected "
                                f"{build.policy_hash} (stale cache? delete {build.build_dir})")
        self._ctx_size = int(self._lib.learnCoreContextSize())
        self._ctx = np.zeros(self.n_drones * self._ctx_size + 16, dtype=np.uint8)
        self._base = (self._ctx.ctypes.data + 15) & ~15  # 16-byte aligned contexts
        self._params = np.zeros(self.n_drones, dtype=[("thrust_offset", "f4"), ("ablate", "u1"),
                                                      ("tof_alpha", "f4"), ("stale_ms", "u2")])
        self.reset()

    # --- contexts -------------------------------------------------------------------------
    def _c(self, drone: int) -> int:
        if not 0 <= drone < self.n_drones:
            raise FirmwareError(f"drone index {drone} out of range 0..{self.n_drones - 1}")
        return self._base + drone * self._ctx_size

    def reset(self, drone: int | None = None) -> None:
        """Re-initialise one drone's context (or all): empty table, ToF at max range, default params."""
        from learn_hil.onboard.loop import DEFAULT_STALE_MS

        drones = range(self.n_drones) if drone is None else [drone]
        for d in drones:
            self._lib.learnCoreInit(self._c(d))
            self._params[d] = (0.0, 0, 1.0, DEFAULT_STALE_MS)
            self._apply_params(d)

    def _apply_params(self, d: int) -> None:
        p = self._params[d]
        self._lib.learnCoreConfigure(self._c(d), float(p["thrust_offset"]), int(p["ablate"]),
                                     float(p["tof_alpha"]), int(p["stale_ms"]))

    def set_params(self, drone: int, *, thrust_offset=None, ablate_neighbors=None, tof_alpha=None,
                   stale_ms=None) -> None:
        """The app's params: learn.thrustOff, learn.ablateNbr, learn.tofAlpha (1 = off), learn.staleMs."""
        p = self._params
        if thrust_offset is not None:
            p["thrust_offset"][drone] = float(thrust_offset)
        if ablate_neighbors is not None:
            p["ablate"][drone] = 1 if ablate_neighbors else 0
        if tof_alpha is not None:
            if not 0.0 < float(tof_alpha) <= 1.0:
                raise FirmwareError(f"tof_alpha must be in (0, 1], got {tof_alpha!r}")
            p["tof_alpha"][drone] = float(tof_alpha)
        if stale_ms is not None:
            if not 0 <= int(stale_ms) <= 65535:
                raise FirmwareError(f"stale_ms must be in 0..65535, got {stale_ms!r}")
            p["stale_ms"][drone] = int(stale_ms)
        self._apply_params(drone)

    def set_self_id(self, drone: int, self_id: int) -> None:
        """Own radio id of `drone`: its own broadcasts are never stored in its table."""
        self._lib.learnCoreSetSelfId(self._c(drone), int(self_id))

    # --- inputs ---------------------------------------------------------------------------
    def set_tof_frame(self, drone: int, tof_mm: np.ndarray, status: np.ndarray | None = None) -> None:
        """A new ToF frame (32,) int16 mm (+ status (32,) uint8, valid = 5 or 9)."""
        mm = np.ascontiguousarray(np.asarray(tof_mm).reshape(-1), dtype=np.int16)
        if mm.size != layout.TOF_DIM:
            raise FirmwareError(f"tof_mm: expected {layout.TOF_DIM} values, got {mm.size}")
        st = None
        if status is not None:
            st = np.ascontiguousarray(np.asarray(status).reshape(-1), dtype=np.uint8)
            if st.size != layout.TOF_DIM:
                raise FirmwareError(f"status: expected {layout.TOF_DIM} values, got {st.size}")
        self._lib.learnCoreSetTofFrame(self._c(drone), _ptr(mm), _ptr(st))

    def set_tof_m(self, drone: int, tof_m: np.ndarray) -> None:
        """A new ToF frame already in metres (32,) float (the simulator's tof_m)."""
        tof = _f32(tof_m, layout.TOF_DIM, "tof_m")  # bound: a temporary would be freed before the call
        self._lib.learnCoreSetTofMeters(self._c(drone), _ptr(tof))

    def neighbor_update(self, drone: int, neighbor_id: int, pos_m, vel_mps, now_ms: int) -> None:
        """A P2P packet of `neighbor_id` (world position, velocity) into `drone`'s table."""
        pos = _f32(pos_m, 3, "pos_m")
        vel = _f32(vel_mps, 3, "vel_mps")
        self._lib.learnCoreNeighborUpdate(self._c(drone), int(neighbor_id) & 0xFF, _ptr(pos), _ptr(vel),
                                          int(now_ms) & 0xFFFFFFFF)

    def neighbor_update_batch(self, drones, neighbor_ids, pos_m, vel_mps, now_ms: int) -> None:
        """P2P packets heard at `now_ms` in one C call: packet k of `neighbor_ids[k]` (world
        position pos_m[k], velocity vel_mps[k]) into drone `drones[k]`'s table, in order.

        drones, neighbor_ids (P,) ints; pos_m, vel_mps (P, 3). Same effect as P calls of
        `neighbor_update`."""
        rows = np.ascontiguousarray(np.asarray(drones).reshape(-1), dtype=np.int32)
        n = rows.size
        if n == 0:
            return
        if rows.min() < 0 or rows.max() >= self.n_drones:
            raise FirmwareError(f"drone indices must be in 0..{self.n_drones - 1}, got {rows.min()}..{rows.max()}")
        ids = np.ascontiguousarray(np.asarray(neighbor_ids).reshape(-1).astype(np.int64) & 0xFF, dtype=np.uint8)
        if ids.size != n:
            raise FirmwareError(f"neighbor_ids: expected {n} values, got {ids.size}")
        pos = _f32(pos_m, 3 * n, "pos_m")
        vel = _f32(vel_mps, 3 * n, "vel_mps")
        self._lib.learnCoreNeighborUpdateBatch(self._base, n, _ptr(rows), _ptr(ids), _ptr(pos), _ptr(vel),
                                               int(now_ms) & 0xFFFFFFFF)

    def set_neighbor_obs(self, drone: int, neighbor_obs12) -> None:
        """Feed the neighbor observation (12,) directly (simulator table, replay of learnNbr)."""
        nbr = _f32(neighbor_obs12, 12, "neighbor_obs12")  # bound: a temporary would be freed early
        self._lib.learnCoreSetNeighborObs(self._c(drone), _ptr(nbr))

    # --- stepping -------------------------------------------------------------------------
    def step(self, drone: int, state13, goal13, now_ms: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One control step of `drone` -> (thrust (4,), attention (9,), neighbor_obs (12,)) float32."""
        state = _f32(state13, layout.STATE_DIM, "state13")
        goal = _f32(goal13, layout.GOAL_DIM, "goal13")
        thrust = np.empty(layout.ACTION_DIM, np.float32)
        attention = np.empty(layout.ATTENTION_DIM, np.float32)
        nbr = np.empty(layout.NEIGHBOR_DIM, np.float32)
        c = self._c(drone)
        self.last_mode = int(self._lib.learnCoreStep(c, _ptr(state), _ptr(goal), int(now_ms) & 0xFFFFFFFF,
                                                     _ptr(thrust), _ptr(attention)))
        self._lib.learnCoreNeighborObs(c, _ptr(nbr))
        return thrust, attention, nbr

    def _rows(self, n: int, states, goals, now_ms, tof_mm, tof_new, neighbor_obs, neighbor_new):
        """C arguments for n rows -> (args, outs, keep). `keep` holds every converted input
        array: the caller must keep it alive until the C call returns, since `args` are bare
        addresses (a temporary freed early would be read after it is gone)."""
        st = np.ascontiguousarray(np.asarray(states, np.float32).reshape(n, layout.STATE_DIM))
        gl = np.ascontiguousarray(np.asarray(goals, np.float32).reshape(n, layout.GOAL_DIM))
        now = np.ascontiguousarray(np.broadcast_to(np.asarray(now_ms, np.int64) & 0xFFFFFFFF, (n,))
                                   .astype(np.uint32))
        tmm = tnew = nobs = nnew = None
        if tof_mm is not None:
            tmm = np.ascontiguousarray(np.asarray(tof_mm).reshape(n, layout.TOF_DIM), dtype=np.int16)
            tnew = np.ascontiguousarray(np.ones(n, np.uint8) if tof_new is None
                                        else np.asarray(tof_new).reshape(n).astype(np.uint8))
        if neighbor_obs is not None:
            nobs = np.ascontiguousarray(np.asarray(neighbor_obs, np.float32).reshape(n, layout.NEIGHBOR_DIM))
            nnew = np.ascontiguousarray(np.ones(n, np.uint8) if neighbor_new is None
                                        else np.asarray(neighbor_new).reshape(n).astype(np.uint8))
        outs = (np.empty((n, layout.ACTION_DIM), np.float32), np.empty((n, layout.ATTENTION_DIM), np.float32),
                np.empty((n, layout.NEIGHBOR_DIM), np.float32), np.empty(n, np.uint8))
        keep = (st, gl, now, tmm, tnew, nobs, nnew)
        args = (*(_ptr(a) for a in keep), *(_ptr(o) for o in outs))
        return args, outs, keep

    def step_batch(self, states, goals, now_ms, *, tof_mm=None, tof_new=None, neighbor_obs=None,
                   neighbor_new=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Step all drones in one C call.

        states, goals (n, 13); now_ms scalar or (n,); optional tof_mm (n, 32) int16 with tof_new (n,)
        bool, neighbor_obs (n, 12) with neighbor_new (n,) bool. Returns thrust (n, 4), attention
        (n, 9), neighbor_obs fed (n, 12) float32 and mode (n,) uint8.
        """
        n = self.n_drones
        args, outs, keep = self._rows(n, states, goals, now_ms, tof_mm, tof_new, neighbor_obs, neighbor_new)
        self._lib.learnCoreStepBatch(self._base, n, *args)
        del keep  # the inputs stay alive until here
        return outs

    def step_sequence(self, drone: int, states, goals, now_ms, *, tof_mm=None, tof_new=None, neighbor_obs=None,
                      neighbor_new=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Run `drone` through T consecutive steps in one C call (replay of a recording).

        Same arrays as `step_batch` with rows = time steps: states, goals (T, 13), now_ms (T,),
        tof_mm (T, 32) + tof_new (T,), neighbor_obs (T, 12) + neighbor_new (T,).
        """
        n = int(np.asarray(states).reshape(-1, layout.STATE_DIM).shape[0])
        args, outs, keep = self._rows(n, states, goals, now_ms, tof_mm, tof_new, neighbor_obs, neighbor_new)
        self._lib.learnCoreStepSequence(self._c(drone), n, *args)
        del keep  # the inputs stay alive until here
        return outs

    # --- introspection --------------------------------------------------------------------
    def observation(self, drone: int) -> np.ndarray:
        """The full observation (62,) of the last step (self, neighbor and ToF parts as fed)."""
        out = np.empty(layout.OBS_DIM, np.float32)
        self._lib.learnCoreObservation(self._c(drone), _ptr(out))
        return out

    def neighbor_count(self, drone: int) -> int:
        return int(self._lib.learnCoreNeighborCount(self._c(drone)))

    def tof_age_ms(self, drone: int, now_ms: int) -> int:
        """ms since the ToF frame in use was consumed (65535 before the first frame)."""
        return int(self._lib.learnCoreTofAgeMs(self._c(drone), int(now_ms) & 0xFFFFFFFF))
