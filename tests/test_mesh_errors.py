"""Bad mesh parameters: a clear error naming the entry, before Gmsh runs, and no file."""

from __future__ import annotations

import subprocess
import sys

import gmsh
import pytest
import yaml

from conftest import ROOT
from meshing import MeshConfigError, load_params, write_mesh

BAD = [
    # (geometry, parameters, entry the message must name, words it must contain)
    ("channel", {"flap_thickness": -1e-4}, "channel.flap_thickness", "> 0 m"),
    ("channel", {"lumen_width": 0}, "channel.lumen_width", "> 0 m"),
    ("channel", {"flap_thickness": 0.002, "layer_thickness": 0.0015},
     "channel.flap_thickness + channel.layer_thickness", "no outer wall"),
    ("channel", {"cells": {"flap": 0}}, "channel.cells.flap", "at least 1 cell"),
    ("channel", {"cells": {"rupturable_layer": 0}}, "channel.cells.rupturable_layer", "at least 1 cell"),
    ("channel", {"cells": {"lumen": 7}}, "channel.cells.lumen", "even"),
    ("channel", {"lenght": 0.05}, "channel.lenght", "unknown entry"),
    ("channel", {"cells": {"alongg": 10}}, "channel.cells.alongg", "unknown entry"),
    ("channel", {"length": "long"}, "channel.length", "expected a number"),
    ("channel", {"cells": {"along": 2.5}}, "channel.cells.along", "expected an integer"),
    ("channel", {"entry_tear": {"x_start": 0.06, "x_end": 0.07}}, "channel.entry_tear.x_start",
     "outside the channel"),
    ("channel", {"entry_tear": {"x_start": -0.01, "x_end": 0.01}}, "channel.entry_tear.x_start",
     "outside the channel"),
    ("channel", {"entry_tear": {"x_start": 0.03, "x_end": 0.06}}, "channel.entry_tear.x_end",
     "between x_start"),
    ("channel", {"entry_tear": {"x_start": 0.03, "x_end": 0.02}}, "channel.entry_tear.x_end",
     "between x_start"),
    ("channel", {"cells": {"lower_wall": 3}}, "channel.cells.lower_wall", "use at least"),
    ("turek-hron", {"cells": {"bar_thickness": 0}}, "turek-hron.cells.bar_thickness", "at least 1 cell"),
    ("turek-hron", {"refinement": -1}, "turek-hron.refinement", "0..6"),
    ("turek-hron", {"radius": 0.1}, "turek-hron.radius", "unknown entry"),
    ("tube", {"wall_thickness": 1e-4}, "tube.flap_thickness + tube.layer_thickness", "no outer wall"),
    ("tube", {"layer_thickness": -1.0}, "tube.layer_thickness", "> 0 m"),
    ("tube", {"cells": {"outer_wall": 0}}, "tube.cells.outer_wall", "at least 1 cell"),
    ("channel", {"reentry_tear": {"x_start": 0.03, "x_end": 0.035}}, "channel.reentry_tear",
     "needs an entry tear"),
    ("channel", {"entry_tear": {"x_start": 0.02, "x_end": 0.03},
                 "reentry_tear": {"x_start": 0.025, "x_end": 0.035}},
     "channel.reentry_tear.x_start", "downstream of the entry tear's end, 0.03 m"),
]


@pytest.mark.parametrize("geometry,params,entry,words", BAD)
def test_bad_parameters_name_the_entry(geometry, params, entry, words, monkeypatch):
    def no_gmsh(*args, **kwargs):
        raise AssertionError("Gmsh was started for invalid parameters")

    monkeypatch.setattr(gmsh, "initialize", no_gmsh)
    with pytest.raises(MeshConfigError) as err:
        load_params(geometry, params)
    assert err.value.entry == entry
    assert str(err.value).startswith(entry + ":")
    assert words in str(err.value)


@pytest.mark.parametrize("geometry,params,entry,words", BAD[:3] + BAD[6:7] + BAD[10:11])
def test_cli_fails_cleanly_and_writes_nothing(tmp_path, geometry, params, entry, words):
    config = tmp_path / "mesh.yaml"
    config.write_text(yaml.safe_dump(params))
    out = tmp_path / "out" / "mesh.msh"
    run = subprocess.run([sys.executable, "-m", "meshing", geometry, "--config", str(config),
                          "-o", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2
    assert run.stderr.startswith(f"meshing: error: {entry}:")
    assert words in run.stderr
    assert "Traceback" not in run.stderr
    assert not out.exists() and not out.with_suffix(".json").exists()
    assert not out.parent.exists() or not any(out.parent.iterdir())


def test_cli_missing_config_and_bad_section(tmp_path):
    base = [sys.executable, "-m", "meshing", "channel", "-o", str(tmp_path / "m.msh")]
    run = subprocess.run(base + ["--config", str(tmp_path / "none.yaml")],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "no such file" in run.stderr
    config = tmp_path / "case.yaml"
    config.write_text("mesh: {length: 0.05}\n")
    run = subprocess.run(base + ["--config", str(config), "--section", "mseh"],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "mseh: no such section" in run.stderr
    assert not (tmp_path / "m.msh").exists()


def test_interrupted_write_leaves_nothing(tmp_path, monkeypatch):
    """A failure after Gmsh ran (here: while summarising) leaves no mesh, no sidecar and
    no temporary file behind."""
    import meshing.generate as generate

    def broken(*args, **kwargs):
        raise RuntimeError("interrupted")

    monkeypatch.setattr(generate, "summarize", broken)
    with pytest.raises(RuntimeError, match="interrupted"):
        write_mesh("channel", load_params("channel", {}), tmp_path / "mesh.msh")
    assert list(tmp_path.iterdir()) == []


def test_default_case_files_are_valid():
    """The case files shipped in config/cases/ describe meshes of their geometry."""
    for case in sorted((ROOT / "config" / "cases").glob("*.yaml")):
        data = yaml.safe_load(case.read_text())
        load_params(data["geometry"], data["mesh"])
