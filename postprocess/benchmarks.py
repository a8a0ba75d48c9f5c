"""The solver's benchmark table (results/benchmarks/turek_hron.csv, the columns below), read
once for every Python reader, and its work-precision picture: relative error of each
benchmark quantity against wall time and against DoFs, one curve per case and quantity."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import PLOT_STYLE, _save  # noqa: E402
from .solver_output import SolverOutputError  # noqa: E402

# The columns aortic_turek_hron_bench writes: the run (dt and wall_s in s), the quantity and
# its value (displacements in mm, forces in N/m, frequencies in Hz), its relative errors [1]
# against the Turek & Hron (2006) and the refined Featflow values (nan where none), and its
# verdict: the target [1] (nan: none), the reference it is judged against ("2006",
# "refined" or empty), the signed relative error the verdict rests on [1], what that error
# is relative to ("reference", or "amplitude" for a mean near zero), "met", "NOT met",
# "failed", "below level N" or empty, and the verdict as the tables print it
# (solver/include/aortic/benchmark_verdict.h, the one place both are written).
COLUMNS = ["case", "level", "dofs", "dt", "wall_s", "newton_steps", "quantity", "value",
           "reference", "rel_error", "refined", "rel_error_refined", "target", "judged_against",
           "judged_error", "judged_relative_to", "verdict", "verdict_text"]
NUMERIC = ["level", "dofs", "dt", "wall_s", "newton_steps", "value", "reference", "rel_error",
           "refined", "rel_error_refined", "target", "judged_error"]


def missed(row: dict) -> bool:
    """Whether a row misses its target (a failed run misses every one)."""
    return row["verdict"] in ("NOT met", "failed")


def read_benchmark_table(path: str | Path) -> list[dict]:
    path = Path(path)
    try:
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames != COLUMNS:
                raise SolverOutputError(f"{path}: columns {reader.fieldnames}, expected {COLUMNS}")
            rows = list(reader)
    except FileNotFoundError:
        raise SolverOutputError(f"{path}: no benchmark table") from None
    if not rows:
        raise SolverOutputError(f"{path}: the benchmark table has no rows")
    for row in rows:
        for key in NUMERIC:
            row[key] = float(row[key])
    return rows


def work_precision_figure(table: str | Path, output: str | Path) -> list[Path]:
    """|relative error| over wall time [s] (left) and over DoFs (right), log-log; each
    curve one (case, quantity) through its refinement levels."""
    rows = read_benchmark_table(table)
    curves: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        curves.setdefault((row["case"], row["quantity"]), []).append(row)
    with plt.rc_context(PLOT_STYLE):
        fig, (by_time, by_dofs) = plt.subplots(1, 2, sharey=True, constrained_layout=True)
        for (case, quantity), points in sorted(curves.items()):
            points.sort(key=lambda r: (r["dofs"], r["dt"]))
            # against the reference the case is judged by (FSI2/FSI3: the refined values)
            error = np.maximum(np.abs([p["rel_error_refined"] if p["judged_against"] == "refined"
                                       else p["rel_error"] for p in points]), 1e-16)
            label = f"{case} {quantity}"
            by_time.loglog([p["wall_s"] for p in points], error, "o-", label=label)
            by_dofs.loglog([p["dofs"] for p in points], error, "o-", label=label)
        by_time.set_xlabel("wall time [s]")
        by_dofs.set_xlabel("degrees of freedom [1]")
        by_time.set_ylabel("|relative error| [1]")
        for ax in (by_time, by_dofs):
            ax.grid(True, which="both", alpha=0.3)
        by_dofs.legend(fontsize=7, ncol=2)
        return _save(fig, output)
