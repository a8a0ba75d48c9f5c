"""What a 3D case costs as it grows: runs of one case at several mesh sizes, each on some
MPI processes with some linear solver, from the solver's own records.

Per run: its ``statistics.txt`` (Newton iterations, and with FGMRES the Krylov iterations
of each step), ``timing.txt`` (the wall time of each part) and ``resources.txt`` (cells,
DoFs, processes and the peak resident memory of the largest process and of all). The table
gives the wall time per step, the memory per DoF and the linear iterations per Newton
iteration, the numbers a larger case's cost is projected from (the manual, "3D and MPI").
"""

from __future__ import annotations

import csv
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .solver_output import SolverOutputError, read_table
from .step_cost import read_timing

RESOURCES = "resources.txt"


@dataclass(frozen=True)
class ScalingRun:
    resolution: str
    variant: str
    processes: int
    cells: int
    dofs: int
    steps: int
    wall_per_step: float          # s
    newton_per_step: float        # 1
    linear_per_newton: float      # 1 (NaN with a direct solver)
    factorization_share: float    # 1: of the run's wall time
    peak_memory_largest: float    # MB
    bytes_per_dof: float          # B, all processes together


def read_resources(path: str | Path) -> dict[str, float]:
    path = Path(path)
    if not path.is_file():
        raise SolverOutputError(f"{path}: missing (the solver writes it when a run ends well)")
    lines = path.read_text().splitlines()
    if len(lines) != 2:
        raise SolverOutputError(f"{path}: expected a header and one row")
    names = [n.split("[")[0] for n in lines[0].split()]
    return dict(zip(names, map(float, lines[1].split())))


def scaling_run(folder: str | Path, resolution: str, variant: str) -> ScalingRun:
    folder = Path(folder)
    columns, data = read_table(folder / "statistics.txt")
    names = [c.name for c in columns]
    steps = data[1:] if data[0, 0] == 0 else data  # the t = 0 row is no step
    newton = steps[:, names.index("newton_iterations")]
    linear = (steps[:, names.index("linear_iterations")] if "linear_iterations" in names
              else np.full(len(steps), np.nan))
    timing = read_timing(folder / "timing.txt")
    resources = read_resources(folder / RESOURCES)
    wall = sum(seconds for name, (_, seconds) in timing.items()
               if name.split(":")[0] in ("assembly", "linear", "rupture", "output"))
    return ScalingRun(
        resolution=resolution, variant=variant, processes=int(resources["processes"]),
        cells=int(resources["cells"]), dofs=int(resources["dofs"]), steps=len(steps),
        wall_per_step=float(steps[:, names.index("wall_time")].sum() / len(steps)),
        newton_per_step=float(newton.mean()),
        linear_per_newton=float(linear.sum() / newton.sum()),
        factorization_share=float(timing.get("linear:factorization", (0, 0.0))[1] / wall)
        if wall > 0 else float("nan"),
        peak_memory_largest=resources["peak_memory_largest"],
        bytes_per_dof=resources["peak_memory_all"] * 1e6 / resources["dofs"])


def format_scaling(runs: list[ScalingRun]) -> str:
    header = (f"{'resolution':>10} {'variant':>12} {'np':>3} {'cells':>7} {'DoFs':>9} "
              f"{'s/step':>8} {'Newton/step':>11} {'lin/Newton':>10} {'fact.':>6} "
              f"{'MB (largest)':>12} {'B/DoF':>7}")
    rows = [header]
    for r in runs:
        rows.append(f"{r.resolution:>10} {r.variant:>12} {r.processes:>3} {r.cells:>7} "
                    f"{r.dofs:>9} {r.wall_per_step:>8.3g} {r.newton_per_step:>11.3g} "
                    f"{r.linear_per_newton:>10.3g} {r.factorization_share:>6.2f} "
                    f"{r.peak_memory_largest:>12.4g} {r.bytes_per_dof:>7.4g}")
    return "\n".join(rows)


def write_scaling(runs: list[ScalingRun], output: str | Path) -> Path:
    """The runs as CSV, units in the header."""
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    units = {"wall_per_step": "s", "peak_memory_largest": "MB", "bytes_per_dof": "B"}
    with output.open("w", newline="") as f:
        writer = csv.writer(f)
        fields = list(asdict(runs[0]))
        writer.writerow([f"{n}[{units.get(n, '1')}]" if n not in ("resolution", "variant")
                         else n for n in fields])
        for r in runs:
            writer.writerow(list(asdict(r).values()))
    return output
