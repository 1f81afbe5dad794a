"""Parameters from outside: TOML files and documents, ``section.key = value`` settings, type coercion.

Every malformed input is one :class:`ParameterError` line naming the file or the parameter: a file
that cannot be read or is not UTF-8 (TOML is UTF-8 by definition), invalid TOML, an unknown section
or key, a value of the wrong type or out of range (NaN and ±inf included). Generic over the parameter
dataclasses; :mod:`mmet_mb.parameters` wires it into ``Parameters.from_dict``/``from_toml``.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path
from typing import Any

from .errors import ParameterError
from .validation import validate

# Parameters that existed once and are accepted, and ignored, with one of these values so that older
# results files and parameter files still load; any other value is an error naming the reason.
RETIRED_PARAMETERS = {
    "solver.method": (("auto", "RK44"),
                      "every model is integrated by explicit RK44 at a fixed step (docs/model.md §7.1)"),
}


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """A TOML file as a dict, with a one-line ParameterError naming ``what`` and the file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise ParameterError(f"cannot read {what} {path}: {err.strerror or err}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        raise ParameterError(f"{what} {path} is not UTF-8 (TOML must be): byte 0x{data[err.start]:02x} on line "
                             f"{line}; save the file as UTF-8") from None
    return parse_toml(text, f"{what} {path}")


def parse_toml(text: str, what: str = "parameter text") -> dict[str, Any]:
    """A TOML document as a dict, with a one-line ParameterError naming ``what``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ParameterError(f"{what} is not valid TOML: {err}") from None


def sections_of(params) -> dict[str, Any]:
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}


def load_dict(params, data: dict[str, Any]):
    """Set every ``[section] key = value`` of ``data`` on ``params`` (missing entries keep their values); validates."""
    sections = sections_of(params)
    for section_name, values in data.items():
        if section_name not in sections:
            raise ParameterError(f"unknown parameter section [{printable(section_name)}]; allowed: {', '.join(sections)}")
        if not isinstance(values, dict):
            raise ParameterError(f"[{printable(section_name)}] must be a table of parameters")
        for key, value in values.items():
            set_parameter(params, f"{section_name}.{key}", value, validate_now=False)
    validate(params)
    return params


def field_of(section, key: str, section_name: str):
    """The dataclass field ``key`` of a section (instance or class), or a one-line error listing the keys."""
    for f in dataclasses.fields(section):
        if f.name == key:
            return f
    allowed = ", ".join(f.name for f in dataclasses.fields(section))
    raise ParameterError(f"unknown parameter {section_name}.{printable(key)}; allowed in [{section_name}]: {allowed}")


def set_parameter(params, dotted: str, value, *, validate_now: bool = True) -> None:
    """Set ``section.key`` (e.g. ``"tether.length_m"``) with type coercion; validates unless told not to."""
    sections = sections_of(params)
    section_name, _, key = dotted.partition(".")
    if section_name not in sections or not key:
        raise ParameterError(f"unknown parameter {dotted!r}; write it as section.key, sections: {', '.join(sections)}")
    if dotted in RETIRED_PARAMETERS:
        accepted, reason = RETIRED_PARAMETERS[dotted]
        if isinstance(value, str) and value in accepted:
            return
        raise ParameterError(f"{dotted} = {value!r} is not available: {reason}")
    section = sections[section_name]
    field_of(section, key, section_name)
    setattr(section, key, coerce(value, getattr(section, key), f"{section_name}.{key}"))
    if validate_now:
        validate(params)


def coerce(value, current, name: str):
    """Coerce a TOML/CLI value to the type of the current value, with a one-line error."""
    try:
        if isinstance(current, bool):
            if isinstance(value, str):
                if value.lower() in ("true", "1", "yes", "on"):
                    return True
                if value.lower() in ("false", "0", "no", "off"):
                    return False
                raise ValueError
            if not isinstance(value, (bool, int)):
                raise ValueError
            return bool(value)
        if isinstance(current, int):
            if isinstance(value, str):
                value = float(value)           # "1e3" is a valid integer spelling on the command line
            if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
                raise ValueError
            return int(value)
        if isinstance(current, float):
            if isinstance(value, bool):
                raise ValueError
            return float(value)   # NaN and ±inf pass; the range check refuses them
        if isinstance(current, list):
            if isinstance(value, str):
                value = [v for v in value.split(",") if v.strip()]
            if not isinstance(value, (list, tuple)) or any(isinstance(v, bool) for v in value):
                raise ValueError
            return [float(v) for v in value]
        if isinstance(current, str):
            if not isinstance(value, str):
                raise ValueError
            return value
    except (TypeError, ValueError, OverflowError):
        kind = type(current).__name__ if not isinstance(current, list) else "list of numbers"
        raise ParameterError(f"{name} = {_short(value)} is not a valid {kind}") from None
    return value


def printable(name: str) -> str:
    """A section or key name as typed, or its repr if it holds characters that would break the line."""
    return name if name.isprintable() else repr(name)


def _short(value) -> str:
    """``repr(value)`` on one line and at most 80 characters (a TOML value can be a long table)."""
    text = repr(value).replace("\n", "\\n")
    return text if len(text) <= 80 else text[:77] + "..."
