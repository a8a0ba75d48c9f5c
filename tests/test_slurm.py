"""The workflow's SLURM profile, against a real one-node cluster on localhost
(``make test-slurm``; not part of ``make test``, as it installs and starts system daemons).
Jobs submitted through profiles/slurm must finish and give what a local run gives."""

from __future__ import annotations

import shutil

import pytest

from slurm_cluster import local_cluster, missing_programs
from conftest import BUILD_DIR, ROOT
from test_workflow import snakemake

pytestmark = pytest.mark.slurm

CASES = ["dissection", "dissection_entry_tear"]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    missing = missing_programs()
    assert not missing, f"SLURM test bed needs {', '.join(missing)} (make test-slurm installs them)"
    with local_cluster(tmp_path_factory.mktemp("slurm")) as partition:
        yield partition


def test_cases_through_slurm_profile_match_local_run(cluster, tmp_path, mesh_info_exe):
    targets = [f"results/{case}/{name}" for case in CASES
               for name in ("mesh.msh", "mesh_census.txt")]
    workdirs = {}
    for where, profile in (("slurm", "slurm"), ("local", "default")):
        workdir = tmp_path / where
        shutil.copytree(ROOT / "config", workdir / "config")
        (workdir / "build").mkdir()
        (workdir / "build" / "solver").symlink_to(BUILD_DIR)
        args = ["--profile", str(ROOT / "profiles" / profile)]
        if where == "slurm":
            # the test's cluster: its partition, and quick polling instead of the
            # plugin's production defaults
            args += ["--default-resources", f"slurm_partition={cluster}",
                     "--slurm-init-seconds-before-status-checks", "2",
                     "--seconds-between-status-checks", "2"]
        run = snakemake(workdir, *args, *targets)
        assert run.returncode == 0, run.output
        workdirs[where] = workdir
        if where == "slurm":
            # every job (case file, mesh and census of each case) went through sbatch
            assert run.output.count("submitted with SLURM jobid") == 3 * len(CASES), run.output
    for target in targets:
        assert (workdirs["slurm"] / target).read_bytes() == \
            (workdirs["local"] / target).read_bytes(), target
