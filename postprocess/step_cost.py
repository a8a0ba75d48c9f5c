"""The cost of a time step, from runs of one case with different solver settings.

Each run's folder holds the solver's ``statistics.txt`` (Newton iterations and Jacobians per
step), its ``timing.txt`` (calls and wall time [s] of each part: residual and Jacobian
assembly, factorization, back-substitution, the linear solve around it) and its log (the
mesh's cells and DoFs). Per run the table gives the step's wall time and what it is made
of, and the *floor*: what a step would cost if every Newton iteration were one residual
assembly and one back-substitution, i.e. with the factorization of an earlier step reused
and nothing else, at the run's own Newton iterations. The ratio of the two says how much
of a step is spent above that floor (Jacobians, factorizations, refinement of the solves).
More Newton iterations raise the floor and lower the ratio, so the ratio alone cannot see a
Newton regression: the judged runs' Newton iterations and Jacobians per step are also held
to the values recorded for them (missed_counts).
"""

from __future__ import annotations

import csv
import re
from dataclasses import asdict, dataclass
from pathlib import Path

from .solver_output import SolverOutputError, read_table

TIMING = "timing.txt"
_MESH_LINE = re.compile(r"^Mesh: (?P<cells>\d+) cells, (?P<dofs>\d+) DoFs")

# the solver's timer sections (timing.txt), as the table names them
PARTS = {
    "residual": "assembly:residual",
    "jacobian": "assembly:Jacobian",
    "factorization": "linear:factorization",
    "back_substitution": "linear:back-substitution",
    "solve": "linear:solve",
}


def read_timing(path: str | Path) -> dict[str, tuple[int, float]]:
    """Calls [1] and wall time [s] of each part the solver timed."""
    path = Path(path)
    if not path.is_file():
        raise SolverOutputError(f"{path}: missing (the solver writes it when a run ends well)")
    lines = path.read_text().splitlines()
    if not lines or lines[0].split() != ["part", "calls[1]", "wall_time[s]"]:
        raise SolverOutputError(f"{path}:1: expected the header 'part calls[1] wall_time[s]'")
    parts = {}
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split()
        try:
            name, calls, seconds = fields
            parts[name] = (int(calls), float(seconds))
        except ValueError:
            raise SolverOutputError(f"{path}:{number}: expected 'part calls seconds', got "
                                    f"{line!r}") from None
    return parts


def read_mesh_size(log: str | Path) -> tuple[int, int]:
    """Cells and DoFs, from the solver's log line 'Mesh: N cells, M DoFs'."""
    log = Path(log)
    for line in log.read_text().splitlines():
        match = _MESH_LINE.match(line)
        if match:
            return int(match["cells"]), int(match["dofs"])
    raise SolverOutputError(f"{log}: no 'Mesh: N cells, M DoFs' line (not a solver log?)")


@dataclass(frozen=True)
class StepCost:
    resolution: str
    variant: str
    cells: int
    dofs: int
    steps: int
    step_wall_s: float  # s per step, the table's wall_time over its steps
    newton_per_step: float
    jacobians_per_step: float
    residual_ms: float  # ms per call of each part
    jacobian_ms: float
    factorization_ms: float
    back_substitution_ms: float
    solve_ms: float  # ms per linear solve: back-substitutions plus refinement
    floor_s: float  # s per step: Newton iterations x (residual + back-substitution)
    ratio_to_floor: float  # 1


def step_cost(folder: str | Path, log: str | Path, resolution: str, variant: str) -> StepCost:
    folder = Path(folder)
    columns, rows = read_table(folder / "statistics.txt")
    names = [c.name for c in columns]
    for needed in ("newton_iterations", "jacobian_builds", "wall_time"):
        if needed not in names:
            raise SolverOutputError(f"{folder / 'statistics.txt'}: no column {needed}")
    timing = read_timing(folder / TIMING)
    missing = [section for section in PARTS.values() if section not in timing]
    if missing:
        raise SolverOutputError(f"{folder / TIMING}: no part {', '.join(missing)}")
    cells, dofs = read_mesh_size(log)

    def per_call_ms(part):
        calls, seconds = timing[PARTS[part]]
        return 1e3 * seconds / calls if calls else float("nan")

    steps = len(rows)
    newton = rows[:, names.index("newton_iterations")].sum() / steps
    jacobians = rows[:, names.index("jacobian_builds")].sum() / steps
    wall = rows[:, names.index("wall_time")].sum() / steps
    floor = newton * 1e-3 * (per_call_ms("residual") + per_call_ms("back_substitution"))
    return StepCost(resolution, variant, cells, dofs, steps, wall, newton, jacobians,
                    per_call_ms("residual"), per_call_ms("jacobian"),
                    per_call_ms("factorization"), per_call_ms("back_substitution"),
                    per_call_ms("solve"), floor, wall / floor)


def write_step_costs(costs: list[StepCost], path: str | Path) -> Path:
    """The table as CSV, one row per run (units in the column names' suffixes)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(asdict(costs[0]))
    with open(path.with_suffix(".tmp"), "w", newline="") as out:
        writer = csv.DictWriter(out, fieldnames=fields)
        writer.writeheader()
        for cost in costs:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                             for k, v in asdict(cost).items()})
    path.with_suffix(".tmp").replace(path)
    return path


def format_step_costs(costs: list[StepCost]) -> str:
    """The table as text, one line per run, with the change of each run's step against
    the first variant of its resolution."""
    header = (f"{'resolution':<10} {'variant':<8} {'DoFs':>7} {'steps':>5} {'step':>8} "
              f"{'Newton':>6} {'Jac':>5} {'res':>6} {'Jac':>6} {'fact':>6} {'back':>6} "
              f"{'solve':>6} {'floor':>8} {'x floor':>7} {'vs first':>8}")
    units = (f"{'':<10} {'':<8} {'':>7} {'':>5} {'[ms]':>8} {'/step':>6} {'/step':>5} "
             f"{'[ms]':>6} {'[ms]':>6} {'[ms]':>6} {'[ms]':>6} {'[ms]':>6} {'[ms]':>8} "
             f"{'[1]':>7} {'[1]':>8}")
    lines = [header, units]
    first = {}
    for c in costs:
        first.setdefault(c.resolution, c)
        lines.append(
            f"{c.resolution:<10} {c.variant:<8} {c.dofs:>7} {c.steps:>5} "
            f"{1e3 * c.step_wall_s:>8.1f} {c.newton_per_step:>6.2f} "
            f"{c.jacobians_per_step:>5.2f} {c.residual_ms:>6.1f} {c.jacobian_ms:>6.1f} "
            f"{c.factorization_ms:>6.1f} {c.back_substitution_ms:>6.2f} {c.solve_ms:>6.2f} "
            f"{1e3 * c.floor_s:>8.1f} {c.ratio_to_floor:>7.2f} "
            f"{c.step_wall_s / first[c.resolution].step_wall_s:>8.2f}")
    return "\n".join(lines)


def missed_targets(costs: list[StepCost], variant: str, target: float) -> list[str]:
    """Each run of ``variant`` whose step costs more than ``target`` times its floor."""
    return [f"{c.resolution}: a step of {1e3 * c.step_wall_s:.1f} ms is {c.ratio_to_floor:.2f} "
            f"times its floor of {1e3 * c.floor_s:.1f} ms (target: at most {target:g})"
            for c in costs if c.variant == variant and c.ratio_to_floor > target]


def missed_counts(costs: list[StepCost], variant: str, recorded: dict[str, dict[str, float]],
                  tolerance: float) -> list[str]:
    """Each run of ``variant`` that takes more Newton iterations or Jacobians per step than
    recorded for its resolution (``recorded[resolution]`` with newton_per_step and
    jacobians_per_step), by more than the fraction ``tolerance``. Once there are records, a
    judged resolution without one is a miss too. Fewer is not a miss (an improvement, to be
    recorded)."""
    missed = []
    for c in costs:
        if c.variant != variant or not recorded:
            continue
        record = recorded.get(c.resolution)
        if record is None:
            missed.append(f"{c.resolution}: no recorded Newton iterations and Jacobians per "
                          f"step to judge it by (step_cost.recorded)")
            continue
        for name, value in (("newton_per_step", c.newton_per_step),
                            ("jacobians_per_step", c.jacobians_per_step)):
            limit = record[name] * (1.0 + tolerance)
            if value > limit:
                missed.append(f"{c.resolution}: {value:.3g} {name.replace('_', ' ')}, recorded "
                              f"{record[name]:g} (at most {limit:.3g} allowed)")
    return missed
