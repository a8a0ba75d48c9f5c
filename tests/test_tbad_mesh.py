"""The tbad geometry (meshing/tbad.py): a straight type B dissection whose flap is a septum
between the true lumen (TL, material fluid) and the false lumen (FL, rupturable_layer),
fixed to the outer wall at its two edges. Checked on the written .msh through meshio: the
default mesh and a variant (false lumen over 180 degrees, a curved flap, both tears).

The cross-section's areas per material (mesh volume / length) are compared with closed
forms derived here, independently of the module's own numbers (which it integrates along
the exact boundary): a circular segment R^2 acos(x/R) - x sqrt(R^2 - x^2) beyond the
chord at x, for a straight flap, and the lens of two discs for a curved one. The linear
mesh replaces each arc by chords: an arc of radius r over the angle Phi, cut into chords
of at most delta each, loses or gains at most r^2 Phi / 2 (1 - sin(delta) / delta) (the
sum of its circular segments r^2 / 2 (delta_k - sin delta_k)), which is the tolerance, with
delta the largest angle between neighbouring nodes on that circle in the mesh itself.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections import Counter

import gmsh
import numpy as np
import pytest

from conftest import ROOT, WrittenMesh
from meshing import MeshConfigError, load_params
from meshing.quality import cell_sizes, corner_jacobians
from meshing.tags import BOUNDARIES, INTERFACES, MATERIALS

VARIANT = {"false_lumen_angle": 180.0, "flap_sag": 0.002,
           "entry_tear": {"z_start": 0.01, "z_end": 0.015, "center": -0.002, "width": 0.006},
           "reentry_tear": {"z_start": 0.035, "z_end": 0.04, "center": 0.004, "width": 0.004}}
FLAP = ("flap", "entry_tear")
REL = 1e-9


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    out = tmp_path_factory.mktemp("tbad")
    return {"default": WrittenMesh("tbad", {}, out / "default.msh"),
            "variant": WrittenMesh("tbad", VARIANT, out / "variant.msh")}


def tag(name: str) -> int:
    return MATERIALS[name]


def face_keys(faces: np.ndarray) -> list[tuple[int, ...]]:
    return [tuple(sorted(f)) for f in faces.reshape(-1, faces.shape[-1])]


class Geometry:
    """The cross-section's closed forms, from the parameters alone."""

    def __init__(self, p):
        self.R, self.t, self.h = p.lumen_radius, p.flap_thickness, p.outer_wall_thickness
        half = math.radians(p.false_lumen_angle) / 2
        self.d, self.c, self.s = self.R * math.cos(half), self.R * math.sin(half), p.flap_sag
        self.straight = self.s == 0
        if not self.straight:
            # the mid-line: the circle through (d, -c), (d - s, 0) and (d, c)
            self.rho = (self.c**2 + self.s**2) / (2 * self.s)
            self.D = self.d - self.s + self.rho  # its centre, on the x-axis
        self.ends = [complex(self.d, -self.c), complex(self.d, self.c)]

    def width(self) -> float:
        """The length of the flap's mid-line."""
        if self.straight:
            return 2 * self.c
        return 2 * self.rho * math.asin(self.c / self.rho)

    def beyond(self, side: str) -> float:
        """Area of the disc R beyond the face toward ``side`` ('fl': the FL; 'tl': the FL
        and the flap)."""
        R = self.R
        if self.straight:
            x = self.d + (0.5 if side == "fl" else -0.5) * self.t
            return R**2 * math.acos(x / R) - x * math.sqrt(R**2 - x**2)
        # the lens of the disc R and the disc of the face's circle (centre D on the x-axis)
        r, D = self.face_radius(side), self.D
        k = math.sqrt((-D + R + r) * (D + R - r) * (D - R + r) * (D + R + r))
        return (R**2 * math.acos((D**2 + R**2 - r**2) / (2 * D * R))
                + r**2 * math.acos((D**2 + r**2 - R**2) / (2 * D * r)) - 0.5 * k)

    def face_radius(self, side: str) -> float:
        return self.rho + (0.5 if side == "tl" else -0.5) * self.t

    def corner(self, side: str) -> complex:
        """Where the face toward ``side`` meets the circle R, at +y."""
        R = self.R
        if self.straight:
            x = self.d + (0.5 if side == "fl" else -0.5) * self.t
        else:
            r = self.face_radius(side)
            x = (R**2 - r**2 + self.D**2) / (2 * self.D)
        return complex(x, math.sqrt(R**2 - x**2))

    def areas(self) -> dict[str, float]:
        disc = math.pi * self.R**2
        fl, beyond_tl = self.beyond("fl"), self.beyond("tl")
        return {"rupturable_layer": fl, "flap": beyond_tl - fl, "fluid": disc - beyond_tl,
                "outer_wall": math.pi * ((self.R + self.h) ** 2 - self.R**2)}

    def arcs(self) -> dict[str, list[tuple[str, float, float]]]:
        """Each region's arcs: (circle, radius, angle) with circle 'R' or 'face_fl',
        'face_tl' (the flap's faces); the outer wall's are bounded on their own."""
        phi_fl = math.atan2(self.corner("fl").imag, self.corner("fl").real)
        phi_tl = math.atan2(self.corner("tl").imag, self.corner("tl").real)
        out = {"rupturable_layer": [("R", self.R, 2 * phi_fl)],
               "fluid": [("R", self.R, 2 * math.pi - 2 * phi_tl)],
               "flap": [("R", self.R, 2 * (phi_tl - phi_fl))],
               "outer_wall": []}  # see test_cross_section_areas_per_material
        if not self.straight:
            for side, region in (("fl", "rupturable_layer"), ("tl", "fluid")):
                r = self.face_radius(side)
                arc = ("face_" + side, r, 2 * math.asin(self.corner(side).imag / r))
                out[region].append(arc)
                out["flap"].append(arc)
        return out

    def mid_s(self, xy: np.ndarray) -> np.ndarray:
        """The mid-line coordinate (from its end at -y) of points of the flap."""
        if self.straight:
            return xy[:, 1] + self.c
        psi = np.arctan2(xy[:, 1], xy[:, 0] - self.D) % (2 * np.pi)
        half_arc = math.asin(self.c / self.rho)
        return (np.pi + half_arc - psi) * self.rho


def largest_gap(points: np.ndarray, center: complex, radius: float, closed: bool) -> float:
    """The largest angle between neighbouring nodes on the circle (center, radius): all
    round it if ``closed``, else along the arc they cover (less than a half circle)."""
    z = points[:, 0] + 1j * points[:, 1] - center
    on = np.isclose(np.abs(z), radius, rtol=REL, atol=0)
    if closed:
        angles = np.sort(np.angle(z[on]))
        return float(np.diff(np.concatenate([angles, [angles[0] + 2 * np.pi]])).max())
    mean = z[on].mean()
    angles = np.sort(np.angle(z[on] / mean))  # about the arc's middle: no wrap
    return float(np.diff(angles).max())


def chord_loss(delta: float) -> float:
    """1 - sin(delta)/delta: the relative area an arc loses to chords of angle delta."""
    return 1 - math.sin(delta) / delta


@pytest.mark.parametrize("name", ["default", "variant"])
def test_all_hexahedra_conforming_and_good_for_q2(meshes, name):
    m = meshes[name]
    assert m.element_types == {"hexahedron", "quad"}
    assert m.info["summary"]["other_element_types"] == []
    assert 1500 <= len(m.cells) <= 3000
    # every interior face shared by two cells, the boundary faces exactly the tagged ones
    counts = Counter(face_keys(m.cell_faces()))
    assert max(counts.values()) == 2
    assert set(face_keys(m.faces)) == {f for f, n in counts.items() if n == 1}
    # no corner angle near 0 or 180 degrees: the extruded cells' scaled Jacobian is the
    # sine of the cross-section's corner angle, >= 0.75 here (between 49 and 131 degrees)
    assert corner_jacobians(m.points, m.cells, 3).min() > 0
    assert m.info["summary"]["smallest_scaled_jacobian"] >= 0.75


@pytest.mark.parametrize("name", ["default", "variant"])
def test_tags_present_and_where_they_belong(meshes, name):
    m = meshes[name]
    promised = m.params.promised()
    assert set(m.info["tags"]["materials"]) == set(promised["materials"]) == {
        "fluid", "rupturable_layer", "flap", "entry_tear", "outer_wall"}
    assert Counter(m.cell_tags.tolist()).keys() == {tag(n) for n in promised["materials"]}
    expected = {"inlet": ("fluid", 0), "outlet": ("fluid", 1),
                "layer_inlet_end": ("rupturable_layer", 0),
                "layer_outlet_end": ("rupturable_layer", 1),
                "flap_inlet_end": ("flap", 0), "flap_outlet_end": ("flap", 1),
                "outer_wall_inlet_end": ("outer_wall", 0),
                "outer_wall_outlet_end": ("outer_wall", 1),
                "outer_surface": ("outer_wall", None)}
    assert set(promised["boundaries"]) == set(expected)
    assert set(np.unique(m.face_tags)) == {BOUNDARIES[b] for b in expected}
    owner = {f: int(t) for t, cf in zip(m.cell_tags, m.cell_faces()) for f in face_keys(cf)}
    p, R_out = m.params, m.params.lumen_radius + m.params.outer_wall_thickness
    for boundary, (material, end) in expected.items():
        faces = m.faces[m.face_tags == BOUNDARIES[boundary]]
        assert {owner[f] for f in face_keys(faces)} == {tag(material)}, boundary
        x = m.points[faces]
        if end is None:
            assert np.hypot(x[..., 0], x[..., 1]) == pytest.approx(R_out, rel=REL)
        else:
            assert x[..., 2] == pytest.approx(end * p.length, abs=REL * p.length)
    # the flap's surface toward the TL: faces between fluid and flap cells
    assert promised["interfaces"] == ["flap_surface"]
    shared: dict[tuple, set] = {}
    for t, cf in zip(m.cell_tags, m.cell_faces()):
        for f in face_keys(cf):
            shared.setdefault(f, set()).add(int(t))
    a, b = (tag(n) for n in INTERFACES["flap_surface"])
    assert sum(1 for s in shared.values() if s == {a, b}) > 0


@pytest.mark.parametrize("name", ["default", "variant"])
def test_cross_section_areas_per_material(meshes, name):
    """Volume per material over the length: each within the chords' bound of its closed
    form (the tear's cells counted as flap)."""
    m = meshes[name]
    g = Geometry(m.params)
    volumes = cell_sizes(m.points, m.cells, 3)
    centers = {"R": 0j}
    if not g.straight:
        centers.update(face_fl=complex(g.D, 0), face_tl=complex(g.D, 0))
    analytic, arcs = g.areas(), g.arcs()
    metadata = m.info["geometry_data"]["areas"]
    for material, area in analytic.items():
        tags_ = [tag(n) for n in FLAP] if material == "flap" else [tag(material)]
        measured = volumes[np.isin(m.cell_tags, tags_)].sum() / m.params.length
        bound = sum(0.5 * r**2 * phi
                    * chord_loss(largest_gap(m.points, centers[circle], r, circle == "R"))
                    for circle, r, phi in arcs[material])
        if material == "outer_wall":
            # its nodes on R and on R + h at the same angles: each cell an annular sector
            # of the angle delta cut to a trapezoid, which keeps sin(delta)/delta of it
            bound = area * chord_loss(largest_gap(m.points, 0j, g.R, True))
        assert abs(measured - area) <= bound + REL * area, (material, measured, area, bound)
        assert 0 < bound < 0.025 * area  # the bound is a real check: 2.5 % at most
        # and the module's own numbers (Green's theorem along the exact boundary) agree
        region = {"fluid": "true_lumen", "rupturable_layer": "false_lumen"}.get(material,
                                                                                material)
        assert metadata[region] == pytest.approx(area, rel=1e-10)


@pytest.mark.parametrize("name", ["default", "variant"])
def test_flap_width_and_cells_across_and_along(meshes, name):
    """The flap's mid-line, measured along its mesh nodes (two cells across, so a row of
    nodes on it) from one wall to the other, against the analytic chord or arc length."""
    m = meshes[name]
    g, p = Geometry(m.params), m.params
    W = g.width()
    assert m.info["geometry_data"]["flap_width"] == pytest.approx(W, rel=1e-12)
    flap = np.isin(m.cell_tags, [tag(n) for n in FLAP])
    nodes = np.unique(m.cells[flap])
    x = m.points[nodes]
    x = x[np.abs(x[:, 2]) < REL]  # the inlet's cross-section
    if g.straight:
        on_mid = np.abs(x[:, 0] - g.d) < REL * g.R
    else:
        on_mid = np.abs(np.hypot(x[:, 0] - g.D, x[:, 1]) - g.rho) < REL * g.rho
    interior = x[on_mid]
    # the row's ends: the middles of the flap's two ends on the wall (arcs of 2 cells)
    r = np.hypot(x[:, 0], x[:, 1])
    at_wall = x[np.isclose(r, g.R, rtol=REL)]
    ends = []
    for sign in (-1, 1):
        side = at_wall[np.sign(at_wall[:, 1]) == sign]
        angles = np.sort(np.arctan2(side[:, 1], side[:, 0]))
        assert len(angles) == 3  # T, the middle, S: two cells across the flap's end
        ends.append(g.R * np.array([math.cos(angles[1]), math.sin(angles[1])]))
    row = np.vstack([ends[0], interior[np.argsort(g.mid_s(interior)), :2], ends[1]])
    measured = np.sum(np.hypot(*np.diff(row, axis=0).T))
    # the end nodes lie at the middle angle of the ends' arcs, not exactly where the
    # mid-line meets the wall: a difference second order in the thickness
    offset = sum(abs(complex(*e) - z) for e, z in zip(ends, g.ends))
    # a curved mid-line: each chord of the angle delta about the arc's centre is shorter
    # than its arc by 1 - sin(delta/2)/(delta/2) (the row's end chords less still)
    mid_gap = 0.0 if g.straight else largest_gap(interior, complex(g.D, 0), g.rho, False)
    tol = offset + (W * chord_loss(mid_gap / 2) if mid_gap else 0.0)
    assert abs(measured - W) <= tol + REL * W, (measured, W, tol)
    assert offset < 1e-3 * W
    # cells across the flap's thickness and along its width, at the inlet
    n_flap = p.counts().flap
    section = flap & (m.points[m.cells][..., 2].min(axis=1) < REL)  # the first layer
    assert n_flap >= 2
    assert section.sum() == n_flap * (len(interior) + 1) >= 2 * 8


@pytest.mark.parametrize("name", ["default", "variant"])
def test_tears_are_holes_through_the_flap_at_their_ranges(meshes, name):
    m = meshes[name]
    g, p = Geometry(m.params), m.params
    W = g.width()
    tear = m.cell_tags == tag("entry_tear")
    xs = m.points[m.cells[tear]]  # (cells, 8 vertices, xyz)
    z_lo, z_hi = xs[..., 2].min(axis=1), xs[..., 2].max(axis=1)
    volumes = cell_sizes(m.points, m.cells, 3)[tear]
    found = 0
    for name_, t in p.tears():
        mine = (z_lo >= t.z_start - REL) & (z_hi <= t.z_end + REL)
        found += mine.sum()
        assert xs[mine][..., 2].min() == pytest.approx(t.z_start, abs=REL)
        assert xs[mine][..., 2].max() == pytest.approx(t.z_end, abs=REL)
        s = g.mid_s(xs[mine].reshape(-1, 3))
        assert s.min() == pytest.approx(W / 2 + t.center - t.width / 2, abs=REL * W)
        assert s.max() == pytest.approx(W / 2 + t.center + t.width / 2, abs=REL * W)
        # through the whole thickness: the hole's volume is width x thickness x z-range
        # (a rectangle; an annular sector with a curved flap, chords inside it)
        exact = t.width * g.t * (t.z_end - t.z_start)
        rel = REL
        if not g.straight:  # cells of annular sectors of at most delta about the flap's
            # centre, cut to trapezoids: sin(delta)/delta of the sector's area each
            gap = largest_gap(xs[mine].reshape(-1, 3), complex(g.D, 0), g.face_radius("tl"),
                              False)
            rel += chord_loss(gap)
        assert volumes[mine].sum() == pytest.approx(exact, rel=rel)
        data = m.info["geometry_data"][name_]
        assert data["z_range"] == [t.z_start, t.z_end]
        assert data["across_range"] == pytest.approx([t.center - t.width / 2,
                                                      t.center + t.width / 2])
    assert found == tear.sum() > 0
    assert (m.info["geometry_data"]["reentry_tear"] is None) == (p.reentry_tear is None)


@pytest.mark.parametrize("name", ["default", "variant"])
def test_the_wall_is_the_cylinder_and_the_flap_is_inside_it(meshes, name):
    """The solver curves every cell with all vertices at radius >= R: exactly the outer
    wall's. The flap touches R only at its two fixed edges, whose nodes it shares with
    the wall."""
    m = meshes[name]
    R = m.params.lumen_radius
    manifold = m.info["geometry_data"]["manifolds"]
    assert manifold == [{"kind": "cylinder", "axis": [0.0, 0.0, 1.0],
                         "point": [0.0, 0.0, 0.0], "radius": R}]
    r = np.hypot(m.points[:, 0], m.points[:, 1])
    outside = np.all(r[m.cells] >= R * (1 - 1e-6), axis=1)
    assert set(np.unique(m.cell_tags[outside])) == {tag("outer_wall")}
    assert outside.sum() == np.sum(m.cell_tags == tag("outer_wall"))
    flap = np.isin(m.cell_tags, [tag(n) for n in FLAP])
    flap_at_wall = set(np.unique(m.cells[flap][np.isclose(r[m.cells[flap]], R, rtol=REL)]))
    wall_nodes = set(np.unique(m.cells[m.cell_tags == tag("outer_wall")]))
    assert flap_at_wall and flap_at_wall <= wall_nodes
    # only the columns at the two edges touch the wall
    touching = np.isclose(r[m.cells[flap]], R, rtol=REL).any(axis=1)
    y = m.points[m.cells[flap][touching]][..., 1].mean(axis=1)
    g = Geometry(m.params)
    assert np.all(np.abs(y) > 0.5 * g.c)


@pytest.mark.parametrize("name", ["default", "variant"])
def test_probe_points_lie_in_their_materials(meshes, name):
    m = meshes[name]
    points = m.info["geometry_data"]["points"]
    bottom = m.points[m.cells][:, :4, :]  # the cells' faces toward the inlet, z = z0
    at_inlet = np.all(np.abs(bottom[..., 2]) < REL, axis=1)
    quads, tags_ = bottom[at_inlet][..., :2], m.cell_tags[at_inlet]

    def holders(xy) -> set[int]:
        a, b = quads, np.roll(quads, -1, axis=1)
        cross = ((b[..., 0] - a[..., 0]) * (xy[1] - a[..., 1])
                 - (b[..., 1] - a[..., 1]) * (xy[0] - a[..., 0]))
        scale = np.abs(cross).max(axis=1, keepdims=True)
        inside = np.all(cross >= -1e-9 * scale, axis=1) | np.all(cross <= 1e-9 * scale, axis=1)
        return {int(t) for t in tags_[inside]}

    assert holders(points["true_lumen_centroid"]) == {tag("fluid")}
    assert holders(points["false_lumen_centroid"]) == {tag("rupturable_layer")}
    assert holders(points["flap_middle"]) == {tag("flap")}
    g = Geometry(m.params)
    x_mid = g.d if g.straight else g.d - g.s
    assert points["flap_middle"] == pytest.approx([x_mid, 0.0], abs=REL * g.R)


BEND_RADIUS = 0.05  # m: 2.4 x the default's outer radius, 57 degrees over its 0.05 m


def test_a_curved_vessel_is_the_straight_one_bent(tmp_path, meshes):
    """bend_radius bends the straight mesh node by node: the same cells and tags, every
    node at the arc length and the distance from the axis it had (so that every check of
    the straight mesh above holds for it), checked against the arc's own geometry rather
    than the module's map: the axis a circle of radius R_b about (-R_b, 0, 0) in the x-z
    plane, the wall's surfaces tubes of radius R and R + h about it, the outlet the plane
    at the angle length / R_b, the false lumen on the outer curvature."""
    straight = meshes["default"]
    bent = WrittenMesh("tbad", {"bend_radius": BEND_RADIUS}, tmp_path / "bent.msh")
    Rb, L = BEND_RADIUS, bent.params.length
    R, h = bent.params.lumen_radius, bent.params.outer_wall_thickness
    assert np.array_equal(bent.cells, straight.cells)
    assert np.array_equal(bent.cell_tags, straight.cell_tags)
    assert np.array_equal(bent.faces, straight.faces)
    assert np.array_equal(bent.face_tags, straight.face_tags)
    X = bent.points
    q1, q2 = X[:, 0] + Rb, X[:, 2]
    psi = np.arctan2(q2, q1)  # the angle along the arc, 0 at the inlet
    rho = np.hypot(q1, q2)  # the distance from the arc's own axis (the y-axis through it)
    # the arc length along the axis and the cross-section's coordinates of each node
    assert np.allclose(Rb * psi, straight.points[:, 2], rtol=0, atol=1e-12)
    assert np.allclose(rho - Rb, straight.points[:, 0], rtol=0, atol=1e-12)
    assert np.allclose(X[:, 1], straight.points[:, 1], rtol=0, atol=1e-12)
    w = np.hypot(rho - Rb, X[:, 1])  # the distance from the arc, the vessel's axis
    wall = bent.cells[bent.cell_tags == tag("outer_wall")]
    on_inner = np.isclose(w, R, rtol=REL)
    assert np.all(on_inner[wall] | np.isclose(w[wall], R + h, rtol=REL)
                  | ((w[wall] > R) & (w[wall] < R + h)))
    assert np.isclose(w[wall].max(), R + h, rtol=REL) and np.isclose(w[wall].min(), R, rtol=REL)
    for boundary, angle in (("inlet", 0.0), ("outlet", L / Rb)):
        nodes = np.unique(bent.faces[bent.face_tags == BOUNDARIES[boundary]])
        assert np.allclose(psi[nodes], angle, rtol=0, atol=1e-12), boundary
    assert np.allclose(X[np.unique(bent.faces[bent.face_tags == BOUNDARIES["inlet"]]), 2], 0,
                       atol=1e-15)
    # the false lumen on the outer curvature: farther from the arc's axis than the true one
    fl = np.unique(bent.cells[bent.cell_tags == tag("rupturable_layer")])
    tl = np.unique(bent.cells[bent.cell_tags == tag("fluid")])
    assert rho[fl].mean() > Rb > rho[tl].mean()
    assert bent.info["summary"]["smallest_scaled_jacobian"] > 0.5
    cylinder = bent.info["geometry_data"]["manifolds"][0]
    assert cylinder["bend_center"] == [-Rb, 0.0, 0.0]
    assert bent.info["geometry_data"]["bend_radius"] == Rb


def test_refinement_doubles_every_count(tmp_path, meshes):
    coarse = meshes["default"]
    fine = WrittenMesh("tbad", {"refinement": 1}, tmp_path / "fine.msh")
    cc, cf = Counter(coarse.cell_tags.tolist()), Counter(fine.cell_tags.tolist())
    assert cc.keys() == cf.keys() and all(cf[t] == 8 * cc[t] for t in cc)
    fc, ff = Counter(coarse.face_tags.tolist()), Counter(fine.face_tags.tolist())
    assert fc.keys() == ff.keys() and all(ff[t] == 4 * fc[t] for t in fc)
    assert fine.info["summary"]["smallest_scaled_jacobian"] >= 0.75


BAD = [
    ({"false_lumen_angle": 80}, "tbad.false_lumen_angle", "[90, 200] degrees"),
    ({"false_lumen_angle": 210}, "tbad.false_lumen_angle", "[90, 200] degrees"),
    ({"flap_thickness": 0.004}, "tbad.flap_thickness", "at most 0.2 x lumen_radius"),
    ({"flap_thickness": 0.0}, "tbad.flap_thickness", "> 0 m"),
    ({"outer_wall_thickness": -0.001}, "tbad.outer_wall_thickness", "> 0 m"),
    ({"flap_sag": -0.001}, "tbad.flap_sag", ">= 0 m"),
    ({"flap_sag": 0.004}, "tbad.flap_sag", "more than 30"),
    ({"false_lumen_angle": 200, "flap_sag": 0.0025}, "tbad.flap_sag", "below 60"),
    ({"entry_tear": {"z_start": 0.06, "z_end": 0.07}}, "tbad.entry_tear.z_start",
     "outside the vessel"),
    ({"entry_tear": {"z_start": 0.02, "z_end": 0.01}}, "tbad.entry_tear.z_end",
     "between z_start"),
    ({"entry_tear": {"center": 0.01}}, "tbad.entry_tear.center", "from each fixed edge"),
    ({"entry_tear": {"width": 0.03}}, "tbad.entry_tear.width", "at most"),
    ({"entry_tear": {"width": 0.0}}, "tbad.entry_tear.width", "must be > 0 m"),
    ({"reentry_tear": {"z_start": 0.012, "z_end": 0.02}}, "tbad.reentry_tear.z_start",
     "downstream of the entry tear's end, 0.015 m"),
    ({"reentry_tear": {"z_start": 0.03, "z_end": 0.035, "center": -0.011}},
     "tbad.reentry_tear.center", "from each fixed edge"),
    ({"cells": {"flap": 0}}, "tbad.cells.flap", "at least 1 cell"),
    ({"cells": {"flap_width": 6}}, "tbad.cells.flap_width", "more than 60 degrees a cell"),
    ({"cells": {"along": 0}}, "tbad.cells.along", "at least 1 cell"),
    ({"refinement": 5}, "tbad.refinement", "0..4"),
    ({"bend_radius": 0.02}, "tbad.bend_radius", "at least 2 x (lumen_radius"),
    ({"bend_radius": -0.1}, "tbad.bend_radius", "at least 2 x (lumen_radius"),
    ({"bend_radius": 0.03, "length": 0.1}, "tbad.bend_radius", "more than 170"),
    ({"curvature": 0.1}, "tbad.curvature", "unknown entry"),
]


@pytest.mark.parametrize("params,entry,words", BAD)
def test_bad_parameters_name_the_entry_before_gmsh_runs(params, entry, words, monkeypatch):
    def no_gmsh(*args, **kwargs):
        raise AssertionError("Gmsh was started for invalid parameters")

    monkeypatch.setattr(gmsh, "initialize", no_gmsh)
    with pytest.raises(MeshConfigError) as err:
        load_params("tbad", params)
    assert err.value.entry == entry
    assert str(err.value).startswith(entry + ":")
    assert words in str(err.value)


def test_the_command_line_shows_the_parameters_and_writes_the_mesh(tmp_path):
    run = subprocess.run([sys.executable, "-m", "meshing", "tbad", "--show-parameters"],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert "false_lumen_angle: 150.0  # [degree]" in run.stdout
    assert "reentry_tear: null  # [m]" in run.stdout
    out = tmp_path / "tbad.msh"
    run = subprocess.run([sys.executable, "-m", "meshing", "tbad", "-o", str(out)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith(f"tbad mesh written to {out}")
    assert out.is_file() and out.with_suffix(".json").is_file()
