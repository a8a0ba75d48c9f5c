"""A run may start from another run's checkpoint (Time/Initial state): on the same mesh it
goes on exactly as the other run would have; with another time step it goes on with its
own; on a mesh with more global refinements it starts from the same functions, interpolated
onto the nested finer space (exactly but next to curved boundaries, where the finer cells
follow the manifold). So a periodic state reached once on a coarse mesh (hours for
FSI3) can be carried to a finer mesh or a smaller time step, and a spin-up can be shared by
the cases that branch from it. Anything else that differs is refused, naming the entry.

The references: the uninterrupted run itself, and for the refined start the coarse state,
which the finer space represents exactly (Q2 and P1 on a cell are Q2 and P1 on its children).
"""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from conftest import BUILD_DIR, ROOT
from meshing import load_params, write_mesh
from solver_runs import run_channel
from test_mpi import mpi_environment, mpirun

CHECKPOINT_EVERY_5 = ("--set", "Output/Checkpoint interval=5")
# As in test_restart: the failure front converts a cell in step 7, after the checkpoint of
# step 5, so the cell states carried over matter.
CASE = dict(end_time=0.012, output_times=(0.004, 0.012), failure_speed=0.2)
# Columns that say how a step was solved, not what state it reached.
SOLVE_COLUMNS = ("newton_iterations[1]", "jacobian_builds[1]", "residual_l2[-]", "wall_time[s]")


def _table(folder):
    lines = (folder / "out" / "statistics.txt").read_text().splitlines()
    return lines[0].split(), [line.split() for line in lines[1:]]


def _state(header, row):
    return [v for name, v in zip(header, row) if name not in SOLVE_COLUMNS]


@pytest.fixture(scope="module")
def spin_up(tmp_path_factory):
    """The whole run to 12 ms, and a checkpoint of the same case at 5 ms, kept aside."""
    base = tmp_path_factory.mktemp("initial_state")
    whole = run_channel(base / "whole", solver_args=CHECKPOINT_EVERY_5, **CASE)
    assert whole.returncode == 0, whole.stderr
    first = run_channel(base / "case", solver_args=CHECKPOINT_EVERY_5,
                        **{**CASE, "end_time": 0.005})
    assert first.returncode == 0, first.stderr
    start = base / "start_5ms.bin"
    shutil.copy(base / "case" / "out" / "checkpoint.bin", start)
    return base, start


def _from(spin_up, *settings, **case):
    base, start = spin_up
    args = [*CHECKPOINT_EVERY_5, "--set", f"Time/Initial state={start}"]
    for s in settings:
        args += ["--set", s]
    return run_channel(base / "case", solver_args=tuple(args), **{**CASE, **case})


def test_on_the_same_mesh_a_run_goes_on_as_the_other_would_have(spin_up):
    run = _from(spin_up)
    assert run.returncode == 0, run.stderr
    assert "Initial state:" in run.stdout and "at t = 0.005 s" in run.stdout
    header, rows = _table(spin_up[0] / "case")
    header_whole, whole = _table(spin_up[0] / "whole")
    assert header == header_whole
    # the first row is the state it starts from: the whole run's row at 5 ms
    assert len(rows) == 1 + 7
    assert _state(header, rows[0]) == _state(header, whole[4])
    assert rows[0][header.index("newton_iterations[1]")] == "0"
    # then every step as in the whole run, to the last digit printed (10 significant)
    wall = header.index("wall_time[s]")
    assert [r[:wall] for r in rows[1:]] == [r[:wall] for r in whole[5:]]
    converted = header.index("converted_cells[1]")
    assert int(rows[-1][converted]) > int(rows[0][converted]), "a cell converts after 5 ms"


def test_with_another_time_step_a_run_goes_on_with_its_own(spin_up, tmp_path):
    run = _from(spin_up, "Time/Time step=5e-4")
    assert run.returncode == 0, run.stderr
    header, rows = _table(spin_up[0] / "case")
    times = np.array([float(r[0]) for r in rows])
    np.testing.assert_allclose(times, 0.005 + 5e-4 * np.arange(15), rtol=0, atol=1e-12)
    # The flap's probe at 12 ms: halving the step throughout moves it by 0.7 %, nearly all
    # of it from the steps after 5 ms (the ramp before moves the flap little). So the run
    # continued at 0.5 ms lies within 0.2 % of the run at 0.5 ms throughout (0.05 % here),
    # and not of the run at 1 ms it started from.
    halved = run_channel(tmp_path, solver_args=("--set", "Time/Time step=5e-4"), **CASE)
    assert halved.returncode == 0, halved.stderr
    _, whole = _table(spin_up[0] / "whole")
    _, throughout = _table(tmp_path)
    uy = header.index("probe0_uy[m]")
    assert float(rows[-1][uy]) == pytest.approx(float(throughout[-1][uy]), rel=2e-3)
    assert float(rows[-1][uy]) != pytest.approx(float(whole[-1][uy]), rel=2e-3)


@pytest.mark.parametrize("settings, case, entry, says", [
    ((), {"youngs_modulus": 8e5}, "Time/Initial state",
     "checkpoint: 'Solid/Young's modulus = 400000', now: 'Solid/Young's modulus = 800000'"),
    (("Time/Time step=3e-4",), {}, "Time/Time step", "not a whole number of steps"),
    (("Mesh/Global refinements=1",), {}, "Time/Initial state",
     "with failure zones a run starts only from a checkpoint on its own mesh"),
    (("Time/End time=0.004",), {"end_time": 0.004}, "Time/End time",
     "before the initial state's time"),
])
def test_a_start_it_cannot_continue_is_refused(spin_up, settings, case, entry, says):
    run = _from(spin_up, *settings, **case)
    assert run.returncode == 1, run.stdout
    assert entry in run.stderr and says in run.stderr, run.stderr
    assert "at t = 0.005 s" not in run.stdout  # it did not start


def test_a_missing_initial_state_is_refused_before_the_mesh_is_read(tmp_path):
    run = run_channel(tmp_path, solver_args=("--set", f"Time/Initial state={tmp_path}/none.bin"),
                      **CASE)
    assert run.returncode == 1
    assert "Time/Initial state" in run.stderr and "none.bin" in run.stderr
    assert "Mesh:" not in run.stdout


def test_a_finer_mesh_starts_from_the_coarse_state_interpolated(tmp_path):
    """FSI3 on level 0 to 20 ms, then on level 0 refined once (level 1's DoF count) from
    its checkpoint, on two processes: the refined run's first row holds the coarse state,
    so the displacement at point A, a point value of the same function, agrees to
    round-off. (Each process interpolates the whole state and keeps its own DoFs.)"""
    mesh = tmp_path / "turek_hron.msh"
    write_mesh("turek-hron", load_params("turek-hron", {}), mesh)
    exe, prm = BUILD_DIR / "aortic_solver", ROOT / "solver" / "cases" / "turek_hron" / "FSI3.prm"

    def solve(out, *settings, launcher=()):
        args = [*launcher, str(exe), str(prm), "--set", f"Mesh/File={mesh}",
                "--set", f"Output/Directory={tmp_path / out}",
                "--set", "Output/Checkpoint interval=10"]
        for s in settings:
            args += ["--set", s]
        return subprocess.run(args, capture_output=True, text=True, cwd=tmp_path,
                              env=mpi_environment())

    coarse = solve("coarse", "Time/End time=0.02")
    assert coarse.returncode == 0, coarse.stderr
    fine = solve("fine", "Time/End time=0.021", "Mesh/Global refinements=1",
                 f"Time/Initial state={tmp_path / 'coarse' / 'checkpoint.bin'}", "Output/Threads=1",
                 launcher=mpirun(2))
    assert fine.returncode == 0, fine.stderr
    assert "on 2 MPI processes" in fine.stdout
    assert fine.stdout.count("interpolated from 17984 to 70624 DoFs") == 1

    def table(out):
        lines = (tmp_path / out / "statistics.txt").read_text().splitlines()
        return lines[0].split(), np.array([[float(v) for v in l.split()] for l in lines[1:]])

    header, c = table("coarse")
    _, f = table("fine")
    assert f[:, 0] == pytest.approx([0.02, 0.021], abs=1e-12)
    for name in ("probe0_ux[m]", "probe0_uy[m]"):
        k = header.index(name)
        assert abs(c[-1, k]) > 1e-9, "the bar has moved by 20 ms"
        assert f[0, k] == pytest.approx(c[-1, k], rel=1e-9)
    # the step after it is a real step of the finer problem, whose bar moves on
    assert f[1, header.index("newton_iterations[1]")] > 0
    assert np.isfinite(f).all()


def test_a_run_started_from_a_checkpoint_restarts_from_its_own(spin_up):
    """A run that started at 5 ms with another time step writes checkpoints counted in its
    own steps: interrupted after 8.5 ms (its checkpoint of step 16, at 8 ms) and restarted,
    it continues as the run through to 12 ms does. (One folder for all runs: a checkpoint
    records its mesh file's path.)"""
    base, start = spin_up
    settings = ("Time/Time step=5e-4", "Output/Checkpoint interval=4")
    whole = _from(spin_up, *settings)
    assert whole.returncode == 0, whole.stderr
    header, expected = _table(base / "case")
    first = _from(spin_up, *settings, end_time=0.0085)
    assert first.returncode == 0, first.stderr
    args = ["--restart", "--set", f"Time/Initial state={start}"]
    for setting in settings:
        args += ["--set", setting]
    again = run_channel(base / "case", solver_args=tuple(args), **CASE)
    assert again.returncode == 0, again.stderr
    assert "after step 16 (t = 0.008 s)" in again.stdout, again.stdout
    _, got = _table(base / "case")
    wall = header.index("wall_time[s]")
    assert len(got) == len(expected) == 15
    assert [r[:wall] for r in got] == [r[:wall] for r in expected]
