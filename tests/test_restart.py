"""Checkpoint and restart: a run restarted from a checkpoint continues exactly as
if it had never been interrupted, and a checkpoint of other parameters is refused, naming
the entry that differs (other Newton or linear-solver settings are allowed).

The reference is the uninterrupted run itself. Every column of the solver's table except
the wall time must agree to the last printed digit: the restarted run takes the same
Newton steps with the same Jacobians, because the solver rebuilds the Jacobian after every
checkpoint, whether or not it is restarted from one.
"""

from __future__ import annotations

import subprocess

import numpy as np

from conftest import BUILD_DIR, ROOT
from solver_runs import run_channel

CHECKPOINT_EVERY_5 = ("--set", "Output/Checkpoint interval=5")
# The failure front at 0.2 m/s reaches the centre x = 0.02625 m of the next layer cell of
# the tiny mesh (2.5 mm cells) at t = 6.25 ms, in step 7, after the checkpoint of step 5:
# the restored cell states matter.
CASE = dict(end_time=0.012, output_times=(0.004, 0.012), failure_speed=0.2)


def _rows(folder):
    lines = (folder / "out" / "statistics.txt").read_text().splitlines()
    header = lines[0].split()
    keep = [k for k, name in enumerate(header) if not name.startswith("wall_time")]
    return [header[k] for k in keep], [[line.split()[k] for k in keep] for line in lines[1:]]


def _whole_and_restarted(tmp_path, solver_args, interrupted_at):
    """CASE run whole into tmp_path/whole, and into tmp_path/interrupted first up to
    ``interrupted_at`` [s], then restarted from its last checkpoint to the end; the
    restarted run's output."""
    whole = run_channel(tmp_path / "whole", solver_args=solver_args, **CASE)
    assert whole.returncode == 0, whole.stderr
    cut = tmp_path / "interrupted"
    first = run_channel(cut, solver_args=solver_args, **{**CASE, "end_time": interrupted_at})
    assert first.returncode == 0, first.stderr
    again = run_channel(cut, solver_args=("--restart", *solver_args), **CASE)
    assert again.returncode == 0, again.stderr
    assert "continuing from" in again.stdout
    return again


def test_a_restarted_run_continues_exactly(tmp_path):
    # Interrupted after step 7: the last checkpoint is the one after step 5.
    again = _whole_and_restarted(tmp_path, CHECKPOINT_EVERY_5, 0.007)
    assert "after step 5" in again.stdout
    cut = tmp_path / "interrupted"

    header, expected = _rows(tmp_path / "whole")
    header_again, got = _rows(cut)
    assert header_again == header
    assert len(got) == len(expected) == 12
    assert got == expected  # every value, to the last digit printed (10 significant)
    converted = np.array([float(row[header.index("converted_cells[1]")]) for row in got])
    assert converted[5:].max() > converted[:5].max(), "a cell converts after the checkpoint"
    # the snapshots of both runs, the one before the checkpoint kept, the later one rewritten
    def datasets(folder):  # the PVD's entries (its header comment holds the date)
        return [line for line in (folder / "out" / "solution.pvd").read_text().splitlines()
                if "<DataSet" in line]
    assert len(datasets(cut)) == 2 and datasets(cut) == datasets(tmp_path / "whole")


def test_a_checkpoint_of_other_parameters_is_refused(tmp_path):
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **CASE)
    assert first.returncode == 0, first.stderr
    other = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5),
                        youngs_modulus=8e5, **CASE)
    assert other.returncode == 1
    assert "cannot restart from" in other.stderr
    assert "Solid/Young's modulus = 400000" in other.stderr and "= 800000" in other.stderr


def test_a_restart_may_solve_with_other_newton_settings(tmp_path):
    """Newton and Linear solver entries say how each step's equations are solved, not which:
    a run whose Newton failed can go on from its last checkpoint with other settings."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.007})
    assert first.returncode == 0, first.stderr
    again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5,
                                               "--set", "Newton/Max iterations=40",
                                               "--set", "Linear solver/Solver=UMFPACK"), **CASE)
    assert again.returncode == 0, again.stderr
    assert "continuing from" in again.stdout and "after step 5" in again.stdout
    header, rows = _rows(tmp_path)
    assert len(rows) == 12


def test_restart_without_a_checkpoint_starts_at_zero(tmp_path):
    run = run_channel(tmp_path, solver_args=("--restart",), **{**CASE, "end_time": 0.002})
    assert run.returncode == 0, run.stderr
    assert "no checkpoint" in run.stdout
    _, rows = _rows(tmp_path)
    assert len(rows) == 2


def _run_solver_script(folder, prm, mesh):
    """The workflow's solve step (workflow/scripts/run_solver.sh) on a prepared case."""
    script = ROOT / "workflow" / "scripts" / "run_solver.sh"
    log, status = folder / "solve.log", folder / "out" / "status.txt"
    run = subprocess.run(["bash", str(script), str(BUILD_DIR / "aortic_solver"), str(prm),
                          str(mesh), "1", str(log), str(status), "no"],
                         capture_output=True, text=True, cwd=folder)
    return run, log.read_text()


def test_the_workflow_resumes_only_from_its_own_checkpoint(tmp_path):
    """The solve rule passes --restart only when the checkpoint was written by the same
    solver, parameter file and mesh: a job run again after an interruption goes on, a job
    run again because its case changed starts at t = 0."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.005})
    assert first.returncode == 0, first.stderr
    prm, mesh = tmp_path / "case.prm", tmp_path / "mesh.msh"
    prm.write_text(prm.read_text() + "subsection Output\n  set Checkpoint interval = 5\nend\n")
    run, log = _run_solver_script(tmp_path, prm, mesh)  # no stamp yet: from t = 0
    assert run.returncode == 0 and "continuing from" not in log and "no checkpoint" not in log
    run, log = _run_solver_script(tmp_path, prm, mesh)  # the same job again: it goes on
    assert run.returncode == 0 and "continuing from" in log, log
    prm.write_text(prm.read_text().replace("Young's modulus = 400000", "Young's modulus = 800000"))
    run, log = _run_solver_script(tmp_path, prm, mesh)  # another case: from t = 0 again
    assert run.returncode == 0 and "continuing from" not in log, log
    assert len(_rows(tmp_path)[1]) == 5


def test_a_job_resumes_only_with_the_files_its_checkpoint_was_written_with(tmp_path):
    """workflow/scripts/resume_flag.sh, which the solve and benchmark rules ask whether to
    go on: only when a checkpoint is there and the program, case and mesh are unchanged."""
    script = ROOT / "workflow" / "scripts" / "resume_flag.sh"
    files = [tmp_path / name for name in ("program", "case.prm", "mesh.msh")]
    for f in files:
        f.write_text(f.name)
    folder = tmp_path / "run"

    def ask():
        run = subprocess.run(["bash", str(script), str(folder), "--resume", *map(str, files)],
                             capture_output=True, text=True, check=True)
        return run.stdout.strip()

    assert ask() == ""  # nothing to go on from
    (folder / "checkpoint.bin").write_bytes(b"state")
    assert ask() == "--resume"  # the same files: go on
    files[0].write_text("rebuilt")
    assert ask() == ""  # another program: from t = 0, and the old state is gone
    assert not (folder / "checkpoint.bin").exists()
    (folder / "checkpoint.bin").write_bytes(b"state of the rebuilt program")
    assert ask() == "--resume"
    # settings given on the job's command line count too
    also = subprocess.run(["bash", str(script), str(folder), "--resume", "--also", "for 1.2 s",
                           *map(str, files)], capture_output=True, text=True, check=True)
    assert also.stdout.strip() == ""


def test_a_restart_past_the_end_time_is_refused(tmp_path):
    """A checkpoint later than End time cannot be continued to it: the run would keep the
    longer table it restored."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.012})
    assert first.returncode == 0, first.stderr
    again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5),
                        **{**CASE, "end_time": 0.007})
    assert again.returncode == 1
    assert "Time/End time" in again.stderr and "0.01 s" in again.stderr, again.stderr


ADAPTIVE = ("--set", "Time/Adaptive=true", "--set", "Time/Velocity tolerance=1e-3",
            "--set", "Time/Displacement tolerance=1e-7", "--set", "Time/Time step=2e-4",
            "--set", "Output/Checkpoint interval=1")


def test_an_adaptive_run_restarts_exactly_and_lands_on_its_events(tmp_path):
    """Error-controlled steps: the restarted run takes the same steps as the uninterrupted
    one (the control's history and next step size are in the checkpoint), and steps end on
    the output times, on End time and at the front's arrival at the layer cell centre
    x = 0.02625 m, t = (0.02625 - 0.025) / 0.2 = 6.25 ms, where that cell converts."""
    # Interrupted at the output time 4 ms, an event of both runs, so the steps before it
    # are the same; every step writes a checkpoint.
    _whole_and_restarted(tmp_path, ADAPTIVE, 0.004)
    header, expected = _rows(tmp_path / "whole")
    _, got = _rows(tmp_path / "interrupted")
    assert got == expected  # every value, to the last digit printed (10 significant)
    column = {name: np.array([float(row[k]) for row in got]) for k, name in enumerate(header)}
    t, steps = column["time[s]"], column["time_step[s]"]
    assert len(t) > 12 and np.ptp(steps[2:]) > 0, "the steps differ from fixed ones"
    assert np.all(column["error_estimate[1]"] <= 1.0)
    for event in (0.004, 0.00625, 0.012):
        assert np.isclose(t, event, rtol=0, atol=1e-12).any(), f"no step ends at {event} s"
    k = int(np.flatnonzero(np.isclose(t, 0.00625, rtol=0, atol=1e-12))[0])
    converted = column["converted_cells[1]"]
    assert converted[k] == converted[k - 1] + 1, "the cell converts in the step ending there"


def test_a_restarted_run_with_a_windkessel_continues_exactly(tmp_path):
    """The Windkessel's distal pressure is part of the checkpoint: without it the restarted
    run's outlet pressure (and every other column after the restart) would differ."""
    windkessel = ("--set", "Boundary conditions/Windkessel=outlet: 6.4e5, 1.3e-7, 1e7, 0, 1000",
                  "--set", "Boundary conditions/Windkessel ramp time=0.003")
    _whole_and_restarted(tmp_path, CHECKPOINT_EVERY_5 + windkessel, 0.007)
    header, expected = _rows(tmp_path / "whole")
    header_again, got = _rows(tmp_path / "interrupted")
    assert "distal_pressure_outlet[Pa]" in header and header_again == header
    assert got == expected
    distal = [float(row[header.index("distal_pressure_outlet[Pa]")]) for row in got]
    assert distal[5] != distal[6], "the distal pressure evolves across the restart"
