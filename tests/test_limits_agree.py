"""The workflow refuses what the solver refuses, at the same limits.

The case schema checks a case before any job starts, so that a bad value fails in seconds
and names the case-file entry; the solver checks the same entries again when it reads its
parameter file. The workflow's defaults come from the solver (build/solver/parameters.json,
read by workflow/rules/common.smk); its limits are the schema's, and here each limit is
held to the solver's own: a value at the limit is refused by both, one just inside it is
accepted by both (the solver runs one step of a tiny case with it).
"""

from __future__ import annotations

import json

import jsonschema
import pytest
import yaml

from conftest import BUILD_DIR, ROOT
from solver_runs import channel_case, run_channel
from test_workflow import make_workdir, snakemake

SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "case.schema.yaml").read_text())

# case-file entry, solver entry, values both must refuse, a value both must accept, and
# solver entries that make the entry matter (adaptive steps)
LIMITS = [
    ("time.step_cut_factor", "Time/Step cut factor", [0.0, 1.0], 0.25, ()),
    ("physics.solid.poisson_ratio", "Solid/Poisson's ratio", [0.5, -0.1], 0.0, ()),
    ("physics.solid.youngs_modulus", "Solid/Young's modulus", [0.0, -1.0], 1e5, ()),
    ("time.adaptive.safety_factor", "Time/Safety factor", [0.0, 1.0], 0.5,
     ("Time/Adaptive=true",)),
    ("time.adaptive.maximum_growth", "Time/Maximum step growth", [1.0], 1.5,
     ("Time/Adaptive=true",)),
]


def schema_accepts(entry: str, value: float) -> bool:
    case = channel_case()
    case["time"]["adaptive"] = {"velocity_tolerance": 1e-3, "displacement_tolerance": 1e-6}
    node = case
    *path, last = entry.split(".")
    for key in path:
        node = node[key]
    node[last] = value
    try:
        jsonschema.validate(case, SCHEMA)
        return True
    except jsonschema.ValidationError:
        return False


@pytest.mark.parametrize("entry, solver_entry, refused, accepted, context", LIMITS,
                         ids=[limit[0] for limit in LIMITS])
def test_the_schema_and_the_solver_share_the_limit(entry, solver_entry, refused, accepted,
                                                   context, tmp_path):
    def solver(value):
        sets = [f"{solver_entry}={value:g}", *context, "Time/End time=0.001"]
        return run_channel(tmp_path, solver_args=tuple(a for s in sets for a in ("--set", s)))

    for value in refused:
        assert not schema_accepts(entry, value), f"{entry} = {value:g}: the schema accepts it"
        run = solver(value)
        assert run.returncode == 1 and solver_entry in run.stderr, (value, run.stderr)
    assert schema_accepts(entry, accepted), f"{entry} = {accepted:g}: the schema refuses it"
    run = solver(accepted)
    assert run.returncode == 0, (accepted, run.stderr)


def test_the_workflow_takes_the_solver_defaults_from_its_build(tmp_path):
    """The smallest step the workflow checks an adaptive case's largest step against is the
    one the solver's build says: with a build whose default is 1e-4 s instead of 1e-5 s,
    a largest step of 5e-5 s is refused, and the message gives the build's value."""
    workdir = make_workdir(tmp_path)
    (workdir / "build" / "solver").unlink()
    build = workdir / "build" / "solver"
    build.mkdir()
    for item in BUILD_DIR.iterdir():
        if item.name != "parameters.json":
            (build / item.name).symlink_to(item)
    tree = json.loads((BUILD_DIR / "parameters.json").read_text())
    assert tree["Time"]["Minimum time step"]["default_value"] == "1e-5"
    tree["Time"]["Minimum time step"]["default_value"] = "1e-4"
    (build / "parameters.json").write_text(json.dumps(tree))
    case = yaml.safe_load((workdir / "config" / "cases" / "tiny.yaml").read_text())
    case["time"].pop("minimum_step", None)
    case["time"]["adaptive"] = {"velocity_tolerance": 1e-3, "displacement_tolerance": 1e-6,
                                "maximum_step": 5e-5}
    (workdir / "config" / "cases" / "tiny.yaml").write_text(yaml.safe_dump(case))
    run = snakemake(workdir, "-n")
    assert run.returncode != 0
    assert "time.adaptive.maximum_step: 5e-05 s is below the smallest step, " \
           "time.minimum_step = 0.0001 s" in run.output, run.output
    # without the file, the workflow says what to do
    (build / "parameters.json").unlink()
    run = snakemake(workdir, "-n")
    assert run.returncode != 0 and "build the solver first (make setup)" in run.output
