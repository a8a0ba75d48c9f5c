"""The manual's tutorials, command by command, as a user types them.

Every tutorial (docs/tutorials/*.md) gives its commands in ```console blocks, one per line
after "$ ". They run in a scratch copy of the project (its config and docs copied, so
that a tutorial's `cp` into config/ stays there; everything else linked), in the order
written, each from the project's folder:

- "Your own case" (own_case.md) for real: the case is written, meshed, solved and
  post-processed, the sweep over it runs, and what the tutorial says comes out is there;
- every other tutorial (hours of runs) as a Snakemake dry run: `-n` is added to each
  snakemake command, which checks that the workflow accepts the command as written (its
  targets, its config) and plans jobs for it. A tutorial whose command is neither a
  snakemake command nor one of the file commands below cannot be checked so, and fails.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest
import xarray as xr

from conftest import BUILD_DIR, ROOT

TUTORIALS = ROOT / "docs" / "tutorials"
RUN_FOR_REAL = {"own_case.md"}
# The commands a dry-run tutorial may have besides snakemake: they change no result.
FILE_COMMANDS = ("cp", "source")


def commands(page: Path) -> list[str]:
    """The "$ " lines of the page's console blocks, in order."""
    found, inside = [], False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            inside = line.strip() == "```console"
            continue
        if inside and line.startswith("$ "):
            found.append(line[2:].strip())
    return found


def tutorial_pages() -> list[Path]:
    return sorted(p for p in TUTORIALS.glob("*.md") if p.name != "index.md")


def scratch_project(path: Path) -> Path:
    """The project as a user's clone has it after make setup, without its results."""
    for entry in ROOT.iterdir():
        if entry.name in {".git", "results", ".snakemake", ".pytest_cache", "build", "docs",
                          "config"}:
            continue
        (path / entry.name).symlink_to(entry)
    shutil.copytree(ROOT / "config", path / "config")
    shutil.copytree(ROOT / "docs", path / "docs",
                    ignore=shutil.ignore_patterns("_build", "_generated", "generated"))
    (path / "build").mkdir()
    (path / "build" / "solver").symlink_to(BUILD_DIR)
    return path


def run(command: str, cwd: Path, activated: bool) -> subprocess.CompletedProcess:
    prefix = "source .venv/bin/activate && " if activated else ""
    env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    result = subprocess.run(["bash", "-c", prefix + command], cwd=cwd, env=env,
                            capture_output=True, text=True, timeout=1800)
    result.output = result.stdout + result.stderr
    return result


def dry(command: str) -> str:
    words = shlex.split(command)
    if "-n" not in words and "--dry-run" not in words:
        words.insert(1, "-n")
    return shlex.join(words)


def test_every_tutorial_has_commands_and_is_in_the_tree():
    index = (TUTORIALS / "index.md").read_text()
    for page in tutorial_pages():
        assert commands(page), f"{page.name}: no command in a ```console block"
        assert re.search(rf"^{page.stem}$", index, re.M), f"{page.name}: not in the index"


@pytest.mark.parametrize("page", [p for p in tutorial_pages() if p.name not in RUN_FOR_REAL],
                         ids=lambda p: p.stem)
def test_a_long_tutorial_is_planned_as_written(page, tmp_path):
    project = scratch_project(tmp_path)
    activated = False
    for command in commands(page):
        program = shlex.split(command)[0]
        if program == "source":
            assert command == "source .venv/bin/activate", command
            activated = True
            continue
        assert program in ("snakemake",) + FILE_COMMANDS, (
            f"{page.name}: '{command}' is no snakemake or file command, so a dry run cannot "
            f"check it: run the tutorial for real (RUN_FOR_REAL) or make it one")
        result = run(dry(command) if program == "snakemake" else command, project, activated)
        assert result.returncode == 0, f"{page.name}: {command}\n{result.output}"
        if program == "snakemake":
            # the plan names jobs: the command asks for something the workflow makes
            assert re.search(r"^total\s+\d+", result.output, re.M) or \
                "Nothing to be done" in result.output, f"{command}\n{result.output}"


def test_your_own_case_runs_as_written(tmp_path):
    """The newcomer's walk-through: a case of one's own (another tear position and wall
    stiffness), run, opened, and a 2 x 2 sweep over it, every command as the page gives it."""
    page = TUTORIALS / "own_case.md"
    project = scratch_project(tmp_path)
    activated, outputs = False, {}
    for command in commands(page):
        if command == "source .venv/bin/activate":
            activated = True
            continue
        result = run(command, project, activated)
        assert result.returncode == 0, f"{command}\n{result.output}"
        outputs[command] = result.output
    case = project / "results" / "my_tear"
    summary = (case / "summary.txt").read_text()
    assert "100 steps" in summary and "min det F fluid" in summary, summary
    # the case as run is the tutorial's: the tear moved and the stiffer wall
    prm = (case / "case.prm").read_text()
    assert re.search(r"Young's modulus\s*=\s*800000\b|Young's modulus\s*=\s*8e\+05", prm), prm
    with xr.open_dataset(case / "timeseries.nc") as ds:
        assert ds["time"].values[-1] == pytest.approx(0.1)
        # the printed flap displacement is the dataset's, in m
        uy = float(ds["probe_uy"].sel(probe=0).max())
    printed = next(out for cmd, out in outputs.items() if cmd.startswith("python -c"))
    value, unit = printed.split()
    assert float(value) == pytest.approx(uy) and unit == "m"
    # the sweep: four points, one dataset over both entries, the heat maps
    sweep = project / "results" / "sweeps" / "my_tear_sweep"
    with xr.open_dataset(sweep / "sweep.nc") as ds:
        assert ds.sizes["x_start"] == 2 and ds.sizes["youngs_modulus"] == 2
        assert set(ds["status"].values.ravel()) == {"finished"}
    listed = next(out for cmd, out in outputs.items() if cmd.startswith("ls "))
    for figure in ("p_max", "min_J_fluid", "false_lumen_area_cur", "flap_uy_rms",
                   "converted_cells"):
        assert f"{figure}.png" in listed, listed
    # the dry run planned the four points before they ran
    planned = next(out for cmd, out in outputs.items() if " -n " in f" {cmd} ")
    assert re.search(r"^solve\s+4$", planned, re.M), planned


def test_every_entry_the_newcomer_sets_is_in_the_reference():
    """The walk-through's case file and sweep set entries that the generated case-file
    reference describes, each under its anchor, which the tutorial's links reach."""
    import sys

    import yaml

    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    import reference

    case = yaml.safe_load((TUTORIALS / "own_case" / "my_tear.yaml").read_text())
    sweep = yaml.safe_load((TUTORIALS / "own_case" / "my_sweep.yaml").read_text())

    def leaves(node, path=()):
        if isinstance(node, dict):
            for key, value in node.items():
                yield from leaves(value, (*path, key))
        else:
            yield path

    entries = {".".join(p) for p in leaves(case)}
    entries |= set(next(iter(sweep["sweeps"].values()))["vary"])
    pages, problems = reference.build_pages()
    assert not problems, problems
    page = pages["case_file"]
    missing = []
    for entry in sorted(entries):
        # mesh entries are the geometry's (meshing/'s dataclasses): under the channel's anchors
        anchors = [f"(entry-{entry.replace('.', '-')})=",
                   f"(entry-channel-{entry.replace('.', '-')})="]
        if not any(a in page for a in anchors):
            missing.append(entry)
    assert not missing, f"not in the case-file reference: {missing}"
