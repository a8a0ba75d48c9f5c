"""Reading what the solver writes into a case's output folder.

- ``statistics.txt``: the per-step table, whitespace-separated, one header line whose
  tokens are ``name[unit]`` (unit ``1`` or ``-`` for dimensionless quantities);
- ``solution.pvd`` with its ``*.vtu`` snapshots (point data velocity, displacement,
  pressure, J; cell data cell_state, material_id), on the reference configuration;
- ``used_parameters.prm``: every parameter of the run in deal.II's PRM syntax, each entry's
  documentation (with its unit in brackets) in the comment above it.

Every reader checks what it reads and fails with a :class:`SolverOutputError` naming the
file (and line) instead of returning something half-read.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

TABLE = "statistics.txt"
PVD = "solution.pvd"
PARAMETERS = "used_parameters.prm"


class SolverOutputError(ValueError):
    """A case folder lacks what the solver writes, or holds it incomplete."""


@dataclass(frozen=True)
class Column:
    name: str
    unit: str  # as the solver wrote it; "1" for dimensionless

    @property
    def cf_unit(self) -> str:
        """The unit in the form CF/UDUNITS expects ('1' for dimensionless)."""
        unit = "1" if self.unit in ("-", "", "1") else self.unit
        return unit.replace("^", "")  # UDUNITS writes m2 for m^2


_HEADER_TOKEN = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)\[(?P<unit>[^\]]*)\]$")


def case_files(folder: str | Path) -> Path:
    folder = Path(folder)
    if not folder.is_dir():
        raise SolverOutputError(f"{folder}: no such folder")
    if not (folder / TABLE).is_file():
        partial = folder / (TABLE + ".tmp")
        if partial.exists():
            raise SolverOutputError(f"{folder}: the solver has not finished ({partial.name} "
                                    f"exists, {TABLE} does not): the run is going on, or "
                                    f"stopped before writing its table")
        raise SolverOutputError(f"{folder}: no solver output ({TABLE} is missing)")
    return folder


def read_table(path: str | Path) -> tuple[list[Column], np.ndarray]:
    """Columns (name, unit) and the rows of a per-step table, shape (steps, columns)."""
    path = Path(path)
    lines = path.read_text().splitlines()
    if not lines:
        raise SolverOutputError(f"{path}: empty table")
    columns = []
    for token in lines[0].split():
        match = _HEADER_TOKEN.match(token)
        if not match:
            raise SolverOutputError(f"{path}:1: header entry {token!r} is not name[unit]")
        columns.append(Column(match["name"], match["unit"]))
    names = [c.name for c in columns]
    if len(set(names)) != len(names) or names[0] != "time":
        raise SolverOutputError(f"{path}:1: the header must start with time[s] and name each "
                                f"column once")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split()
        if len(fields) != len(columns):
            raise SolverOutputError(f"{path}:{number}: {len(fields)} values for {len(columns)} "
                                    f"columns (truncated table?)")
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            raise SolverOutputError(f"{path}:{number}: not a number in {line!r}") from None
    if not rows:
        raise SolverOutputError(f"{path}: the table has a header but no steps")
    data = np.array(rows)
    if np.any(np.diff(data[:, 0]) <= 0):
        raise SolverOutputError(f"{path}: time does not increase from row to row")
    return columns, data


def read_snapshots(folder: str | Path) -> list[tuple[float, Path]]:
    """(time in s, .vtu path) of each snapshot listed in solution.pvd; every file must exist."""
    folder = Path(folder)
    pvd = folder / PVD
    if not pvd.is_file():
        return []
    try:
        root = ET.parse(pvd).getroot()
    except ET.ParseError as e:
        raise SolverOutputError(f"{pvd}: not a readable PVD file ({e})") from None
    snapshots = []
    for dataset in root.iter("DataSet"):
        path = folder / dataset.get("file", "")
        if not path.is_file():
            raise SolverOutputError(f"{pvd}: snapshot {path.name} (t = {dataset.get('timestep')} s) "
                                    f"is missing")
        snapshots.append((float(dataset.get("timestep")), path))
    return sorted(snapshots)


_SET = re.compile(r"^\s*set\s+(?P<key>.+?)\s*=\s*(?P<value>.*?)\s*$")
_UNIT = re.compile(r"\[(?P<unit>[^\]]+)\]")


@dataclass(frozen=True)
class Parameter:
    path: str  # "Subsection/Entry"
    value: str
    unit: str | None  # from the documentation, None when it names none


def read_parameters(path: str | Path) -> dict[str, Parameter]:
    """The entries of a deal.II PRM file with the unit its documentation gives."""
    path = Path(path)
    if not path.is_file():
        raise SolverOutputError(f"{path}: missing (the solver writes it before its first step)")
    sections: list[str] = []
    comment: list[str] = []
    result: dict[str, Parameter] = {}
    for line in path.read_text().splitlines():
        stripped = line.strip()
        if stripped.startswith("#"):
            comment.append(stripped.lstrip("#").strip())
            continue
        if stripped.startswith("subsection "):
            sections.append(stripped[len("subsection "):].strip())
        elif stripped == "end":
            if sections:
                sections.pop()
        else:
            match = _SET.match(line)
            if match:
                unit = _UNIT.search(" ".join(comment))
                key = "/".join([*sections, match["key"]])
                # deal.II appends "# default: ..." to entries that differ from their default
                value = match["value"].split("#", 1)[0].strip()
                result[key] = Parameter(key, value, unit["unit"] if unit else None)
        comment = []
    return result
