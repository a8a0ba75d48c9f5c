"""How a run ends: the solver's exit codes, the word the workflow records for each
(status.txt), what becomes of the job, and what a sweep's point or a stability map makes
of it. The one table of them.

The solver returns the codes (solver/app/aortic_solver.cc), the workflow's solve step
classifies them (workflow/scripts/run_solver.sh), sweep.py and stress.py take their
outcomes and stress.nc's flag values from here, and the manual's reference lists it
(docs/_ext/reference.py). tests/test_reference.py holds the solver's exit codes (its
header comment and its return statements) and run_solver.sh's classification against
this table, so that a code added on one side only fails a test.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Ending:
    kind: str  # the word status.txt and a sweep's outcome use
    codes: tuple[int, ...]  # the exit codes it is; () for the dataset's own categories
    meaning: str
    job: str  # what the workflow does with a job whose solve ends so
    in_sweep: bool  # whether a sweep's point that ends so is a result, kept
    flag: int | None  # its value in stress.nc's <map>_outcome (None: no point ends so)


FAILS = ("the job fails with this exit code; its table up to the last good step, "
         "used_parameters.prm, log, last good state and status.txt are kept in "
         "results/<case>/failed/")

ENDINGS = (
    Ending("finished", (0,), "the run reached its end time (Time/End time), or its steady "
           "solution", "the job ends well; a failed/ of an earlier run is removed", True, 0),
    Ending("bad input", (1,), "the parameters or the mesh were refused (the message names "
           "the entry), or the command line was wrong", FAILS, False, None),
    Ending("newton failed", (2,), "Newton did not converge, also with the step cut down to "
           "Time/Minimum time step", FAILS, True, 1),
    Ending("mesh inverted", (3,), "det F <= 0 in a cell (the message says where)", FAILS,
           True, 3),
    Ending("error", (4,), "any other error (also any exit code not in this table, e.g. "
           "a process killed by a signal)", FAILS, False, None),
    Ending("non-finite", (5,), "a residual, an update or the state is not finite (NaN or "
           "infinite)", FAILS, True, 2),
    Ending("interrupted", (6,), "stopped by SIGTERM or SIGINT after finishing the step "
           "under way and writing its checkpoint (a second signal ends it at once)",
           FAILS + "; the next run of the workflow goes on from the checkpoint", False,
           None),
    Ending("time limit", (124, 137), "stopped by timeout at the study's time_limit [s of "
           "wall time]: SIGTERM (124), SIGKILL 10 s later (137); without a time limit these "
           "codes are an error", "a stability map's point only: the table's complete rows "
           "are kept", True, 4),
    Ending("ended early", (), "a point whose table stops before its end time and which "
           "has no status.txt (a folder not run by the workflow)", "", True, 5),
    Ending("no output", (), "a point that wrote no table at all", "", True, 6),
)

# The solver's own codes (timeout's are the workflow's)
SOLVER_CODES = {code: e.kind for e in ENDINGS for code in e.codes if code < 100}


def by_kind(kind: str) -> Ending:
    return next(e for e in ENDINGS if e.kind == kind)


def flagged() -> tuple[str, ...]:
    """The outcomes of stress.nc's flag variable, in the order of their flag values."""
    return tuple(e.kind for e in sorted((e for e in ENDINGS if e.flag is not None),
                                        key=lambda e: e.flag))
