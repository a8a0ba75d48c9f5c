"""The benchmark table's verdicts (workflow/scripts/benchmark_table.py): each row against its
target and the Turek & Hron (2006) value, and FSI2/FSI3 rows against the refined Featflow
values as well. The rows are those a run writes; their values are measured ones (FSI3 on
levels 1 and 2), so the verdicts are the ones a user reads."""

from __future__ import annotations

import importlib.util
import json

import pytest

from conftest import ROOT

CASES = ROOT / "solver" / "cases" / "turek_hron"


@pytest.fixture(scope="module")
def table():
    spec = importlib.util.spec_from_file_location(
        "benchmark_table", ROOT / "workflow" / "scripts" / "benchmark_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # without a snakemake object it defines, and runs nothing
    return module


@pytest.fixture(scope="module")
def targets():
    return json.loads((CASES / "targets.json").read_text())


@pytest.fixture(scope="module")
def refined():
    return json.loads((CASES / "featflow_level4.json").read_text())


def row(case, quantity, value, reference, level=1):
    rel = (value - reference) / abs(reference)
    return [case, str(level), "70624", "0.001", "7224", "54000", quantity, str(value),
            str(reference), str(rel)]


def fsi3_rows(turek_hron_reference):
    """FSI3 on level 1 as measured, against the 2006 values."""
    ref = turek_hron_reference["reference"]["FSI3"]
    measured = {"lift": (2.038, 149.41, 5.462), "uy_A": (1.457, 34.01, 5.462),
                "drag": (458.54, 25.98, 10.919)}
    return [row("FSI3", f"{q}_{kind}", v[i], ref[q][i])
            for q, v in measured.items() for i, kind in enumerate(("mean", "amplitude",
                                                                   "frequency"))]


def fsi3_level2_rows(turek_hron_reference):
    """FSI3 on level 2 (continued from level 1's end) as measured, against the 2006 values."""
    ref = turek_hron_reference["reference"]["FSI3"]
    measured = {"drag": (459.998, 27.285, 11.002), "ux_A": (-2.846, 2.683, 10.937)}
    return [row("FSI3", f"{q}_{kind}", v[i], ref[q][i], level=2)
            for q, v in measured.items() for i, kind in enumerate(("mean", "amplitude",
                                                                   "frequency"))]


def by_quantity(rows, table, targets, refined):
    return {r[6]: table.printed_columns(r, rows, targets, refined) for r in rows}


def test_the_refined_reference_is_self_consistent(refined, turek_hron_reference):
    """Why the refined values are printed: the drag oscillates at twice the lift's
    frequency (the bar's two strokes per period), which the refined values satisfy to their
    digits and the 2006 ones do not (3.8 against 2 x 2.0 Hz, 10.9 against 2 x 5.3 Hz)."""
    for case in ("FSI2", "FSI3"):
        new, old = refined["reference"][case], turek_hron_reference["reference"][case]
        assert new["drag"][2] == pytest.approx(2 * new["lift"][2], rel=2e-3)
        assert new["ux_A"][2] == new["drag"][2] and new["uy_A"][2] == new["lift"][2]
        assert abs(old["drag"][2] - 2 * old["lift"][2]) / old["drag"][2] > 0.02


def test_a_frequency_is_judged_against_both_references(table, targets, refined,
                                                       turek_hron_reference):
    rows = fsi3_rows(turek_hron_reference)
    cols = by_quantity(rows, table, targets, refined)
    # 5.462 Hz: +3.1 % against the 2006 5.3 Hz, +0.04 % against the refined 5.46 Hz
    assert cols["lift_frequency"] == ["NOT met (2 %)", "5.46", "+0.04 % met (2 %)"]
    assert cols["uy_A_frequency"][0] == "NOT met (2 %)"
    assert cols["drag_frequency"] == ["met (2 %)", "10.93", "-0.10 % met (2 %)"]
    # the drag amplitude 25.98 N/m: +14.7 % of 22.66, -6.3 % of 27.74, missed against both
    assert cols["drag_amplitude"] == ["NOT met (5 %)", "27.74", "-6.34 % NOT met (5 %)"]


def test_a_mean_near_zero_is_judged_against_its_amplitude(table, targets, refined,
                                                          turek_hron_reference):
    rows = fsi3_rows(turek_hron_reference)
    cols = by_quantity(rows, table, targets, refined)
    # lift mean 2.038 against 2.50 (refined) is -18 % of the mean but -0.3 % of the swing
    assert cols["lift_mean"] == ["met (5 % of the amplitude)", "2.5",
                                 "-0.30 % met (5 % of the amplitude)"]
    # the drag's mean is far from zero: judged as itself
    assert cols["drag_mean"][0] == "met (5 %)"


def test_steady_and_failed_rows(table, targets, refined, turek_hron_reference):
    cfd1 = row("CFD1", "drag", 14.30, turek_hron_reference["reference"]["CFD1"]["drag"], 0)
    assert table.printed_columns(cfd1, [cfd1], targets, refined) == ["met (0.1 %)", "", ""]
    lift = row("CFD1", "lift", 1.2, turek_hron_reference["reference"]["CFD1"]["lift"], 0)
    assert table.printed_columns(lift, [lift], targets, refined) == ["", "", ""]
    failed = ["FSI2", "1", "70624", "0.002", "12.5", "0", "failed", "nan", "nan", "nan"]
    assert table.printed_columns(failed, [failed], targets, refined) == ["run failed", "", ""]


def test_level_2_meets_the_refined_values_where_2006_is_missed(table, targets, refined,
                                                                turek_hron_reference):
    """FSI3 on level 2: the drag amplitude and ux_A converge to the refined values, which
    are 18 % and 5-7 % from the 2006 ones, so the verdicts part."""
    rows = fsi3_level2_rows(turek_hron_reference)
    cols = by_quantity(rows, table, targets, refined)
    assert cols["drag_amplitude"] == ["NOT met (5 %)", "27.74", "-1.64 % met (5 %)"]
    assert cols["ux_A_mean"] == ["NOT met (5 %)", "-2.88", "+1.18 % met (5 %)"]
    assert cols["ux_A_amplitude"] == ["NOT met (5 %)", "2.72", "-1.36 % met (5 %)"]
    assert cols["drag_mean"] == ["met (5 %)", "460.5", "-0.11 % met (5 %)"]
