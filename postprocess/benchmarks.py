"""The work-precision picture of the solver's benchmarks: relative error of each benchmark
quantity against wall time and against DoFs, one curve per case and quantity, from the
benchmark table (results/benchmarks/turek_hron.csv: case, level, dofs, dt, wall_s,
newton_steps, quantity, value, reference, rel_error)."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import PLOT_STYLE, _save  # noqa: E402
from .solver_output import SolverOutputError  # noqa: E402

COLUMNS = ["case", "level", "dofs", "dt", "wall_s", "newton_steps", "quantity", "value",
           "reference", "rel_error"]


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
        for key in ("level", "dofs", "dt", "wall_s", "newton_steps", "value", "reference",
                    "rel_error"):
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
            error = np.maximum(np.abs([p["rel_error"] for p in points]), 1e-16)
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
