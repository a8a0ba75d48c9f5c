"""The benchmark table judges, and fails: a transient Turek-Hron case run in full (CSM3 on
level 0, 10 s of the bar swinging under gravity) against the published frequency, amplitude
and mean of its tip's displacement; the same run with one target tightened below what it
reaches, which the bench program and the workflow's verdict must both refuse, naming the row.
(The verdict rule itself is tested in C++ on measured rows: solver/tests/benchmark_verdict.cc.)
"""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys

import pytest

from conftest import BUILD_DIR, ROOT, TUREK_HRON_CASES

BENCH = BUILD_DIR / "aortic_turek_hron_bench"
TABLE_SCRIPT = ROOT / "workflow" / "scripts" / "benchmark_table.py"
# CSM3's targets (targets.json): 1 % on every frequency, mean and amplitude. Level 0 with
# Crank-Nicolson is within 0.42 % of each (the manual's Verification page), so 1 % leaves room for round-off and
# BLAS differences but not for a damped scheme (the shifted one loses 1.3-1.5 % amplitude).
CSM3_TARGET = 0.01


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def bench(tmp, case_dir, *extra):
    return subprocess.run(
        [str(BENCH), "--cases", "CSM3", "--transient-level", "0", "--mesh-dir", str(tmp),
         "--work-dir", str(tmp / "runs"), "--case-dir", str(case_dir),
         "--set", "Output/Threads=2", *extra],
        capture_output=True, text=True, cwd=tmp)


@pytest.fixture(scope="module")
def csm3(tmp_path_factory):
    """CSM3 on level 0 for its full 10 s (2,000 steps, about a minute)."""
    assert BENCH.is_file(), f"{BENCH} is missing: build the solver first (make setup)"
    tmp = tmp_path_factory.mktemp("csm3")
    subprocess.run([sys.executable, "-m", "meshing", "turek-hron", "--refinement", "0",
                    "-o", str(tmp / "turek_hron_level0.msh")], check=True, capture_output=True,
                   cwd=ROOT)
    run = bench(tmp, TUREK_HRON_CASES, "--output", str(tmp / "csm3.csv"))
    return tmp, run


def test_the_refined_reference_is_self_consistent(turek_hron_reference):
    """Why FSI2 and FSI3 are judged against the refined values: the drag oscillates at twice
    the lift's frequency (the bar's two strokes per period), which the refined values satisfy
    to their digits and the 2006 ones do not (3.8 against 2 x 2.0 Hz, 10.9 against 2 x 5.3 Hz)."""
    refined = json.loads((TUREK_HRON_CASES / "featflow_level4.json").read_text())
    for case in ("FSI2", "FSI3"):
        new, old = refined["reference"][case], turek_hron_reference["reference"][case]
        assert new["drag"][2] == pytest.approx(2 * new["lift"][2], rel=2e-3)
        assert new["ux_A"][2] == new["drag"][2] and new["uy_A"][2] == new["lift"][2]
        assert abs(old["drag"][2] - 2 * old["lift"][2]) / old["drag"][2] > 0.02


def test_csm3_swings_at_the_published_frequency_and_amplitude(csm3, turek_hron_reference):
    tmp, run = csm3
    assert run.returncode == 0, run.stdout + run.stderr
    rows = {r["quantity"]: r for r in rows_of(tmp / "csm3.csv")}
    reference = turek_hron_reference["reference"]["CSM3"]
    for q in ("ux_A", "uy_A"):
        for i, kind in enumerate(("mean", "amplitude", "frequency")):
            row = rows[f"{q}_{kind}"]
            # against the published value itself, not the CSV's copy of it
            error = (float(row["value"]) - reference[q][i]) / abs(reference[q][i])
            assert abs(error) <= CSM3_TARGET, (q, kind, error)
            assert float(row["reference"]) == reference[q][i]
            assert row["verdict"] == "met" and row["judged_against"] == "2006", row
    # the tip swings at 1.0995 Hz with an amplitude of 65 mm: a wrong mass or stiffness
    # term would move the frequency by far more than 1 %, damping would shrink the swing
    assert float(rows["uy_A_frequency"]["value"]) == pytest.approx(1.0995, rel=CSM3_TARGET)


def test_a_target_tightened_below_what_the_code_reaches_fails_naming_it(csm3, tmp_path):
    """The same finished run (continued from its last checkpoint, no step taken) judged
    against ux_A's amplitude target tightened to 0.01 %: the bench writes the whole table,
    then exits with 4 naming the row; the workflow's verdict on that table does the same,
    and passes on the untightened one."""
    tmp, first = csm3
    assert first.returncode == 0, first.stderr
    cases = tmp_path / "cases"
    shutil.copytree(TUREK_HRON_CASES, cases)
    targets = json.loads((cases / "targets.json").read_text())
    targets["relative_error"]["CSM3"]["ux_A_amplitude"] = 1e-4
    (cases / "targets.json").write_text(json.dumps(targets))
    run = bench(tmp, cases, "--resume", "--output", str(tmp_path / "tight.csv"))
    assert run.returncode == 4, run.stdout + run.stderr
    assert "1 benchmark target(s) NOT met" in run.stderr
    assert "CSM3 level 0 ux_A_amplitude: NOT met (0.01 %)" in run.stderr
    rows = {r["quantity"]: r for r in rows_of(tmp_path / "tight.csv")}
    assert len(rows) == 6 and rows["ux_A_amplitude"]["verdict"] == "NOT met"
    assert rows["uy_A_amplitude"]["verdict"] == "met"
    # the same values as the full run: it was continued, not run again
    full = {r["quantity"]: r for r in rows_of(tmp / "csm3.csv")}
    assert rows["ux_A_amplitude"]["value"] == full["ux_A_amplitude"]["value"]

    check = subprocess.run([sys.executable, str(TABLE_SCRIPT), "check", str(tmp_path / "tight.csv")],
                           capture_output=True, text=True, cwd=ROOT)
    assert check.returncode == 4, check.stdout + check.stderr
    assert "CSM3 level 0 ux_A_amplitude: NOT met" in check.stderr
    good = subprocess.run([sys.executable, str(TABLE_SCRIPT), "check", str(tmp / "csm3.csv")],
                          capture_output=True, text=True, cwd=ROOT)
    assert good.returncode == 0 and "every benchmark target met" in good.stdout, good.stderr


@pytest.mark.parametrize("options, names", [
    (["--cases", "CSM9"], "--cases: CSM9 is not a Turek-Hron case"),
    (["--cases", "CSM1", "--levels", "0,x"], "mesh levels 0..9, got x"),
    (["--cases", "CSM3", "--transient-level", "-1"], "mesh levels 0..9, got -1"),
    (["--cases", "CSM1", "--refine", "7"], "--refine 7"),
])
def test_bad_bench_options_are_refused_before_any_case_runs(tmp_path, options, names):
    """A wrong case name or mesh level stops the bench at once with exit 1, naming the
    option, and writes no table (there are no meshes here: any case started would fail)."""
    run = subprocess.run([str(BENCH), *options, "--mesh-dir", str(tmp_path), "--work-dir",
                          str(tmp_path / "runs"), "--case-dir", str(TUREK_HRON_CASES),
                          "--output", str(tmp_path / "t.csv")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 1, run.stdout + run.stderr
    assert names in run.stderr and "==" not in run.stdout
    assert not (tmp_path / "t.csv").exists()
