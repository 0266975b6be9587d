"""The mission YAML schema: one table of keys that drives conversion, error messages and JSON Schema.

Every key of a mission file is described once here (its type, bounds, unit, meaning). Conversion
walks the YAML, checks each value against its entry and raises `MissionError` with the file, the
line, the key path (`fleet[3].start`), the bad value and what was expected.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from dataclasses import dataclass
from typing import Any

from learn_hil.errors import MissionError

REQUIRED = object()


@dataclass(frozen=True)
class Key:
    """One key of a mission section.

    kind: float, int, str, bool, enum, vec2, vec3, points (list of [x, y, z]), strlist, box
    ([[x, y, z], [x, y, z]]), cylinder ([x, y, r] or {x_m, y_m, radius_m}), cylinders (a list
    of those), section, list (of `section`).
    """

    kind: str
    doc: str
    field: str | None = None  # dataclass field name when it differs from the YAML key
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple[str, ...] = ()
    nullable: bool = False
    required: bool = False
    section: dict[str, Key] | None = None
    cls: type | None = None  # dataclass built from a section


class Context:
    """Where values came from: the file name and the line of every key path."""

    def __init__(self, source: str, lines: dict[tuple, int]):
        self.source = source
        self.lines = lines

    def line(self, path: tuple) -> int | None:
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def error(self, path: tuple, problem: str) -> MissionError:
        return MissionError(problem, file=self.source, line=self.line(path), key=format_path(path) or None)


def format_path(path: tuple) -> str:
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def show(value: Any) -> str:
    """A value as the user wrote it (JSON-like)."""
    try:
        return json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _bounds_text(key: Key) -> str:
    parts = []
    if key.minimum is not None:
        parts.append(f"{'>' if key.exclusive_minimum else '>='} {key.minimum:g}")
    if key.maximum is not None:
        parts.append(f"<= {key.maximum:g}")
    return " and ".join(parts)


def _check_bounds(value: float, key: Key, path: tuple, ctx: Context, what: str) -> None:
    low_bad = key.minimum is not None and (value <= key.minimum if key.exclusive_minimum else value < key.minimum)
    high_bad = key.maximum is not None and value > key.maximum
    if low_bad or high_bad:
        raise ctx.error(path, f"expected {what} {_bounds_text(key)}, got {show(value)}")


def _unit(key_name: str) -> str:
    for suffix, unit in (("_mps2", " in m/s^2"), ("_mps", " in m/s"), ("_m", " in metres"), ("_s", " in seconds"),
                         ("_hz", " in Hz"), ("_v", " in volts"), ("_deg", " in degrees"), ("_radps", " in rad/s")):
        if key_name.endswith(suffix):
            return unit
    return ""


def _vector(value: Any, n: int, path: tuple, ctx: Context, key: Key, name: str) -> tuple[float, ...]:
    labels = {2: "[x, y]", 3: "[x, y, z]"}[n]
    unit = _unit(name) or " in metres"
    if not isinstance(value, list) or len(value) != n or not all(_is_number(v) for v in value):
        raise ctx.error(path, f"expected {labels}{unit}, got {show(value)}")
    out = tuple(float(v) for v in value)
    if key.minimum is not None:
        for v in out:
            _check_bounds(v, key, path, ctx, f"{labels}{unit} with every value")
    return out


def convert(value: Any, key: Key, path: tuple, ctx: Context) -> Any:
    """Check and convert one YAML value per its `Key`."""
    name = str(path[-1]) if path and isinstance(path[-1], str) else ""
    if value is None:
        if key.nullable:
            return None
        raise ctx.error(path, f"expected {describe(key, name)}, got null")
    kind = key.kind
    if kind == "float":
        if not _is_number(value):
            raise ctx.error(path, f"expected a number{_unit(name)}, got {show(value)}")
        _check_bounds(float(value), key, path, ctx, f"a number{_unit(name)}")
        return float(value)
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise ctx.error(path, f"expected an integer, got {show(value)}")
        _check_bounds(value, key, path, ctx, "an integer")
        return int(value)
    if kind == "bool":
        if not isinstance(value, bool):
            raise ctx.error(path, f"expected true or false, got {show(value)}")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise ctx.error(path, f"expected a string, got {show(value)}")
        return value
    if kind == "enum":
        if value not in key.choices:
            hint = did_you_mean(str(value), key.choices)
            raise ctx.error(path, f"expected one of {', '.join(key.choices)}, got {show(value)}{hint}")
        return value
    if kind == "strlist":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ctx.error(path, f"expected a list of strings, got {show(value)}")
        for i, v in enumerate(value):
            if key.choices and v not in key.choices:
                raise ctx.error(path + (i,), f"expected one of {', '.join(key.choices)}, got {show(v)}"
                                f"{did_you_mean(v, key.choices)}")
        return tuple(value)
    if kind == "vec2":
        return _vector(value, 2, path, ctx, key, name)
    if kind == "vec3":
        return _vector(value, 3, path, ctx, key, name)
    if kind == "points":
        if not isinstance(value, list) or not value:
            raise ctx.error(path, f"expected a non-empty list of [x, y, z] in metres, got {show(value)}")
        return tuple(_vector(v, 3, path + (i,), ctx, key, name) for i, v in enumerate(value))
    if kind == "box":
        if not isinstance(value, list) or len(value) != 2:
            raise ctx.error(path, f"expected [[x_min, y_min, z_min], [x_max, y_max, z_max]] in metres, got {show(value)}")
        low, high = (_vector(v, 3, path + (i,), ctx, key, name) for i, v in enumerate(value))
        if not all(a < b for a, b in zip(low, high, strict=True)):
            raise ctx.error(path, f"expected the min corner below the max corner in x, y and z, got {show(value)}")
        return (low, high)
    if kind == "cylinder":
        return _cylinder(value, path, ctx)
    if kind == "cylinders":
        if not isinstance(value, list):
            raise ctx.error(path, f"expected a list of cylinders [x, y, radius] in metres, got {show(value)}")
        return tuple(_cylinder(v, path + (i,), ctx) for i, v in enumerate(value))
    if kind == "section":
        return build_section(value, key, path, ctx)
    if kind == "list":
        if not isinstance(value, list):
            raise ctx.error(path, f"expected a list, got {show(value)}")
        return tuple(convert(v, dataclasses.replace(key, kind="section"), path + (i,), ctx)
                     for i, v in enumerate(value))
    raise AssertionError(f"unknown key kind {kind}")


def _cylinder(value: Any, path: tuple, ctx: Context) -> Any:
    from learn_hil.mission import Cylinder

    if isinstance(value, dict):
        section = {"x_m": Key("float", "centre x (m)", required=True),
                   "y_m": Key("float", "centre y (m)", required=True),
                   "radius_m": Key("float", "radius (m)", minimum=0.0, exclusive_minimum=True, required=True)}
        return build_section(value, Key("section", "", section=section, cls=Cylinder), path, ctx)
    if (not isinstance(value, list) or len(value) != 3 or not all(_is_number(v) for v in value)
            or value[2] <= 0):
        raise ctx.error(path, f"expected a cylinder [x, y, radius] in metres with radius > 0, got {show(value)}")
    return Cylinder(float(value[0]), float(value[1]), float(value[2]))


def did_you_mean(word: str, options: Any) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def build_section(value: Any, key: Key, path: tuple, ctx: Context) -> Any:
    """A mapping checked against `key.section` (unknown keys rejected) and built into `key.cls`."""
    assert key.section is not None
    if not isinstance(value, dict):
        raise ctx.error(path, f"expected a mapping with keys {', '.join(key.section)}, got {show(value)}")
    for k in value:
        if k not in key.section:
            raise ctx.error(path + (k,), f"unknown key {show(k)}{did_you_mean(str(k), key.section)}; "
                            f"expected one of {', '.join(key.section)}")
    kwargs = {}
    for k, sub in key.section.items():
        if k not in value:
            if sub.required:
                raise ctx.error(path, f"missing required key {k!r} ({sub.doc})")
            continue
        kwargs[sub.field or k] = convert(value[k], sub, path + (k,), ctx)
    return key.cls(**kwargs) if key.cls is not None else kwargs


def describe(key: Key, name: str = "") -> str:
    return {"float": f"a number{_unit(name)}", "int": "an integer", "str": "a string", "bool": "true or false",
            "enum": "one of " + ", ".join(key.choices), "vec2": "[x, y]", "vec3": "[x, y, z]",
            "points": "a list of [x, y, z]", "strlist": "a list of strings", "box": "[[min], [max]]",
            "cylinder": "[x, y, radius]", "cylinders": "a list of [x, y, radius]", "section": "a mapping", "list": "a list"}[key.kind]


# --- JSON Schema ------------------------------------------------------------------------------

def _number_schema(key: Key) -> dict:
    out: dict[str, Any] = {"type": "number"}
    if key.minimum is not None:
        out["exclusiveMinimum" if key.exclusive_minimum else "minimum"] = key.minimum
    if key.maximum is not None:
        out["maximum"] = key.maximum
    return out


def json_schema_of(key: Key, default: Any = dataclasses.MISSING) -> dict:
    kind = key.kind
    vec3 = {"type": "array", "items": _number_schema(key), "minItems": 3, "maxItems": 3}
    if kind == "float":
        out = _number_schema(key)
    elif kind == "int":
        out = _number_schema(key) | {"type": "integer"}
    elif kind == "str":
        out = {"type": "string"}
    elif kind == "bool":
        out = {"type": "boolean"}
    elif kind == "enum":
        out = {"enum": list(key.choices)}
    elif kind == "strlist":
        out = {"type": "array", "items": {"enum": list(key.choices)} if key.choices else {"type": "string"}}
    elif kind == "vec2":
        out = {"type": "array", "items": _number_schema(key), "minItems": 2, "maxItems": 2}
    elif kind == "vec3":
        out = vec3
    elif kind == "points":
        out = {"type": "array", "items": vec3, "minItems": 1}
    elif kind == "box":
        out = {"type": "array", "items": vec3, "minItems": 2, "maxItems": 2}
    elif kind in ("cylinder", "cylinders"):
        out = {"oneOf": [
            {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3,
             "description": "[x, y, radius] in metres"},
            {"type": "object", "additionalProperties": False, "required": ["x_m", "y_m", "radius_m"],
             "properties": {"x_m": {"type": "number"}, "y_m": {"type": "number"},
                            "radius_m": {"type": "number", "exclusiveMinimum": 0}}}]}
        if kind == "cylinders":
            out = {"type": "array", "items": out}
    elif kind in ("section", "list"):
        assert key.section is not None
        defaults = {f.name: f for f in dataclasses.fields(key.cls)} if key.cls is not None else {}
        props = {}
        for k, sub in key.section.items():
            f = defaults.get(sub.field or k)
            d: Any = dataclasses.MISSING
            if f is not None and f.default is not dataclasses.MISSING and sub.kind not in ("section", "list"):
                d = f.default
            props[k] = json_schema_of(sub, d)
        obj = {"type": "object", "additionalProperties": False, "properties": props}
        required = [k for k, sub in key.section.items() if sub.required]
        if required:
            obj["required"] = required
        out = {"type": "array", "items": obj, "minItems": 1} if kind == "list" else obj
    else:
        raise AssertionError(kind)
    if key.nullable:
        out = {"anyOf": [out, {"type": "null"}]}
    out["description"] = key.doc
    if default is not dataclasses.MISSING:
        out["default"] = _jsonable(default)
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_jsonable(v) for v in value]
    return value
