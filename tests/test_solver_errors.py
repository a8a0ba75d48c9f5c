"""The solver's exit codes mean what the manual's exit-code reference says: 1 bad input
(a parameter, the mesh file), 2 Newton failure at the smallest time step, 3 mesh inversion, each with a message
that names the entry or says where and when; and bad input stops before any assembly, with
no table or snapshot written."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import BUILD_DIR, ROOT, TUREK_HRON_CASES

SOLVER = BUILD_DIR / "aortic_solver"


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    path = tmp_path_factory.mktemp("th") / "turek_hron_level0.msh"
    subprocess.run([sys.executable, "-m", "meshing", "turek-hron", "--refinement", "0",
                    "-o", str(path)], check=True, capture_output=True, cwd=ROOT)
    return path


def solve(case, mesh, out, *settings):
    args = [str(SOLVER), str(TUREK_HRON_CASES / f"{case}.prm"), "--set", f"Mesh/File={mesh}",
            "--set", f"Output/Directory={out}", "--set", "Output/Verbose=false"]
    for s in settings:
        args += ["--set", s]
    return subprocess.run(args, capture_output=True, text=True)


def nothing_finished(out):
    return not (out / "statistics.txt").exists() and not (out / "solution.pvd").exists()


@pytest.mark.parametrize("setting, entry", [
    ("Boundary conditions/Constants=U=nan, H=0.41", "Boundary conditions/Constants"),
    ("Solid/Density=inf", "Solid/Density"),
    ("Output/Probe points=0.6, nan", "Output/Probe points"),
    ("Output/Output times=-0.1", "Output/Output times"),
    ("Time/Time step=20", "Time/Time step"),
])
def test_a_bad_number_is_refused_naming_its_entry(mesh, tmp_path, setting, entry):
    run = solve("FSI3", mesh, tmp_path / "out", setting)
    assert run.returncode == 1, run.stdout + run.stderr
    assert f"Bad parameter '{entry}'" in run.stderr, run.stderr
    assert "Stacktrace" not in run.stderr
    assert nothing_finished(tmp_path / "out")


def test_an_output_time_past_the_end_is_said(mesh, tmp_path):
    """A time past Time/End time is kept, since a run may be extended by a restart (which
    needs the same list of output times), but the solver says it will not be written (the
    workflow, whose cases are not extended, refuses it: tests/test_bad_input.py)."""
    run = solve("CSM1", mesh, tmp_path / "out", "Time/Steady=false", "Time/Time step=1e-3",
                "Time/End time=1e-3", "Output/Output times=0.5")
    assert run.returncode == 0, run.stderr
    assert ("Warning: Output/Output times: t = 0.5 s lies past Time/End time = 0.001 s: no "
            "snapshot of it unless the run is extended") in run.stderr, run.stderr


@pytest.mark.parametrize("point", ["3.0, 0.2", "0.2, 0.2"])  # past the outlet; in the cylinder
def test_a_probe_point_outside_the_mesh_is_refused_before_assembly(mesh, tmp_path, point):
    run = solve("FSI1", mesh, tmp_path / "out", f"Output/Probe points=0.6, 0.2; {point}")
    assert run.returncode == 1, run.stdout + run.stderr
    assert "Bad parameter 'Output/Probe points'" in run.stderr
    assert "lies in no cell of the mesh, which spans (0, 0) m to (2.5, 0.41) m" in run.stderr
    assert "Stacktrace" not in run.stderr and "Newton" not in run.stdout
    assert nothing_finished(tmp_path / "out")


def test_a_missing_or_broken_mesh_file_is_bad_input(tmp_path):
    missing = solve("FSI1", tmp_path / "none.msh", tmp_path / "a")
    assert missing.returncode == 1 and "Cannot open the mesh file" in missing.stderr
    garbage = tmp_path / "garbage.msh"
    garbage.write_text("not a mesh\n")
    broken = solve("FSI1", garbage, tmp_path / "b")
    assert broken.returncode == 1 and "is not a Gmsh mesh file" in broken.stderr
    assert nothing_finished(tmp_path / "a") and nothing_finished(tmp_path / "b")


def test_mesh_inversion_inside_the_line_search_exits_3_with_its_location(mesh, tmp_path):
    """The bar under 10^4 times its gravity, with plain Newton steps (no backtracking): the
    first step's update folds the bar's cells next to the clamp, every trial of the line
    search inverts the mesh, and the time-step cut reaches its floor. That is an inversion
    (exit 3, where and when), not a convergence failure (2); the last good state is kept."""
    out = tmp_path / "out"
    run = solve("CSM3", mesh, out, "Solid/Body force=0, -2e4", "Newton/Max line search steps=0",
                "Time/Time step=1e-2", "Time/End time=0.02", "Time/Minimum time step=6e-3")
    assert run.returncode == 3, run.stdout + run.stderr
    assert "Error: mesh inversion:" in run.stderr
    assert "at t = 0.01 s" in run.stderr and "<= 0 at reference point (" in run.stderr
    # the last good state (t = 0), which the snapshot series names, and the table up to it:
    # its header, no step
    assert (out / "last_good.vtu").is_file() and "last_good.vtu" in (out / "solution.pvd").read_text()
    assert len((out / "statistics.txt").read_text().splitlines()) == 1


def test_a_state_turned_non_finite_exits_5_with_the_first_error(mesh, tmp_path):
    """A body force that turns NaN at t = 0.015 s makes the residual of the step to 0.02 s
    non-finite: the step is cut to its floor, and the run ends with exit 5 and that first
    error (where and when, and the cuts), not with the snapshot writer's refusal of a
    non-finite state that the error path would meet next. The last good state (t = 0.01 s)
    and the table's row of it are kept."""
    out = tmp_path / "out"
    run = solve("CSM3", mesh, out, "Solid/Body force=0, t > 0.015 ? sqrt(-1) : -2",
                "Time/Time step=1e-2", "Time/End time=0.04", "Time/Minimum time step=6e-3")
    assert run.returncode == 5, run.stdout + run.stderr
    assert "the initial residual is not finite" in run.stderr, run.stderr
    assert "in the step to t = 0.02 s" in run.stderr and "Minimum time step" in run.stderr
    assert "refusing to write snapshot" not in run.stdout + run.stderr
    assert (out / "last_good.vtu").is_file() and "last_good.vtu" in (out / "solution.pvd").read_text()
    rows = (out / "statistics.txt").read_text().splitlines()[1:]
    assert [float(r.split()[0]) for r in rows] == [0.01]
