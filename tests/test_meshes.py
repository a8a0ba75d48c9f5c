"""The meshes written by meshing/, checked through meshio on the written file."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from conftest import MESH_CASES
from meshing.quality import corner_jacobians
from meshing.tags import BOUNDARIES, INTERFACES, MATERIALS

REL = 1e-9  # dimensions must be what was asked for, up to rounding


def face_keys(faces: np.ndarray) -> list[tuple[int, ...]]:
    return [tuple(sorted(f)) for f in faces.reshape(-1, faces.shape[-1])]


@pytest.mark.parametrize("name", MESH_CASES)
def test_only_quads_or_hexes_all_tagged(meshes, name):
    m = meshes[name]
    expected = {"quad", "line"} if m.dim == 2 else {"hexahedron", "quad"}
    assert m.element_types == expected
    assert len(m.cells) > 0
    # every cell carries a tag, and a tag the table knows
    assert len(m.cell_tags) == len(m.cells)
    assert set(np.unique(m.cell_tags)) <= set(MATERIALS.values())
    assert set(np.unique(m.face_tags)) <= set(BOUNDARIES.values())


@pytest.mark.parametrize("name", MESH_CASES)
def test_positive_jacobian(meshes, name):
    m = meshes[name]
    jac = corner_jacobians(m.points, m.cells, m.dim)
    # relative to the cell's own scale, so that tiny thin-layer cells count too
    scale = np.abs(jac).max(axis=1, keepdims=True)
    assert (jac / scale).min() > 0.1, "a cell is inverted or degenerate"


@pytest.mark.parametrize("name", MESH_CASES)
def test_conforming_and_boundary_fully_tagged(meshes, name):
    """Every interior face is shared by exactly two cells (no hanging or duplicated
    nodes), and the faces of exactly one cell are exactly the tagged boundary faces."""
    m = meshes[name]
    counts = Counter(face_keys(m.cell_faces()))
    assert max(counts.values()) == 2
    boundary = {f for f, n in counts.items() if n == 1}
    tagged = face_keys(m.faces)
    assert len(tagged) == len(set(tagged)), "a boundary face is tagged twice"
    assert set(tagged) == boundary


@pytest.mark.parametrize("name", MESH_CASES)
def test_promised_groups_present_and_non_empty(meshes, name):
    m = meshes[name]
    tags = m.info["tags"]
    cells = Counter(m.cell_tags.tolist())
    faces = Counter(m.face_tags.tolist())
    for material, tag in tags["materials"].items():
        assert cells[tag] > 0, f"material {material} is empty"
    for boundary, tag in tags["boundaries"].items():
        assert faces[tag] > 0, f"boundary {boundary} is empty"
    # nothing beyond what is promised
    assert set(cells) == set(tags["materials"].values())
    assert set(faces) == set(tags["boundaries"].values())
    # interfaces: faces shared by a cell of each of the two materials
    owner: dict[tuple, list[int]] = {}
    for tag, cell_faces in zip(m.cell_tags, m.cell_faces()):
        for f in face_keys(cell_faces):
            owner.setdefault(f, []).append(int(tag))
    for interface in tags["interfaces"]:
        a, b = (MATERIALS[n] for n in INTERFACES[interface])
        shared = sum(1 for t in owner.values() if sorted(t) == sorted([a, b]))
        assert shared > 0, f"interface {interface} is empty"


def extent(m, tag: int, axis: int) -> tuple[float, float]:
    x = m.points[m.cells[m.cell_tags == tag]][..., axis]
    return float(x.min()), float(x.max())


def test_channel_dimensions(meshes):
    m = meshes["channel"]
    p = m.params
    t_lw, w, t_up = p.lower_wall_thickness, p.lumen_width, p.upper_wall_thickness
    expected_y = {
        "lower_wall": (0.0, t_lw),
        "fluid": (t_lw, t_lw + w),
        "flap": (t_lw + w, t_lw + w + p.flap_thickness),
        "rupturable_layer": (t_lw + w + p.flap_thickness,
                             t_lw + w + p.flap_thickness + p.layer_thickness),
        "outer_wall": (t_lw + w + p.flap_thickness + p.layer_thickness, t_lw + w + t_up),
    }
    H = t_lw + w + t_up
    for material, (y0, y1) in expected_y.items():
        lo, hi = extent(m, MATERIALS[material], 1)
        assert lo == pytest.approx(y0, rel=REL, abs=REL * H)
        assert hi == pytest.approx(y1, rel=REL, abs=REL * H)
        assert (hi - lo) == pytest.approx(y1 - y0, rel=1e-6)  # thickness of the layer
        x0, x1 = extent(m, MATERIALS[material], 0)
        assert (x0, x1) == pytest.approx((0.0, p.length), rel=REL, abs=REL * p.length)
    # the paper's channel: lumen between the inflow parabola's roots, walls 3 mm
    roots = np.roots([-11072.66, 348.79, -0.95])
    assert sorted(roots) == pytest.approx(expected_y["fluid"], abs=2e-5)


def test_channel_reentry_tear_is_a_second_range_of_tear_cells(tmp_path):
    from conftest import WrittenMesh
    m = WrittenMesh("channel", {"entry_tear": {"x_start": 0.01, "x_end": 0.015},
                                "reentry_tear": {"x_start": 0.035, "x_end": 0.04}},
                    tmp_path / "tears.msh")
    tear = m.cells[m.cell_tags == MATERIALS["entry_tear"]]
    x = m.points[tear][:, :, 0]
    starts = sorted({round(v, 9) for v in x.min(axis=1)})
    ends = sorted({round(v, 9) for v in x.max(axis=1)})
    assert min(starts) == pytest.approx(0.01) and max(ends) == pytest.approx(0.04)
    # no tear cell between the two tears
    assert not np.any((x.min(axis=1) >= 0.015 - 1e-12) & (x.max(axis=1) <= 0.035 + 1e-12))
    assert m.info is not None


def test_channel_entry_tear_range(meshes):
    m = meshes["channel_tear"]
    tear = m.params.entry_tear
    assert extent(m, MATERIALS["entry_tear"], 0) == pytest.approx((tear.x_start, tear.x_end), rel=REL)
    assert extent(m, MATERIALS["entry_tear"], 1) == pytest.approx(extent(m, MATERIALS["flap"], 1), rel=REL)


def test_channel_thin_layers_and_smooth_grading(meshes):
    """Along the column of cells at the inlet: the requested number of cells across each
    layer, and neighbouring cell heights within max_growth everywhere (also across the
    interfaces between regions)."""
    m = meshes["channel"]
    p = m.params
    x = m.points[m.cells][..., 0]
    first_column = np.isclose(x.min(axis=1), 0.0, atol=1e-12)
    y = m.points[m.cells[first_column]][..., 1]
    tags = m.cell_tags[first_column]
    order = np.argsort(y.min(axis=1))
    heights = (y.max(axis=1) - y.min(axis=1))[order]
    per_material = Counter(tags.tolist())
    c = p.cells
    assert per_material[MATERIALS["flap"]] == c.flap
    assert per_material[MATERIALS["rupturable_layer"]] == c.rupturable_layer
    assert per_material[MATERIALS["lower_wall"]] == c.lower_wall
    assert per_material[MATERIALS["fluid"]] == c.lumen
    assert per_material[MATERIALS["outer_wall"]] == c.outer_wall
    ratios = heights[1:] / heights[:-1]
    assert np.maximum(ratios, 1 / ratios).max() <= p.max_growth * (1 + 1e-6)


def test_turek_hron_geometry(meshes, turek_hron_reference):
    m = meshes["turek-hron"]
    g = turek_hron_reference["geometry"]
    L, H = g["channel"]["length"], g["channel"]["height"]
    assert m.points[:, 0].min() == pytest.approx(0.0, abs=REL)
    assert m.points[:, 0].max() == pytest.approx(L, rel=REL)
    assert m.points[:, 1].min() == pytest.approx(0.0, abs=REL)
    assert m.points[:, 1].max() == pytest.approx(H, rel=REL)
    # bar: y range and tip as in the reference; its root on the cylinder
    (bx0, bx1), (by0, by1) = extent(m, MATERIALS["bar"], 0), extent(m, MATERIALS["bar"], 1)
    assert (by0, by1) == pytest.approx(tuple(g["bar"]["y_range"]), rel=REL)
    assert bx1 == pytest.approx(g["bar"]["x_end"], rel=REL)
    cx, cy = g["cylinder"]["center"]
    r = g["cylinder"]["radius"]
    assert bx0 == pytest.approx(cx + math.sqrt(r**2 - (by1 - cy) ** 2), rel=REL)
    assert bx1 - bx0 == pytest.approx(g["bar"]["length"], rel=0.01)  # 0.35 m from the cylinder's surface
    # every node of the cylinder and the bar's clamp lies on the circle
    for name in ("cylinder", "bar_clamp"):
        nodes = np.unique(m.faces[m.face_tags == BOUNDARIES[name]])
        radius = np.hypot(m.points[nodes, 0] - cx, m.points[nodes, 1] - cy)
        assert radius == pytest.approx(r, rel=REL)
    # point A (bar tip centre) is a mesh node, so the solver can probe it exactly
    a = np.array(g["point_A"])
    assert np.min(np.hypot(*(m.points[:, :2] - a).T)) < REL
    # and the solver is told the circle to keep round under refinement
    manifold = m.info["geometry_data"]["manifolds"][0]
    assert manifold["center"] == [cx, cy] and manifold["radius"] == r
    assert manifold["boundaries"] == {"cylinder": BOUNDARIES["cylinder"],
                                      "bar_clamp": BOUNDARIES["bar_clamp"]}


def test_tube_dimensions(meshes):
    m = meshes["tube"]
    p = m.params
    radii = p.radii()
    r = np.hypot(m.points[:, 0], m.points[:, 1])
    for material, (r0, r1) in {"flap": (radii[0], radii[1]),
                               "rupturable_layer": (radii[1], radii[2]),
                               "outer_wall": (radii[2], radii[3])}.items():
        nodes = np.unique(m.cells[m.cell_tags == MATERIALS[material]])
        assert r[nodes].min() == pytest.approx(r0, rel=REL)
        assert r[nodes].max() == pytest.approx(r1, rel=REL)
    nodes = np.unique(m.cells[m.cell_tags == MATERIALS["fluid"]])
    assert r[nodes].max() == pytest.approx(p.lumen_radius, rel=REL)
    assert m.points[:, 2].min() == pytest.approx(0.0, abs=REL)
    assert m.points[:, 2].max() == pytest.approx(p.length, rel=REL)
    # the lateral boundary is the outer surface, on the outermost circle
    outer = np.unique(m.faces[m.face_tags == BOUNDARIES["outer_surface"]])
    assert r[outer] == pytest.approx(radii[3], rel=REL)


@pytest.mark.parametrize("name", MESH_CASES)
def test_counts_scale_under_refinement(meshes, refined_meshes, name):
    """One refinement level doubles every count: cells per tag x4 (2D) / x8 (3D),
    boundary faces per tag x2 / x4."""
    coarse, fine = meshes[name], refined_meshes[name]
    d = coarse.dim
    cc, cf = Counter(coarse.cell_tags.tolist()), Counter(fine.cell_tags.tolist())
    fc, ff = Counter(coarse.face_tags.tolist()), Counter(fine.face_tags.tolist())
    assert set(cc) == set(cf) and set(fc) == set(ff)
    for tag in cc:
        assert cf[tag] == 2**d * cc[tag]
    for tag in fc:
        assert ff[tag] == 2 ** (d - 1) * fc[tag]


@pytest.mark.parametrize("name", MESH_CASES)
def test_ascii_msh41(meshes, name):
    head = meshes[name].path.read_text().splitlines()[:2]
    assert head == ["$MeshFormat", "4.1 0 8"]
