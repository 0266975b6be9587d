"""What makes a recording self-describing: mission and trajectories as attachments.

Trajectories are stored as JSON of their coefficients `(n_pieces, 4, 8)` (axes x, y, z, yaw,
ascending powers of local time) and `durations_s (n_pieces,)` per drone; floats round-trip
exactly through JSON. The mission is stored as its YAML text (or a YAML dump when it was built
in code) and as JSON of its dataclasses, so it can be rebuilt without the mission loader.
"""

from __future__ import annotations

import dataclasses
import json
import types
import typing
from typing import Any

import numpy as np


class StoredTrajectory:
    """Fallback for `learn_hil.trajectory.PiecewisePolynomial` (same attributes, evaluate)."""

    def __init__(self, coeffs: np.ndarray, durations_s: np.ndarray):
        self.coeffs = np.asarray(coeffs, np.float64)
        self.durations_s = np.asarray(durations_s, np.float64)
        self.total_duration_s = float(self.durations_s.sum())

    def evaluate(self, t_s, derivative: int = 0) -> np.ndarray:
        return evaluate_pieces(self.coeffs, self.durations_s, t_s, derivative)


def evaluate_pieces(coeffs: np.ndarray, durations_s: np.ndarray, t_s, derivative: int = 0) -> np.ndarray:
    """Evaluate piecewise polynomials: t_s scalar or (n,) -> (..., 4), clamped to [0, T]."""
    coeffs = np.asarray(coeffs, np.float64)
    durations = np.asarray(durations_s, np.float64)
    t = np.atleast_1d(np.asarray(t_s, np.float64))
    ends = np.cumsum(durations)
    t = np.clip(t, 0.0, ends[-1] if len(ends) else 0.0)
    k = np.minimum(np.searchsorted(ends, t, side="right"), len(durations) - 1)
    tau = t - (ends[k] - durations[k])
    c = coeffs[k]  # (n, 4, 8)
    powers = np.arange(c.shape[-1])
    for _ in range(derivative):
        c = c[..., 1:] * powers[1:c.shape[-1]]
        powers = powers[: c.shape[-1]]
    if c.shape[-1] == 0:
        out = np.zeros(t.shape + (4,))
    else:
        out = np.einsum("nap,np->na", c, tau[:, None] ** np.arange(c.shape[-1]))
    return out[0] if np.ndim(t_s) == 0 else out


def trajectories_to_json(trajectories: dict[int, Any]) -> bytes:
    data = {str(int(k)): {"coeffs": np.asarray(v.coeffs, np.float64).tolist(),
                          "durations_s": np.asarray(v.durations_s, np.float64).tolist()}
            for k, v in (trajectories or {}).items()}
    return json.dumps(data).encode()


def trajectories_from_json(blob: bytes) -> dict[int, Any]:
    """-> {drone id: PiecewisePolynomial (or StoredTrajectory if the trajectory package is absent)}."""
    raw = json.loads(blob.decode())
    out = {}
    for key, v in raw.items():
        coeffs = np.asarray(v["coeffs"], np.float64).reshape(-1, 4, 8)
        durations = np.asarray(v["durations_s"], np.float64)
        out[int(key)] = _make_trajectory(coeffs, durations)
    return out


def _make_trajectory(coeffs: np.ndarray, durations: np.ndarray):
    try:
        from learn_hil.trajectory import PiecewisePolynomial
    except ImportError:
        return StoredTrajectory(coeffs, durations)
    for make in (lambda: PiecewisePolynomial(coeffs=coeffs, durations_s=durations),
                 lambda: PiecewisePolynomial(coeffs, durations)):
        try:
            return make()
        except TypeError:
            continue
    return StoredTrajectory(coeffs, durations)


# --- mission ---------------------------------------------------------------------------------

def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def mission_to_json(mission: Any) -> bytes:
    return json.dumps(_plain(mission)).encode()


def mission_yaml_text(mission: Any) -> str:
    """The mission's own YAML text, or a YAML dump of its fields when built in code."""
    text = getattr(mission, "source_text", None)
    if text:
        return text
    import yaml

    d = _plain(mission)
    d.pop("source_text", None)
    d.pop("source_path", None)
    return yaml.safe_dump(d, sort_keys=False)


def mission_from_json(blob: bytes):
    """Rebuild the Mission dataclass tree from `mission_to_json` output."""
    from learn_hil.mission import Mission

    return _build(Mission, json.loads(blob.decode()))


def _build(tp: Any, value: Any) -> Any:
    if value is None:
        return None
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        for a in args:
            try:
                return _build(a, value)
            except (TypeError, ValueError, KeyError):
                continue
        return value
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise TypeError(f"expected a mapping for {tp.__name__}")
        hints = typing.get_type_hints(tp)
        names = {f.name for f in dataclasses.fields(tp) if f.init}
        return tp(**{k: _build(hints[k], v) for k, v in value.items() if k in names})
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_build(args[0], v) for v in value)
        if args:
            return tuple(_build(a, v) for a, v in zip(args, value, strict=True))
        return tuple(value)
    if tp is float:
        return float(value)
    if tp is int:
        return int(value)
    return value
