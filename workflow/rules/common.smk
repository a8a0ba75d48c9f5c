# Validation of the configuration, the case files and the sweeps, before any job starts,
# and the helpers the rules share.

import copy
import itertools
from pathlib import Path

import yaml
from snakemake.utils import validate

from meshing import MeshConfigError, load_params

validate(config, schema="../schemas/config.schema.yaml")
CASE_SCHEMA = yaml.safe_load(
    (Path(workflow.basedir) / "workflow/schemas/case.schema.yaml").read_text()
)

CASE_DIR = Path("config/cases")
# The solver's programs, as the setup (make setup) builds them.
SOLVER_BUILD_DIR = Path("build/solver")
SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"
# The solver's parameter files of the Turek-Hron benchmark cases.
SOLVER_CASES = Path(workflow.basedir) / "solver" / "cases" / "turek_hron"


def check_case(data, where):
    """A case (from a case file, or a sweep's point): the schema, then the mesh section by
    meshing/'s strict parser, so that a bad entry fails here, naming it, not in a job.
    """
    try:
        validate(data, schema="../schemas/case.schema.yaml")
    except Exception as e:
        raise ValueError(f"{where}: {e}") from None
    try:
        load_params(data["geometry"], data.get("mesh"))
    except MeshConfigError as e:
        raise ValueError(f"{where}: mesh.{str(e).split('.', 1)[1]}") from None
    return data


def load_case(case):
    path = CASE_DIR / f"{case}.yaml"
    if not path.is_file():
        raise ValueError(f"case {case!r}: no case file {path}")
    return check_case(yaml.safe_load(path.read_text()) or {}, path)


CASES = {path.stem: load_case(path.stem) for path in sorted(CASE_DIR.glob("*.yaml"))}
if config["default_case"] not in CASES:
    raise ValueError(
        f"default_case: no case {config['default_case']!r} in {CASE_DIR} "
        f"(there are: {', '.join(CASES)})"
    )


# ---- sweeps: a base case, entries set for every point, entries varied over a product


def entry_schema(dotted):
    """The case schema of a dotted entry such as physics.solid.youngs_modulus, or None."""
    node = CASE_SCHEMA
    for key in dotted.split("."):
        node = node.get("properties", {}).get(key)
        if node is None:
            return None
    return node


def set_entry(data, dotted, value, where):
    *parents, last = dotted.split(".")
    node = data
    for key in parents:
        if not isinstance(node.get(key), dict):
            raise ValueError(f"{where}: no entry {dotted} in the base case")
        node = node[key]
    if last not in node:
        raise ValueError(f"{where}: no entry {dotted} in the base case")
    node[last] = value


def derived_case(base, entries, where):
    """A copy of case ``base`` with the dotted ``entries`` set."""
    if base not in CASES:
        raise ValueError(f"{where}.base: no case {base!r} in {CASE_DIR}")
    data = copy.deepcopy(CASES[base])
    for dotted, value in entries.items():
        set_entry(data, dotted, value, f"{where}.set.{dotted}")
    return data


def point_name(values):
    return "_".join(f"{key.split('.')[-1]}={value:g}" for key, value in values.items())


def sweep_points(name, sweep):
    """{case id: (case data, {dotted entry: value})} of every point of a sweep."""
    where = f"sweeps.{name}"
    base = derived_case(sweep["base"], sweep.get("set", {}), where)
    for dotted in sweep["vary"]:
        schema = entry_schema(dotted)
        if (
            schema is None
            or schema.get("type", "number") != "number"
            and "$ref" not in schema
        ):
            raise ValueError(
                f"{where}.vary.{dotted}: not a numeric entry of a case file"
            )
    points = {}
    keys = list(sweep["vary"])
    for combo in itertools.product(*(sweep["vary"][k] for k in keys)):
        values = dict(zip(keys, combo))
        data = copy.deepcopy(base)
        for dotted, value in values.items():
            set_entry(data, dotted, value, f"{where}.vary.{dotted}")
        case_id = f"sweeps/{name}/{point_name(values)}"
        points[case_id] = (
            check_case(data, f"{where}, point {point_name(values)}"),
            values,
        )
    return points


SWEEPS = {
    name: sweep_points(name, sweep) for name, sweep in config.get("sweeps", {}).items()
}
for name, points in SWEEPS.items():
    CASES.update({case_id: data for case_id, (data, _) in points.items()})
if config.get("default_sweep") is not None and config["default_sweep"] not in SWEEPS:
    raise ValueError(f"default_sweep: no sweep {config['default_sweep']!r} in sweeps")


def swept_parameters(name):
    """Name, units and long name of each varied entry of a sweep (units from the case
    schema's description of the entry)."""
    result = []
    for dotted in config["sweeps"][name]["vary"]:
        description = entry_schema(dotted).get("description", "1")
        result.append(
            {
                "name": dotted.split(".")[-1],
                "units": description.split(",")[0].split(";")[0].strip(),
                "long_name": dotted.replace(".", " ").replace("_", " "),
            }
        )
    return result


# The paper's figures: its case at the paper's resolution, run as case "paper".
PAPER = config.get("paper")
if PAPER is not None:
    if "paper" in CASES:
        raise ValueError(
            f"paper: {CASE_DIR}/paper.yaml would clash with the paper's case"
        )
    CASES["paper"] = check_case(
        derived_case(PAPER["base"], PAPER.get("set", {}), "paper"), "paper"
    )
    missing = [
        t for t in PAPER["figure_times"] if t not in CASES["paper"]["output"]["times"]
    ]
    if missing:
        raise ValueError(
            f"paper.figure_times: {missing} s are not among the case's output times"
        )


def case_source(case):
    """The case file a case is read from, if it has one of its own."""
    path = CASE_DIR / f"{case}.yaml"
    return [path] if path.is_file() else []


def case_outputs(case):
    """What the default target makes of a case: mesh, solution, time series, the run's
    summary and its figures (the paper's Fig. 1 and 2 where the case has their times).
    """
    outputs = [
        f"results/{case}/mesh_census.txt",
        f"results/{case}/timeseries.nc",
        f"results/{case}/summary.txt",
        f"results/{case}/figures/timeseries.png",
    ]
    if PAPER is not None and all(
        t in CASES[case]["output"].get("times", []) for t in PAPER["figure_times"]
    ):
        outputs += [
            f"results/{case}/figures/fig1_pressure.png",
            f"results/{case}/figures/fig2_pressure_velocity_deformed.png",
        ]
    return outputs


def paper_outputs():
    if PAPER is None:
        return []
    return [
        "results/paper/figures/fig1_pressure.png",
        "results/paper/figures/fig2_pressure_velocity_deformed.png",
        "results/paper/figures/timeseries.png",
    ]


# The sweep's heat maps: a quantity of the solver's table, and how it is reduced over time.
SWEEP_FIGURES = {
    "p_max": "max",  # the peak pressure of the run
    "min_J_fluid": "min",  # the worst mesh quality of the run
    "false_lumen_area_cur": "last",  # how far the false lumen has opened at the end
}


def sweep_outputs(name):
    return [f"results/sweeps/{name}/sweep.nc"] + [
        f"results/sweeps/{name}/figures/{quantity}.png" for quantity in SWEEP_FIGURES
    ]


# The solver's verification benchmarks (rules/benchmarks.smk): one run per Turek-Hron case
# and mesh level, and what the target makes of them.
def benchmark_runs():
    if "benchmarks" not in config:
        return []
    b = config["benchmarks"]
    runs = [(case, level) for case in b["steady"] for level in b["levels"]]
    levels = b.get("transient_levels", {})
    runs += [(case, levels.get(case, b["transient_level"])) for case in b["transient"]]
    files = [f"results/benchmarks/runs/{case}_level{level}.csv" for case, level in runs]
    # continued: one level finer, from the end of the case's own run
    for case in b.get("continued", {}):
        if case not in b["transient"]:
            raise ValueError(
                f"config: benchmarks.continued.{case}: {case} is not one of "
                f"benchmarks.transient {b['transient']}"
            )
        level = levels.get(case, b["transient_level"])
        files.append(f"results/benchmarks/runs/{case}_level{level + 1}_from{level}.csv")
    return files


def continued_run(wildcards):
    """benchmark_continued's refinements of its source's mesh and its simulated time [s],
    for a case in benchmarks.continued, one or more levels finer than its source."""
    target = f"results/benchmarks/runs/{wildcards.case}_level{wildcards.level}_from{wildcards.source}.csv"
    continued = config.get("benchmarks", {}).get("continued", {})
    if wildcards.case not in continued:
        raise ValueError(f"{target}: {wildcards.case} is not in benchmarks.continued")
    refine = int(wildcards.level) - int(wildcards.source)
    if refine < 1:
        raise ValueError(f"{target}: its level must be finer than the one it continues")
    return refine, continued[wildcards.case]


def benchmark_outputs():
    if "benchmarks" not in config:
        return []
    outputs = [
        "results/benchmarks/turek_hron.csv",
        "results/benchmarks/figures/work_precision.png",
    ]
    if config["benchmarks"].get("manufactured_solutions", True):
        outputs += [
            "results/benchmarks/manufactured_steady.txt",
            "results/benchmarks/manufactured_transient.txt",
        ]
    return outputs
