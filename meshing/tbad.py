"""A type B aortic dissection (3D), straight or curved, all hexahedra: the flap is a septum.

Cross-section (x, y): the outer wall is a ring of thickness ``outer_wall_thickness``
outside the circle of radius R = ``lumen_radius``. Inside that circle the flap, a band of
thickness ``flap_thickness``, divides the lumen into the true lumen (TL) and the false
lumen (FL). The flap's mid-line runs between the two points of the circle at the angles
-theta/2 and +theta/2 (theta = ``false_lumen_angle``): a straight chord, or with
``flap_sag`` > 0 a circular arc whose middle lies that far from the chord toward the TL.
The FL is the part of the disc beyond the flap on the +x side (a circular segment over
theta, a lens with a sag), the TL the rest. The flap's two ends are short arcs of the
circle R, shared node for node with the outer wall: the flap is fixed to the wall there
and, not being concentric with it, carries a pressure difference by bending.

Blocks (all quadrilaterals, transfinite): the flap is a row of columns along its width,
its nodes uniform between its fixed edges and the tears' edges. Each lumen is a region
bounded by two circular arcs (or an arc and a segment) meeting at two corners; it is cut
as a half O-grid: a core block on the flap, a tip block at each corner (the corner in
one cell) and a cap block along the wall. Its nodes come from the conformal map of the
half-disc H = {|w| <= 1, Im w >= 0} onto it (a Moebius map onto a wedge, a power, and
back), under which angles stay what they are in H: H's half O-grid (right angles, and
120 degrees where three blocks meet) is made there by transfinite interpolation, from
the preimages of the flap's and the wall's nodes and interior block sides whose images
are evenly spaced, and each of its cells becomes a block of its own (one cell at
refinement 0, 2**level x 2**level above). A lumen's core ends at the flap's nodes the
same number of cells from either fixed edge, so that its cap's opposite sides match.
The outer wall is a ring of blocks, one per arc of the circle R between two nodes.

The cross-section is extruded along z (inlet at z = 0, outlet at z = length) in segments
split at the tears' z-ranges. A tear (the entry tear and an optional re-entry tear) is a
hole through the flap: the flap's cells within its range across the flap, over its
z-range, have the material ``entry_tear``.

With ``bend_radius`` the straight vessel is bent, node by node after meshing (``bend``):
its axis, of arc length ``length``, becomes an arc of that radius in the x-z plane whose
centre lies at x = -bend_radius, so that the FL (+x) runs along the outer curvature, as it
mostly does in type B dissections. The inlet stays in the plane z = 0; every z above
(the tears' ranges among them) is an arc length along the axis; each cross-section is
the straight one, perpendicular to the axis, and the flap's normal there is the radial
direction of the arc.

Materials: ``fluid`` is the TL, ``rupturable_layer`` the FL (a case opens it as fluid
with its ``false_lumen``), ``flap``, ``entry_tear`` (both holes) and ``outer_wall``.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field
from typing import Optional

import gmsh
import numpy as np

from .blocks import BlockMesher, boundary_entities, entity_point
from .params import MeshConfigError, param, require_cells, require_positive, scaled_cells
from .tags import BOUNDARIES, MATERIALS

NAME = "tbad"
DIM = 3

ANGLE_RANGE = (90.0, 200.0)  # false_lumen_angle [degree]
# bend_radius over the outer radius R + outer_wall_thickness, at least: the inner
# curvature's cells shrink by 1 - (R + h) / bend_radius along the axis
MIN_BEND_RATIO = 2.0
MAX_BEND_ANGLE = 170.0  # length / bend_radius [degree]: an arc, not a loop
MAX_END_TURN = 30.0  # how far the flap's ends may turn from the chord with a sag [degree]
MIN_TL_CORNER = 60.0  # smallest angle of the TL's corners where the flap meets the wall [degree]
TEAR_EDGE_MARGIN = 0.1  # a tear keeps this fraction of the flap's width from each fixed edge
MAX_THICKNESS_RATIO = 0.2  # flap_thickness over lumen_radius
# Where a lumen's core block ends on the flap: at the flap's nodes nearest to what the
# half-disc's points -1/2 and 1/2 of its diameter map to (its corners being -1 and 1).
_CORE_END = 0.5
# The core's side facing the cap bulges into it, leaving its ends at this angle to the
# chord: the three blocks at each end then meet at 120 degrees each in H, not 90/135/135.
_CORE_BULGE = 30.0
_MAX_ARC = math.pi / 3  # the largest angle of the wall one level-0 cell may span


@dataclass(frozen=True)
class TbadCells:
    flap: int = param(2, "1", "cells across the flap's thickness (uniform)")
    flap_width: int = param(14, "1", "cells along the flap's width between its fixed edges, "
                                     "shared by length among its stretches between those "
                                     "and the tears' edges")
    true_lumen: int = param(4, "1", "cells from the flap into the true lumen's core block "
                                    "(and along each of its tip blocks' arcs of the wall)")
    false_lumen: int = param(3, "1", "cells from the flap into the false lumen's core block "
                                     "(and along each of its tip blocks' arcs of the wall)")
    outer_wall: int = param(2, "1", "cells across the outer wall (uniform)")
    along: int = param(10, "1", "cells along the vessel (z), shared among the z-segments by length")

    def check(self, prefix: str) -> None:
        require_cells(self, prefix)


@dataclass(frozen=True)
class TbadTear:
    z_start: float = param(0.01, "m", "start of the hole's z-range")
    z_end: float = param(0.015, "m", "end of the hole's z-range")
    center: float = param(0.0, "m", "centre of the hole across the flap: distance along the "
                                    "flap's mid-line from its middle, positive toward the "
                                    "fixed edge at +y")
    width: float = param(0.006, "m", "extent of the hole across the flap, along its mid-line")


@dataclass(frozen=True)
class TbadParams:
    length: float = param(0.05, "m", "vessel length (z); inlet at z = 0, outlet at z = length")
    lumen_radius: float = param(0.01275, "m", "inner radius R of the outer wall; the true and "
                                              "false lumen and the flap lie inside it")
    outer_wall_thickness: float = param(0.002, "m", "thickness of the outer wall, a ring "
                                                    "outside R all around")
    flap_thickness: float = param(0.001, "m", "thickness of the flap, the septum between "
                                              "true and false lumen")
    false_lumen_angle: float = param(150.0, "degree",
                                     "angle theta of the circumference the false lumen spans, "
                                     "centred on +x: the flap's mid-line ends at the angles "
                                     "-theta/2 and +theta/2 of the circle R (90 to 200)")
    flap_sag: float = param(0.0, "m", "distance of the middle of the flap's mid-line from the "
                                      "chord between its ends, toward the true lumen "
                                      "(0: a straight chord; else a circular arc)")
    entry_tear: TbadTear = param(TbadTear(), "m", "the hole through the flap where the false "
                                                  "lumen begins: its z-range and its range "
                                                  "across the flap")
    reentry_tear: Optional[TbadTear] = param(None, "m", "a second hole through the flap, "
                                                        "downstream of the entry tear "
                                                        "(null: none)")
    cells: TbadCells = param(TbadCells(), "1", "cell counts at refinement 0")
    refinement: int = param(0, "1", "refinement level: each level doubles every cell count")
    bend_radius: Optional[float] = param(None, "m", "radius of curvature of the vessel's "
                                                    "axis, an arc in the x-z plane bending "
                                                    "toward -x (the false lumen on the outer "
                                                    "curvature); z is then the arc length "
                                                    "along it (null: straight)")

    def check(self, prefix: str) -> None:
        for name in ("length", "lumen_radius", "outer_wall_thickness", "flap_thickness"):
            require_positive(getattr(self, name), f"{prefix}.{name}", "m")
        lo, hi = ANGLE_RANGE
        if not lo <= self.false_lumen_angle <= hi:
            raise MeshConfigError(f"{prefix}.false_lumen_angle",
                                  f"must be in [{lo:g}, {hi:g}] degrees, got "
                                  f"{self.false_lumen_angle:g}")
        if self.flap_thickness > MAX_THICKNESS_RATIO * self.lumen_radius:
            raise MeshConfigError(f"{prefix}.flap_thickness",
                                  f"must be at most {MAX_THICKNESS_RATIO:g} x lumen_radius = "
                                  f"{MAX_THICKNESS_RATIO * self.lumen_radius:g} m, got "
                                  f"{self.flap_thickness:g} m")
        if self.flap_sag < 0:
            raise MeshConfigError(f"{prefix}.flap_sag",
                                  f"must be >= 0 m (toward the true lumen), got {self.flap_sag:g}")
        half_chord = self.lumen_radius * math.sin(math.radians(self.false_lumen_angle) / 2)
        turn = math.degrees(2 * math.atan(self.flap_sag / half_chord))
        if turn > MAX_END_TURN * (1 + 1e-12):
            raise MeshConfigError(
                f"{prefix}.flap_sag",
                f"{self.flap_sag:g} m turns the flap's ends by {turn:.1f} degrees from the chord, "
                f"more than {MAX_END_TURN:g}; at most "
                f"{half_chord * math.tan(math.radians(MAX_END_TURN / 2)):.4g} m")
        corner = 180 - self.false_lumen_angle / 2 - turn
        if corner < MIN_TL_CORNER * (1 - 1e-12):
            most = half_chord * math.tan(math.radians(180 - self.false_lumen_angle / 2
                                                      - MIN_TL_CORNER) / 2)
            raise MeshConfigError(
                f"{prefix}.flap_sag",
                f"{self.flap_sag:g} m leaves the true lumen a corner of {corner:.1f} degrees "
                f"where the flap meets the wall, below {MIN_TL_CORNER:g}; at most {most:.4g} m "
                f"for false_lumen_angle = {self.false_lumen_angle:g}")
        if self.bend_radius is not None:
            outer = self.lumen_radius + self.outer_wall_thickness
            if not self.bend_radius >= MIN_BEND_RATIO * outer:
                raise MeshConfigError(f"{prefix}.bend_radius",
                                      f"must be at least {MIN_BEND_RATIO:g} x (lumen_radius + "
                                      f"outer_wall_thickness) = {MIN_BEND_RATIO * outer:g} m, "
                                      f"got {self.bend_radius:g} m")
            angle = math.degrees(self.length / self.bend_radius)
            if angle > MAX_BEND_ANGLE:
                raise MeshConfigError(f"{prefix}.bend_radius",
                                      f"{self.bend_radius:g} m bends the vessel's "
                                      f"{self.length:g} m by {angle:.0f} degrees, more than "
                                      f"{MAX_BEND_ANGLE:g}; at least "
                                      f"{self.length / math.radians(MAX_BEND_ANGLE):.4g} m")
        if not 0 <= self.refinement <= 4:
            raise MeshConfigError(f"{prefix}.refinement", f"must be in 0..4, got {self.refinement}")
        section = _Section(self)
        for name in ("entry_tear", "reentry_tear"):
            tear = getattr(self, name)
            if tear is not None:
                _check_tear(tear, f"{prefix}.{name}", self.length, section.width)
        if self.reentry_tear is not None and not self.entry_tear.z_end < self.reentry_tear.z_start:
            raise MeshConfigError(f"{prefix}.reentry_tear.z_start",
                                  f"{self.reentry_tear.z_start:g} m must lie downstream of the "
                                  f"entry tear's end, {self.entry_tear.z_end:g} m")
        self.layout(prefix)  # a layout that cannot be made fails here, before Gmsh runs

    def counts(self) -> TbadCells:
        return scaled_cells(self.cells, self.refinement)

    def tears(self) -> list[tuple[str, TbadTear]]:
        return [(n, t) for n, t in (("entry_tear", self.entry_tear),
                                    ("reentry_tear", self.reentry_tear)) if t is not None]

    def z_segments(self) -> list[tuple[float, float, int, Optional[str]]]:
        """(z0, z1, cells, tear name or None) of each segment of the extrusion; cells
        shared by length at refinement 0, then doubled per level."""
        zs, tears = [0.0], [None]
        for name, tear in self.tears():
            zs += [tear.z_start, tear.z_end]
            tears += [name, None]
        zs.append(self.length)
        scale = 2**self.refinement
        return [(z0, z1, max(1, round(self.cells.along * (z1 - z0) / self.length)) * scale, tear)
                for z0, z1, tear in zip(zs[:-1], zs[1:], tears)]

    def layout(self, prefix: str = NAME) -> "_Layout":
        return _Layout(self, prefix)

    def promised(self) -> dict[str, list[str]]:
        return {"materials": ["fluid", "flap", "rupturable_layer", "outer_wall", "entry_tear"],
                "boundaries": ["inlet", "outlet", "outer_surface"] + [
                    f"{part}_{end}_end" for part in ("flap", "layer", "outer_wall")
                    for end in ("inlet", "outlet")],
                "interfaces": ["flap_surface"]}


def _check_tear(tear: TbadTear, entry: str, length: float, width: float) -> None:
    if not 0 < tear.z_start < length:
        raise MeshConfigError(f"{entry}.z_start", f"{tear.z_start:g} m lies outside the vessel's "
                                                  f"interior (0, {length:g}) m")
    if not tear.z_start < tear.z_end < length:
        raise MeshConfigError(f"{entry}.z_end",
                              f"{tear.z_end:g} m must lie between z_start = {tear.z_start:g} m "
                              f"and the outlet at {length:g} m")
    room = (0.5 - TEAR_EDGE_MARGIN) * width  # from the flap's middle to the margin
    if not 0 < tear.width <= 2 * room:
        raise MeshConfigError(f"{entry}.width",
                              f"must be > 0 m and at most {2 * room:.4g} m (the flap's width "
                              f"{width:.4g} m less {TEAR_EDGE_MARGIN:.0%} of it at each fixed "
                              f"edge), got {tear.width:g} m")
    if abs(tear.center) + tear.width / 2 > room * (1 + 1e-12):
        raise MeshConfigError(f"{entry}.center",
                              f"the hole from {tear.center - tear.width / 2:.4g} to "
                              f"{tear.center + tear.width / 2:.4g} m (along the flap's mid-line "
                              f"from its middle) must stay within +-{room:.4g} m, "
                              f"{TEAR_EDGE_MARGIN:.0%} of the flap's width {width:.4g} m away "
                              f"from each fixed edge")


# ---------------------------------------------------------------- the cross-section's geometry

class _Section:
    """The flap's mid-line and faces and where they meet the circle R, in m. Points are
    complex numbers x + iy. The mid-line runs from its end at -y (s = 0) to its end at +y
    (s = width); ``normal(s)`` points from it toward the true lumen."""

    def __init__(self, p: TbadParams):
        self.R = p.lumen_radius
        self.t = p.flap_thickness
        half = math.radians(p.false_lumen_angle) / 2
        self.d = self.R * math.cos(half)  # the chord's x
        self.c = self.R * math.sin(half)  # half the chord
        self.sag = p.flap_sag
        self.curved = p.flap_sag > 1e-9 * self.R
        if self.curved:
            # the mid-line: the circle through (d, -c), (d - sag, 0), (d, c)
            self.rho = (self.c**2 + self.sag**2) / (2 * self.sag)
            self.center = complex(self.d - self.sag + self.rho, 0.0)
            self.half_arc = 2 * math.atan(self.sag / self.c)  # the arc's half-angle
            self.width = 2 * self.rho * self.half_arc
        else:
            self.width = 2 * self.c

    def mid(self, s: float) -> complex:
        if self.curved:
            return self.center + self.rho * cmath.exp(1j * self._psi(s))
        return complex(self.d, -self.c + s)

    def _psi(self, s: float) -> float:
        return math.pi + self.half_arc - s / self.rho

    def normal(self, s: float) -> complex:
        return cmath.exp(1j * self._psi(s)) if self.curved else complex(-1.0, 0.0)

    def face(self, s: float, side: str) -> complex:
        """The point of the flap's face toward ``side`` ('tl' or 'fl') across from mid(s)."""
        sign = 1 if side == "tl" else -1
        return self.mid(s) + sign * 0.5 * self.t * self.normal(s)

    def face_radius(self, side: str) -> float:
        return self.rho + (0.5 if side == "tl" else -0.5) * self.t

    def face_ends(self, side: str) -> tuple[complex, complex]:
        """Where the face toward ``side`` meets the circle R: (at -y, at +y)."""
        R = self.R
        if self.curved:
            xc, r = self.center.real, self.face_radius(side)
            x = (R**2 - r**2 + xc**2) / (2 * xc)
        else:
            x = self.d + (0.5 if side == "fl" else -0.5) * self.t
        y = math.sqrt(R**2 - x**2)
        return complex(x, -y), complex(x, y)

    def face_s(self, z: complex) -> float:
        """The mid-line coordinate s of a point z of a face (its projection)."""
        if self.curved:
            psi = cmath.phase(z - self.center) % (2 * math.pi)
            return (math.pi + self.half_arc - psi) * self.rho
        return z.imag + self.c

    def face_piece(self, a: complex, b: complex, side: str):
        """The face toward ``side`` from a to b, as a boundary piece (see _integrals)."""
        if not self.curved:
            return ("line", a, b)
        r = self.face_radius(side)
        a0 = cmath.phase(a - self.center) % (2 * math.pi)
        a1 = cmath.phase(b - self.center) % (2 * math.pi)
        return ("arc", self.center, r, a0, a1)


class _HalfDisc:
    """The conformal map of the half-disc H = {|w| <= 1, Im w >= 0} onto a region bounded
    by two circular arcs (or an arc and a segment) that meet at its corners z1 and z2:
    w = -1 onto z1, w = +1 onto z2, H's diameter onto the side through ``face_mid`` (the
    flap's face), its semicircle onto the side through ``wall_mid`` (the wall). The region
    is symmetric about the x-axis (z2 = conj(z1), both midpoints on it).

    mu(z) = (z - z1) / (z - z2) takes the region onto a wedge at 0 whose opening is the
    region's corner angle, nu(w) = (1 + w) / (1 - w) takes H onto the quadrant, and
    nu**p with p = 2 angle / pi the quadrant onto the wedge (conjugated when the region is
    traversed the other way round)."""

    def __init__(self, z1: complex, z2: complex, face_mid: complex, wall_mid: complex):
        self.z1, self.z2 = z1, z2
        phi_face = cmath.phase(self.mu(face_mid))
        phi_wall = cmath.phase(self.mu(wall_mid))
        sigma = (phi_wall - phi_face + math.pi) % (2 * math.pi) - math.pi
        self.corner_angle = abs(sigma)
        self.p = 2 * abs(sigma) / math.pi
        self.flip = sigma < 0  # orientation-reversing: H counter-clockwise is clockwise here
        self.rotation = cmath.exp(1j * phi_face)

    def mu(self, z: complex) -> complex:
        return (z - self.z1) / (z - self.z2)

    def __call__(self, w: complex) -> complex:
        nu = (1 + w) / (1 - w)
        psi = nu**self.p if nu != 0 else 0j
        if self.flip:
            psi = psi.conjugate()
        mu = self.rotation * psi
        return (mu * self.z2 - self.z1) / (mu - 1)

    def diameter_x(self, z: complex) -> float:
        """The point of H's diameter that maps onto the face's point z."""
        nu = abs(self.mu(z)) ** (1 / self.p)
        return (nu - 1) / (nu + 1)


def _ray_to_circle(c: complex, direction: complex) -> complex:
    """Where the ray from c (inside the unit circle) along ``direction`` meets it."""
    d = direction / abs(direction)
    b = (c * d.conjugate()).real
    return c + d * (-b + math.sqrt(b * b - abs(c) ** 2 + 1))


def _bisect(f, lo: float, hi: float, target: float) -> float:
    """The x in [lo, hi] with f(x) = target, f increasing."""
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if f(mid) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _fractions(points: np.ndarray) -> np.ndarray:
    """Fractions 0..1 of the chord length along a chain of complex points."""
    d = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(points)))])
    return d / d[-1]


def _even_image(F, path, n: int) -> np.ndarray:
    """Parameters 0..1 along the path t -> w of H whose images under F are n + 1
    evenly spaced points along the image of the path."""
    t = np.linspace(0.0, 1.0, 401)
    z = np.array([F(path(ti)) for ti in t])
    length = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(z)))])
    return np.interp(np.linspace(0.0, length[-1], n + 1), length, t)


def _bulged(w0: complex, w1: complex):
    """The path t -> w from w0 to w1 along the circular arc that leaves w0 at
    _CORE_BULGE degrees to the left of the chord."""
    beta = math.radians(_CORE_BULGE)
    chord = w1 - w0
    radius = abs(chord) / (2 * math.sin(beta))
    center = 0.5 * (w0 + w1) - 1j * chord / abs(chord) * radius * math.cos(beta)
    start = cmath.phase(w0 - center)
    return lambda t: center + radius * cmath.exp(1j * (start - 2 * beta * t))


def _tfi(bottom: np.ndarray, top: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Discrete transfinite interpolation: the grid [a, b] of complex points whose edges
    are the chains bottom[a], top[a] (a = 0..na) and left[b], right[b] (b = 0..nb), which
    share their corners. A node's parameters (u, v) are where the lines joining equal
    fractions of opposite edges cross, so that unequal spacings blend."""
    UB, VL = np.meshgrid(_fractions(bottom), _fractions(left), indexing="ij")
    UT, VR = np.meshgrid(_fractions(top), _fractions(right), indexing="ij")
    u = (UB + VL * (UT - UB)) / (1 - (UT - UB) * (VR - VL))
    v = VL + u * (VR - VL)
    B, T = bottom[:, None], top[:, None]
    L, Rt = left[None, :], right[None, :]
    p00, p10, p01, p11 = bottom[0], bottom[-1], top[0], top[-1]
    return ((1 - v) * B + v * T + (1 - u) * L + u * Rt
            - ((1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11))


@dataclass
class _Lumen:
    """One lumen: its corners z1 (at -y) and z2 on the wall, the map of H onto it, the
    level-0 cells of its half O-grid (tip: along the flap in each tip block and across the
    cap, core: along the flap in the core and along the cap, height: from the flap into
    the core and along each tip block's arc of the wall), H's block corners."""
    name: str  # "true_lumen" / "false_lumen"
    material: str
    side: str  # its face of the flap: "tl" / "fl"
    z1: complex
    z2: complex
    map: _HalfDisc
    height: int
    height_entry: str
    s_lo: float = 0.0  # the face's ends on the circle R (mid-line coordinates)
    s_hi: float = 0.0
    tip: int = 0
    core: int = 0
    h: dict = field(default_factory=dict)  # H points: a1, a2, c1, c2, p1, p2 (complex)
    wall: dict = field(default_factory=dict)  # its wall nodes' indices: z1, p1, p2, z2
    blocks: list = field(default_factory=list)  # (name, grid of node keys [a][b])
    h_of: dict = field(default_factory=dict)  # node key -> its point of H

    def canonical_end(self, section: _Section, x: float) -> float:
        """The mid-line coordinate s of the face's point that H's diameter point x maps to."""
        margin = 1e-9 * section.width  # the map's corners are its poles
        return _bisect(lambda s: self.map.diameter_x(section.face(s, self.side)),
                       self.s_lo + margin, self.s_hi - margin, x)


class _Layout:
    """Everything of the cross-section but the Gmsh entities, at refinement 0: the
    flap's nodes along its width, the wall's nodes on the circle R, each lumen's half
    O-grid as grids of node keys with their points of H. Raises MeshConfigError naming a
    cell-count entry when the counts cannot make the blocks."""

    def __init__(self, p: TbadParams, prefix: str):
        self.p = p
        sec = self.section = _Section(p)
        c = p.cells
        self.scale = 2**p.refinement
        self.n_flap = c.flap * self.scale
        self.n_wall = c.outer_wall * self.scale
        W = sec.width

        lumens = []
        for name, material, side, wall_mid, height in (
                ("false_lumen", "rupturable_layer", "fl", complex(sec.R, 0), c.false_lumen),
                ("true_lumen", "fluid", "tl", complex(-sec.R, 0), c.true_lumen)):
            z1, z2 = sec.face_ends(side)
            lumen = _Lumen(name, material, side, z1, z2,
                           _HalfDisc(z1, z2, sec.face(W / 2, side), wall_mid), height,
                           f"{prefix}.cells.{name}")
            lumen.s_lo, lumen.s_hi = sec.face_s(z1), sec.face_s(z2)
            lumens.append(lumen)
        self.false_lumen, self.true_lumen = lumens

        # the flap's nodes: uniform between its fixed edges and the tears' edges
        fixed = [0.0, W]
        tear_s = {}
        for name, tear in p.tears():
            tear_s[name] = (W / 2 + tear.center - tear.width / 2,
                            W / 2 + tear.center + tear.width / 2)
            fixed += list(tear_s[name])
        fixed.sort()
        ends = [fixed[0]] + [s for a, s in zip(fixed[:-1], fixed[1:]) if s - a > 1e-9 * W]
        ends[-1] = W
        nodes = [0.0]
        for a, b in zip(ends[:-1], ends[1:]):
            n = max(1, round(c.flap_width * (b - a) / W))
            nodes += [a + (b - a) * j / n for j in range(1, n)] + [b]
        self.nodes = nodes
        N = self.n_cells_flap = len(nodes) - 1  # >= 3: the entry tear and either side

        def node_index(s: float) -> int:
            return min(range(len(nodes)), key=lambda k: abs(nodes[k] - s))

        self.tear_cells = {name: (node_index(a), node_index(b)) for name, (a, b) in tear_s.items()}

        # each lumen's core ends: the flap's nodes the same number of cells from either
        # fixed edge (so that its cap block's sides match) closest to where H's half O-grid
        # puts them (the diameter's points -1/2 and 1/2)
        for lumen in lumens:
            s1 = lumen.canonical_end(sec, -_CORE_END)
            s2 = lumen.canonical_end(sec, _CORE_END)
            lumen.tip = min(range(1, (N - 1) // 2 + 1),
                            key=lambda i: abs(nodes[i] - s1) + abs(nodes[N - i] - s2))
            lumen.core = N - 2 * lumen.tip
            x1 = lumen.map.diameter_x(sec.face(nodes[lumen.tip], lumen.side))
            x2 = lumen.map.diameter_x(sec.face(nodes[N - lumen.tip], lumen.side))
            # H's half O-grid: the core on the diameter from x1 to x2, its sides straight
            # up to the three-block vertices c1, c2 at height b, its top an arc bulging
            # into the cap; the wall's points p1, p2 on the rays that halve the angles
            # the core leaves at c1 and c2 (120 degrees each, the core's too)
            b = 0.5 * (x2 - x1)
            c1, c2 = complex(x1, b), complex(x2, b)
            bulge = math.radians(_CORE_BULGE)
            tau1 = cmath.phase(c2 - c1) + bulge  # the core's top leaves c1 along tau1
            tau2 = cmath.phase(c1 - c2) - bulge  # and c2 along tau2
            lumen.h = {"a1": complex(x1, 0), "a2": complex(x2, 0), "c1": c1, "c2": c2,
                       "p1": _ray_to_circle(c1, cmath.exp(0.5j * (tau1 + 1.5 * math.pi))),
                       "p2": _ray_to_circle(c2, cmath.exp(0.5j * (tau2 + 3.5 * math.pi)))}

        # the wall's nodes, counter-clockwise from the FL's corner at -y: FL z1, p1, p2, z2,
        # the flap's end at +y, TL z2, p2, p1, z1, the flap's end at -y; uniform in angle
        # between those, one level-0 cell apart but across the flap's ends (n_flap cells)
        fl, tl = self.false_lumen, self.true_lumen
        two_pi = 2 * math.pi
        knots = [cmath.phase(fl.z1), cmath.phase(fl.map(fl.h["p1"])),
                 cmath.phase(fl.map(fl.h["p2"])), cmath.phase(fl.z2),
                 cmath.phase(tl.z2), cmath.phase(tl.map(tl.h["p2"])) % two_pi,
                 cmath.phase(tl.map(tl.h["p1"])) % two_pi, cmath.phase(tl.z1) + two_pi]
        knots.append(knots[0] + two_pi)
        if any(b <= a for a, b in zip(knots[:-1], knots[1:])):
            raise RuntimeError(f"tbad: the knots on the wall are out of order: {knots}")
        width_entry = f"{prefix}.cells.flap_width"  # a cap's cells are the core's
        arcs = [(fl, "z1", fl.height, fl.height_entry), (fl, "p1", fl.core, width_entry),
                (fl, "p2", fl.height, fl.height_entry), (None, "fl_z2", 1, None),
                (tl, "z2", tl.height, tl.height_entry), (tl, "p2", tl.core, width_entry),
                (tl, "p1", tl.height, tl.height_entry), (None, "tl_z1", 1, None)]
        self.wall_angles: list[float] = []
        self.wall_cells: list[int] = []  # cells (at the refinement level) to the next node
        for (a0, a1), (lumen, role, pieces, entry) in zip(zip(knots[:-1], knots[1:]), arcs):
            if lumen is not None:
                lumen.wall[role] = len(self.wall_angles)
                if (a1 - a0) / pieces > _MAX_ARC * (1 + 1e-12):
                    raise MeshConfigError(
                        entry, f"{pieces} cells along {math.degrees(a1 - a0):.0f} degrees of "
                               f"the wall in the {lumen.name.replace('_', ' ')}: more than "
                               f"{math.degrees(_MAX_ARC):.0f} degrees a cell"
                               + (f"; use at least {math.ceil((a1 - a0) / _MAX_ARC)}"
                                  if entry != width_entry else "; raise it"))
            for j in range(pieces):
                self.wall_angles.append(a0 + (a1 - a0) * j / pieces)
                self.wall_cells.append(self.scale if lumen is not None else self.n_flap)
        fl.wall["z2"] = fl.wall["p2"] + fl.height
        tl.wall["z1"] = len(self.wall_angles) - 1
        for lumen in lumens:
            self._half_o_grid(lumen)

    def face_key(self, side: str, k: int) -> tuple:
        """The key of the flap's node k (0..N) on its face toward ``side``."""
        lumen = self.false_lumen if side == "fl" else self.true_lumen
        if k == 0:
            return ("wall", lumen.wall["z1"])
        if k == self.n_cells_flap:
            return ("wall", lumen.wall["z2"])
        return ("face", side, k)

    def _half_o_grid(self, lumen: _Lumen) -> None:
        """The lumen's four blocks as grids of node keys, and each node's point of H: the
        flap's and the wall's nodes where the map takes them from, the interior sides'
        nodes where their images are evenly spaced, the rest by transfinite interpolation
        in H."""
        sec, F, h, N, i = self.section, lumen.map, lumen.h, self.n_cells_flap, lumen.tip
        name = lumen.name
        h_of = lumen.h_of
        face = [self.face_key(lumen.side, k) for k in range(N + 1)]
        h_of[face[0]], h_of[face[-1]] = complex(-1, 0), complex(1, 0)
        for k in range(1, N):
            h_of[face[k]] = complex(F.diameter_x(sec.face(self.nodes[k], lumen.side)), 0)

        def wall_keys(a: str, b: str) -> list[tuple]:
            ia, ib = lumen.wall[a], lumen.wall[b]
            step = 1 if ib > ia else -1
            return [("wall", j) for j in range(ia, ib + step, step)]

        arc_tip1, arc_cap, arc_tip2 = (wall_keys("z1", "p1"), wall_keys("p1", "p2"),
                                       wall_keys("z2", "p2"))
        for key in arc_tip1 + arc_cap + arc_tip2:
            if key not in h_of:
                # the semicircle's point: arg mu on the wall's ray, |mu| = cot(psi/2)**p
                r = abs(F.mu(sec.R * cmath.exp(1j * self.wall_angles[key[1]])))
                h_of[key] = cmath.exp(2j * math.atan(r ** (-1 / F.p)))
        h_of[arc_cap[0]], h_of[arc_cap[-1]] = h["p1"], h["p2"]

        def pts(keys) -> np.ndarray:
            return np.array([h_of[k] for k in keys])

        def side(tag: str, w0: complex, w1: complex, k0: tuple, k1: tuple, n: int,
                 path=None) -> list:
            """An interior block side from H's w0 to w1 (straight, or along ``path``) of n
            level-0 cells, its nodes' images evenly spaced."""
            path = path or (lambda t: w0 + (w1 - w0) * t)
            f = _even_image(F, path, n)
            keys = [k0] + [(name, tag, j) for j in range(1, n)] + [k1]
            for key, t in zip(keys[1:-1], f[1:-1]):
                h_of[key] = path(t)
            return keys

        c1, c2 = (name, "c1"), (name, "c2")
        h_of[c1], h_of[c2] = h["c1"], h["c2"]
        a1c1 = side("a1c1", h["a1"], h["c1"], face[i], c1, lumen.height)
        a2c2 = side("a2c2", h["a2"], h["c2"], face[N - i], c2, lumen.height)
        p1c1 = side("p1c1", h["p1"], h["c1"], arc_tip1[-1], c1, i)
        c2p2 = side("c2p2", h["c2"], h["p2"], c2, arc_tip2[-1], i)
        c1c2 = side("c1c2", h["c1"], h["c2"], c1, c2, lumen.core, _bulged(h["c1"], h["c2"]))
        for block, (bottom, top, left, right) in {
                "tip1": (face[:i + 1], p1c1, arc_tip1, a1c1),
                "core": (face[i:N - i + 1], c1c2, a1c1, a2c2),
                "tip2": (face[N - i:], c2p2, a2c2, arc_tip2),
                "cap": (c1c2, arc_cap, p1c1[::-1], c2p2)}.items():
            grid = _tfi(pts(bottom), pts(top), pts(left), pts(right))
            keys = [[(name, block, a, b) for b in range(len(left))] for a in range(len(bottom))]
            for a in range(len(bottom)):
                keys[a][0], keys[a][-1] = bottom[a], top[a]
            for b in range(len(left)):
                keys[0][b], keys[-1][b] = left[b], right[b]
            for a in range(1, len(bottom) - 1):
                for b in range(1, len(left) - 1):
                    h_of[keys[a][b]] = grid[a, b]
            lumen.blocks.append((block, keys))

    # --- analytic numbers of the cross-section

    def regions(self) -> dict[str, list]:
        """The boundary of each region as pieces ('line', a, b) or
        ('arc', center, radius, angle from, angle to), in order round it."""
        sec = self.section
        R = sec.R
        fl1, fl2 = self.false_lumen.z1, self.false_lumen.z2
        tl1, tl2 = self.true_lumen.z1, self.true_lumen.z2
        a = cmath.phase
        return {
            "false_lumen": [sec.face_piece(fl1, fl2, "fl"),
                            ("arc", 0j, R, a(fl2), a(fl1))],
            "true_lumen": [sec.face_piece(tl1, tl2, "tl"),
                           ("arc", 0j, R, a(tl2), a(tl1) + 2 * math.pi)],
            "flap": [sec.face_piece(tl1, tl2, "tl"), ("arc", 0j, R, a(tl2), a(fl2)),
                     sec.face_piece(fl2, fl1, "fl"), ("arc", 0j, R, a(fl1), a(tl1))],
        }

    def areas_and_centroids(self) -> dict[str, tuple[float, complex]]:
        out = {name: _integrals(pieces) for name, pieces in self.regions().items()}
        R, h = self.section.R, self.p.outer_wall_thickness
        out["outer_wall"] = (math.pi * ((R + h) ** 2 - R**2), 0j)
        return out


def _integrals(pieces) -> tuple[float, complex]:
    """Area [m^2] and centroid of the region a closed chain of pieces bounds (Green's
    theorem, Gauss-Legendre along each straight or circular piece: exact to round-off)."""
    nodes, weights = np.polynomial.legendre.leggauss(40)
    area = mx = my = 0.0
    for piece in pieces:
        if piece[0] == "line":
            _, a, b = piece
            t = 0.5 * (nodes + 1)
            x = a.real + (b - a).real * t
            y = a.imag + (b - a).imag * t
            dx, dy = np.full_like(t, (b - a).real), np.full_like(t, (b - a).imag)
            w = 0.5 * weights
        else:
            _, c, r, a0, a1 = piece
            t = a0 + (a1 - a0) * 0.5 * (nodes + 1)
            x, y = c.real + r * np.cos(t), c.imag + r * np.sin(t)
            dx, dy = -r * np.sin(t) * (a1 - a0), r * np.cos(t) * (a1 - a0)
            w = 0.5 * weights
        area += np.sum(w * 0.5 * (x * dy - y * dx))
        mx += np.sum(w * 0.5 * x * x * dy)
        my -= np.sum(w * 0.5 * y * y * dx)
    return abs(area), complex(mx / area, my / area)


# ---------------------------------------------------------------- Gmsh

_END = {"fluid": "{}", "flap": "flap_{}_end", "rupturable_layer": "layer_{}_end",
        "outer_wall": "outer_wall_{}_end", "entry_tear": "flap_{}_end"}


def _block(m: BlockMesher, sides: list[list[int]], corners: list[int], material: str,
           reverse: bool) -> int:
    """A transfinite block from four sides (each a chain of signed curves) in a loop;
    ``reverse`` when that loop is clockwise."""
    if reverse:
        sides = [[-c for c in reversed(side)] for side in reversed(sides)]
        corners = [corners[0]] + corners[:0:-1]
    return m.block([c for side in sides for c in side], corners, MATERIALS[material])


def build(p: TbadParams, m: BlockMesher):
    """Create the cross-section's blocks and extrude them; return
    (material id -> volume tags, boundary id -> surface tags)."""
    lay = p.layout()
    sec = lay.section
    R, h = sec.R, p.outer_wall_thickness
    N, scale = lay.n_cells_flap, lay.scale
    origin = m.point(0.0, 0.0)
    tags: dict[tuple, int] = {}  # node key (see _Layout) -> point
    curves: dict[tuple[int, int], int] = {}  # (point, point) -> signed curve, for the
    # wall's arcs and the flap's faces, which the lumens' blocks share
    surfaces: list[tuple[int, str, Optional[int]]] = []  # (surface, material, the flap's
    # column or None)

    def register(a: int, b: int, curve: int) -> int:
        curves[(a, b)], curves[(b, a)] = curve, -curve
        return curve

    # the wall's nodes and the outer wall's ring, a block per arc between two nodes
    n_wall_nodes = len(lay.wall_angles)
    for j, a in enumerate(lay.wall_angles):
        tags[("wall", j)] = m.point(R * math.cos(a), R * math.sin(a))
    outer = [m.point((R + h) * math.cos(a), (R + h) * math.sin(a)) for a in lay.wall_angles]
    for j in range(n_wall_nodes):
        k = (j + 1) % n_wall_nodes
        a, b, cells = tags[("wall", j)], tags[("wall", k)], lay.wall_cells[j]
        inner_arc = register(a, b, m.arc(a, origin, b, cells))
        s = m.block([m.line(a, outer[j], lay.n_wall), m.arc(outer[j], origin, outer[k], cells),
                     -m.line(b, outer[k], lay.n_wall), -inner_arc], [a, outer[j], outer[k], b],
                    MATERIALS["outer_wall"])
        surfaces.append((s, "outer_wall", None))

    # the flap: its faces' nodes, a block per level-0 cell along its width
    face_center = m.point(sec.center.real, sec.center.imag) if sec.curved else None
    face = {}
    for side in ("tl", "fl"):
        for k in range(1, N):
            z = sec.face(lay.nodes[k], side)
            tags[("face", side, k)] = m.point(z.real, z.imag)
        face[side] = [tags[lay.face_key(side, k)] for k in range(N + 1)]
        for k in range(N):
            a, b = face[side][k], face[side][k + 1]
            register(a, b, m.arc(a, face_center, b, scale) if sec.curved
                     else m.line(a, b, scale))
    tl, fl = face["tl"], face["fl"]
    for k in range(N):
        bottom = curves[(tl[0], fl[0])] if k == 0 else m.line(tl[k], fl[k], lay.n_flap)
        top = (curves[(fl[N], tl[N])] if k == N - 1
               else -m.line(tl[k + 1], fl[k + 1], lay.n_flap))
        s = m.block([bottom, curves[(fl[k], fl[k + 1])], top, curves[(tl[k + 1], tl[k])]],
                    [tl[k], fl[k], fl[k + 1], tl[k + 1]], MATERIALS["flap"])
        surfaces.append((s, "flap", k))

    # each lumen's half O-grid, a block per level-0 cell at the mapped nodes of H's grid
    for lumen in (lay.false_lumen, lay.true_lumen):
        F = lumen.map

        def point(key: tuple) -> int:
            if key not in tags:
                z = F(lumen.h_of[key])
                tags[key] = m.point(z.real, z.imag)
            return tags[key]

        def edge(a: int, b: int) -> int:
            return curves.get((a, b)) or m.line(a, b, scale)

        for _, keys in lumen.blocks:
            for a in range(len(keys) - 1):
                for b in range(len(keys[0]) - 1):
                    corners = [point(keys[a][b]), point(keys[a + 1][b]),
                               point(keys[a + 1][b + 1]), point(keys[a][b + 1])]
                    sides = [[edge(corners[q], corners[(q + 1) % 4])] for q in range(4)]
                    s = _block(m, sides, corners, lumen.material, reverse=F.flip)
                    surfaces.append((s, lumen.material, None))

    # extrude segment by segment (the next from the top faces of this one), so that
    # neighbouring blocks share their lateral faces
    materials: dict[int, list[int]] = {}
    material_of = {}
    bottoms = [s for s, _, _ in surfaces]
    # The built-in kernel merges the entities an extrusion duplicates (the lateral faces
    # of neighbouring blocks) after each one, in a time that grows with the square of the
    # model's entities (seconds for this one): instead, merge them once, at the end.
    coherence = gmsh.option.getNumber("Geometry.AutoCoherence")
    gmsh.option.setNumber("Geometry.AutoCoherence", 0)
    for z0, z1, cells, tear in p.z_segments():
        out = gmsh.model.geo.extrude([(2, s) for s in bottoms], 0, 0, z1 - z0,
                                     numElements=[cells], recombine=True)
        # per input face: its top face, then its volume, then its lateral faces
        volumes = [tag for dim, tag in out if dim == 3]
        bottoms = [out[i - 1][1] for i, (dim, _) in enumerate(out) if dim == 3]
        assert len(volumes) == len(surfaces) == len(bottoms)
        k0, k1 = lay.tear_cells[tear] if tear else (0, 0)
        for (_, material, column), volume in zip(surfaces, volumes):
            if tear and column is not None and k0 <= column < k1:
                material = "entry_tear"
            materials.setdefault(MATERIALS[material], []).append(volume)
            material_of[volume] = material
    gmsh.model.geo.removeAllDuplicates()
    gmsh.option.setNumber("Geometry.AutoCoherence", coherence)
    gmsh.model.geo.synchronize()

    boundaries: dict[int, list[int]] = {}
    tol = 1e-9 * p.length
    for surface, (volume,) in boundary_entities(3):
        x, y, z = entity_point(2, surface)
        material = material_of[volume]
        if abs(z) < tol:
            name = _END[material].format("inlet")
        elif abs(z - p.length) < tol:
            name = _END[material].format("outlet")
        elif math.isclose(math.hypot(x, y), R + h, rel_tol=1e-9):
            name = "outer_surface"
        else:
            raise RuntimeError(f"tbad: boundary surface {surface} at ({x}, {y}, {z}) is "
                               f"neither an end nor the outer surface")
        boundaries.setdefault(BOUNDARIES[name], []).append(surface)
    return materials, boundaries


def bend(points, bend_radius: Optional[float]) -> np.ndarray:
    """The straight vessel's points (x, y, s) [m], s along its axis, on the curved one: the
    axis bent into an arc of radius ``bend_radius`` about the centre (-bend_radius, 0, 0)
    in the x-z plane, s its arc length, each cross-section perpendicular to it. The plane
    s = 0 stays where it is. ``None``: straight, the points as they are."""
    points = np.array(points, dtype=float)
    if bend_radius is None:
        return points
    x, y, s = points[..., 0], points[..., 1], points[..., 2]
    psi, rho = s / bend_radius, bend_radius + x
    return np.stack([rho * np.cos(psi) - bend_radius, y, rho * np.sin(psi)], axis=-1)


def unbend(points, bend_radius: Optional[float]) -> np.ndarray:
    """The inverse of ``bend``: a point of the curved vessel as (x, y, s) of the straight one."""
    points = np.array(points, dtype=float)
    if bend_radius is None:
        return points
    q1, y, q2 = points[..., 0] + bend_radius, points[..., 1], points[..., 2]
    return np.stack([np.hypot(q1, q2) - bend_radius, y,
                     bend_radius * np.arctan2(q2, q1)], axis=-1)


def transform_nodes(p: TbadParams) -> None:
    """After meshing: bend the straight mesh's nodes (``bend``), when ``p.bend_radius``
    asks for it. Its entities were tagged on the straight geometry."""
    if p.bend_radius is None:
        return
    tags, coords, _ = gmsh.model.mesh.getNodes()
    for tag, xyz in zip(tags, bend(coords.reshape(-1, 3), p.bend_radius)):
        gmsh.model.mesh.setNode(int(tag), xyz.tolist(), [])


def metadata(p: TbadParams) -> dict:
    """What the solver, case files and post-processing need to know of the geometry (m)."""
    lay = p.layout()
    sec = lay.section
    numbers = lay.areas_and_centroids()
    W = sec.width

    def xy(z: complex) -> list[float]:
        return [z.real, z.imag]

    def tear(name: str):
        t = getattr(p, name)
        if t is None:
            return None
        s0, s1 = W / 2 + t.center - t.width / 2, W / 2 + t.center + t.width / 2
        return {"z_range": [t.z_start, t.z_end],
                # along the flap's mid-line from its middle, positive toward +y
                "across_range": [t.center - t.width / 2, t.center + t.width / 2],
                "across_points": [xy(sec.mid(s0)), xy(sec.mid(s1))],
                "center_point": xy(sec.mid(W / 2 + t.center))}

    cylinder = {"kind": "cylinder", "axis": [0.0, 0.0, 1.0], "point": [0.0, 0.0, 0.0],
                "radius": p.lumen_radius}
    if p.bend_radius is not None:
        # the axis an arc about this centre: the wall's cells follow the tube about the
        # arc, the other cells the cylinders about the arc's own axis (the straight
        # mesh's flat cells, bent)
        cylinder["bend_center"] = [-p.bend_radius, 0.0, 0.0]
    return {
        "length": p.length, "axis": [0.0, 0.0, 1.0], "axis_point": [0.0, 0.0, 0.0],
        # the solver places new points of the wall (every cell at or outside R, and the
        # lumens' and the flap's faces on R) on the cylinder about this axis (at the inlet,
        # bent with the vessel); the flap's cells all have vertices inside R
        "manifolds": [cylinder],
        # null: straight; else the axis is an arc of this radius [m] (bend: a point
        # (x, y, s) of the straight vessel lies at ((R_b + x) cos(s/R_b) - R_b, y,
        # (R_b + x) sin(s/R_b)))
        "bend_radius": p.bend_radius,
        "radii": {"lumen": p.lumen_radius,
                  "outer_wall_outer": p.lumen_radius + p.outer_wall_thickness},
        "lumens": {"true_lumen": "fluid", "false_lumen": "rupturable_layer"},
        "false_lumen_angle_degree": p.false_lumen_angle,
        "false_lumen_direction": [1.0, 0.0],  # from the axis toward the false lumen's middle
        "flap_ends": [xy(sec.mid(0.0)), xy(sec.mid(W))],  # the mid-line's ends on the circle R
        "flap_width": W,  # the length of the flap's mid-line from one fixed edge to the other
        "flap_sag": p.flap_sag,
        "areas": {name: numbers[name][0] for name in ("true_lumen", "false_lumen", "flap",
                                                      "outer_wall")},
        "areas_unit": "m^2",
        "entry_tear": tear("entry_tear"),
        "reentry_tear": tear("reentry_tear"),
        # cross-section points (x, y) [m] for probes, at any z (in a curved vessel:
        # bent with it); the centroids lie on the x-axis, the cross-section's axis of
        # symmetry
        "points": {"flap_middle": xy(sec.mid(W / 2)),
                   "true_lumen_centroid": [numbers["true_lumen"][1].real, 0.0],
                   "false_lumen_centroid": [numbers["false_lumen"][1].real, 0.0]},
    }


Params = TbadParams
