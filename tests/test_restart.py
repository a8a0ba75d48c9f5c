"""Checkpoint and restart: a run restarted from a checkpoint continues exactly as
if it had never been interrupted, and a checkpoint of other parameters is refused, naming
the entry that differs (other Newton or linear-solver settings are allowed).

The reference is the uninterrupted run itself. Every column of the solver's table except
the wall time must agree to the last printed digit: the restarted run takes the same
Newton steps with the same Jacobians, because the solver rebuilds the Jacobian after every
checkpoint, whether or not it is restarted from one.
"""

from __future__ import annotations

import re
import signal
import subprocess

import numpy as np
import pytest
import yaml

from conftest import BUILD_DIR, ROOT
from meshing import load_params, write_mesh
from solver_runs import TINY_MESH, run_channel, solver_parameters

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
    assert_within_tolerance_above_the_floor(column)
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


def test_a_restart_with_other_probe_points_is_refused_naming_the_entry(tmp_path):
    """The probes label the table's columns, which a restart continues: another list would
    put its values under the old points' names (or a header above rows of another width)."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.005})
    assert first.returncode == 0, first.stderr
    one_probe = ("--set", "Output/Probe points=0.025, 0.0286")
    again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5, *one_probe),
                        **CASE)
    assert again.returncode == 1, again.stderr
    assert "Output/Probe points" in again.stderr and "cannot restart from" in again.stderr
    moved = ("--set", "Output/Probe points=0.025, 0.0286; 0.02, 0.015")
    again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5, *moved), **CASE)
    assert again.returncode == 1 and "Output/Probe points" in again.stderr, again.stderr
    fgmres = ("--set", "Linear solver/Solver=FGMRES")
    again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5, *fgmres), **CASE)
    assert again.returncode == 1 and "Linear solver/Solver" in again.stderr, again.stderr
    # the finished table of the first run is untouched
    assert len(_rows(tmp_path)[1]) == 5


def test_a_damaged_checkpoint_is_refused(tmp_path):
    """A checkpoint carries a CRC-32 of its first part and a checksum of each vector: a
    flipped byte in either is found, as is a cut file, not read as a state (which would
    continue from garbage that looks fine)."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.005})
    assert first.returncode == 0, first.stderr
    checkpoint = tmp_path / "out" / "checkpoint.bin"
    whole = checkpoint.read_bytes()
    assert whole[:8] == b"AORTICCK" and int.from_bytes(whole[8:12], "little") == 0x01020304
    first_part = 12 + 8 + int.from_bytes(whole[12:20], "little") + 3 * 8
    n_vectors = int.from_bytes(whole[first_part - 24:first_part - 16], "little")
    n_dofs = int.from_bytes(whole[first_part - 16:first_part - 8], "little")
    assert n_vectors == 4 and len(whole) == first_part + n_vectors * (n_dofs + 1) * 8

    def restart_with(data):
        checkpoint.write_bytes(bytes(data))
        again = run_channel(tmp_path, solver_args=("--restart", *CHECKPOINT_EVERY_5), **CASE)
        assert again.returncode == 1
        return again.stderr

    for where in (first_part // 2, first_part + (len(whole) - first_part) // 2):
        data = bytearray(whole)
        data[where] ^= 0x10
        assert "checksum does not match" in restart_with(data)
    assert "checkpoint is truncated" in restart_with(whole[: len(whole) - 8 * n_dofs])
    assert "checkpoint is truncated" in restart_with(whole[: first_part // 3])


def _tear_growth(folder, end, *solver_args):
    """The stress-driven tear (config/cases/dissection_tear_growth.yaml) on the tiny mesh,
    with a strength of 100 Pa and a damage time of 2 ms so that cells fail within a few
    steps (as in test_mpi), a checkpoint after every step."""
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection_tear_growth.yaml").read_text())
    case["mesh"].update(TINY_MESH)
    case["inflow"]["ramp_time"] = 0.01  # s
    case["time"]["end"] = end  # s
    case["rupture"]["criteria"][0]["strength"] = 100.0  # Pa
    case["rupture"].update(nonlocal_length=0.006, damage_time=0.002)  # m, s
    case["output"] = {"times": []}
    folder.mkdir(parents=True, exist_ok=True)
    mesh = folder.parent / "mesh.msh"
    if not mesh.exists():
        write_mesh("channel", load_params("channel", case["mesh"]), mesh)
    prm = folder / "case.prm"
    prm.write_text(solver_parameters.case_prm(case, mesh, folder / "out"))
    return subprocess.run([str(BUILD_DIR / "aortic_solver"), str(prm), "--set",
                           "Output/Checkpoint interval=1", *solver_args],
                          capture_output=True, text=True, cwd=folder)


def test_a_restart_after_a_criterion_conversion_continues_exactly(tmp_path):
    """Cells that the failure criterion converts at the end of a step start the next one
    without the predictor (their pressure was just initialised). The checkpoint of that
    step says so: the restarted run takes the very steps of the uninterrupted one."""
    whole = _tear_growth(tmp_path / "whole", 0.012)
    assert whole.returncode == 0, whole.stderr
    header, expected = _rows(tmp_path / "whole")
    converted = [int(row[header.index("converted_cells[1]")]) for row in expected]
    steps = [k for k in range(1, len(converted) - 1) if converted[k] > converted[k - 1]]
    assert steps, f"the criterion converts cells before the last step: {converted}"
    k = steps[0]  # the table's row k is step k + 1
    cut_at = float(expected[k][0])
    first = _tear_growth(tmp_path / "cut", cut_at)
    assert first.returncode == 0, first.stderr
    again = _tear_growth(tmp_path / "cut", 0.012, "--restart")
    assert again.returncode == 0, again.stderr
    assert f"after step {k + 1}" in again.stdout, again.stdout
    _, got = _rows(tmp_path / "cut")
    assert got == expected  # every value, to the last digit printed (10 significant)


def _stopped_after(folder, step, stop, solver_args, progress=None):
    """The solver on folder/case.prm with solver_args, its progress lines every step
    (checked against ``progress`` if given), sent ``stop`` when step ``step`` is done;
    its exit code and stderr once it has ended."""
    solver = subprocess.Popen([str(BUILD_DIR / "aortic_solver"), str(folder / "case.prm"),
                               *solver_args, "--set", "Output/Progress interval=0"],
                              cwd=folder, text=True, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE)
    for line in solver.stdout:  # Verbose is off: the progress lines, whatever it says
        if line.startswith("Progress:"):
            if progress is not None:
                assert progress.match(line), line
            if f", step {step}," in line:
                solver.send_signal(stop)
                break
    _, err = solver.communicate(timeout=300)
    return solver.returncode, err


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_sigterm_finishes_the_step_checkpoints_and_a_restart_ends_as_the_uninterrupted_run(
        tmp_path, stop):
    """SIGTERM (a cluster's time limit) or SIGINT (Ctrl-C) in the middle of a run: the
    solver finishes the step under way, writes its checkpoint, leaves its table unfinished (statistics.txt.tmp, no
    statistics.txt) and exits 6; run again with --restart, it ends with the table of the
    run that was never stopped. Both write a checkpoint after every step, as the stopped one
    does at the signal, so that both rebuild their Jacobians at the same steps."""
    every_step = ("--set", "Output/Checkpoint interval=1")
    case = {**CASE, "end_time": 0.02}
    whole = run_channel(tmp_path / "whole", solver_args=every_step, **case)
    assert whole.returncode == 0, whole.stderr
    folder = tmp_path / "stopped"
    run_channel(folder, **{**case, "end_time": 0.001})  # the mesh and parameter file
    every_step += ("--set", "Time/End time=0.02")
    exe = BUILD_DIR / "aortic_solver"
    progress = re.compile(r"Progress: t = [\d.e-]+ s of 0\.02 s \([\d.]+ %\), step (\d+), "
                          r"[\d.]+ s per step, [\d.]+ Newton iterations per step, \d+ "
                          r"time-step cut\(s\), ETA \d+ (s|min)")
    returncode, err = _stopped_after(folder, 3, stop, every_step, progress)
    assert returncode == 6, err
    assert f"stopped by {stop.name} after step" in err and "--restart" in err, err
    stopped_at = int(re.search(r"after step (\d+)", err)[1])
    assert 3 <= stopped_at < 20, "stopped part-way, after the step under way"
    assert (folder / "out" / "checkpoint.bin").exists()
    assert not (folder / "out" / "statistics.txt").exists(), "an unfinished table is not finished"
    assert len((folder / "out" / "statistics.txt.tmp").read_text().splitlines()) == 1 + stopped_at
    again = subprocess.run([str(exe), str(folder / "case.prm"), "--restart", *every_step],
                           cwd=folder, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert f"after step {stopped_at}" in again.stdout
    assert _rows(folder) == _rows(tmp_path / "whole")


def test_a_run_stopped_with_the_default_checkpoints_resumes_to_newtons_tolerance(tmp_path):
    """With the default Checkpoint interval the stopped run writes a checkpoint the
    uninterrupted one does not, and the restarted run starts with a fresh Jacobian where
    the other reused its old one: Newton takes other iterations to the same tolerance
    (relative 1e-9), so the counts may differ, and every other column of the table agrees
    to 1e-8 of its largest value (measured: 6.5e-10), the residual at convergence aside."""
    case = {**CASE, "end_time": 0.02}
    whole = run_channel(tmp_path / "whole", **case)
    assert whole.returncode == 0, whole.stderr
    folder = tmp_path / "stopped"
    run_channel(folder, **{**case, "end_time": 0.001})  # the mesh and parameter file
    exe = BUILD_DIR / "aortic_solver"
    returncode, err = _stopped_after(folder, 3, signal.SIGTERM, ("--set", "Time/End time=0.02"))
    assert returncode == 6, err
    again = subprocess.run([str(exe), str(folder / "case.prm"), "--restart", "--set",
                            "Time/End time=0.02"], cwd=folder, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    header, expected = _rows(tmp_path / "whole")
    _, got = _rows(folder)
    assert len(got) == len(expected) == 20
    skip = ("newton_iterations", "jacobian_builds", "linear_iterations", "residual_l2",
            "wall_time")
    for k, name in enumerate(header):
        if name.startswith(skip):
            continue
        a = np.array([float(r[k]) for r in expected])
        b = np.array([float(r[k]) for r in got])
        assert np.max(np.abs(a - b)) <= 1e-8 * max(np.max(np.abs(a)), 1e-300), name


def at_the_floor(column):
    """The steps the control takes at Time/Minimum time step (1e-5 s here), accepting them
    whatever their estimate: those of the floor's size, and a floor step stretched by less
    than the floor to end where a cell converts (the step after it could not stop short)."""
    step, converted = column["time_step[s]"], column["converted_cells[1]"]
    converts = np.diff(converted, prepend=converted[0]) > 0
    return (step <= 1e-5 * (1 + 1e-9)) | (converts & (step < 2e-5))


def assert_within_tolerance_above_the_floor(column):
    """Every step's error estimate is within the tolerance (at most 1) but at the floor,
    where the table shows the estimate of a step accepted above it."""
    error, above_floor = column["error_estimate[1]"], ~at_the_floor(column)
    assert np.all(error[above_floor] <= 1.0), (error[above_floor].max(),
                                               column["time_step[s]"][above_floor])


def test_every_adaptive_step_after_a_conversion_is_judged(tmp_path):
    """After a conversion the trajectory starts again at the converting step's start. The
    converting step, the trajectory's first, has no level before it on it, as the run's
    first step: it is judged by step doubling (taken whole and as two halves), as are the
    run's first two steps; the next, backward Euler, at first order from the line through
    the halves' two levels; the Crank-Nicolson steps from the quadratic through three. So
    every row has an error estimate (0 would be a step not judged), and the converting
    steps too are retried smaller (here at least once) where it is above the tolerance."""
    run = run_channel(tmp_path, solver_args=ADAPTIVE, **{**CASE, "end_time": 0.012,
                                                         "failure_speed": 0.5})
    assert run.returncode == 0, run.stderr
    header, rows = _rows(tmp_path)
    column = {name: np.array([float(row[k]) for row in rows]) for k, name in enumerate(header)}
    converted, error = column["converted_cells[1]"], column["error_estimate[1]"]
    converting = [k for k in range(1, len(rows)) if converted[k] > converted[k - 1]]
    assert len(converting) >= 2, f"cells convert in several steps: {converted}"
    assert np.all(error > 0), f"steps not judged: {np.flatnonzero(error == 0)}"
    rejected = column["rejected_steps[1]"]
    assert rejected[converting].sum() + rejected[[k + 1 for k in converting
                                                  if k + 1 < len(rows)]].sum() > 0, \
        "a conversion's steps were judged too large"
    assert_within_tolerance_above_the_floor(column)
    # a step accepted at the floor above the tolerance is said, not only tabled
    at_floor = at_the_floor(column) & (error > 1.0)
    assert ("is accepted at Time/Minimum time step" in run.stdout) == bool(at_floor.any())


def test_a_straight_runs_checkpoint_has_the_fingerprint_it_had_before_tubes_could_bend(
        tmp_path):
    """The fingerprint leaves out Mesh/Cylindrical manifold bend center while it is empty
    (straight), so that checkpoints written before the entry existed still continue; a
    checkpoint holds its fingerprint as text."""
    first = run_channel(tmp_path, solver_args=CHECKPOINT_EVERY_5, **{**CASE, "end_time": 0.005})
    assert first.returncode == 0, first.stderr
    checkpoint = (tmp_path / "out" / "checkpoint.bin").read_bytes()
    assert b"Mesh/Cylindrical manifold point" in checkpoint  # the Mesh entries are there
    assert b"bend center" not in checkpoint
