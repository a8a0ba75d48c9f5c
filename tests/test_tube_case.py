"""The 3D dissection in the workflow: the layered tube with an entry tear
(config/cases/dissection_3d.yaml), from the case file through mesh, parameter file,
solver, netCDF time series and the slices figure.

What is checked holds independently of the discretisation: the entry tear is the flap's
quarter facing +x over its z-range (counted from the mesh's own layout), the cells that
convert at t = 0 are the layer's and the tear's with centre z <= front_start, the inflow
reaches the outlet, and the walls that the cylindrical manifold curves stay where the
cylinders are (the flap's probe moves by a fraction of the flap's thickness).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import BUILD_DIR, ROOT
from meshing import EntryError, MeshConfigError, load_params, write_mesh
from test_workflow import make_workdir, snakemake

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402

CASE = ROOT / "config" / "cases" / "dissection_3d.yaml"


def tiny_tube_case() -> dict:
    """The 3D case for three steps of 1 ms, its snapshot at the last."""
    case = yaml.safe_load(CASE.read_text())
    case["time"]["end"] = 0.003
    case["output"]["times"] = [0.003]
    return case


def test_the_tube_entry_tear_is_the_flaps_quarter_over_its_z_range(tmp_path):
    case = yaml.safe_load(CASE.read_text())
    params = load_params("tube", case["mesh"])
    info = write_mesh("tube", params, tmp_path / "tube.msh")
    import meshio
    mesh = meshio.read(tmp_path / "tube.msh")
    tags = info["tags"]["materials"]
    cells, materials = [], []
    for block, block_tags in zip(mesh.cells, mesh.cell_data["gmsh:physical"]):
        if block.type == "hexahedron":
            cells.append(block.data)
            materials.append(block_tags)
    cells, materials = np.concatenate(cells), np.concatenate(materials)
    tear = mesh.points[cells[materials == tags["entry_tear"]]]  # (cells, 8 vertices, xyz)
    n = params.counts()
    z_cells = [s for s in params.z_segments() if s[3]][0][2]
    assert len(tear) == n.quarter * z_cells == 2
    # every vertex on the flap's two cylinders, within -45..45 degrees, in the z-range
    r = np.hypot(tear[..., 0], tear[..., 1])
    inner, outer = params.lumen_radius, params.lumen_radius + params.flap_thickness
    assert np.all(np.isclose(r, inner, rtol=1e-9) | np.isclose(r, outer, rtol=1e-9))
    assert np.all(np.abs(np.degrees(np.arctan2(tear[..., 1], tear[..., 0]))) <= 45 + 1e-9)
    assert np.all((tear[..., 2] >= 0.02 - 1e-12) & (tear[..., 2] <= 0.025 + 1e-12))
    # the flap keeps the rest of its ring: with the tear, it is the whole ring
    flap = np.sum(materials == tags["flap"]) + len(tear)
    assert flap == 4 * n.quarter * n.along
    # the sidecar names the cylinder the solver curves the wall with
    cylinder = info["geometry_data"]["manifolds"][0]
    assert cylinder["kind"] == "cylinder" and cylinder["radius"] == params.lumen_radius


@pytest.mark.parametrize("tear", [{"z_start": 0.03, "z_end": 0.02},
                                  {"z_start": 0.02, "z_end": 0.06}])
def test_a_tear_outside_the_tube_is_refused(tear):
    case = yaml.safe_load(CASE.read_text())
    with pytest.raises(MeshConfigError, match=r"entry_tear: needs 0 < z_start < z_end < length"):
        load_params("tube", {**case["mesh"], "entry_tear": tear})


def test_the_tubes_parameter_file_has_3d_conditions_and_the_front_along_z(tmp_path):
    prm = solver_parameters.case_prm(tiny_tube_case(), tmp_path / "mesh.msh", tmp_path / "out")
    assert "set Velocity = inlet: 0, 0, (1.8*(1 - (x^2 + y^2)/0.01275^2))" in prm
    assert "flap_outlet_end: 0, 0, 0" in prm and "outer_wall_inlet_end: 0, 0, 0" in prm
    assert "rupturable_layer, entry_tear: z - front_start - failure_speed*t" in prm
    case = tiny_tube_case()
    case["physics"]["solid"]["hoop_radius"] = 0.012
    with pytest.raises(EntryError, match="hoop_radius"):
        solver_parameters.case_prm(case, tmp_path / "mesh.msh", tmp_path / "out")


def test_the_3d_case_runs_from_the_workflow(tmp_path):
    workdir = make_workdir(tmp_path)
    (workdir / "config" / "cases" / "tube.yaml").write_text(yaml.safe_dump(tiny_tube_case()))
    run = snakemake(workdir, "--cores", "2", "results/tube/figures/slices.png",
                    "results/tube/timeseries.nc")
    assert run.returncode == 0, run.output
    case = workdir / "results" / "tube"
    assert (case / "figures" / "slices.pdf").is_file()
    log = (case / "logs" / "solve.log").read_text()
    assert "600 cells" in log and "(Q2^3 x Q2^3 x P1disc)" in log
    used = (case / "solver" / "used_parameters.prm").read_text()
    assert re.search(r"set Cylindrical manifold radius\s+= 0\.01275\b", used)  # the sidecar's
    ds = xr.open_dataset(case / "timeseries.nc")
    assert list(ds.time.values) == pytest.approx([0.001, 0.002, 0.003])
    # the layer (8 around x 10 along) and the tear (2) with centre z <= 25 mm: the first
    # five layer cells along z and both tear cells, at t = 0
    assert ds.converted_cells.values.tolist() == [8 * 5 + 2] * 3
    # measured along the tube's axis z (5 mm cells): the fifth cell's centre, 0 to 25 mm torn
    assert ds.front_position.values == pytest.approx([0.0225] * 3, abs=1e-12)
    assert ds.converted_length.values == pytest.approx([0.025] * 3, abs=1e-12)
    assert np.all(ds.min_J_fluid.values > 0.9)
    # the flap's probe (r = 12.8 mm, inside the 0.1 mm flap) moves by less than the flap's
    # thickness in 3 ms of the ramp: the wall stays on its cylinders
    u = np.stack([ds[f"probe_u{c}"].sel(probe=0).values for c in "xyz"], axis=-1)
    assert np.all(np.linalg.norm(u, axis=-1) < 1e-4)
    # the inflow reaches the lumen: the largest speed (at quadrature points) lies between
    # the mean of the ramped Poiseuille profile (half its peak: the plug flow of an
    # impulsive start) and its peak
    peak = 1.8 * 0.5 * (1 - math.cos(math.pi * 0.003 / 0.1))  # m/s
    assert 0.5 * peak < float(ds.v_max.values[-1]) <= 1.02 * peak


def table_columns(folder) -> tuple[list[str], dict[str, np.ndarray]]:
    """The solver's per-step table in folder: its header, and each column by its name
    without the unit."""
    lines = (folder / "statistics.txt").read_text().splitlines()
    header = lines[0].split()
    rows = np.array([[float(v) for v in line.split()] for line in lines[1:]])
    return header, {name.split("[")[0]: rows[:, k] for k, name in enumerate(header)}


# An outlet Windkessel in 3D units and physiological size (0.075, 1.33 and 1 in mmHg and
# mL): R_p [Pa s/m^3], C [m^3/Pa], R_d [Pa s/m^3]
WINDKESSEL_3D = {"proximal_resistance": 1.0e7, "compliance": 1.0e-8,
                 "distal_resistance": 1.3e8}


def test_the_tube_takes_the_physiological_outlet_and_support(tmp_path):
    """The physiological scene's boundary conditions on the tube: a Windkessel on the
    lumen's outlet and the tissue's spring-dashpot support on the outer surface. Run by the
    solver directly on the straight-sided mesh (three steps of the ramp): the outlet's flow
    is the volume flux [m^3/s], at most what the Poiseuille inflow brings in, and the
    Windkessel's pressures obey its own ODE, integrated here from the table's flows."""
    case = tiny_tube_case()
    case["outlet"] = {"windkessel": WINDKESSEL_3D}
    case["support"] = {"stiffness": 1.0e6, "damping": 1.0e4}  # Pa/m, Pa s/m
    case["output"] = {"times": []}
    mesh = tmp_path / "mesh.msh"
    write_mesh("tube", load_params("tube", case["mesh"]), mesh)
    prm = solver_parameters.case_prm(case, mesh, tmp_path / "out")
    assert "outlet: 10000000, 1e-08, 130000000, 0, 0" in prm
    assert "outer_surface: 1000000, 10000" in prm
    (tmp_path / "case.prm").write_text(prm)
    run = subprocess.run([str(BUILD_DIR / "aortic_solver"), str(tmp_path / "case.prm")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    header, col = table_columns(tmp_path / "out")
    assert "outlet_flow_outlet[m^3/s]" in header and "outlet_pressure_outlet[Pa]" in header
    t, q = col["time"], col["outlet_flow_outlet"]
    p_c, p_out = col["distal_pressure_outlet"], col["outlet_pressure_outlet"]
    # the inflow: the ramped Poiseuille profile's flux, peak * pi R^2 / 2 [m^3/s]
    inflow = 1.8 * math.pi * 0.01275 ** 2 / 2 * 0.5 * (1 - np.cos(np.pi * t / 0.1))
    assert np.all(q > 0) and np.all(q <= 1.001 * inflow)
    assert p_out == pytest.approx(p_c + WINDKESSEL_3D["proximal_resistance"] * q, rel=1e-9)
    assert p_c == pytest.approx(distal_pressures(WINDKESSEL_3D, q, dt=1e-3), rel=1e-6)


def distal_pressures(windkessel: dict, flows, dt: float) -> list[float]:
    """P_c [Pa] after each step of dt [s] of shifted Crank-Nicolson, integrated from the
    outlet's flows [m^3/s] from rest (Q = 0) and its initial pressure:
    C (P - P_o)/dt = theta (Q - P/R_d) + (1 - theta)(Q_o - P_o/R_d) with P_ref = 0."""
    c, r_d = windkessel["compliance"], windkessel["distal_resistance"]
    theta = 0.5 + dt
    expected, p, q_old = [], float(windkessel.get("initial_pressure", 0.0)), 0.0
    for q_new in flows:
        p = ((c / dt - (1 - theta) / r_d) * p + theta * q_new + (1 - theta) * q_old) / (
            c / dt + theta / r_d)
        expected.append(p)
        q_old = q_new
    return expected


PHYSIOLOGICAL_3D = ROOT / "config" / "cases" / "dissection_physiological_3d.yaml"


def test_the_physiological_tube_runs_with_supg_and_an_open_false_lumen(tmp_path):
    """config/cases/dissection_physiological_3d.yaml, the physiological scene on the tube,
    for three steps of 2 ms: the false lumen's materials are fluid from the start, the
    momentum equation is SUPG-stabilised, and the outlet pressure is the Windkessel's
    P_c + R_p Q times its start-up ramp, P_c starting at the end-diastolic 80 mmHg."""
    case = yaml.safe_load(PHYSIOLOGICAL_3D.read_text())
    case["time"]["end"] = 0.006
    case["output"] = {"times": [], "probes": case["output"]["probes"]}
    mesh = tmp_path / "mesh.msh"
    write_mesh("tube", load_params("tube", case["mesh"]), mesh)
    prm = solver_parameters.case_prm(case, mesh, tmp_path / "out")
    assert re.search(r"set Material ids = fluid, rupturable_layer, entry_tear\n", prm)
    assert "set Convection stabilization = SUPG" in prm
    (tmp_path / "case.prm").write_text(prm)
    run = subprocess.run([str(BUILD_DIR / "aortic_solver"), str(tmp_path / "case.prm")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "680 cells" in run.stdout
    _, col = table_columns(tmp_path / "out")
    wk = case["outlet"]["windkessel"]
    t, q = col["time"], col["outlet_flow_outlet"]
    p_c, p_out = col["distal_pressure_outlet"], col["outlet_pressure_outlet"]
    assert t == pytest.approx([0.002, 0.004, 0.006])
    # P_c falls from 80 mmHg by the Windkessel's own ODE (12 Pa per step while Q ~ 0)
    assert p_c == pytest.approx(distal_pressures(wk, q, dt=2e-3), rel=1e-6)
    ramp_time = case["outlet"]["pressure_ramp_time"]
    ramp = 0.5 * (1 - np.cos(np.pi * t / ramp_time))
    assert p_out == pytest.approx(ramp * (p_c + wk["proximal_resistance"] * q), rel=1e-6)
    assert np.all(col["min_J_fluid"] > 0.95) and np.all(col["min_J_solid"] > 0.95)
