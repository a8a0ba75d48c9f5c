"""The solve rule's script, workflow/scripts/run_solver.sh, with a fake solver: how each
exit code of the solver's contract is recorded, what a failed run keeps in the case's
failed/ folder, and a run stopped by SIGTERM (exit 6, its checkpoint written) that the next
run resumes. The real solver's failures through Snakemake are in tests/test_workflow.py."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from conftest import ROOT

SCRIPT = ROOT / "workflow" / "scripts" / "run_solver.sh"

# Writes what the real solver writes into its Output/Directory: the table row by row as
# statistics.txt.tmp (renamed when it stops with an error), used_parameters.prm, the last
# good state; then the error message and FAKE_EXIT. With FAKE_EXIT=wait it runs until a
# SIGTERM, then writes its checkpoint, leaves the table unfinished and exits 6.
FAKE_SOLVER = r"""#!/usr/bin/env bash
out=$(sed -n 's/^ *set Directory = //p' "$1")
mkdir -p "$out"
echo "$*" >> "$out/args.txt"
printf 'time[s] newton_iterations[1]\n0.001 3\n0.002 4\n0.0' > "$out/statistics.txt.tmp"
echo "Output/Directory = $out" > "$out/used_parameters.prm"
echo "<VTKFile/>" > "$out/last_good.vtu"
case "$FAKE_EXIT" in
    0) mv "$out/statistics.txt.tmp" "$out/statistics.txt" ;;
    wait)
        trap 'touch "$out/checkpoint.bin"
              echo "Error: stopped by SIGTERM after step 2 (t = 0.002 s of 1 s)"; exit 6' TERM
        while :; do sleep 0.05; done ;;
    6) touch "$out/checkpoint.bin"; echo "Error: stopped by SIGTERM after step 2" ;;
    *) mv "$out/statistics.txt.tmp" "$out/statistics.txt"; echo "Error: $FAKE_MESSAGE" ;;
esac
exit "$FAKE_EXIT"
"""


class Case:
    """A case folder as the workflow lays it out: results/<case>/{case.prm, mesh.msh,
    solver/, logs/}, and the fake solver beside it."""

    def __init__(self, root: Path):
        self.root = root
        self.solver = root / "aortic_solver"
        self.solver.write_text(FAKE_SOLVER)
        self.solver.chmod(0o755)
        self.dir = root / "results" / "c"
        (self.dir / "logs").mkdir(parents=True)
        self.out = self.dir / "solver"
        self.prm = self.dir / "case.prm"
        self.prm.write_text(f"subsection Output\n  set Directory = {self.out}\nend\n")
        (self.dir / "mesh.msh").write_text("mesh\n")
        self.failed = self.dir / "failed"

    def args(self, tolerate: str, limit: str = "0") -> list[str]:
        return ["bash", str(SCRIPT), str(self.solver), str(self.prm), str(self.dir / "mesh.msh"),
                "1", str(self.dir / "logs" / "solve.log"), str(self.out / "status.txt"),
                tolerate, limit]

    def run(self, code, tolerate="no", limit="0", message="Newton did not converge"):
        env = {**os.environ, "FAKE_EXIT": str(code), "FAKE_MESSAGE": message}
        return subprocess.run(self.args(tolerate, limit), env=env, capture_output=True,
                              text=True, timeout=30)


@pytest.fixture
def case(tmp_path) -> Case:
    return Case(tmp_path)


@pytest.mark.parametrize("code, message, status", [
    (2, "Newton did not converge. Residual history: 1 0.5", "newton failed: Newton did not converge"),
    # the kind is the exit code's, whatever the message says
    (2, "the residual is not finite", "newton failed: the residual is not finite"),
    (3, "mesh inversion: det F = -0.1 <= 0", "mesh inverted: det F = -0.1 <= 0"),
    (5, "non-finite values in the residual", "non-finite: non-finite values in the residual"),
])
def test_a_sweep_point_that_fails_is_a_result_named_by_its_exit_code(case, code, message,
                                                                      status):
    run = case.run(code, tolerate="yes", message=message)
    assert run.returncode == 0, run.stderr
    assert (case.out / "status.txt").read_text().startswith(status + " (see ")
    assert not case.failed.exists()


def test_a_time_limit_keeps_the_complete_rows(case):
    run = case.run("wait", tolerate="yes", limit="1")  # timeout's SIGTERM: exit 6, 124 by timeout
    assert run.returncode == 0, run.stderr
    assert (case.out / "status.txt").read_text().startswith("time limit: 1 s of wall time")
    assert (case.out / "statistics.txt").read_text().splitlines()[-1] == "0.002 4"


def test_a_failed_run_keeps_what_explains_it_until_a_run_finishes(case):
    run = case.run(2)
    assert run.returncode == 2
    assert f"solve failed (exit 2, newton failed): kept its table, status, log and last good " \
           f"state in {case.failed}/" in run.stderr
    kept = sorted(p.name for p in case.failed.iterdir())
    assert kept == ["last_good.vtu", "solve.log", "statistics.txt", "status.txt",
                    "used_parameters.prm"]
    assert (case.failed / "statistics.txt").read_text().splitlines()[1:] == ["0.001 3", "0.002 4",
                                                                              "0.0"]
    assert (case.failed / "status.txt").read_text() == (
        f"newton failed: Newton did not converge (exit 2; see {case.failed}/solve.log)\n")
    # another code the contract does not tolerate, in a sweep too
    assert case.run(1, tolerate="yes", message="Time/Time step: bad").returncode == 1
    assert (case.failed / "status.txt").read_text().startswith("bad input: Time/Time step: bad (exit 1;")
    assert case.run(0).returncode == 0
    assert not case.failed.exists()
    assert (case.out / "status.txt").read_text() == "finished\n"


def test_a_run_stopped_by_sigterm_fails_and_the_next_run_resumes_it(case):
    """SIGTERM to the job's processes (as SLURM's --signal sends it to every process of the
    job step): the script waits for the solver, which writes its checkpoint and exits 6;
    the job fails, keeping the checkpoint, and the next run passes --restart."""
    env = {**os.environ, "FAKE_EXIT": "wait"}
    job = subprocess.Popen(case.args("no"), env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, start_new_session=True)
    for _ in range(200):  # the fake has written its table
        if (case.out / "statistics.txt.tmp").is_file():
            break
        time.sleep(0.05)
    os.killpg(job.pid, signal.SIGTERM)
    _, stderr = job.communicate(timeout=20)
    assert job.returncode == 6, stderr
    assert "interrupted (exit 6): its checkpoint is" in stderr
    assert "run the workflow again to resume" in stderr
    assert "run the workflow again to resume" in (case.dir / "logs" / "solve.log").read_text()
    assert (case.out / "checkpoint.bin").is_file() and (case.out / "statistics.txt.tmp").is_file()
    assert (case.failed / "statistics.txt").read_text().splitlines()[-1] == "0.002 4"
    assert (case.failed / "status.txt").read_text().startswith(
        "interrupted: stopped by SIGTERM after step 2 (t = 0.002 s of 1 s) (exit 6;")
    assert case.run(0).returncode == 0
    assert (case.out / "args.txt").read_text().splitlines()[-1].split()[1] == "--restart"
    assert not case.failed.exists()
