"""The Snakemake workflow: what it plans, what it runs, and how it refuses bad config."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import BUILD_DIR, ROOT

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    run = subprocess.run(SNAKEMAKE + ["-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
                                      "--cores", "1", *args],
                         capture_output=True, text=True, env=env, cwd=workdir)
    run.output = run.stdout + run.stderr  # Snakemake prints its errors on either
    return run


@pytest.fixture
def workdir(tmp_path) -> Path:
    """A scratch project: the repository's config and a tiny case, the solver's build."""
    shutil.copytree(ROOT / "config", tmp_path / "config")
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection.yaml").read_text())
    case["mesh"]["cells"] = {"along": 10, "lower_wall": 6, "lumen": 16, "flap": 1,
                             "rupturable_layer": 1, "outer_wall": 6}
    case["mesh"]["max_growth"] = 2.0
    (tmp_path / "config" / "cases" / "tiny.yaml").write_text(yaml.safe_dump(case))
    (tmp_path / "config" / "config.yaml").write_text("default_case: tiny\n")
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "solver").symlink_to(BUILD_DIR)
    return tmp_path


def test_dry_run_plans_the_default_case(workdir):
    (workdir / "config" / "config.yaml").write_text((ROOT / "config" / "config.yaml").read_text())
    run = snakemake(workdir, "-n", "--quiet", "rules")
    assert run.returncode == 0, run.output
    for rule in ("mesh", "mesh_census", "all"):
        assert rule in run.output


def test_runs_a_tiny_case_and_then_has_nothing_to_do(workdir, mesh_info_exe):
    run = snakemake(workdir)
    assert run.returncode == 0, run.output
    assert (workdir / "results" / "tiny" / "mesh.msh").is_file()
    census = (workdir / "results" / "tiny" / "mesh_census.txt").read_text()
    assert "dimension 2" in census and "rupturable_layer" in census
    again = snakemake(workdir)
    assert again.returncode == 0
    assert "Nothing to be done" in again.output


def test_unknown_config_key_is_refused_before_any_job(workdir):
    (workdir / "config" / "config.yaml").write_text("default_case: tiny\ndefualt_sweep: x\n")
    run = snakemake(workdir, "-n")
    assert run.returncode != 0
    assert "defualt_sweep" in run.output
    assert not (workdir / "results").exists()


def test_bad_case_entry_is_named_before_any_job(workdir):
    path = workdir / "config" / "cases" / "tiny.yaml"
    case = yaml.safe_load(path.read_text())
    case["mesh"]["cells"]["flap"] = 0
    path.write_text(yaml.safe_dump(case))
    run = snakemake(workdir)
    assert run.returncode != 0
    assert "tiny.yaml: mesh.cells.flap: needs at least 1 cell" in run.output
    assert not (workdir / "results").exists()


def test_unknown_default_case(workdir):
    (workdir / "config" / "config.yaml").write_text("default_case: nothing_here\n")
    run = snakemake(workdir, "-n")
    assert run.returncode != 0
    assert "default_case: no case 'nothing_here'" in run.output


def test_rules_are_snakefmt_formatted():
    files = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
    run = subprocess.run([str(Path(sys.executable).parent / "snakefmt"), "--check",
                          *map(str, files)], capture_output=True, text=True)
    assert run.returncode == 0, run.output
