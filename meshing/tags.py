"""The shared tag table (tags.json beside this file), as Python mappings.

The same JSON file is compiled into solver/'s C++ constants, so a name means the same
integer on both sides of the .msh file.
"""

from __future__ import annotations

import json
from pathlib import Path

TABLE_FILE = Path(__file__).with_name("tags.json")
_TABLE = json.loads(TABLE_FILE.read_text())

#: material name -> material_id (physical surface in 2D, physical volume in 3D)
MATERIALS: dict[str, int] = {name: entry["id"] for name, entry in _TABLE["materials"].items()}
#: boundary name -> boundary_id (physical curve in 2D, physical surface in 3D)
BOUNDARIES: dict[str, int] = {name: entry["id"] for name, entry in _TABLE["boundaries"].items()}
#: interface name -> the two material names it separates (interior faces, no tag of their own)
INTERFACES: dict[str, tuple[str, str]] = {
    name: tuple(entry["between"]) for name, entry in _TABLE["interfaces"].items()}

MATERIAL_NAMES = {v: k for k, v in MATERIALS.items()}
BOUNDARY_NAMES = {v: k for k, v in BOUNDARIES.items()}
