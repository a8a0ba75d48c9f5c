"""The manual's generated reference (docs/_ext/reference.py) against references of its
own: the schema files walked here, the solver's --print-parameters, a real run's table
and time series, the solver's source, Snakemake's --list-target-rules, the Makefile and
run_solver.sh. The pages are built by calling the generator (no Sphinx build: the docs
build is tested elsewhere), so that an entry added anywhere without reaching the
reference fails here."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from conftest import BUILD_DIR, ROOT
from solver_runs import run_channel

sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import reference  # noqa: E402

from postprocess import columns, outcomes  # noqa: E402
from postprocess.solver_output import read_table  # noqa: E402
from postprocess.timeseries import case_dataset  # noqa: E402

SCHEMAS = ROOT / "workflow" / "schemas"


@pytest.fixture(scope="module")
def built():
    assert (BUILD_DIR / "aortic_solver").is_file(), "build the solver first (make setup)"
    return reference.build_pages()


@pytest.fixture(scope="module")
def pages(built):
    return built[0]


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    """A few steps of the paper's case on a tiny mesh with the energy terms: a table with
    probes, rupture and energy columns, and its time series."""
    folder = tmp_path_factory.mktemp("reference_run")
    run = run_channel(folder, solver_args=("--set", "Output/Energy balance=true"),
                      end_time=0.003, output_times=(0.002,))
    assert run.returncode == 0, run.stderr
    return folder / "out"


def test_everything_could_be_derived(built):
    _, problems = built
    assert problems == []


# ---- the schemas, walked here on their own

def _deref(node, root):
    node = dict(node or {})
    while "$ref" in node:
        target = root
        for part in node.pop("$ref").lstrip("#/").split("/"):
            target = target[part]
        node = {**target, **node}
    return node


def schema_names(node, root, prefix=""):
    """Every entry's dotted name: properties, a list's items' entries (name[].entry) and a
    mapping's values (name.<name>) when they have entries of their own."""
    node = _deref(node, root)
    for key, sub in node.get("properties", {}).items():
        name = f"{prefix}.{key}" if prefix else key
        yield name, _deref(sub, root)
        yield from schema_names(sub, root, name)
    items = _deref(node.get("items"), root) if node.get("type") == "array" else {}
    if "properties" in items:
        yield from schema_names(items, root, prefix + "[]")
    values = node.get("additionalProperties")
    if isinstance(values, dict):
        values = _deref(values, root)
        if "properties" in values or isinstance(values.get("additionalProperties"), dict):
            yield f"{prefix}.<name>", values
            yield from schema_names(values, root, f"{prefix}.<name>")


def _section(page: str, name: str) -> str:
    """The text of an entry's section: from its heading to the next heading."""
    match = re.search(rf"^#+ `{re.escape(name)}`\n(.*?)(?=^\(|^#)", page, re.M | re.S)
    assert match, f"{name} has no section"
    return match[1]


@pytest.mark.parametrize("schema_file, page_name", [("case.schema.yaml", "case_file"),
                                                     ("config.schema.yaml", "config_file")])
def test_every_schema_entry_is_in_the_reference(pages, schema_file, page_name):
    schema = yaml.safe_load((SCHEMAS / schema_file).read_text())
    names = [n for n, _ in schema_names(schema, schema)]
    assert len(names) > 30
    page = pages[page_name]
    missing = [n for n in names if f"`{n}`" not in page]
    assert missing == []
    # each with a label others can link to: dots as hyphens, no list index
    prefix = "entry" if page_name == "case_file" else "config"
    for name in names:
        label = prefix + "-" + name.replace("[]", "").replace(".", "-").replace("<name>", "name")
        assert f"({label})=" in page, name


def test_every_case_leaf_says_which_solver_entries_it_becomes(pages):
    schema = yaml.safe_load((SCHEMAS / "case.schema.yaml").read_text())
    page = pages["case_file"]
    for name, node in schema_names(schema, schema):
        if "properties" in node or "properties" in _deref(node.get("items"), schema) \
                or name == "mesh":
            continue
        assert re.search(r"^- solver: ", _section(page, name), re.M), name


@pytest.mark.parametrize("entry, solver_entries", [
    ("physics.solid.youngs_modulus", ["Solid/Young's modulus", "Solid/Foundation stiffness"]),
    ("physics.fluid.kinematic_viscosity", ["Fluid/Kinematic viscosity"]),
    ("time.step", ["Time/Time step"]),
    ("time.adaptive.safety_factor", ["Time/Safety factor"]),
    ("outlet.windkessel.compliance", ["Boundary conditions/Windkessel"]),
    ("false_lumen.open", ["Fluid/Material ids", "Solid/Material ids"]),
    ("rupture.criteria[].strength", ["Rupture/Failure criteria"]),
    ("inflow.waveform.period", ["Boundary conditions/Velocity"]),
])
def test_case_entries_become_the_solver_entries_the_translation_writes(pages, entry,
                                                                       solver_entries):
    section = _section(pages["case_file"], entry)
    solver_line = re.search(r"^- solver: (.*)$", section, re.M)[1]
    for solver_entry in solver_entries:
        assert f"{solver_entry} <" in solver_line, (entry, solver_line)


@pytest.mark.parametrize("entry", ["parallel.processes", "output.probe_roles.flap"])
def test_workflow_entries_say_the_solver_does_not_get_them(pages, entry):
    assert "- solver: none" in _section(pages["case_file"], entry)


def test_every_mesh_entry_of_every_geometry(pages):
    from meshing import GEOMETRIES, load_params
    from meshing.params import describe

    for geometry in GEOMETRIES:
        # what python -m meshing GEOMETRY --show-parameters prints
        shown = describe(load_params(geometry, {}))
        section = pages["case_file"].split(f"`geometry: {geometry}`", 1)[1].split(
            "`geometry: ", 1)[0]
        # "  lower_wall: 10  # [1] ..." nested under "cells:": mesh.cells.lower_wall
        stack = []
        for line in shown.splitlines():
            depth = (len(line) - len(line.lstrip())) // 2
            name = line.strip().split(":", 1)[0]
            stack[depth:] = [name]
            assert f"`mesh.{'.'.join(stack)}`" in section, (geometry, stack)


# ---- the solver's entries

def test_every_solver_entry_is_in_the_reference(pages):
    listing = subprocess.run([str(BUILD_DIR / "aortic_solver"), "--print-parameters"],
                             capture_output=True, text=True, check=True).stdout
    sections, entries = [], []
    for line in listing.splitlines():
        s = line.strip()
        if s.startswith("subsection "):
            sections.append(s.split(" ", 1)[1])
        elif s == "end":
            sections.pop()
        elif s.startswith("set "):
            entries.append("/".join([*sections, s[4:].split("=", 1)[0].strip()]))
    assert len(entries) > 50
    page = pages["solver_parameters"]
    assert [e for e in entries if f"### `{e}`" not in page] == []


def test_the_json_listing_is_read_like_the_prm_one():
    """deal.II's JSON listing (mangled names, an object with a value per entry) gives the
    same entries as its PRM listing."""
    prm = ("subsection Solid\n  # Young's modulus E [Pa].\n  set Young's modulus = 1e6\n"
           "end\n")
    tree = {"Solid": {"Young_27s_20modulus": {
        "value": "1e6", "default_value": "1e6", "documentation": "Young's modulus E [Pa].",
        "pattern": "3", "pattern_description": "[Double 0...MAX_DOUBLE (inclusive)]"}}}
    a, = reference.parse_parameters_prm(prm)
    b, = reference.parse_parameters_json(tree)
    assert (a.path, a.default, a.unit) == (b.path, b.default, b.unit) == (
        "Solid/Young's modulus", "1e6", "Pa")
    assert b.pattern.startswith("[Double")


# ---- the table's columns

def _table_header_source() -> str:
    source = (ROOT / "solver" / "source" / "fsi_outputs.cc").read_text()
    body = source.split("FSIProblem<dim>::table_header() const", 1)[1]
    return body.split("\n  }\n", 1)[0]


def test_the_column_table_and_the_solver_header_name_the_same_columns():
    body = _table_header_source()
    # the string literals, kept apart (" probe" << k << "_u" are no name "probe_u")
    literals = "\n".join(re.findall(r'"((?:[^"\\]|\\.)*)"', body))
    # every name the header writes before a [unit]: a column of the table, or the end of one
    # with a placeholder (probe{k}_pressure's "_pressure[")
    written = set(re.findall(r"([A-Za-z_][A-Za-z0-9_]*)\[", literals))
    known = {c.name for c in columns.COLUMNS}
    tails = {c.name.rsplit("}", 1)[1] for c in columns.COLUMNS if "}" in c.name}
    assert {n for n in written if n not in known and n not in tails} == set()
    # every column's literal parts appear in the header's code
    for column in columns.COLUMNS:
        for part in re.split(r"\{[a-z]+\}", column.name):
            assert part in literals, (column.name, part)
    # and where the header writes the unit as a literal, it is the table's
    for name, unit in re.findall(r"([A-Za-z_][A-Za-z0-9_]*)\[([^\]\"\n]+)\]", literals):
        if name in known:
            column, _ = columns.column_of(name)
            assert unit == column.unit_2d == column.unit_3d, name


def test_every_column_of_a_real_table_is_in_the_reference(pages, real_run):
    table_columns, _ = read_table(real_run / "statistics.txt")
    page = pages["statistics"]
    for c in table_columns:
        found = columns.column_of(c.name)
        assert found is not None, c.name
        assert found[0].unit_2d == c.unit, c.name
        assert f"`{found[0].name}`" in page, c.name


def test_every_variable_of_a_real_time_series_is_in_the_reference(pages, real_run):
    ds = case_dataset(real_run)
    page = pages["netcdf"]
    names = [*ds.coords, *ds.data_vars]
    assert len(names) > 30
    assert [n for n in names if f"| `{n}` |" not in page] == []


# ---- the targets

def test_every_target_rule_is_in_the_reference(pages):
    listed = subprocess.run([str(Path(sys.executable).parent / "snakemake"),
                             "--list-target-rules"], capture_output=True, text=True, cwd=ROOT,
                            check=True).stdout
    rules = [line.split()[0] for line in listed.splitlines()
             if line and not line.startswith((" ", "Using"))]
    assert {"all", "paper", "stress", "benchmarks"} <= set(rules)
    assert [r for r in rules if f"`{r}`" not in pages["targets"]] == []


def test_every_target_says_how_long_it_takes_and_its_make_shortcut(pages):
    page = pages["targets"]
    rows = [line for line in page.splitlines() if line.startswith("| {ref}")]
    assert rows and not [r for r in rows if r.rstrip(" |").endswith("not measured")]
    # the Makefile's recipes that call snakemake, each named where its target is
    makefile = (ROOT / "Makefile").read_text()
    for make_target, recipe in re.findall(r"^([a-z-]+):.*\n((?:\t.*\n)+)", makefile, re.M):
        if re.search(r"\bsnakemake\b", recipe):
            assert f"`make {make_target}`" in page, make_target


# ---- exit codes

def test_exit_codes_agree_with_the_solver():
    source = (ROOT / "solver" / "app" / "aortic_solver.cc").read_text()
    comment = re.search(r"// Exit codes: (.*?)\n//\n", source, re.S)[1]
    stated = {int(c) for c in re.findall(r"(?:^|, )(\d+) ", " ".join(
        line.lstrip("/ ") for line in comment.splitlines()))}
    returned = {int(c) for c in re.findall(r"return (\d+);", source)}
    returned |= {int(c) for c in re.findall(r"MPI_Abort\(MPI_COMM_WORLD, (\d+)\)", source)}
    assert stated == set(outcomes.SOLVER_CODES) == returned


def test_exit_codes_agree_with_run_solver_sh():
    script = (ROOT / "workflow" / "scripts" / "run_solver.sh").read_text()
    block = script.split('case "$code" in', 1)[1].split("esac", 1)[0]
    classified = {}
    for codes, kind in re.findall(r"^\s*([\d |]+)\)[^\n]*?kind=\"([^\"]+)\"", block, re.M):
        for code in codes.split("|"):
            classified[int(code)] = kind
    table = {code: e.kind for e in outcomes.ENDINGS for code in e.codes}
    assert classified == {c: k for c, k in table.items() if k != "error"}
    assert 'kind="error"' in script  # every other code
    tolerated = re.search(r'case "\$kind" in ([^)]*)\) result=\$tolerate', script)[1]
    kinds = {k.strip().strip('"') for k in tolerated.split("|")}
    assert kinds == {e.kind for e in outcomes.ENDINGS
                     if e.in_sweep and e.codes and e.kind != "finished"}


def test_every_exit_code_and_outcome_is_in_the_reference(pages):
    page = pages["exit_codes"]
    from postprocess.stress import CATEGORIES

    for e in outcomes.ENDINGS:
        row = next(line for line in page.splitlines() if f"| `{e.kind}` |" in line)
        for code in e.codes:
            assert f"`{code}`" in row
    assert list(CATEGORIES) == [e.kind for e in sorted(
        (e for e in outcomes.ENDINGS if e.flag is not None), key=lambda e: e.flag)]
    assert [e.flag for e in outcomes.ENDINGS if e.flag is not None] != []


# ---- make list

def test_list_targets_prints_every_case_sweep_and_target():
    run = subprocess.run([sys.executable, str(ROOT / "workflow" / "scripts" / "list_targets.py")],
                         capture_output=True, text=True, cwd=ROOT, check=True)
    lines = run.stdout.splitlines()
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for path in sorted((ROOT / "config" / "cases").glob("*.yaml")):
        assert sum(line.strip().startswith(f"case {path.stem}: ") for line in lines) == 1
    for name, sweep in config["sweeps"].items():
        line, = [line for line in lines if line.strip().startswith(f"sweep {name}: ")]
        for entry in sweep["vary"]:
            assert entry in line
    for target in ("paper", "stress", "stress_physiological", "benchmarks", "sweep"):
        assert any(line.strip().startswith(f"snakemake {target} ") for line in lines), target
