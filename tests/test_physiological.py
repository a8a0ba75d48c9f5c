"""The physiological scene (config/cases/dissection_physiological.yaml) as it is, over the
first 0.35 s of its first cycle, where the flow at the outlets reverses for the first time
(about 0.29 s, at the end of systole): with the backflow term (beta = 1, the case's) it
runs; without it (beta = 0) the kinetic energy the re-entering flow brings in through the
false lumen's outlet is not taken out, and the run stops with the mesh inverted there, as a
run that fails must: exit code 3 (mesh inversion), its message naming where. Both runs
use the Galerkin form: the scene's SUPG (dissection_physiological.yaml) damps that
instability too, and with it beta = 0 runs to 0.35 s as well (measured), so the backflow
term's own effect shows without SUPG."""

from __future__ import annotations

import subprocess
import sys

import yaml

from conftest import BUILD_DIR, ROOT
from meshing import load_params, write_mesh

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402

END = 0.35  # s


def run(tmp_path, backflow: float, folder_name: str | None = None,
        edit=None) -> subprocess.CompletedProcess:
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection_physiological.yaml")
                          .read_text())
    case["outlet"]["backflow_stabilization"] = backflow
    case["physics"]["fluid"]["convection_stabilization"] = "none"
    case["time"]["end"] = END
    case["output"]["times"] = []
    if edit is not None:
        edit(case)
    folder = tmp_path / (folder_name or f"beta{backflow:g}")
    folder.mkdir()
    mesh = folder / "mesh.msh"
    write_mesh("channel", load_params("channel", case["mesh"]), mesh)
    prm = folder / "case.prm"
    prm.write_text(solver_parameters.channel_prm(case, mesh, folder / "out"))
    return subprocess.run([str(BUILD_DIR / "aortic_solver"), str(prm)], capture_output=True,
                          text=True, cwd=folder)


def test_the_backflow_term_keeps_the_physiological_scene_running(tmp_path):
    stabilized = run(tmp_path, 1.0)
    assert stabilized.returncode == 0, stabilized.stderr
    rows = (tmp_path / "beta1" / "out" / "statistics.txt").read_text().splitlines()
    header = rows[0].split()
    flows = [float(r.split()[header.index("outlet_flow_layer_outlet_end[m^2/s]")])
             for r in rows[1:]]
    assert min(flows) < 0 < max(flows), "the flow at the false lumen's outlet reverses"
    unstabilized = run(tmp_path, 0.0)
    assert unstabilized.returncode == 3, unstabilized.stderr
    assert "inverted" in unstabilized.stderr


def test_the_soft_wall_with_the_small_tear_runs_through_the_flow_reversal(tmp_path):
    """The softest wall with the smallest tear of the physiological sweep (E = 0.4 MPa, a
    tear of 5 mm: x_end = 0.02 m) once stopped at t = 0.28 s, the first flow reversal,
    with the mesh inverted at the tear's downstream corner (seven step cuts, exit 3). The
    scene's SUPG (its own setting, kept here) damps the node-to-node oscillation the flow
    through the narrow tear grows there: it runs through the reversal, its cells' det F
    staying positive. (With the Galerkin form it still stops: measured, exit 3 at t =
    0.276 s, det F < 0 at (0.02, 0.0195) m.)"""
    def soft_small_tear(case):
        case["physics"]["fluid"]["convection_stabilization"] = "SUPG"
        case["physics"]["solid"]["youngs_modulus"] = 4.0e5  # Pa
        case["mesh"]["entry_tear"]["x_end"] = 0.02          # m: a tear of 5 mm
    done = run(tmp_path, 1.0, "soft_small_tear", soft_small_tear)
    assert done.returncode == 0, done.stderr
    rows = (tmp_path / "soft_small_tear" / "out" / "statistics.txt").read_text().splitlines()
    header = rows[0].split()
    column = {name: [float(r.split()[k]) for r in rows[1:]] for k, name in enumerate(header)}
    assert column["time[s]"][-1] == END
    assert min(column["min_J_fluid[1]"]) > 0 and min(column["min_J_solid[1]"]) > 0
    assert min(column["outlet_flow_layer_outlet_end[m^2/s]"]) < 0, "the flow reverses"
