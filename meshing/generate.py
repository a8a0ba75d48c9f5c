"""Run one geometry through Gmsh and write its mesh atomically.

Writes ``<name>.msh`` (ASCII MSH 4.1, only physical groups' elements) and beside it
``<name>.json``: the geometry, the parameters used, the tag names it carries, geometric
data the solver needs (for example the cylinder to keep round under refinement) and the
mesh summary. Both are first written under temporary names and renamed when complete;
the .msh last, so a mesh file that exists is a finished one.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import gmsh

from . import channel, tbad, tube, turek_hron
from .blocks import BlockMesher
from .quality import summarize
from .tags import BOUNDARIES, BOUNDARY_NAMES, INTERFACES, MATERIALS, MATERIAL_NAMES

GEOMETRIES = {m.NAME: m for m in (channel, turek_hron, tube, tbad)}


def sidecar_path(mesh_path: str | Path) -> Path:
    return Path(mesh_path).with_suffix(".json")


def write_mesh(geometry: str, params, output: str | Path) -> dict:
    """Mesh ``geometry`` with validated ``params``; return the sidecar's contents."""
    module = GEOMETRIES[geometry]
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp_mesh = output.with_name(f".{output.stem}.partial-{os.getpid()}.msh")
    tmp_side = output.with_name(f".{output.stem}.partial-{os.getpid()}.json")
    try:
        _run_gmsh(module, params, tmp_mesh)
        summary = summarize(tmp_mesh, module.DIM)
        promised = params.promised()
        info = {
            "geometry": geometry,
            "dim": module.DIM,
            "length_unit": "m",
            "gmsh_version": gmsh.__version__,
            "parameters": dataclasses.asdict(params),
            "tags": {
                "materials": {n: MATERIALS[n] for n in promised["materials"]},
                "boundaries": {n: BOUNDARIES[n] for n in promised["boundaries"]},
                "interfaces": {n: [MATERIALS[m] for m in INTERFACES[n]]
                               for n in promised["interfaces"]},
            },
            "geometry_data": module.metadata(params),
            "summary": summary,
        }
        tmp_side.write_text(json.dumps(info, indent=2) + "\n")
        os.replace(tmp_side, sidecar_path(output))
        os.replace(tmp_mesh, output)
        return info
    finally:
        for tmp in (tmp_mesh, tmp_side):
            tmp.unlink(missing_ok=True)


def _run_gmsh(module, params, path: Path) -> None:
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(module.NAME)
        mesher = BlockMesher()
        result = module.build(params, mesher)
        if module.DIM == 2:
            materials, boundaries = mesher.blocks, result
        else:
            materials, boundaries = result
        gmsh.model.geo.synchronize()
        for tag, entities in sorted(materials.items()):
            gmsh.model.addPhysicalGroup(module.DIM, entities, tag, MATERIAL_NAMES[tag])
        for tag, entities in sorted(boundaries.items()):
            gmsh.model.addPhysicalGroup(module.DIM - 1, entities, tag, BOUNDARY_NAMES[tag])
        gmsh.option.setNumber("Mesh.ElementOrder", 1)
        gmsh.model.mesh.generate(module.DIM)
        transform = getattr(module, "transform_nodes", None)  # a geometry's last touch
        if transform is not None:
            transform(params)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 0)  # deal.II reads ASCII only
        gmsh.option.setNumber("Mesh.SaveAll", 0)  # only elements of physical groups
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
