"""The manual (docs/) builds without a warning, and documents what the project ships.

Sphinx runs with warnings as errors and conf.py's nitpicky: a broken internal link, a
missing figure, a page left out of the tree or a heading that skips a level fails the
build. The text builder gives the built manual as plain text, in which every shipped case
file, every sweep and every stability map must be named, and the README stays the short
overview the manual points from.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import ROOT

DOCS = ROOT / "docs"


@pytest.fixture(scope="module")
def built_text(tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("manual")
    # -E: a fresh environment, so that no page is skipped as unchanged; -W: warnings fail
    build = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q",
                            "-b", "text", str(DOCS), str(out)],
                           capture_output=True, text=True, cwd=ROOT)
    assert build.returncode == 0, build.stdout + build.stderr
    return "\n".join(p.read_text() for p in sorted(out.rglob("*.txt")))


def test_the_manual_builds_without_a_warning(built_text):
    assert "The model" in built_text and "Tutorials" in built_text


def test_a_broken_link_fails_the_build(tmp_path):
    """The check above can fail: a page linking to a page that does not exist stops it."""
    project = tmp_path / "project"  # the project, with a copy of docs/ to break
    project.mkdir()
    for entry in ROOT.iterdir():
        if entry.name not in {"docs", ".git"}:
            (project / entry.name).symlink_to(entry)
    copy = project / "docs"
    shutil.copytree(DOCS, copy, ignore=shutil.ignore_patterns("_build"))
    page = copy / "model.md"
    page.write_text(page.read_text() + "\nSee [a page](no_such_page.md).\n")
    build = subprocess.run([sys.executable, "-m", "sphinx", "-W", "-E", "-q", "-b", "text",
                            str(copy), str(tmp_path / "out")],
                           capture_output=True, text=True, cwd=ROOT)
    assert build.returncode != 0 and "no_such_page" in build.stderr


def test_every_case_file_is_documented(built_text):
    readme = (ROOT / "README.md").read_text()
    for case in sorted((ROOT / "config" / "cases").glob("*.yaml")):
        assert f"`{case.stem}`" in readme, f"README: the scene {case.stem} is not listed"
        assert case.stem in built_text, f"the manual does not name {case.stem}"


def test_every_sweep_and_stability_map_is_documented(built_text):
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    names = list(config["sweeps"])
    for study in ("stress", "stress_physiological"):
        names.append(study)
        names += list(config[study]["maps"])
    for name in names:
        assert name in built_text, f"the manual does not name {name}"


def test_the_readme_is_the_short_overview():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 200
    for command in ("make run", "make test", "make docs", "make list"):
        assert command in readme
    # where the manual is, and how to cite
    assert "docs/" in readme and "CITATION.cff" in readme and "10.1002/pamm.201900100" in readme


def test_one_version_everywhere():
    """pyproject.toml holds the version; CITATION.cff, the changelog's latest release, the
    solver (--version) and the manual say the same."""
    import tomllib

    from conftest import BUILD_DIR

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert str(citation["version"]) == version
    changelog = (ROOT / "CHANGELOG.md").read_text()
    # the latest release: the first version heading after what is not yet released
    first_release = next(line for line in changelog.splitlines()
                         if line.startswith("## ") and line != "## Unreleased")
    assert first_release.startswith(f"## {version} ")
    solver = subprocess.run([str(BUILD_DIR / "aortic_solver"), "--version"],
                            capture_output=True, text=True)
    assert solver.returncode == 0 and solver.stdout.strip() == f"aortic_solver {version}"
    assert f"version {version}" in (ROOT / "README.md").read_text()
