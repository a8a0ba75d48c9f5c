"""The shipped scenes give the numbers the manual quotes: each scene of tests/golden.py run
as a user runs it, its quantities against tests/golden/values.json, each to the tolerance
stored with it (a count equal, a smooth quantity to 1e-6, the peak of a spiky signal to
1e-3; tests/golden.py says why). The default scene takes about 2 min, the physiological
scene's first cycle 2-3 min, the tear to 0.22 s and the 3D scene's first steps under 1 min
each."""

from __future__ import annotations

import json

import pytest

import golden

STORED = json.loads(golden.VALUES.read_text())["scenes"]


@pytest.mark.parametrize("scene", list(golden.SCENES))
def test_the_scene_gives_its_golden_values(scene, tmp_path):
    assert scene in STORED, f"{scene}: no stored values (tests/golden.py --write)"
    assert STORED[scene]["set"] == golden.SCENES[scene]["set"], "stored from another run"
    out = golden.run_scene(scene, tmp_path)
    got = golden.quantities(scene, out)
    assert golden.compare(STORED[scene]["quantities"], got) == []
    assert_progress_every_10_s(tmp_path / "solve.log", out)


def assert_progress_every_10_s(log, out):
    """The log a user follows has a progress line every 10 s of wall time (the default
    Output/Progress interval), Verbose off as the workflow runs it: about as many as the
    run's wall time over 10 s (the steps' time, from the table, plus the start)."""
    wall = sum(float(r.split()[-1]) for r in (out / "statistics.txt").read_text().splitlines()[1:])
    lines = [line for line in log.read_text().splitlines() if line.startswith("Progress: t = ")]
    assert int(wall // 10) - 1 <= len(lines) <= (wall + 30) / 10, (wall, len(lines))


def test_a_changed_value_is_caught_and_its_tolerance_named():
    stored = {"p_max": {"value": 100.0, "tolerance": 1e-6, "why": "smooth"},
              "converted_cells_end": {"value": 15.0, "tolerance": 0.0, "why": "a count"}}
    assert golden.compare(stored, {"p_max": 100.00001, "converted_cells_end": 15.0}) == []
    missed = golden.compare(stored, {"p_max": 100.001, "converted_cells_end": 16.0})
    assert len(missed) == 2 and "p_max: 100.001, stored 100" in missed[0]
    assert "converted_cells_end" in missed[1]
    assert golden.compare(stored, {"p_max": 100.0}) == ["converted_cells_end: not computed"]


def test_the_manual_shows_the_stored_values():
    """The manual's table of golden values is made from the stored ones when it is built
    (docs/_ext/measured_tables.py, through tests/golden.py --markdown), and the page shows
    that table, so its numbers cannot drift from what make test checks."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "measured_tables", golden.ROOT / "docs" / "_ext" / "measured_tables.py")
    tables = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tables)
    assert tables.golden_values_table().strip() == golden.markdown(
        json.loads(golden.VALUES.read_text()))
    page = (golden.ROOT / "docs" / "verification.md").read_text()
    assert "```{include} _generated/golden_values.md" in page
    # and no hand-written copy of a stored row beside it
    assert "| dissection | p_max [Pa] |" not in page
