"""The workflow's solve on several MPI processes (a case's parallel.processes): the tiny
case of test_workflow on 2 processes, started by config's mpi_launcher (Open MPI's
mpirun here), gives the table of the same case on one process (as tests/test_mpi.py
compares them: the counts equal, every other column to the 10 printed digits, the Newton
residual, at its round-off floor, of the same size)."""

from __future__ import annotations

import yaml

from test_mpi import assert_equal_tables
from test_workflow import make_workdir, snakemake


def add_two_process_case(workdir, name: str = "tiny_np2") -> None:
    """The tiny case again as ``name``, on 2 MPI processes."""
    case = yaml.safe_load((workdir / "config" / "cases" / "tiny.yaml").read_text())
    case["parallel"] = {"processes": 2}
    (workdir / "config" / "cases" / f"{name}.yaml").write_text(yaml.safe_dump(case))


def test_a_case_on_two_processes_equals_it_on_one(tmp_path):
    workdir = make_workdir(tmp_path)
    add_two_process_case(workdir)
    tables = [f"results/{case}/solver/statistics.txt" for case in ("tiny", "tiny_np2")]
    # 2 cores: the serial solve's 2 threads and the MPI solve's 2 processes, one at a time
    run = snakemake(workdir, "--cores", "2", "--printshellcmds", *tables)
    assert run.returncode == 0, run.output
    results = workdir / "results"
    assert "on 2 MPI processes" in (results / "tiny_np2" / "logs" / "solve.log").read_text()
    assert "MPI processes" not in (results / "tiny" / "logs" / "solve.log").read_text()
    # the MPI solve's command: the launcher last, one process of one thread each
    commands = [line for line in run.output.splitlines() if "run_solver.sh" in line]
    assert len(commands) == 2, run.output
    mpi = next(c for c in commands if "tiny_np2" in c)
    assert mpi.endswith(" 'mpirun -np 2 --oversubscribe'") and " 1 results/tiny_np2/logs" in mpi
    serial = next(c for c in commands if "tiny_np2" not in c)
    assert serial.rstrip().endswith(" no 0") and " 2 results/tiny/logs" in serial
    assert_equal_tables(results / "tiny" / "solver", results / "tiny_np2" / "solver")
    assert (results / "tiny_np2" / "solver" / "status.txt").read_text() == "finished\n"


def test_the_cluster_launcher_reaches_the_solve(tmp_path):
    """A launcher set from the command line (as profiles/slurm sets srun's) is what the MPI
    solve runs with, its {processes} filled in, with the resources the SLURM executor reads
    (tasks, one CPU per task, mpi); a serial solve has no launcher and no mpi resource (the
    executor would take it for an MPI job)."""
    workdir = make_workdir(tmp_path)
    add_two_process_case(workdir)
    run = snakemake(workdir, "-n", "--printshellcmds", "--cores", "2",
                    "results/tiny/solver/statistics.txt", "results/tiny_np2/solver/statistics.txt",
                    "--config", "mpi_launcher=srun --mpi=pmix -n {processes}")
    assert run.returncode == 0, run.output
    jobs = {}  # case -> (resources, shell command) of its solve
    for block in run.output.split("rule solve:")[1:]:
        lines = [line.strip() for line in block.splitlines()]
        case = next(line for line in lines if line.startswith("wildcards:")).split("case=")[1]
        resources = next(line for line in lines if line.startswith("resources:"))
        command = next(line for line in lines if "run_solver.sh" in line)
        jobs[case] = (resources.split(": ", 1)[1].split(", "), command)
    assert set(jobs) == {"tiny", "tiny_np2"}, run.output
    resources, command = jobs["tiny_np2"]
    assert {"tasks=2", "mpi=srun --mpi=pmix -n 2", "cpus_per_task=1"} <= set(resources)
    assert command.endswith(" 'srun --mpi=pmix -n 2'")
    resources, command = jobs["tiny"]
    assert "tasks=1" in resources
    assert not any(r.startswith(("mpi=", "cpus_per_task=")) for r in resources), resources
    assert command.rstrip().endswith(" no 0")


def test_a_launcher_without_the_process_count_is_refused(tmp_path):
    """srun alone would start one process: the jobs of the SLURM executor run without the
    allocation's task count in their environment."""
    workdir = make_workdir(tmp_path)
    run = snakemake(workdir, "-n", "--config", "mpi_launcher=srun")
    assert run.returncode != 0
    assert "config: mpi_launcher: 'srun' does not match" in run.output


def test_a_bad_process_count_is_refused_before_any_job(tmp_path):
    workdir = make_workdir(tmp_path)
    path = workdir / "config" / "cases" / "tiny.yaml"
    case = yaml.safe_load(path.read_text())
    case["parallel"] = {"processes": "two"}
    path.write_text(yaml.safe_dump(case))
    run = snakemake(workdir)
    assert run.returncode != 0
    assert "tiny.yaml: parallel.processes: 'two' is not of type 'integer'" in run.output
    assert not (workdir / "results").exists()
