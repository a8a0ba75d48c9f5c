"""The layered channel of the paper's example (Schussnig et al. 2019), all quadrilaterals.

From bottom to top (Y): lower wall, lumen, then the upper wall made of the flap (solid,
next to the lumen), the rupturable layer and the outer wall. An optional entry tear is an
X-range of the flap with its own material (``entry_tear``): rupturable with the layer, or
open from the start with the false lumen (the case says which). An optional re-entry tear
is a second such X-range downstream, of the same material. The mesh is a tensor
product of X- and Y-segments: the thin flap and rupturable layer get a uniform number of
cells across, and the thick regions (walls, both halves of the lumen) are graded
geometrically so that their cells next to a thin layer are as high as the thin layer's
cells, growing by at most ``max_growth`` from one cell to the next.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from .blocks import BlockMesher
from .grading import graded_cells
from .params import MeshConfigError, param, require_cells, require_layers_fit, require_positive
from .tags import BOUNDARIES, MATERIALS

NAME = "channel"
DIM = 2
# The materials a dissection that has happened (a case's false_lumen) makes fluid: the
# layer between flap and outer wall, and the entry tear through the flap.
FALSE_LUMEN_MATERIALS = ("rupturable_layer", "entry_tear")


@dataclass(frozen=True)
class EntryTear:
    x_start: float = param(0.024, "m", "start of the X-range where the flap is rupturable")
    x_end: float = param(0.026, "m", "end of the X-range where the flap is rupturable")


@dataclass(frozen=True)
class ChannelCells:
    along: int = param(60, "1", "cells along the channel (X), shared among the X-segments by length")
    lower_wall: int = param(10, "1", "cells across the lower wall, graded toward the lumen")
    lumen: int = param(32, "1", "cells across the lumen (even), graded toward both walls")
    flap: int = param(1, "1", "cells across the flap (uniform)")
    rupturable_layer: int = param(1, "1", "cells across the rupturable layer (uniform)")
    outer_wall: int = param(10, "1", "cells across the outer wall, graded toward the layer")

    def check(self, prefix: str) -> None:
        require_cells(self, prefix)
        if self.lumen % 2:
            raise MeshConfigError(f"{prefix}.lumen",
                                  f"must be even (the lumen is graded toward both walls "
                                  f"from its centre line), got {self.lumen}")


@dataclass(frozen=True)
class ChannelParams:
    length: float = param(0.05, "m", "channel length (X); inlet at X = 0, outlet at X = length")
    lumen_width: float = param(0.0255, "m", "lumen width (Y), between the walls")
    lower_wall_thickness: float = param(0.003, "m", "lower wall thickness")
    upper_wall_thickness: float = param(0.003, "m", "upper wall thickness: flap + rupturable layer + outer wall")
    flap_thickness: float = param(1.0e-4, "m", "flap thickness (solid between lumen and rupturable layer)")
    layer_thickness: float = param(1.0e-4, "m", "rupturable layer thickness")
    entry_tear: Optional[EntryTear] = param(None, "m", "X-range where the flap is rupturable too (null: none)")
    reentry_tear: Optional[EntryTear] = param(None, "m", "a second X-range of the flap like entry_tear, downstream of it (null: none)")
    cells: ChannelCells = param(ChannelCells(), "1", "cell counts at refinement 0")
    max_growth: float = param(1.3, "1", "largest size ratio of neighbouring cells in graded regions")
    refinement: int = param(0, "1", "refinement level: each level doubles every cell count")

    @property
    def outer_wall_thickness(self) -> float:
        return self.upper_wall_thickness - self.flap_thickness - self.layer_thickness

    @property
    def height(self) -> float:
        return self.lower_wall_thickness + self.lumen_width + self.upper_wall_thickness

    def check(self, prefix: str) -> None:
        for name in ("length", "lumen_width", "lower_wall_thickness", "upper_wall_thickness",
                     "flap_thickness", "layer_thickness"):
            require_positive(getattr(self, name), f"{prefix}.{name}", "m")
        require_layers_fit(self.flap_thickness, self.layer_thickness,
                           self.upper_wall_thickness, "upper_wall_thickness", prefix)
        if self.max_growth < 1:
            raise MeshConfigError(f"{prefix}.max_growth", f"must be >= 1, got {self.max_growth}")
        if not 0 <= self.refinement <= 8:
            raise MeshConfigError(f"{prefix}.refinement", f"must be in 0..8, got {self.refinement}")
        for name in ("entry_tear", "reentry_tear"):
            tear = getattr(self, name)
            if tear is None:
                continue
            if not 0 < tear.x_start < self.length:
                raise MeshConfigError(f"{prefix}.{name}.x_start",
                                      f"{tear.x_start:g} m lies outside the channel's "
                                      f"interior (0, {self.length:g}) m")
            if not tear.x_start < tear.x_end < self.length:
                raise MeshConfigError(f"{prefix}.{name}.x_end",
                                      f"{tear.x_end:g} m must lie between x_start = "
                                      f"{tear.x_start:g} m and the outlet at {self.length:g} m")
        if self.reentry_tear is not None:
            if self.entry_tear is None:
                raise MeshConfigError(f"{prefix}.reentry_tear",
                                      "a re-entry tear needs an entry tear (mesh.entry_tear)")
            if not self.entry_tear.x_end < self.reentry_tear.x_start:
                raise MeshConfigError(f"{prefix}.reentry_tear.x_start",
                                      f"{self.reentry_tear.x_start:g} m must lie downstream "
                                      f"of the entry tear's end, {self.entry_tear.x_end:g} m")
        self.layout(prefix)  # grading that cannot be done fails here, before Gmsh runs

    def layout(self, prefix: str = NAME):
        """X-segments [(x0, x1, n_cells, is_tear)] and Y-segments
        [(y0, y1, n_cells, ratio, region)], ratio being the growth from bottom to top."""
        scale = 2**self.refinement
        c = self.cells  # level-0 counts; scaled below, per segment
        xs, tears = [0.0], [False]
        for tear in (self.entry_tear, self.reentry_tear):
            if tear is not None:
                xs += [tear.x_start, tear.x_end]
                tears += [True, False]
        xs.append(self.length)
        x_segments = []
        for x0, x1, is_tear in zip(xs[:-1], xs[1:], tears):
            n = max(1, round(c.along * (x1 - x0) / self.length)) * scale
            x_segments.append((x0, x1, n, is_tear))

        n_flap, n_layer = c.flap * scale, c.rupturable_layer * scale
        h_thin = min(self.flap_thickness / n_flap, self.layer_thickness / n_layer)
        g = self.max_growth
        half = 0.5 * self.lumen_width
        r_lower = graded_cells(self.lower_wall_thickness, c.lower_wall * scale, h_thin, g,
                               f"{prefix}.cells.lower_wall")
        r_lumen = graded_cells(half, c.lumen // 2 * scale, h_thin, g, f"{prefix}.cells.lumen")
        r_outer = graded_cells(self.outer_wall_thickness, c.outer_wall * scale, h_thin, g,
                               f"{prefix}.cells.outer_wall")
        y = [0.0]
        for t in (self.lower_wall_thickness, half, half, self.flap_thickness,
                  self.layer_thickness, self.outer_wall_thickness):
            y.append(y[-1] + t)
        y[-1] = self.height  # the top exactly where the sum of the given thicknesses puts it
        rows = [
            (c.lower_wall * scale, 1 / r_lower, "lower_wall"),
            (c.lumen // 2 * scale, r_lumen, "lumen"),
            (c.lumen // 2 * scale, 1 / r_lumen, "lumen"),
            (n_flap, 1.0, "flap"),
            (n_layer, 1.0, "rupturable_layer"),
            (c.outer_wall * scale, r_outer, "outer_wall"),
        ]
        y_segments = [(y[j], y[j + 1], n, r, region) for j, (n, r, region) in enumerate(rows)]
        return x_segments, y_segments

    def promised(self) -> dict[str, list[str]]:
        """The tag-table names this mesh carries."""
        materials = ["fluid", "lower_wall", "flap", "rupturable_layer", "outer_wall"]
        if self.entry_tear is not None:
            materials.append("entry_tear")
        boundaries = ["inlet", "outlet", "outer_bottom", "outer_top"] + [
            f"{part}_{end}_end" for part in ("lower_wall", "flap", "layer", "outer_wall")
            for end in ("inlet", "outlet")]
        interfaces = ["flap_surface", "lower_wall_surface"]
        return {"materials": materials, "boundaries": boundaries, "interfaces": interfaces}


# Material and end-boundary names of each Y-region.
_REGION_MATERIAL = {"lower_wall": "lower_wall", "lumen": "fluid", "flap": "flap",
                    "rupturable_layer": "rupturable_layer", "outer_wall": "outer_wall"}
_REGION_END = {"lower_wall": "lower_wall_{}_end", "lumen": "{}", "flap": "flap_{}_end",
               "rupturable_layer": "layer_{}_end", "outer_wall": "outer_wall_{}_end"}


def build(p: ChannelParams, mesher: BlockMesher) -> dict[int, list[int]]:
    """Create the blocks; return boundary id -> curve tags."""
    x_segments, y_segments = p.layout()
    xs = [s[0] for s in x_segments] + [x_segments[-1][1]]
    ys = [s[0] for s in y_segments] + [y_segments[-1][1]]
    pts = [[mesher.point(x, y) for y in ys] for x in xs]
    boundaries: dict[int, list[int]] = {}

    def mark(name: str, curve: int) -> None:
        boundaries.setdefault(BOUNDARIES[name], []).append(abs(curve))

    for i, (_, _, nx, is_tear) in enumerate(x_segments):
        for j, (_, _, ny, ratio, region) in enumerate(y_segments):
            p00, p10 = pts[i][j], pts[i + 1][j]
            p01, p11 = pts[i][j + 1], pts[i + 1][j + 1]
            bottom = mesher.line(p00, p10, nx)
            right = mesher.line(p10, p11, ny, ratio)
            top = mesher.line(p01, p11, nx)
            left = mesher.line(p00, p01, ny, ratio)
            material = "entry_tear" if (is_tear and region == "flap") else _REGION_MATERIAL[region]
            mesher.block([bottom, right, -top, -left], [p00, p10, p11, p01], MATERIALS[material])
            if i == 0:
                mark(_REGION_END[region].format("inlet"), left)
            if i == len(x_segments) - 1:
                mark(_REGION_END[region].format("outlet"), right)
            if j == 0:
                mark("outer_bottom", bottom)
            if j == len(y_segments) - 1:
                mark("outer_top", top)
    return boundaries


def metadata(p: ChannelParams) -> dict:
    """What the solver and post-processing need to know of the geometry (in m)."""
    _, y_segments = p.layout()
    return {
        "length": p.length,
        "height": p.height,
        "lumen_y_range": [y_segments[1][0], y_segments[2][1]],
        "flap_y_range": [y_segments[3][0], y_segments[3][1]],
        "rupturable_layer_y_range": [y_segments[4][0], y_segments[4][1]],
        "entry_tear_x_range": (None if p.entry_tear is None
                               else [p.entry_tear.x_start, p.entry_tear.x_end]),
        "reentry_tear_x_range": (None if p.reentry_tear is None
                                 else [p.reentry_tear.x_start, p.reentry_tear.x_end]),
    }
Params = ChannelParams
