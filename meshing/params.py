"""Strict parsing of mesh parameters.

Each geometry declares its parameters as a (frozen) dataclass whose fields carry a unit
and a one-line description in their metadata. :func:`parse` builds such a dataclass
from a plain mapping (read from YAML), rejecting unknown entries and wrong types with
a message that names the entry by its full path, e.g. ``channel.cells.lumen``. Physical
checks (positive thickness, layers that fit in the wall, ...) belong to each class's
``check`` method, which raises :class:`MeshConfigError` the same way. All of this runs
before Gmsh is started, so bad input never produces a mesh file.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from typing import Any


class EntryError(ValueError):
    """An entry of a configuration, named by its dotted path, is wrong."""

    def __init__(self, entry: str, message: str):
        super().__init__(f"{entry}: {message}")
        self.entry = entry


class MeshConfigError(EntryError):
    """A mesh parameter is missing, unknown, of the wrong type or out of range."""


def require_finite(data: Any, prefix: str = "", error: type[EntryError] = EntryError) -> None:
    """Every number in ``data`` (a value, or mappings and lists of them, as read from
    YAML) is finite; else ``error`` naming the first that is not by its dotted path
    (``rupture.failure_speed``, ``output.times[1]``).

    YAML reads ``.nan`` and ``.inf`` as floats, and neither JSON Schema's bounds nor
    comparisons such as ``value > 0`` reject NaN (every comparison with it is false), so a
    NaN would pass every range check and reach the solver. This one function is the
    check for the mesh parameters here, the workflow's case files and config, and the
    workflow's scripts that read case files."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            require_finite(value, f"{prefix}.{key}" if prefix else str(key), error)
    elif isinstance(data, (list, tuple)):
        for i, value in enumerate(data):
            require_finite(value, f"{prefix}[{i}]", error)
    elif isinstance(data, float) and not math.isfinite(data):
        raise error(prefix or "value", f"must be a finite number, got {data!r}")


def param(default: Any, unit: str, doc: str) -> Any:
    """A dataclass field with its physical unit ('1' for counts and ratios) and meaning.
    Defaults are immutable (numbers, tuples, frozen dataclasses), so they can be shared."""
    return dataclasses.field(default=default, metadata={"unit": unit, "doc": doc})


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value: Any, tp: Any, entry: str) -> Any:
    """Check one value against a field type: float, int, bool, str, a dataclass,
    an Optional of one of those, or a tuple of floats."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is typing.Union:
        inner = [a for a in args if a is not type(None)]
        if value is None:
            return None
        return _convert(value, inner[0], entry)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise MeshConfigError(entry, f"expected a mapping of entries, got {value!r}")
        return parse(tp, value, entry)
    if origin is tuple:
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise MeshConfigError(entry, f"expected a list of {len(args)} numbers, got {value!r}")
        return tuple(_convert(v, a, f"{entry}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise MeshConfigError(entry, f"expected a number, got {value!r}")
        require_finite(value, entry, MeshConfigError)
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise MeshConfigError(entry, f"expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise MeshConfigError(entry, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise MeshConfigError(entry, f"expected a string, got {value!r}")
        return value
    raise TypeError(f"unsupported parameter type {_type_name(tp)} for {entry}")


def parse(cls: type, mapping: Mapping[str, Any] | None, prefix: str) -> Any:
    """Build dataclass ``cls`` from ``mapping``; entries not given keep their defaults."""
    mapping = {} if mapping is None else mapping
    if not isinstance(mapping, Mapping):
        raise MeshConfigError(prefix, f"expected a mapping of entries, got {mapping!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in mapping:
        if key not in fields:
            known = ", ".join(sorted(fields))
            raise MeshConfigError(f"{prefix}.{key}", f"unknown entry (known entries: {known})")
    values = {name: _convert(mapping[name], hints[name], f"{prefix}.{name}")
              for name in fields if name in mapping}
    obj = cls(**values)
    check = getattr(obj, "check", None)
    if check is not None:
        check(prefix)
    return obj


def describe(obj: Any, prefix: str = "", indent: int = 0) -> str:
    """The parameters of ``obj`` as commented YAML (value, unit, meaning)."""
    lines = []
    pad = "  " * indent
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        unit, doc = f.metadata.get("unit", ""), f.metadata.get("doc", "")
        if dataclasses.is_dataclass(value):
            lines.append(f"{pad}{f.name}:  # {doc}")
            lines.append(describe(value, f"{prefix}{f.name}.", indent + 1))
        else:
            shown = "null" if value is None else (list(value) if isinstance(value, tuple) else value)
            lines.append(f"{pad}{f.name}: {shown}  # [{unit}] {doc}")
    return "\n".join(lines)


def require_positive(value: float, entry: str, unit: str) -> None:
    if not value > 0:
        raise MeshConfigError(entry, f"must be > 0 {unit}, got {value!r}")


def require_cells(cells: Any, prefix: str) -> None:
    """Every count of a cell-count dataclass is at least one cell."""
    for f in dataclasses.fields(cells):
        if getattr(cells, f.name) < 1:
            raise MeshConfigError(f"{prefix}.{f.name}",
                                  f"needs at least 1 cell, got {getattr(cells, f.name)}")


def scaled_cells(cells: Any, refinement: int) -> Any:
    """The cell counts after ``refinement`` levels, each of which doubles every count."""
    return dataclasses.replace(cells, **{f.name: getattr(cells, f.name) * 2**refinement
                                         for f in dataclasses.fields(cells)})


def require_layers_fit(flap: float, layer: float, wall: float, wall_entry: str,
                       prefix: str) -> None:
    """Flap and rupturable layer leave room for an outer wall in a wall of thickness ``wall``."""
    if wall - flap - layer <= 0:
        raise MeshConfigError(
            f"{prefix}.flap_thickness + {prefix}.layer_thickness",
            f"flap ({flap:g} m) and rupturable layer ({layer:g} m) must be thinner than the "
            f"wall ({prefix}.{wall_entry} = {wall:g} m), which leaves no outer wall")
