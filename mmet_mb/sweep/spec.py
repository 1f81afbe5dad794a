"""The sweep file: its grammar (``[sweep]``, ``[base]``, ``[grid]`` or ``[[cases]]``), checked when read.

Every table and key name, list value, the model, Tn and every case's parameters are checked here, each
with a one-line :class:`ParameterError` naming the key; the workers trust a parsed :class:`SweepSpec`.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..parameters import Parameters, read_toml, set_parameter, validate

MAX_CASES = 100_000
TABLES = ("sweep", "base", "grid", "cases")
SWEEP_KEYS = ("model", "orbits", "name")
SECTIONS = tuple(f.name for f in dataclasses.fields(Parameters))


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep. ``cases[i]`` holds case i's own overrides (coerced to the parameter types)."""

    model: str
    orbits: float
    name: str
    base: dict[str, Any] = field(default_factory=dict)
    cases: tuple[dict[str, Any], ...] = ()
    grid: dict[str, list] | None = None      # the [grid] the cases came from, None for [[cases]]

    @property
    def swept(self) -> list[str]:
        """The parameters that vary between cases: the grid's keys, or every key any case sets."""
        if self.grid is not None:
            return list(self.grid)
        return list(dict.fromkeys(k for case in self.cases for k in case))

    def overrides(self, index: int) -> dict[str, Any]:
        """Every override of case ``index``: the base, then the case's own."""
        return {**self.base, **self.cases[index]}

    def value(self, index: int, key: str):
        """The value ``section.key`` has in case ``index`` (its override, else the default)."""
        merged = self.overrides(index)
        return merged[key] if key in merged else _default(key)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"sweep": {"model": self.model, "orbits": self.orbits, "name": self.name}}
        if self.base:
            out["base"] = dict(self.base)
        if self.grid is not None:
            out["grid"] = {k: list(v) for k, v in self.grid.items()}
        else:
            out["cases"] = [dict(c) for c in self.cases]
        return out

    def to_toml(self) -> str:
        import tomli_w
        return tomli_w.dumps(self.to_dict())


@functools.lru_cache(maxsize=1)
def _defaults() -> Parameters:
    return Parameters()


def _default(key: str):
    section, _, name = key.partition(".")
    value = getattr(getattr(_defaults(), section), name)
    return list(value) if isinstance(value, list) else value


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (TOML); the output folder name defaults to the file's stem."""
    path = Path(path)
    return parse_sweep(read_toml(path, "sweep file"), default_name=path.stem)


def parse_sweep(data: dict[str, Any], *, default_name: str = "sweep") -> SweepSpec:
    """Validate a sweep given as the dict a TOML sweep file parses to (see the module docstring)."""
    from ..models import MODELS
    for table in data:
        if table not in TABLES:
            raise ParameterError(f"unknown table [{table}] in the sweep file; "
                                 "allowed: [sweep], [base], [grid], [[cases]]")
    head = data.get("sweep")
    if not isinstance(head, dict):
        raise ParameterError("the sweep file has no [sweep] table (model = \"...\", orbits = ...)")
    for key in head:
        if key not in SWEEP_KEYS:
            raise ParameterError(f"unknown key [sweep] {key}; allowed: {', '.join(SWEEP_KEYS)}")
    model = head.get("model")
    if model is None:
        raise ParameterError(f"[sweep] model is missing; choose one of: {', '.join(MODELS)}")
    if model not in MODELS:
        raise ParameterError(f"[sweep] model = {model!r} is unknown; choose one of: {', '.join(MODELS)}")
    orbits = head.get("orbits", 4.01)
    if isinstance(orbits, bool) or not isinstance(orbits, (int, float)):
        raise ParameterError(f"[sweep] orbits = {orbits!r} is not a number")
    if not (math.isfinite(orbits) and 0 < orbits <= 1e5):
        raise ParameterError(f"[sweep] orbits = {orbits!r} is outside the allowed range (0, 1e5]")
    name = head.get("name", default_name)
    if not isinstance(name, str) or not name.strip() or "/" in name or "\\" in name or name in (".", ".."):
        raise ParameterError(f"[sweep] name = {name!r} must be a folder name (no path separators)")

    base = _coerce_table(_flatten(data.get("base", {}), "[base]"), "[base]")
    grid = None
    if "grid" in data and "cases" in data:
        raise ParameterError("the sweep file has both [grid] and [[cases]]; give one of them")
    if "grid" in data:
        raw = _flatten(data["grid"], "[grid]")
        if not raw:
            raise ParameterError("[grid] is empty; give at least one parameter and its values, "
                                 'e.g. "motor.torque_Nm" = [5e4, 1e5]')
        for key, values in raw.items():
            if not isinstance(values, list):
                raise ParameterError(f"[grid] {key} = {values!r} must be a list of values, e.g. [{values!r}]")
            if not values:
                raise ParameterError(f"[grid] {key} is an empty list; give at least one value")
        size = math.prod(len(v) for v in raw.values())
        if size > MAX_CASES:
            raise ParameterError(f"[grid] makes {size} cases; at most {MAX_CASES} are allowed")
        grid = {key: [_coerce_one(key, v, "[grid]") for v in values] for key, values in raw.items()}
        cases = tuple(dict(zip(grid, combo)) for combo in itertools.product(*grid.values()))
    elif "cases" in data:
        raw_cases = data["cases"]
        if not isinstance(raw_cases, list) or not all(isinstance(c, dict) for c in raw_cases):
            raise ParameterError("cases must be an array of tables: write each case as [[cases]] followed by "
                                 "its section.key = value lines")
        if not raw_cases:
            raise ParameterError("[[cases]] is empty; give at least one case")
        if len(raw_cases) > MAX_CASES:
            raise ParameterError(f"[[cases]] has {len(raw_cases)} cases; at most {MAX_CASES} are allowed")
        cases = tuple(_coerce_table(_flatten(c, f"[[cases]] #{i}"), f"[[cases]] #{i}")
                      for i, c in enumerate(raw_cases))
    else:
        raise ParameterError("the sweep file needs a [grid] table or [[cases]] tables naming the swept parameters")

    spec = SweepSpec(model=model, orbits=float(orbits), name=name.strip(), base=base, cases=cases, grid=grid)
    for i in range(len(spec.cases)):
        try:
            case_parameters(spec.overrides(i))
        except ParameterError as err:
            raise ParameterError(f"sweep case {i} ({describe_case(spec.cases[i])}): {err}") from None
    return spec


def _flatten(table, where: str) -> dict[str, Any]:
    """``{"tether": {"length_m": 1}, "motor.torque_Nm": 2}`` → ``{"tether.length_m": 1, "motor.torque_Nm": 2}``."""
    if not isinstance(table, dict):
        raise ParameterError(f"{where} must be a table of section.key = value entries")
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            if "." in key or key not in SECTIONS:
                raise ParameterError(f"{where} unknown parameter section {key!r}; sections: {', '.join(SECTIONS)}")
            for sub, v in value.items():
                if isinstance(v, dict):
                    raise ParameterError(f"{where} {key}.{sub} is a table; parameters are section.key = value")
                flat[f"{key}.{sub}"] = v
        elif "." not in key:
            raise ParameterError(f"{where} {key} = {value!r}: write parameters as section.key, "
                                 f"sections: {', '.join(SECTIONS)}")
        else:
            flat[key] = value
    return flat


def _coerce_one(key: str, value, where: str):
    """The value as the parameter's type (checks the key exists), with a one-line error naming the table."""
    scratch = Parameters()
    try:
        set_parameter(scratch, key, value, validate_now=False)
    except ParameterError as err:
        raise ParameterError(f"{where} {err}") from None
    section, _, name = key.partition(".")
    return getattr(getattr(scratch, section), name)


def _coerce_table(flat: dict[str, Any], where: str) -> dict[str, Any]:
    return {key: _coerce_one(key, value, where) for key, value in flat.items()}


def case_parameters(overrides: dict[str, Any]) -> Parameters:
    """Parameters with ``section.key`` overrides applied to the defaults, validated."""
    params = Parameters()
    for key, value in overrides.items():
        set_parameter(params, key, value, validate_now=False)
    return validate(params)


def describe_case(case: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v!r}" for k, v in case.items()) or "base"

