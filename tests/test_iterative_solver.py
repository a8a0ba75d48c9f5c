"""The iterative linear solver (Linear solver/Solver = FGMRES, with the block
preconditioner of solver/source/fsi_iterative.cc) against the direct one (MUMPS).

FGMRES ends a linear solve at |b - A x| <= 1e-8 |b|, and Newton iterates on to its own
tolerance whichever solver gives it the directions: the converged steps are the same
solution. So the per-step tables must agree: the counts (Newton iterations, Jacobians,
conversions, cuts) equal, every other column to AGREEMENT of its largest value (measured:
identical in all 10 printed digits), the final residual of the same size.

The preconditioner must also work: every linear solve converged, in at most
ITERATIONS_PER_NEWTON_STEP FGMRES iterations per Newton step on average over a step
(measured on this mesh: 28-31 with the default, the least-squares commutator with the Q1
coarse space, and 29-36 with SIMPLE). A preconditioner that failed (AMG on
the whole velocity block, as in an earlier version) runs into Linear solver/Max
iterations instead.

The case is the paper's on a tiny mesh with a moving failure front (cells convert, the
wall-lumen split of the preconditioner changes), serially and on two processes (the Q1 coarse
space's prolongation then spans the processes' boundary), serially with SIMPLE (Linear
solver/Pressure Schur complement = SIMPLE, Pressure coarse space = none), and serially with
inner solves (Linear solver/Inner tolerance = 1e-4: GMRES on each AMG block to 1e-4 of its
residual), whose steps must be the same. On this tiny mesh each AMG's coarsest level is a
direct solve, so the blocks are exact already and each inner solve takes one iteration
(the outer counts are the default's); on the physiological scene's levels 0-3 they make
the outer counts those of exact blocks (docs/tutorials/mpi_3d.md).
"""

from __future__ import annotations

import shutil

import numpy as np

from solver_runs import run_channel
from test_mpi import CASE, ONE_THREAD, assert_equal_tables, mpi_environment, mpirun, table

AGREEMENT = 1e-7
ITERATIONS_PER_NEWTON_STEP = 60
FGMRES = ("--set", "Linear solver/Solver=FGMRES", "--set", "Linear solver/Max iterations=300")
# the earlier default: SIMPLE's pressure Schur complement, L^-1 by one AMG V-cycle
SIMPLE = ("--set", "Linear solver/Pressure Schur complement=SIMPLE",
          "--set", "Linear solver/Pressure coarse space=none")
INNER = ("--set", "Linear solver/Inner tolerance=1e-4", "--set", "Linear solver/Inner iterations=100")


def test_fgmres_gives_the_direct_solvers_steps_in_few_iterations(tmp_path):
    direct = run_channel(tmp_path / "direct", solver_args=ONE_THREAD, **CASE)
    assert direct.returncode == 0, direct.stderr
    serial = run_channel(tmp_path / "fgmres", solver_args=(*ONE_THREAD, *FGMRES), **CASE)
    assert serial.returncode == 0, serial.stderr
    (tmp_path / "fgmres_np2").mkdir()
    shutil.copy(tmp_path / "direct" / "mesh.msh", tmp_path / "fgmres_np2" / "mesh.msh")
    parallel = run_channel(tmp_path / "fgmres_np2", solver_args=(*ONE_THREAD, *FGMRES),
                           launcher=mpirun(2), env=mpi_environment(), **CASE)
    assert parallel.returncode == 0, parallel.stderr
    simple = run_channel(tmp_path / "fgmres_simple", solver_args=(*ONE_THREAD, *FGMRES, *SIMPLE),
                         **CASE)
    assert simple.returncode == 0, simple.stderr
    inner = run_channel(tmp_path / "fgmres_inner", solver_args=(*ONE_THREAD, *FGMRES, *INNER),
                        **CASE)
    assert inner.returncode == 0, inner.stderr

    runs = ("fgmres", "fgmres_np2", "fgmres_simple", "fgmres_inner")
    for run in runs:
        header, rows = table(tmp_path / run / "out")
        converted = rows[:, header.index("converted_cells[1]")]
        assert converted[-1] > converted[0], "cells convert during the run"
        linear = rows[:, header.index("linear_iterations[1]")]
        newton = rows[:, header.index("newton_iterations[1]")]
        per_step = linear / newton
        assert np.all(per_step <= ITERATIONS_PER_NEWTON_STEP), (run, per_step)
        assert np.all(linear > 0)
    for run in runs:
        assert_equal_tables(tmp_path / "direct" / "out", tmp_path / run / "out",
                            tolerance=AGREEMENT, same_columns=False)


def test_a_newton_failure_says_how_far_fgmres_fell_short(tmp_path):
    """FGMRES stopped by Linear solver/Max iterations before its tolerance gives Newton a
    poor direction; when Newton then fails, its report says so, with the solve's relative
    residual and the entries that bound it (one FGMRES iteration, one Newton iteration:
    measured, the run fails after 6 cuts with |b - A x| / |b| = 0.086)."""
    run = run_channel(tmp_path, end_time=0.002,
                      solver_args=(*ONE_THREAD, "--set", "Linear solver/Solver=FGMRES",
                                   "--set", "Linear solver/Max iterations=1",
                                   "--set", "Newton/Max iterations=1"))
    assert run.returncode == 2, run.stderr
    assert "Newton failed" in run.stderr
    assert "the last FGMRES solve stopped at |b - A x| / |b| = " in run.stderr
    assert "after 1 iterations (Linear solver/Tolerance = 1.00e-08, Max iterations = 1)" \
        in run.stderr
    assert not (tmp_path / "out" / "statistics.txt").with_suffix(".txt.tmp").exists()


def test_a_shorter_restart_length_takes_more_iterations_to_the_same_steps(tmp_path):
    """Linear solver/Restart length is FGMRES's m: with 20 Krylov vectors where a solve
    needs about 30, each restart drops what the vectors held, so the solves take more
    iterations, and end at the same tolerance, so the steps are the same (measured on this
    mesh over 3 ms: 1,200 iterations against 533). With 10 they stall short of the
    tolerance within Max iterations = 300, and Newton takes other steps."""
    runs = {}
    for m in (20, 100):
        runs[m] = run_channel(tmp_path / f"m{m}", end_time=0.003,
                              solver_args=(*ONE_THREAD, *FGMRES,
                                           "--set", f"Linear solver/Restart length={m}"))
        assert runs[m].returncode == 0, runs[m].stderr
    totals = {}
    for m in runs:
        header, rows = table(tmp_path / f"m{m}" / "out")
        totals[m] = rows[:, header.index("linear_iterations[1]")].sum()
    assert totals[20] > 1.2 * totals[100], totals
    assert_equal_tables(tmp_path / "m100" / "out", tmp_path / "m20" / "out",
                        tolerance=AGREEMENT, loose={"linear_iterations[1]": np.inf})
