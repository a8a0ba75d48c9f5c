"""A straight layered vessel (3D), all hexahedra.

Cross-section (x, y), from the axis outward: the lumen, meshed as an O-grid (a square
core and four blocks out to the lumen wall), then the flap, the rupturable layer and the
outer wall as full rings. The cross-section is extruded along z (inlet at z = 0, outlet
at z = length). Radial grading as in the channel: the lumen's cells next to its wall and
the outer wall's cells next to the layer are as thick as the thin layers' cells.

An entry tear (optional) is a z-range of the flap's quarter facing +x (angles -45 to 45
degrees) with its own material, ``entry_tear``, as the channel's X-range of the flap: the
cross-section is then extruded in three segments, their cells along z shared by length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import gmsh

from .blocks import BlockMesher, boundary_entities, entity_point
from .grading import graded_cells
from .params import (MeshConfigError, param, require_cells, require_layers_fit,
                     require_positive, scaled_cells)
from .tags import BOUNDARIES, MATERIALS

NAME = "tube"
DIM = 3


@dataclass(frozen=True)
class TubeCells:
    quarter: int = param(4, "1", "cells along a quarter of the circumference (and the core square's side)")
    lumen: int = param(10, "1", "cells from the core square out to the lumen wall, graded toward the wall")
    flap: int = param(1, "1", "cells across the flap (uniform)")
    rupturable_layer: int = param(1, "1", "cells across the rupturable layer (uniform)")
    outer_wall: int = param(8, "1", "cells across the outer wall, graded toward the layer")
    along: int = param(20, "1", "cells along the vessel (z)")

    def check(self, prefix: str) -> None:
        require_cells(self, prefix)


@dataclass(frozen=True)
class TubeTear:
    z_start: float = param(0.02, "m", "start of the z-range where the flap's +x quarter is rupturable")
    z_end: float = param(0.025, "m", "end of the z-range where the flap's +x quarter is rupturable")


@dataclass(frozen=True)
class TubeParams:
    length: float = param(0.05, "m", "vessel length (z); inlet at z = 0")
    lumen_radius: float = param(0.01275, "m", "lumen radius")
    wall_thickness: float = param(0.003, "m", "wall thickness: flap + rupturable layer + outer wall")
    flap_thickness: float = param(1.0e-4, "m", "flap thickness (solid next to the lumen)")
    layer_thickness: float = param(1.0e-4, "m", "rupturable layer thickness")
    core_fraction: float = param(0.5, "1", "radius of the core square's corners over the lumen radius")
    cells: TubeCells = param(TubeCells(), "1", "cell counts at refinement 0")
    max_growth: float = param(1.5, "1", "largest size ratio of neighbouring cells in graded regions")
    refinement: int = param(0, "1", "refinement level: each level doubles every cell count")
    entry_tear: Optional[TubeTear] = param(None, "m", "z-range where the flap's +x quarter is rupturable too (null: none)")

    @property
    def outer_wall_thickness(self) -> float:
        return self.wall_thickness - self.flap_thickness - self.layer_thickness

    def radii(self) -> list[float]:
        """Radii of the lumen wall and of the outer faces of flap, layer and outer wall, in m."""
        r = self.lumen_radius
        return [r, r + self.flap_thickness, r + self.flap_thickness + self.layer_thickness,
                r + self.wall_thickness]

    def check(self, prefix: str) -> None:
        for name in ("length", "lumen_radius", "wall_thickness", "flap_thickness", "layer_thickness"):
            require_positive(getattr(self, name), f"{prefix}.{name}", "m")
        require_layers_fit(self.flap_thickness, self.layer_thickness, self.wall_thickness,
                           "wall_thickness", prefix)
        if not 0.1 <= self.core_fraction <= 0.9:
            raise MeshConfigError(f"{prefix}.core_fraction",
                                  f"must be in [0.1, 0.9], got {self.core_fraction}")
        if self.max_growth < 1:
            raise MeshConfigError(f"{prefix}.max_growth", f"must be >= 1, got {self.max_growth}")
        if not 0 <= self.refinement <= 4:
            raise MeshConfigError(f"{prefix}.refinement", f"must be in 0..4, got {self.refinement}")
        if self.entry_tear is not None:
            t = self.entry_tear
            if not 0 < t.z_start < t.z_end < self.length:
                raise MeshConfigError(f"{prefix}.entry_tear",
                                      f"needs 0 < z_start < z_end < length = {self.length:g} m, "
                                      f"got z_start = {t.z_start:g} m, z_end = {t.z_end:g} m")
        self.gradings(prefix)

    def counts(self) -> TubeCells:
        return scaled_cells(self.cells, self.refinement)

    def gradings(self, prefix: str = NAME) -> tuple[float, float]:
        """Growth ratios of the lumen (toward the axis) and of the outer wall (outward)."""
        n = self.counts()
        h_thin = min(self.flap_thickness / n.flap, self.layer_thickness / n.rupturable_layer)
        lumen = graded_cells((1 - self.core_fraction) * self.lumen_radius, n.lumen, h_thin,
                             self.max_growth, f"{prefix}.cells.lumen")
        outer = graded_cells(self.outer_wall_thickness, n.outer_wall, h_thin, self.max_growth,
                             f"{prefix}.cells.outer_wall")
        return lumen, outer

    def z_segments(self) -> list[tuple[float, float, int, bool]]:
        """(z0, z1, cells, is_tear) of each segment of the extrusion."""
        along = self.counts().along
        zs, tears = [0.0], [False]
        if self.entry_tear is not None:
            zs += [self.entry_tear.z_start, self.entry_tear.z_end]
            tears += [True, False]
        zs.append(self.length)
        return [(z0, z1, max(1, round(along * (z1 - z0) / self.length)), tear)
                for z0, z1, tear in zip(zs[:-1], zs[1:], tears)]

    def promised(self) -> dict[str, list[str]]:
        tear = ["entry_tear"] if self.entry_tear is not None else []
        return {"materials": ["fluid", "flap", "rupturable_layer", "outer_wall"] + tear,
                "boundaries": ["inlet", "outlet", "outer_surface"] + [
                    f"{part}_{end}_end" for part in ("flap", "layer", "outer_wall")
                    for end in ("inlet", "outlet")],
                "interfaces": ["flap_surface"]}


_RINGS = ["flap", "rupturable_layer", "outer_wall"]
_END = {"fluid": "{}", "flap": "flap_{}_end", "rupturable_layer": "layer_{}_end",
        "outer_wall": "outer_wall_{}_end", "entry_tear": "flap_{}_end"}


def build(p: TubeParams, m: BlockMesher):
    """Create the cross-section's blocks and extrude them; return
    (material id -> volume tags, boundary id -> surface tags)."""
    n = p.counts()
    r_lumen, r_outer = p.gradings()
    radii = p.radii()
    center = m.point(0.0, 0.0)
    angles = [math.pi / 4 + k * math.pi / 2 for k in range(4)]

    def polar(r: float, a: float) -> int:
        return m.point(r * math.cos(a), r * math.sin(a))

    core = [polar(p.core_fraction * p.lumen_radius, a) for a in angles]
    circles = [[polar(r, a) for a in angles] for r in radii]

    surfaces: list[tuple[int, int]] = []  # (surface, material id)
    tear_quarter = None  # the index in surfaces of the flap's block facing +x
    s0, s1, s2, s3 = core
    core_block = m.block([m.line(s2, s3, n.quarter), m.line(s3, s0, n.quarter),
                          -m.line(s1, s0, n.quarter), -m.line(s2, s1, n.quarter)],
                         [s2, s3, s0, s1], MATERIALS["fluid"])
    surfaces.append((core_block, MATERIALS["fluid"]))
    rings = [("fluid", core, circles[0], n.lumen, 1.0 / r_lumen, False)]
    ring_cells = {"flap": n.flap, "rupturable_layer": n.rupturable_layer, "outer_wall": n.outer_wall}
    ring_ratio = {"flap": 1.0, "rupturable_layer": 1.0, "outer_wall": r_outer}
    for i, name in enumerate(_RINGS):
        rings.append((name, circles[i], circles[i + 1], ring_cells[name], ring_ratio[name], True))
    for name, inner, outer, n_radial, ratio, inner_is_arc in rings:
        for k in range(4):
            k1 = (k + 1) % 4
            out_arc = m.arc(outer[k], center, outer[k1], n.quarter)
            in_side = (m.arc(inner[k], center, inner[k1], n.quarter) if inner_is_arc
                       else m.line(inner[k], inner[k1], n.quarter))
            ra = m.line(inner[k], outer[k], n_radial, ratio)
            rb = m.line(inner[k1], outer[k1], n_radial, ratio)
            surface = m.block([ra, out_arc, -rb, -in_side], [inner[k], outer[k], outer[k1], inner[k1]],
                              MATERIALS[name])
            if name == "flap" and k == 3:  # from -45 to 45 degrees
                tear_quarter = len(surfaces)
            surfaces.append((surface, MATERIALS[name]))

    # Each segment one extrusion of all blocks, so that neighbouring blocks share their
    # lateral faces; the next segment is extruded from the top faces of this one.
    materials: dict[int, list[int]] = {}
    material_of = {}
    bottoms = [s for s, _ in surfaces]
    for z0, z1, cells, is_tear in p.z_segments():
        out = gmsh.model.geo.extrude([(2, s) for s in bottoms], 0, 0, z1 - z0,
                                     numElements=[cells], recombine=True)
        # per input face: its top face, then its volume, then its lateral faces
        volumes = [tag for dim, tag in out if dim == 3]
        bottoms = [out[i - 1][1] for i, (dim, _) in enumerate(out) if dim == 3]
        assert len(volumes) == len(surfaces) == len(bottoms)
        for index, ((_, material), volume) in enumerate(zip(surfaces, volumes)):
            if is_tear and index == tear_quarter:
                material = MATERIALS["entry_tear"]
            materials.setdefault(material, []).append(volume)
            material_of[volume] = material
    gmsh.model.geo.synchronize()

    names = {v: k for k, v in MATERIALS.items()}
    boundaries: dict[int, list[int]] = {}
    tol = 1e-9 * p.length
    for surface, (volume,) in boundary_entities(3):
        x, y, z = entity_point(2, surface)
        material = names[material_of[volume]]
        if abs(z) < tol:
            name = _END[material].format("inlet")
        elif abs(z - p.length) < tol:
            name = _END[material].format("outlet")
        elif math.isclose(math.hypot(x, y), radii[-1], rel_tol=1e-9):
            name = "outer_surface"
        else:
            raise RuntimeError(f"tube: boundary surface {surface} at ({x}, {y}, {z}) is "
                               f"neither an end nor the outer surface")
        boundaries.setdefault(BOUNDARIES[name], []).append(surface)
    return materials, boundaries


def metadata(p: TubeParams) -> dict:
    return {"length": p.length, "axis": [0.0, 0.0, 1.0], "axis_point": [0.0, 0.0, 0.0],
            # the solver places new points of the wall (every cell at or outside the lumen
            # wall, and the lumen's faces on it) on cylinders about this axis
            "manifolds": [{"kind": "cylinder", "axis": [0.0, 0.0, 1.0], "point": [0.0, 0.0, 0.0],
                           "radius": p.lumen_radius}],
            "entry_tear_z_range": (None if p.entry_tear is None
                                   else [p.entry_tear.z_start, p.entry_tear.z_end]),
            "radii": dict(zip(["lumen", "flap_outer", "rupturable_layer_outer", "outer_wall_outer"],
                              p.radii()))}
Params = TubeParams
