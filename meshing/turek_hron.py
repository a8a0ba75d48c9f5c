"""The Turek-Hron FSI benchmark geometry (Turek & Hron 2006), all quadrilaterals.

A channel of 2.5 m x 0.41 m with a rigid cylinder (centre (0.2, 0.2) m, radius 0.05 m)
and an elastic bar (0.35 m x 0.02 m, tip at x = 0.6 m) glued to it. The geometry is the
benchmark's and fixed here; only the resolution is a parameter. Around the cylinder
sits an O-grid of five fluid blocks and the bar's root block, inside a box
[0.1, 0.3] x [0.1, 0.3]; the rest of the channel is a tensor grid of blocks. The wake
behind the bar is graded to coarsen toward the outlet, and the cells grow away from the
cylinder and from the bar's faces, where the boundary layers are (at Re = 100 the
uniform O-grid gave CFD2's drag -3.4 % on level 0, the graded one -0.2 %).

The cylinder is a circle in the geometry, but the mesh's boundary faces are straight
segments; the sidecar records the circle so the solver attaches a spherical manifold
to the boundaries ``cylinder`` and ``bar_clamp`` and stays round under refinement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .blocks import BlockMesher
from .grading import graded_cells
from .params import MeshConfigError, param, require_cells, scaled_cells
from .tags import BOUNDARIES, MATERIALS

NAME = "turek-hron"
DIM = 2

# The benchmark's geometry, in m (solver/cases/turek_hron/turek_hron_2006.json).
LENGTH, HEIGHT = 2.5, 0.41
CENTER, RADIUS = (0.2, 0.2), 0.05
BAR_Y, BAR_X_END = (0.19, 0.21), 0.6
BOX = (0.1, 0.3)  # x- and y-range of the box holding the O-grid around the cylinder
POINT_A, POINT_B = (0.6, 0.2), (0.15, 0.2)


@dataclass(frozen=True)
class TurekHronCells:
    cylinder_quarter: int = param(8, "1", "cells on a quarter of the cylinder facing the inlet, top or bottom")
    radial: int = param(4, "1", "cells between the cylinder and the box around it")
    bar_thickness: int = param(2, "1", "cells across the bar")
    bar_gap: int = param(4, "1", "cells between the bar and the box's top (and bottom)")
    bar_length: int = param(12, "1", "cells along the bar beyond the box (x from 0.3 m to 0.6 m)")
    wall_gap: int = param(4, "1", "cells between the box and the channel walls, and upstream of it")
    wake: int = param(24, "1", "cells behind the bar tip to the outlet, coarsening downstream")

    def check(self, prefix: str) -> None:
        require_cells(self, prefix)


@dataclass(frozen=True)
class TurekHronParams:
    refinement: int = param(0, "1", "refinement level: each level doubles every cell count")
    cells: TurekHronCells = param(TurekHronCells(), "1", "cell counts at level 0")
    max_growth: float = param(1.15, "1", "largest size ratio of neighbouring cells in the wake")
    radial_growth: float = param(1.5, "1", "size ratio of neighbouring cells from the cylinder outward in the O-grid")
    bar_growth: float = param(1.5, "1", "size ratio of neighbouring cells from the bar toward the box's top and bottom")

    def check(self, prefix: str) -> None:
        if not 0 <= self.refinement <= 6:
            raise MeshConfigError(f"{prefix}.refinement", f"must be in 0..6, got {self.refinement}")
        for name in ("max_growth", "radial_growth", "bar_growth"):
            if getattr(self, name) < 1:
                raise MeshConfigError(f"{prefix}.{name}", f"must be >= 1, got {getattr(self, name)}")
        self.wake_ratio(prefix)

    def counts(self) -> TurekHronCells:
        return scaled_cells(self.cells, self.refinement)

    def wake_ratio(self, prefix: str = NAME) -> float:
        n = self.counts()
        h_bar = (BAR_X_END - BOX[1]) / n.bar_length
        return graded_cells(LENGTH - BAR_X_END, n.wake, h_bar, self.max_growth,
                            f"{prefix}.cells.wake")

    def promised(self) -> dict[str, list[str]]:
        return {"materials": ["fluid", "bar"],
                "boundaries": ["inlet", "outlet", "channel_wall", "cylinder", "bar_clamp"],
                "interfaces": ["bar_surface"]}


def build(p: TurekHronParams, m: BlockMesher) -> dict[int, list[int]]:
    n = p.counts()
    fluid, bar = MATERIALS["fluid"], MATERIALS["bar"]
    boundaries: dict[int, list[int]] = {}

    def mark(name: str, *curves: int) -> None:
        boundaries.setdefault(BOUNDARIES[name], []).extend(abs(c) for c in curves)

    cx, cy = CENTER
    center = m.point(cx, cy)
    a0 = math.asin((BAR_Y[1] - cy) / RADIUS)  # where the bar's top edge meets the circle

    def on_circle(angle: float) -> int:
        return m.point(cx + RADIUS * math.cos(angle), cy + RADIUS * math.sin(angle))

    q = math.pi / 4
    # Circle points: bar top, 45, 135, 225, 315 degrees, bar bottom.
    A1, A2, A3, A4, A5, A6 = (on_circle(a) for a in (a0, q, 3 * q, 5 * q, 7 * q, -a0))
    x0, x1 = BOX
    B1, B2, B3 = m.point(x1, BAR_Y[1]), m.point(x1, x1), m.point(x0, x1)
    B4, B5, B6 = m.point(x0, x0), m.point(x1, x0), m.point(x1, BAR_Y[0])

    # Arcs of the cylinder, counter-clockwise.
    # Cells grow away from the cylinder and the bar; at level L each level-0 cell is split
    # into 2^L cells whose ratio is the 2^L-th root, so the levels are nested.
    rg, bg = (g ** (1 / 2**p.refinement) for g in (p.radial_growth, p.bar_growth))
    arc_ru = m.arc(A1, center, A2, n.bar_gap, bg)
    arc_top = m.arc(A2, center, A3, n.cylinder_quarter)
    arc_left = m.arc(A3, center, A4, n.cylinder_quarter)
    arc_bottom = m.arc(A4, center, A5, n.cylinder_quarter)
    arc_rl = m.arc(A5, center, A6, n.bar_gap, 1 / bg)
    arc_bar = m.arc(A6, center, A1, n.bar_thickness)
    mark("cylinder", arc_ru, arc_top, arc_left, arc_bottom, arc_rl)
    mark("bar_clamp", arc_bar)

    # Radial sides from the circle to the box.
    r1, r2, r3 = (m.line(a, b, n.radial, rg) for a, b in ((A1, B1), (A2, B2), (A3, B3)))
    r4, r5, r6 = (m.line(a, b, n.radial, rg) for a, b in ((A4, B4), (A5, B5), (A6, B6)))
    # Box sides.
    s_ru, s_top = m.line(B1, B2, n.bar_gap, bg), m.line(B3, B2, n.cylinder_quarter)
    s_left, s_bottom = m.line(B4, B3, n.cylinder_quarter), m.line(B4, B5, n.cylinder_quarter)
    s_rl, s_bar = m.line(B5, B6, n.bar_gap, 1 / bg), m.line(B6, B1, n.bar_thickness)

    m.block([r1, s_ru, -r2, -arc_ru], [A1, B1, B2, A2], fluid)
    m.block([r2, -s_top, -r3, -arc_top], [A2, B2, B3, A3], fluid)
    m.block([r3, -s_left, -r4, -arc_left], [A3, B3, B4, A4], fluid)
    m.block([r4, s_bottom, -r5, -arc_bottom], [A4, B4, B5, A5], fluid)
    m.block([r5, s_rl, -r6, -arc_rl], [A5, B5, B6, A6], fluid)
    m.block([r6, s_bar, -r1, -arc_bar], [A6, B6, B1, A1], bar)

    # Tensor-grid blocks outside the box: columns in x, each with its rows in y.
    wake = p.wake_ratio()
    ys_full = [0.0, BOX[0], BAR_Y[0], BAR_Y[1], BOX[1], HEIGHT]
    ny_full = [n.wall_gap, n.bar_gap, n.bar_thickness, n.bar_gap, n.wall_gap]
    ry_full = [1.0, 1 / bg, 1.0, bg, 1.0]
    columns = [
        (0.0, BOX[0], n.wall_gap, 1.0, [0.0, BOX[0], BOX[1], HEIGHT],
         [n.wall_gap, n.cylinder_quarter, n.wall_gap], [1.0] * 3, [True, True, True]),
        (BOX[0], BOX[1], n.cylinder_quarter, 1.0, [0.0, BOX[0], BOX[1], HEIGHT],
         [n.wall_gap, None, n.wall_gap], [1.0] * 3, [True, False, True]),
        (BOX[1], BAR_X_END, n.bar_length, 1.0, ys_full, ny_full, ry_full, [True] * 5),
        (BAR_X_END, LENGTH, n.wake, wake, ys_full, ny_full, ry_full, [True] * 5),
    ]
    for ci, (xa, xb, nx, rx, ys, nys, rys, present) in enumerate(columns):
        for j in range(len(ys) - 1):
            if not present[j]:
                continue  # the box, meshed by the O-grid above
            p00, p10 = m.point(xa, ys[j]), m.point(xb, ys[j])
            p01, p11 = m.point(xa, ys[j + 1]), m.point(xb, ys[j + 1])
            bottom, top = m.line(p00, p10, nx, rx), m.line(p01, p11, nx, rx)
            left, right = m.line(p00, p01, nys[j], rys[j]), m.line(p10, p11, nys[j], rys[j])
            is_bar = ci == 2 and j == 2
            m.block([bottom, right, -top, -left], [p00, p10, p11, p01], bar if is_bar else fluid)
            if ci == 0:
                mark("inlet", left)
            if ci == len(columns) - 1:
                mark("outlet", right)
            if j == 0:
                mark("channel_wall", bottom)
            if j == len(ys) - 2:
                mark("channel_wall", top)
    return boundaries


def metadata(p: TurekHronParams) -> dict:
    return {
        "channel": {"length": LENGTH, "height": HEIGHT},
        "point_A": list(POINT_A),
        "point_B": list(POINT_B),
        "bar": {"y_range": list(BAR_Y), "x_end": BAR_X_END},
        "manifolds": [{"kind": "circle", "center": list(CENTER), "radius": RADIUS,
                       "boundaries": {"cylinder": BOUNDARIES["cylinder"],
                                      "bar_clamp": BOUNDARIES["bar_clamp"]}}],
    }
Params = TurekHronParams
