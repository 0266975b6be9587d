"""numpy's power and arctan2 with libm's rounding on every CPU (`learn_hil/native/libm.c`).

numpy's AVX-512 builds compute pow, exp, log, atan, asin and atan2 of float64 with their own vectorised routines,
which differ from libm in the last bit on 5-10 % of inputs; without AVX-512 numpy calls libm. A training recipe's
samples pass through these (min-snap planning, the simulator's constants, the expert's class-K term and ToF view),
so with numpy's own they differed between an AVX-512 machine and an AVX2 one. These give the AVX2 machines' bits
everywhere. (Python floats already use libm: `math`, `float ** int`.)
"""

from __future__ import annotations

import numpy as np


def _binary(name: str, a, b) -> np.ndarray:
    from learn_hil.native import kernels, ptr

    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    a, b = np.asarray(a, order="C"), np.asarray(b, order="C")  # (0-d stays 0-d)
    out = np.empty(a.shape)
    getattr(kernels(), name)(a.size, ptr(a), ptr(b), ptr(out))
    return out


def power(base, exponent) -> np.ndarray:
    """`base ** exponent` elementwise (broadcast), float64, libm's pow."""
    return _binary("libmPow", base, exponent)


def arctan2(y, x) -> np.ndarray:
    """`np.arctan2(y, x)` elementwise (broadcast), float64, libm's atan2."""
    return _binary("libmAtan2", y, x)
