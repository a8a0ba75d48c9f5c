"""Structured multi-block meshes on Gmsh's built-in kernel.

A geometry is put together from four-sided blocks whose sides are straight lines or
circle arcs with a prescribed number of cells and a geometric grading. Points and sides
are shared between neighbouring blocks (asking for the same side twice returns the same
curve), so the transfinite meshes of neighbouring blocks match node for node and the
whole mesh is conforming. Every block is meshed transfinitely and recombined into
quadrilaterals; 3D meshes extrude the 2D blocks into hexahedra.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import gmsh


@dataclass
class _Side:
    tag: int
    start: int
    end: int
    n_cells: int
    ratio: float  # growth ratio of neighbouring cells from start to end


@dataclass
class BlockMesher:
    """Collects points, sides and blocks in Gmsh's built-in (geo) kernel.

    Call between ``gmsh.initialize()`` and ``gmsh.model.geo.synchronize()``.
    """

    tolerance: float = 1e-12
    _points: dict[tuple[float, ...], int] = field(default_factory=dict)
    _sides: dict[tuple[int, int], _Side] = field(default_factory=dict)
    blocks: dict[int, list[int]] = field(default_factory=dict)  # material tag -> surfaces

    def point(self, x: float, y: float, z: float = 0.0) -> int:
        key = tuple(round(c / self.tolerance) for c in (x, y, z))
        if key not in self._points:
            self._points[key] = gmsh.model.geo.addPoint(x, y, z)
        return self._points[key]

    def _side(self, start: int, end: int, n_cells: int, ratio: float, make) -> int:
        """Signed curve tag from point ``start`` to ``end``, created by ``make`` once."""
        if (start, end) in self._sides:
            side = self._sides[(start, end)]
            self._expect(side, n_cells, ratio)
            return side.tag
        if (end, start) in self._sides:
            side = self._sides[(end, start)]
            self._expect(side, n_cells, 1.0 / ratio)
            return -side.tag
        tag = make()
        # gmsh's "Progression": each cell is `ratio` times the one before, along the curve
        gmsh.model.geo.mesh.setTransfiniteCurve(tag, n_cells + 1, "Progression", ratio)
        self._sides[(start, end)] = _Side(tag, start, end, n_cells, ratio)
        return tag

    @staticmethod
    def _expect(side: _Side, n_cells: int, ratio: float) -> None:
        if side.n_cells != n_cells or not math.isclose(side.ratio, ratio, rel_tol=1e-9):
            raise RuntimeError(
                f"inconsistent block sides: curve {side.tag} has {side.n_cells} cells "
                f"(ratio {side.ratio}), asked for {n_cells} (ratio {ratio})")

    def line(self, start: int, end: int, n_cells: int, ratio: float = 1.0) -> int:
        return self._side(start, end, n_cells, ratio,
                          lambda: gmsh.model.geo.addLine(start, end))

    def arc(self, start: int, center: int, end: int, n_cells: int, ratio: float = 1.0) -> int:
        return self._side(start, end, n_cells, ratio,
                          lambda: gmsh.model.geo.addCircleArc(start, center, end))

    def block(self, sides: list[int], corners: list[int], material: int) -> int:
        """A transfinite quadrilateral block from four signed sides forming a
        counter-clockwise loop; ``corners`` are its four corner points."""
        loop = gmsh.model.geo.addCurveLoop(sides)
        surface = gmsh.model.geo.addPlaneSurface([loop])
        gmsh.model.geo.mesh.setTransfiniteSurface(surface, "Left", corners)
        gmsh.model.geo.mesh.setRecombine(2, surface)
        self.blocks.setdefault(material, []).append(surface)
        return surface


def boundary_entities(dim: int) -> list[tuple[int, list[int]]]:
    """Each boundary entity of dimension ``dim - 1`` with the entities of dimension
    ``dim`` it bounds (one for an outer boundary). Call after synchronize."""
    result = []
    for _, tag in gmsh.model.getEntities(dim - 1):
        up, _ = gmsh.model.getAdjacencies(dim - 1, tag)
        if len(up) == 1:
            result.append((tag, list(up)))
    return result


def entity_point(dim: int, tag: int) -> tuple[float, float, float]:
    """A point on a model entity (at the middle of its parameter range), to tell
    which boundary it is: unlike a bounding-box centre it lies on curved entities too."""
    low, high = gmsh.model.getParametrizationBounds(dim, tag)
    mid = [0.5 * (a + b) for a, b in zip(low, high)]
    x, y, z = gmsh.model.getValue(dim, tag, mid)
    return (x, y, z)
