"""The contract between meshing/ and solver/: what deal.II reads from a written mesh
(solver/'s mesh_info tool, through GridIn::read_msh) is what meshio reads from it."""

from __future__ import annotations

import json
import subprocess
from collections import Counter

import pytest

from conftest import MESH_CASES


def deal_ii_census(exe, path) -> dict:
    run = subprocess.run([str(exe), "--json", str(path)], capture_output=True, text=True,
                         check=False)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


@pytest.mark.parametrize("name", MESH_CASES)
def test_deal_ii_sees_what_meshio_sees(meshes, mesh_info_exe, name):
    m = meshes[name]
    census = deal_ii_census(mesh_info_exe, m.path)
    assert census["dim"] == m.dim
    assert census["n_cells"] == len(m.cells)
    assert {int(k): v for k, v in census["cells_per_material"].items()} == \
        dict(Counter(m.cell_tags.tolist()))
    assert {int(k): v for k, v in census["faces_per_boundary"].items()} == \
        dict(Counter(m.face_tags.tolist()))
    # interior faces between two materials, counted from meshio's cell connectivity
    owner: dict[tuple, list[int]] = {}
    for tag, cell_faces in zip(m.cell_tags, m.cell_faces()):
        for f in cell_faces:
            owner.setdefault(tuple(sorted(f)), []).append(int(tag))
    interfaces = Counter(f"{min(t)}-{max(t)}" for t in owner.values()
                         if len(t) == 2 and t[0] != t[1])
    assert census["faces_per_interface"] == dict(interfaces)


def test_mesh_info_rejects_untagged_boundary(tmp_path, mesh_info_exe):
    """A mesh whose boundary is not fully tagged is refused by name, not read silently
    with boundary id 0."""
    import gmsh

    path = tmp_path / "untagged.msh"
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("square")
        s = gmsh.model.occ.addRectangle(0, 0, 0, 1, 1)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [s], 1)
        bottom = [c for _, c in gmsh.model.getBoundary([(2, s)], oriented=False)][:1]
        gmsh.model.addPhysicalGroup(1, bottom, 1)  # only one side tagged
        gmsh.model.mesh.setTransfiniteAutomatic()
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.model.mesh.generate(2)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    run = subprocess.run([str(mesh_info_exe), str(path)], capture_output=True, text=True)
    assert run.returncode != 0
    assert "in no physical group (boundary id 0)" in run.stderr
    assert str(path) in run.stderr


def test_mesh_info_missing_file(tmp_path, mesh_info_exe):
    run = subprocess.run([str(mesh_info_exe), str(tmp_path / "nope.msh")],
                         capture_output=True, text=True)
    assert run.returncode != 0
    assert "Cannot open the mesh file" in run.stderr


@pytest.mark.parametrize("bend_radius", [None, 0.05], ids=["straight", "curved"])
def test_the_solver_curves_a_tbad_vessel_to_its_exact_volumes(tmp_path, mesh_info_exe,
                                                               bend_radius):
    """The solver's manifolds (the sidecar's tube, straight or bent about its arc) and Q2
    mapping make each material's volume the exact one: the cross-section's area A times
    the axis's length, or for the curved vessel Pappus's A (R_b + x_c) psi, x_c the
    centroid's distance toward the outer curvature and psi = length / R_b. A and x_c come
    from the layout's closed-form boundary, not from the mesh. The linear mesh misses
    these by about 1 % (chords across the circle and along the arc); the curved cells must
    come within 5e-5 (measured 1.3e-5 at most) and, the mapping's geometry error falling
    as h^4, within an eighth of that after one refinement (measured 16 times smaller)."""
    from meshing import load_params
    from meshing.generate import write_mesh
    from meshing.tags import MATERIALS

    p = load_params("tbad", {} if bend_radius is None else {"bend_radius": bend_radius})
    path = tmp_path / "tbad.msh"
    write_mesh("tbad", p, path)
    numbers = p.layout().areas_and_centroids()
    errors = []
    for refinements in (0, 1):
        run = subprocess.run([str(mesh_info_exe), "--volumes", str(refinements), str(path)],
                             capture_output=True, text=True, check=False)
        assert run.returncode == 0, run.stderr
        volumes = {int(k): v for k, v in json.loads(run.stdout)["volumes"].items()}
        worst = 0.0
        for region, materials in (("true_lumen", ["fluid"]),
                                  ("false_lumen", ["rupturable_layer"]),
                                  ("flap", ["flap", "entry_tear"]),
                                  ("outer_wall", ["outer_wall"])):
            area, centroid = numbers[region]
            exact = area * p.length
            if bend_radius is not None:
                exact *= (bend_radius + centroid.real) / bend_radius
            volume = sum(volumes.get(MATERIALS[m], 0.0) for m in materials)
            worst = max(worst, abs(volume / exact - 1))
        errors.append(worst)
    assert errors[0] < 5e-5, errors
    assert errors[1] < errors[0] / 8, errors


def test_mesh_info_volumes_needs_a_refinement_count(mesh_info_exe, tmp_path):
    run = subprocess.run([str(mesh_info_exe), "--volumes", "many", str(tmp_path / "x.msh")],
                         capture_output=True, text=True, check=False)
    assert run.returncode == 2 and "--volumes takes a number of refinements" in run.stderr
