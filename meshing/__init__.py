"""Layered vessel meshes for the solver, made with Gmsh.

Geometries: ``channel`` (the paper's layered 2D channel), ``turek-hron`` (the FSI
benchmark), ``tube`` (a layered 3D vessel), ``tbad`` (a 3D type B dissection whose flap is a
septum). All meshes are all-quadrilateral /
all-hexahedral ASCII MSH 4.1 files whose physical groups carry the tags of tags.json.
"""

from .generate import GEOMETRIES, sidecar_path, write_mesh
from .params import EntryError, MeshConfigError, require_finite

__all__ = ["GEOMETRIES", "EntryError", "MeshConfigError", "load_params", "require_finite",
           "sidecar_path", "write_mesh"]


def load_params(geometry: str, mapping=None):
    """Validated parameters of ``geometry`` from a mapping (defaults where absent)."""
    from .params import parse

    if geometry not in GEOMETRIES:
        raise MeshConfigError("geometry", f"unknown geometry {geometry!r} "
                              f"(known: {', '.join(GEOMETRIES)})")
    return parse(GEOMETRIES[geometry].Params, mapping, geometry)
