"""Host-compiled numeric kernels, one C file per idea (dynamics.c, tof.c, collisions.c,
neighbors.c, radio.c, trajectory.c, active_set.c, sbc.c, attitude.c, actor_fit.c, adam.c, libm.c; common.h):
built once per machine, loaded with ctypes.

`kernels()` compiles the C files of `learn_hil/native/` with the host compiler into one library

    $LEARN_HIL_CACHE_DIR (default ~/.cache/learn-hil)/native/kernels-<key>/libkernels.so

(<key> covers the source, the flags and the compiler; written under a temporary name and renamed,
so concurrent processes never load a half-written file) and returns the loaded library with its
signatures declared. `ptr(a)` is the address of a C-contiguous array for the calls.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import threading
from pathlib import Path

import numpy as np

from learn_hil.firmware.build import (
    HOST_CC,
    WARNING_FLAGS,
    cache_root,
    compiler_id,
    find_compiler,
    run_compiler,
)

NATIVE_DIR = Path(__file__).parent
SOURCES = tuple(sorted(NATIVE_DIR.glob("*.c")))
HEADERS = tuple(sorted(NATIVE_DIR.glob("*.h")))
# (no -Werror at run time: a newer compiler's new warning must not stop a user's simulation; the
# test suite compiles the sources with WARNING_FLAGS, -Werror included)
# (-Wno-psabi: actor_fit.c's vector helpers take and return vectors but are always inlined, so no call passes one
# across the ABI GCC notes a change of; its diagnostic pragma silences the warning, not the note)
CFLAGS = ["-std=c11", "-O2", "-fPIC", "-ffp-contract=off", "-Wno-psabi",
          *[f for f in WARNING_FLAGS if f != "-Werror"]]

_P = ctypes.c_void_p
_I32 = ctypes.c_int32
_I64 = ctypes.c_int64
_D = ctypes.c_double
_SIGNATURES = {
    "simAdvance": (None, [_I32, _I32, _P, _P, _P, _P, _P, _P, _P, _P, _P, _I64]),
    "simCastRays": (None, [_I32, _I32, _P, _P, _P, _P, _P, _P, _P, _I32, _D, _P]),
    "simTofFrames": (None, [_I32, _P, _I32, _I32, _P, _P, _P, _P, _P, _P, _I32, _D, _P, _P]),
    "tofQuantize": (None, [_I32, _P, _D, _P]),
    "rotToQuat": (None, [_I32, _P, _P]),
    "simEstimate": (None, [_I32, _P, _P, _P, _P, _P, _P]),
    "flatOutputs": (None, [_I32, _P, _P, _P, _P, _D, _P, _P]),
    "flatGoal": (None, [_I32, _P, _D, _P]),
    "radioDue": (_I32, [_I32, _P, _D, _D, _D, _P, _P]),
    "radioDeliver": (_I64, [_I32, _I32, _P, _D, _P, _P, _P, _D, _P, _P, _P, _P, _P]),
    "trajEvaluate": (None, [_I32, _I32, _I32, _P, _I64, _I64, _P, _P, _P, _P, _D, _P, _P]),
    "simCollide": (_I32, [_I32, _I32, _I32] + [_P] * 24),
    "qpActiveSet": (_I32, [_I32, _I32, _P, _P, _P, _P, _D, _D, _I32, _P, _P, _P]),
    "actorFitCacheFloats": (_I64, [_I32, _I32, _I32]),
    "actorFitForward": (_I32, [_I32, _I32, _I32, _P, _P, _P, _P, _P]),
    "actorFitBackward": (_I32, [_I32, _I32, _I32, _P, _P, _P, _P, _P]),
    "adamStep": (_D, [_I32, _P, _P, _P, _P, _P, _D, _D, _D, _D, _D, _P, _D]),
    "sbcRows": (None, [_I32, _I32, _I32, _I32] + [_P] * 14),
    "sbcObstacleSurface": (None, [_I32, _I32, _I32, _P, _P, _P, _P, _P]),
    "sbcGatherObstacles": (None, [_I32, _I32, _I32, _I32, _I32, _P, _P, _P, _P, _D, _P, _P, _P]),
    "sbcTofView": (None, [_I32, _I32, _P, _P, _P, _P, _P, _I32, _P, _D, _D, _P]),
    "attLimit": (None, [_I32, _P, _D, _D, _D]),
    "attDesiredRotation": (None, [_I32, _P, _P, _P]),
    "attWrench": (None, [_I32] + [_P] * 10),
    "attThrusts": (None, [_I32] + [_P] * 10),
    "attMix": (None, [_I32, _P, _P, _P, _P]),
    "libmPow": (None, [_I64, _P, _P, _P]),
    "libmAtan2": (None, [_I64, _P, _P, _P]),
    "nbrObservation": (None, [_I32, _I32, _I32, _P, _P, _P, _P, _P, _P, _I32, _P, _P, _D, _D, _P, _I32, _P, _P]),
}
_LIB: ctypes.CDLL | None = None
_LOCK = threading.Lock()


def build() -> Path:
    """Path of the built shared library (compiled on first use, then cached)."""
    cc = find_compiler(HOST_CC, "the compiled numeric kernels (learn_hil/native)")
    digest = hashlib.sha256()
    for path in SOURCES + HEADERS:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(" ".join(CFLAGS).encode() + compiler_id(cc).encode())
    key = digest.hexdigest()[:12]
    build_dir = cache_root().parent / "native" / f"kernels-{key}"
    lib = build_dir / "libkernels.so"
    if not lib.is_file():
        build_dir.mkdir(parents=True, exist_ok=True)
        tmp = build_dir / f".libkernels.{os.getpid()}.so"
        run_compiler([cc, *CFLAGS, "-shared", "-o", str(tmp), *map(str, SOURCES), "-lm"], build_dir,
                     "native kernels build")
        tmp.replace(lib)
    return lib


def kernels() -> ctypes.CDLL:
    """The loaded kernel library (built and loaded once per process)."""
    global _LIB
    with _LOCK:
        if _LIB is None:
            lib = ctypes.CDLL(str(build()))
            for name, (restype, argtypes) in _SIGNATURES.items():
                fn = getattr(lib, name)
                fn.restype, fn.argtypes = restype, argtypes
            _LIB = lib
        return _LIB


def _data_offset() -> int | None:
    """Where a numpy array object holds its data pointer (numpy's C ABI: `PyArrayObject_fields.data` right after the
    object header, what PyArray_DATA reads), checked on a probe array; None where it is not there."""
    probe = np.zeros(3)
    offset = object.__basicsize__
    if ctypes.c_void_p.from_address(id(probe) + offset).value == probe.__array_interface__["data"][0]:
        return offset
    return None


_DATA_OFFSET = _data_offset()


def ptr(a: np.ndarray | None) -> int | None:
    """Address of the data of a C-contiguous array (None -> NULL). Read from the array object's data field (about
    0.13 us; `__array_interface__` builds a dict, about 0.8 us, a step's hundred calls 8 % of a rollout's time)."""
    if a is None:
        return None
    if _DATA_OFFSET is not None and type(a) is np.ndarray:
        return ctypes.c_void_p.from_address(id(a) + _DATA_OFFSET).value
    return a.__array_interface__["data"][0]


def tensor_pointers(tensors) -> ctypes.Array:
    """The data addresses of C-contiguous torch tensors, as a C array of pointers (a kernel's `float *const *`)."""
    return (ctypes.c_void_p * len(tensors))(*[t.data_ptr() for t in tensors])


def contiguous(a: np.ndarray, dtype=np.float64) -> np.ndarray:
    """`a` itself when it is C-contiguous of `dtype`, else a converted copy."""
    if a.dtype == dtype and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=dtype)


def broadcast_contiguous(a, shape: tuple[int, ...], dtype=np.float64) -> np.ndarray:
    """`a` as a C-contiguous array of `shape` and `dtype`: itself where it is one, else broadcast and copied."""
    a = np.asarray(a, dtype=dtype)
    return contiguous(a if a.shape == shape else np.broadcast_to(a, shape), dtype)


class PointerCache:
    """The addresses of a fixed set of arrays that kernels read and write in place, taken again
    only when one of them was replaced (an identity check per call instead of an address lookup
    per array); on a replacement each array is checked to be C-contiguous, writeable, of its dtype."""

    def __init__(self) -> None:
        self._held: tuple[np.ndarray, ...] = ()
        self._ptrs: tuple[int, ...] = ()

    def of(self, arrays: tuple[np.ndarray, ...], dtypes: tuple) -> tuple[int, ...]:
        held = self._held
        if len(arrays) == len(held) and all(a is b for a, b in zip(arrays, held, strict=True)):
            return self._ptrs
        for a, kind in zip(arrays, dtypes, strict=True):
            if not (a.dtype == kind and a.flags.c_contiguous and a.flags.writeable):
                raise ValueError(f"kernel arrays must be C-contiguous writeable {np.dtype(kind)}, "
                                 f"got {a.dtype} of shape {a.shape}")
        self._held, self._ptrs = tuple(arrays), tuple(ptr(a) for a in arrays)
        return self._ptrs
