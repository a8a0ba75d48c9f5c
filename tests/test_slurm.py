"""The workflow's SLURM profile, against a real one-node cluster on localhost
(``make test-slurm``; not part of ``make test``, as it installs and starts system daemons).
Jobs submitted through profiles/slurm must finish and give what a local run gives."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from conftest import ROOT
from slurm_cluster import local_cluster, missing_programs
from test_mpi import assert_equal_tables
from test_workflow import TINY_SWEEP, _jobs, make_workdir, snakemake
from test_workflow_mpi import add_two_process_case

pytestmark = pytest.mark.slurm

@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    missing = missing_programs()
    assert not missing, f"SLURM test bed needs {', '.join(missing)} (make test-slurm installs them)"
    with local_cluster(tmp_path_factory.mktemp("slurm")) as partition:
        yield partition


def test_sweep_through_slurm_profile_matches_local_run(cluster, tmp_path, mesh_info_exe):
    """The tiny 2x2 sweep (one stiffness folds the mesh) through profiles/slurm:
    every job goes through sbatch, and sweep.nc holds what a local run gives."""
    datasets = {}
    for where, profile in (("slurm", "slurm"), ("local", "default")):
        workdir = make_workdir(tmp_path / where)
        config = workdir / "config" / "config.yaml"
        config.write_text(config.read_text() + TINY_SWEEP)
        args = ["--profile", str(ROOT / "profiles" / profile)]
        if where == "slurm":
            # the test's cluster: its partition, and quick polling instead of the
            # plugin's production defaults
            args += ["--default-resources", f"slurm_partition={cluster}",
                     "--slurm-init-seconds-before-status-checks", "2",
                     "--seconds-between-status-checks", "2"]
        run = snakemake(workdir, *args, "sweep")
        assert run.returncode == 0, run.output
        if where == "slurm":
            jobs = sum(_jobs(run, rule) for rule in ("case_file", "mesh", "parameters", "solve",
                                                     "sweep_dataset", "sweep_figure"))
            assert jobs == 4 * 4 + 1 + 5  # four per point, the dataset, five heat maps
            assert run.output.count("submitted with SLURM jobid") == jobs, run.output
        datasets[where] = xr.open_dataset(workdir / "results" / "sweeps" / "tiny_sweep" / "sweep.nc")
    slurm, local = datasets["slurm"], datasets["local"]
    assert (slurm.status.values == local.status.values).all()
    for name in local.data_vars:
        # not compared: how long a step took, and the final nonlinear residual, which is
        # round-off (1e-11) and so differs with the order of the threaded sums
        if name in ("status", "wall_time", "residual_l2"):
            continue
        # the same program on the same machine: equal up to the order of threaded sums
        np.testing.assert_allclose(slurm[name].values, local[name].values, rtol=1e-9,
                                   atol=1e-12, equal_nan=True, err_msg=name)


def test_a_case_on_two_processes_through_slurm_profile_matches_local_run(cluster, tmp_path):
    """The tiny case with parallel.processes 2 through profiles/slurm: its solve is the
    executor's MPI job, submitted with --ntasks=2 of one CPU each, and started inside the
    allocation by the profile's launcher (srun --mpi=pmix -n 2), not by mpirun; its table is
    the local run's on 2 processes, and the serial one's."""
    solver = {}
    for where, profile in (("slurm", "slurm"), ("local", "default")):
        workdir = make_workdir(tmp_path / where)
        add_two_process_case(workdir)
        args = ["--profile", str(ROOT / "profiles" / profile)]
        if where == "slurm":
            args += ["--default-resources", f"slurm_partition={cluster}",
                     "--slurm-init-seconds-before-status-checks", "2",
                     "--seconds-between-status-checks", "2",
                     "--slurm-keep-successful-logs",  # the jobs' own logs
                     "--verbose"]  # the plugin's sbatch calls
        targets = ["results/tiny_np2/solver/statistics.txt"]
        if where == "local":
            targets.append("results/tiny/solver/statistics.txt")
        run = snakemake(workdir, *args, "--cores", "2", *targets)
        assert run.returncode == 0, run.output
        if where == "slurm":
            sbatch = [line for line in run.output.splitlines()
                      if line.startswith("sbatch call:") and "rule_solve" in line]
            assert len(sbatch) == 1, run.output
            assert " --ntasks=2 " in sbatch[0] and " --cpus-per-task=1 " in sbatch[0], sbatch
            # the job's own log: the shell command the job ran, with the launcher
            logs = list((workdir / ".snakemake" / "slurm_logs" / "rule_solve").rglob("*.log"))
            assert len(logs) == 1, logs
            job_log = logs[0].read_text()
            assert "'srun --mpi=pmix -n 2'" in job_log, job_log
            assert "mpirun" not in job_log, job_log
        log = (workdir / "results" / "tiny_np2" / "logs" / "solve.log").read_text()
        assert "on 2 MPI processes" in log, log
        solver[where] = workdir / "results" / "tiny_np2" / "solver"
    assert_equal_tables(solver["local"], solver["slurm"])
    assert_equal_tables(solver["local"].parents[1] / "tiny" / "solver", solver["slurm"])
