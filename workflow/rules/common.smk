# Validation of the configuration, the case files and the sweeps, before any job starts,
# and the helpers the rules share. Every refusal names the entry by its dotted path
# (rupture.failure_speed, output.times[1], sweeps.<name>.vary.<entry>) and where it is.

import copy
import dataclasses
import itertools
import json
import math
import shlex
import typing
from pathlib import Path

import jsonschema
import yaml

from meshing import GEOMETRIES, EntryError, MeshConfigError, load_params, require_finite
from meshing.channel import FALSE_LUMEN_MATERIALS
from meshing.tbad import unbend as unbend_tbad

SCHEMAS = Path(workflow.basedir) / "workflow" / "schemas"
CONFIG_SCHEMA = yaml.safe_load((SCHEMAS / "config.schema.yaml").read_text())
CASE_SCHEMA = yaml.safe_load((SCHEMAS / "case.schema.yaml").read_text())

CASE_DIR = Path("config/cases")
# The solver's programs, as the setup (make setup) builds them.
SOLVER_BUILD_DIR = Path("build/solver")
SCRIPTS = Path(workflow.basedir) / "workflow" / "scripts"
# Every solver entry with its default, as the solver's build writes them
# (aortic_solver --print-parameters json): the workflow's checks take the solver's defaults
# from here instead of repeating them.
SOLVER_PARAMETERS = SOLVER_BUILD_DIR / "parameters.json"


def solver_default(entry):
    """The solver's default of "Subsection/Entry", as a number where it is one."""
    if not SOLVER_PARAMETERS.is_file():
        raise ValueError(
            f"{SOLVER_PARAMETERS} is missing: build the solver first (make setup), whose "
            "build writes it"
        )
    node = json.loads(SOLVER_PARAMETERS.read_text())
    for part in entry.split("/"):
        node = node[part]
    value = node["default_value"]
    try:
        return float(value)
    except ValueError:
        return value


# The solver's parameter files of the Turek-Hron benchmark cases.
SOLVER_CASES = Path(workflow.basedir) / "solver" / "cases" / "turek_hron"


def dotted_path(path):
    """A path into YAML data as the messages name entries: mapping keys joined by dots,
    list items as [i]."""
    text = ""
    for key in path:
        if isinstance(key, int):
            text += f"[{key}]"
        else:
            text += f".{key}" if text else str(key)
    return text


def check_schema(data, schema, where):
    """``data`` against a JSON Schema; its first error (jsonschema's best match) as a
    ValueError that names the entry by its dotted path, like every other check here."""
    validator = jsonschema.validators.validator_for(schema)(schema)
    error = jsonschema.exceptions.best_match(validator.iter_errors(data))
    if error is not None:
        entry = dotted_path(error.absolute_path)
        raise ValueError(f"{where}: {f'{entry}: ' if entry else ''}{error.message}")


def check_finite(data, where):
    """No NaN or infinity anywhere in ``data``: JSON Schema's bounds let NaN through."""
    try:
        require_finite(data)
    except EntryError as e:
        raise ValueError(f"{where}: {e}") from None


check_finite(config, "config")
check_schema(config, CONFIG_SCHEMA, "config")


def snapshot_step(t, step):
    """The time step whose end the solver writes the snapshot of output time ``t`` [s] at:
    the first step within half a step of it (the earlier one at a tie)."""
    return max(0, math.ceil(t / step - 0.5 - 1e-9))


def check_waveform(waveform):
    """A waveform is a Fourier series or a table of one cycle, not both; the table's times
    increase within [0, table_period), table_period being period unless given."""
    series = [key for key in ("mean", "cos", "sin") if key in waveform]
    if "table" in waveform and series:
        raise EntryError(
            "inflow.waveform.table",
            f"give the table or the series ({', '.join(series)}), not both",
        )
    for key in ("harmonics", "table_period"):
        if key in waveform and "table" not in waveform:
            raise EntryError(f"inflow.waveform.{key}", "is for a table; there is none")
    times = [t for t, _ in waveform.get("table", [])]
    period = waveform.get("table_period", waveform["period"])
    name = "table_period" if "table_period" in waveform else "period"
    if times and (
        times[0] < 0
        or times[-1] >= period
        or any(b <= a for a, b in zip(times, times[1:]))
    ):
        raise EntryError(
            "inflow.waveform.table",
            f"the times {times} s must increase within [0, {name} = {period:g} s)",
        )


# m, how far a probe section's displacement probes may lie off their line along the
# flap's normal; 1, how far the normal's length may be from 1
SECTION_LINE_TOLERANCE = 1e-6
NORMAL_TOLERANCE = 1e-6


# a probe section's entries that are indices into output.probes (all but its normal)
SECTION_PROBE_ROLES = (
    "flap",
    "true_lumen_wall",
    "false_lumen_wall",
    "true_lumen",
    "false_lumen",
)


def check_unit_normal(case, entry, normal):
    """A flap's normal [1] at ``entry`` (output.flap_normal, output.probe_sections[j].normal):
    three finite components of length 1 within NORMAL_TOLERANCE, in a 3D case. An
    EntryError naming the entry."""
    if len(normal) != 3:
        raise EntryError(
            entry, f"give its 3 components nx, ny, nz [1], got {len(normal)}"
        )
    if case["geometry"] not in ("tube", "tbad"):
        raise EntryError(
            entry,
            f"is for a 3D vessel (tube, tbad): a {case['geometry']} case is 2D, where "
            f"the cycles read the flap's u_y",
        )
    length = math.sqrt(sum(c * c for c in normal))
    if not math.isfinite(length) or abs(length - 1) > NORMAL_TOLERANCE:
        raise EntryError(
            entry,
            f"must be a unit vector (its length within {NORMAL_TOLERANCE:g} of 1): "
            f"its length is {length:.9g}",
        )


def check_flap_sections(case):
    """output.flap_normal and output.probe_sections (which need it), each section's own
    normal where it has one (check_unit_normal): every probe a section names exists, and
    its three displacement probes lie (reference coordinates [m]) on one line along its
    normal (its own, else flap_normal), in the order true lumen wall, flap, false lumen
    wall. An EntryError naming the entry.
    """
    output = case.get("output", {})
    flap_normal = output.get("flap_normal")
    sections = output.get("probe_sections", [])
    probes = output.get("probes", [])
    if flap_normal is not None:
        check_unit_normal(case, "output.flap_normal", flap_normal)
    if sections and flap_normal is None:
        raise EntryError(
            "output.probe_sections",
            "needs output.flap_normal: a section's probes lie on a line along it, and its "
            "flap moves along it",
        )
    for j, section in enumerate(sections):
        for role in SECTION_PROBE_ROLES:
            if section[role] >= len(probes):
                raise EntryError(
                    f"output.probe_sections[{j}].{role}",
                    f"probe {section[role]} does not exist: output.probes has "
                    f"{len(probes)}",
                )
        if "normal" in section:
            name = f"output.probe_sections[{j}].normal"
            check_unit_normal(case, name, section["normal"])
            normal = section["normal"]
        else:
            name, normal = "output.flap_normal", flap_normal
        line = [
            (role, section[role], probes[section[role]])
            for role in ("true_lumen_wall", "flap", "false_lumen_wall")
        ]
        if any(len(point) != 3 for _, _, point in line):
            continue  # the probes' own check names a probe that is not 3D
        origin = probes[section["flap"]]  # m
        along = {}  # role -> n . (X - X_flap) [m]
        for role, k, point in line:
            d = [a - b for a, b in zip(point, origin)]
            s = sum(a * b for a, b in zip(d, normal))
            off = math.sqrt(sum((a - s * b) ** 2 for a, b in zip(d, normal)))
            if off > SECTION_LINE_TOLERANCE:
                raise EntryError(
                    f"output.probe_sections[{j}]",
                    f"probe {k} ({role}) lies {off:.3g} m off the line through the flap's "
                    f"probe {section['flap']} along {name} (at most "
                    f"{SECTION_LINE_TOLERANCE:g} m): a section's displacement probes lie "
                    f"on one line along the normal",
                )
            along[role] = s
        if not along["true_lumen_wall"] < 0 < along["false_lumen_wall"]:
            raise EntryError(
                f"output.probe_sections[{j}]",
                f"its probes must lie in the order true_lumen_wall, flap, false_lumen_wall "
                f"along {name}; they lie at {along['true_lumen_wall']:.4g}, 0 "
                f"and {along['false_lumen_wall']:.4g} m along it from the flap's probe",
            )


def check_run(case, mesh):
    """What the schema cannot say of a case: entries that are each in range but do not
    fit together (time step, end time and output times; all in s), or lie outside the
    channel, whose length and height [m] the mesh section gives. An EntryError naming
    the entry."""
    time = case.get("time")
    output = case.get("output", {})
    waveform = case.get("inflow", {}).get("waveform")
    if waveform is not None:
        check_waveform(waveform)
    outlet = case.get("outlet", {})
    has_windkessel = outlet.get("windkessel") or (case.get("false_lumen") or {}).get(
        "windkessel"
    )
    if outlet.get("pressure_ramp_time", 0) > 0 and not has_windkessel:
        raise EntryError(
            "outlet.pressure_ramp_time", "ramps Windkessel pressures, and there is none"
        )
    if "resistance_scale" in outlet and not has_windkessel:
        raise EntryError(
            "outlet.resistance_scale",
            "scales Windkessel resistances, and there is none",
        )
    support = case.get("support")
    if support is not None and not support.get("stiffness", 0) + support.get(
        "damping", 0
    ):
        raise EntryError("support", "needs a stiffness or a damping above 0")
    if time is not None:
        end, step = time["end"], time["step"]
        if step > end:
            raise EntryError(
                "time.step", f"{step:g} s is longer than the run, time.end = {end:g} s"
            )
        adaptive = time.get("adaptive")
        if adaptive is not None:
            # s, each the solver's default unless the case sets it
            smallest = time.get(
                "minimum_step", solver_default("Time/Minimum time step")
            )
            largest = adaptive.get(
                "maximum_step", solver_default("Time/Maximum time step")
            )
            if largest < smallest:
                raise EntryError(
                    "time.adaptive.maximum_step",
                    f"{largest:g} s is below the smallest step, "
                    f"time.minimum_step = {smallest:g} s",
                )
        # The solver takes ceil(end / step) whole steps: a remainder would run past end.
        # (Adaptive steps land on end and on the output times, whatever their sizes.)
        n_steps = math.ceil(end / step - 1e-9)
        if adaptive is None and n_steps * step - end > 1e-6 * step:
            raise EntryError(
                "time.end",
                f"{end:g} s is not a whole number of time steps (time.step = {step:g} s):"
                f" the solver would run to {n_steps * step:g} s",
            )
        times = output.get("times", [])
        steps = {}  # the time step each output time is written at -> its index
        for i, t in enumerate(times):
            # The solver writes a snapshot at the step nearest each output time, and
            # silently none for a time outside the run.
            if not 0 <= t <= end:
                raise EntryError(
                    f"output.times[{i}]",
                    f"{t:g} s lies outside the run, [0, {end:g}] s (time.end = {end:g} s):"
                    f" the solver would write no snapshot for it",
                )
            k = snapshot_step(t, step) if adaptive is None else t
            if k in steps:
                j = steps[k]
                raise EntryError(
                    f"output.times[{i}]",
                    f"{t:g} s falls on the same time step as output.times[{j}] = "
                    f"{times[j]:g} s (t = {k * step if adaptive is None else t:g} s, "
                    f"time.step = {step:g} s): the "
                    f"solver writes one snapshot per step, so one of them would be missing",
                )
            steps[k] = i
    roles = output.get("probe_roles", {})
    for role, k in roles.items():
        if k >= len(output.get("probes", [])):
            raise EntryError(
                f"output.probe_roles.{role}",
                f"probe {k} does not exist: output.probes has "
                f"{len(output.get('probes', []))}",
            )
    check_flap_sections(case)
    if case["geometry"] not in ("channel", "tube", "tbad"):
        return
    probes = output.get("probes", [])
    if case["geometry"] in ("tube", "tbad"):
        if "hoop_radius" in case.get("physics", {}).get("solid", {}):
            raise EntryError(
                "physics.solid.hoop_radius",
                "a 3D vessel carries its hoop stress itself: the spring is for the 2D "
                "channel",
            )
        radius = (
            mesh.radii()[-1]
            if case["geometry"] == "tube"
            else mesh.lumen_radius + mesh.outer_wall_thickness
        )  # m
        length = mesh.length  # m
        for i, point in enumerate(probes):
            if len(point) != 3:
                raise EntryError(
                    f"output.probes[{i}]",
                    f"the tube is 3D: give x, y, z in m, got {len(point)} coordinates",
                )
            x, y, z = point
            bend_radius = getattr(mesh, "bend_radius", None)  # m; a curved tbad vessel
            # a curved vessel's point as the straight one's: z its arc length along the axis
            sx, sy, sz = unbend_tbad(point, bend_radius) if bend_radius else point
            if not (math.hypot(sx, sy) <= radius and 0 <= sz <= length):
                raise EntryError(
                    f"output.probes[{i}]",
                    f"({x:g}, {y:g}, {z:g}) m lies outside the vessel, radius {radius:g} m "
                    f"(mesh.lumen_radius + mesh."
                    f"{'wall_thickness' if case['geometry'] == 'tube' else 'outer_wall_thickness'}"
                    f"), "
                    + (
                        f"arc length along its axis (mesh.bend_radius {bend_radius:g} m) "
                        f"in [0, {length:g}] m: it is {math.hypot(sx, sy):g} m from the "
                        f"axis at {sz:g} m"
                        if bend_radius
                        else f"z in [0, {length:g}] m"
                    ),
                )
    else:
        length, height = mesh.length, mesh.height  # m
        for i, point in enumerate(probes):
            if len(point) != 2:
                raise EntryError(
                    f"output.probes[{i}]",
                    f"the channel is 2D: give x, y in m, got {len(point)} coordinates",
                )
            x, y = point
            if not (0 <= x <= length and 0 <= y <= height):
                raise EntryError(
                    f"output.probes[{i}]",
                    f"({x:g}, {y:g}) m lies outside the channel, "
                    f"[0, {length:g}] x [0, {height:g}] m (mesh.length and the wall and "
                    f"lumen widths)",
                )
    rupture = case.get("rupture")
    # every list of failing materials, by the entry that names it
    failing = {}
    if rupture is not None:
        if "materials" in rupture:
            failing["rupture.materials"] = rupture["materials"]
        for i, criterion in enumerate(rupture.get("criteria", [])):
            failing[f"rupture.criteria[{i}].materials"] = criterion["materials"]
    seen = {}
    for entry, materials in failing.items():
        if entry == "rupture.materials":
            continue
        for m in materials:
            if m in seen:
                raise EntryError(
                    entry, f"lists {m}, which {seen[m]} gives a criterion already"
                )
            seen[m] = entry
    if case.get("false_lumen") is not None:
        for entry, materials in failing.items():
            opened = sorted(set(materials) & set(FALSE_LUMEN_MATERIALS))
            if opened:
                raise EntryError(
                    entry,
                    f"lists {', '.join(opened)}, which an open false lumen (false_lumen) "
                    f"makes fluid from the start: nothing is left to fail",
                )
        if mesh.entry_tear is None:
            raise EntryError(
                "false_lumen",
                "an open false lumen needs an entry tear (mesh.entry_tear) for blood "
                "to reach it",
            )
        if (
            case["geometry"]
            == "channel"  # tbad's tears are holes: its flap stays fixed
            and getattr(mesh, "reentry_tear", None) is not None
            and "hoop_radius" not in case["physics"]["solid"]
        ):
            raise EntryError(
                "mesh.reentry_tear",
                "cuts the flap between the two tears loose from the walls: in 2D only "
                "the hoop spring (physics.solid.hoop_radius) holds it",
            )
    for entry, materials in failing.items():
        if "entry_tear" in materials and mesh.entry_tear is None:
            raise EntryError(
                entry,
                "lists entry_tear, but the mesh has none (mesh.entry_tear is null)",
            )
    if rupture is not None and "materials" in rupture:
        # The failure front x = front_start + failure_speed t [m] must be inside the
        # channel, x in (0, length), at some time of the run, or it does nothing.
        x0, speed = rupture["front_start"], rupture["failure_speed"]
        if x0 >= length:
            raise EntryError(
                "rupture.front_start",
                f"{x0:g} m lies at or past the outlet (mesh.length = {length:g} m): "
                f"every cell of rupture.materials would have failed before the first step",
            )
        if time is not None and x0 + speed * time["end"] <= 0:
            raise EntryError(
                "rupture.front_start",
                f"the failure front x = front_start + failure_speed t stays behind the "
                f"inlet (x = 0 m) for the whole run ({x0:g} m + {speed:g} m/s x "
                f"{time['end']:g} s): no cell would fail",
            )


def check_case(data, where):
    """A case (from a case file, or a sweep's point): no NaN or infinity, the schema, then
    the mesh section by meshing/'s strict parser, then the entries that must fit together
    (check_run), so that a bad entry fails here, naming it, not in a job.
    """
    check_finite(data, where)
    check_schema(data, CASE_SCHEMA, where)
    try:
        mesh = load_params(data["geometry"], data.get("mesh"))
    except MeshConfigError as e:
        raise ValueError(f"{where}: mesh.{str(e).split('.', 1)[1]}") from None
    try:
        check_run(data, mesh)
    except EntryError as e:
        raise ValueError(f"{where}: {e}") from None
    return data


def load_case(case):
    path = CASE_DIR / f"{case}.yaml"
    if not path.is_file():
        raise ValueError(f"case {case!r}: no case file {path}")
    return check_case(yaml.safe_load(path.read_text()) or {}, path)


CASES = {path.stem: load_case(path.stem) for path in sorted(CASE_DIR.glob("*.yaml"))}
for key in ("default_case", "physiological_case"):
    if key in config and config[key] not in CASES:
        raise ValueError(
            f"{key}: no case {config[key]!r} in {CASE_DIR} "
            f"(there are: {', '.join(CASES)})"
        )


# ---- sweeps: a base case, entries set for every point, entries varied over a product


def entry_schema(dotted, geometry=None):
    """The case schema of a dotted entry such as physics.solid.youngs_modulus, or None. The
    mesh section is meshing/'s: a number of its geometry's parameters (mesh.flap_thickness)
    is described by the unit and meaning that meshing/ gives it."""
    parts = dotted.split(".")
    if parts[0] == "mesh" and len(parts) >= 2 and geometry in GEOMETRIES:
        # down the geometry's parameter classes: mesh.entry_tear.x_end is the x_end of
        # the (optional) EntryTear of the channel's parameters
        params = GEOMETRIES[geometry].Params
        for depth, name in enumerate(parts[1:], start=2):
            fields = {f.name: f for f in dataclasses.fields(params)}
            if name not in fields:
                return None
            hint = typing.get_type_hints(params)[name]
            inner = [a for a in typing.get_args(hint) if a is not type(None)]
            if typing.get_origin(hint) is typing.Union and len(inner) == 1:
                hint = inner[0]  # Optional[X]
            if depth == len(parts):
                if hint not in (float, int):
                    return None
                return {
                    "type": "number",
                    "description": f"{fields[name].metadata['unit']}; "
                    f"{fields[name].metadata['doc']}",
                }
            if not dataclasses.is_dataclass(hint):
                return None
            params = hint
    node = CASE_SCHEMA
    for key in dotted.split("."):
        # a list's element by its index: rupture.criteria.0.strength
        node = (
            node.get("items")
            if key.isdigit() and node.get("type") == "array"
            else node.get("properties", {}).get(key)
        )
        if node is None:
            return None
    return node


def set_entry(data, dotted, value, where):
    """data's entry at the dotted path set to value; a number in the path is a list's
    index (rupture.criteria.0.strength)."""
    *parents, last = dotted.split(".")

    def child(node, key):
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            return node[int(key)]
        if isinstance(node, dict) and key in node:
            return node[key]
        raise ValueError(f"{where}: no entry {dotted} in the base case")

    node = data
    for key in parents:
        node = child(node, key)
        if not isinstance(node, (dict, list)):
            raise ValueError(f"{where}: no entry {dotted} in the base case")
    child(node, last)
    node[int(last) if isinstance(node, list) else last] = value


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


def check_point_names(vary, where):
    """Every point of a sweep gets a folder of its own: a point is named by the last part
    of each varied entry and its value to 6 significant digits (point_name), and sweep.nc
    has a dimension of each last part. Two entries with the same last part, or two values
    that look the same, would make two points one (the second overwriting the first)."""
    entries = {}
    for dotted, values in vary.items():
        name = dotted.split(".")[-1]
        if name in entries:
            raise ValueError(
                f"{where}.vary: {entries[name]} and {dotted} would both be named "
                f"{name!r} (in the points' folder names and as sweep.nc's dimensions)"
            )
        entries[name] = dotted
        seen = {}
        for value in values:
            label = f"{value:g}"
            if label in seen:
                raise ValueError(
                    f"{where}.vary.{dotted}: {seen[label]!r} and {value!r} would be the "
                    f"same point, {name}={label} (points are told apart by 6 significant "
                    f"digits)"
                )
            seen[label] = value


def sweep_points(name, sweep, where=None):
    """{case id: (case data, {dotted entry: value})} of every point of a sweep; ``where``
    names the sweep's place in the configuration in messages."""
    where = where or f"sweeps.{name}"
    base = derived_case(sweep["base"], sweep.get("set", {}), where)
    for dotted in sweep["vary"]:
        schema = entry_schema(dotted, base.get("geometry"))
        if (
            schema is None
            or schema.get("type", "number") != "number"
            and "$ref" not in schema
        ):
            raise ValueError(
                f"{where}.vary.{dotted}: not a numeric entry of a case file"
            )
        if dotted in sweep.get("set", {}):
            raise ValueError(
                f"{where}.set.{dotted}: also varied ({where}.vary.{dotted}), whose "
                f"values would replace it at every point"
            )
    check_point_names(sweep["vary"], where)
    points = {}
    keys = list(sweep["vary"])
    # A sweep is every combination of its values; one with grids (the convergence study)
    # is the union of the grids' combinations, a point in two grids run once.
    combos = dict.fromkeys(
        combo
        for grid in sweep.get("grids", [sweep["vary"]])
        for combo in itertools.product(*(grid[k] for k in keys))
    )
    for combo in combos:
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


# Every sweep's definition: config's sweeps, the convergence study (a sweep named
# convergence over mesh.refinement and time.step), and the stability map's maps, each a
# sweep named stress_<map> whose points run with a wall-time limit (rule solve).
SWEEP_DEFINITIONS = dict(config.get("sweeps", {}))
SWEEP_PLACES = {}  # where a sweep that is not under sweeps: is configured, for messages
CONVERGENCE = config.get("convergence")
if CONVERGENCE is not None:
    if "convergence" in SWEEP_DEFINITIONS:
        raise ValueError(
            "sweeps.convergence: the name is taken by the convergence study (convergence)"
        )
    SPACE_SERIES, TIME_SERIES = CONVERGENCE["space"], CONVERGENCE["time"]
    if SPACE_SERIES["time_step"] not in TIME_SERIES["time_steps"]:
        raise ValueError(
            f"convergence.space.time_step: {SPACE_SERIES['time_step']} s is not one of "
            f"convergence.time.time_steps {TIME_SERIES['time_steps']}: the two series "
            f"must share a run"
        )
    if TIME_SERIES["refinement"] not in SPACE_SERIES["refinements"]:
        raise ValueError(
            f"convergence.time.refinement: {TIME_SERIES['refinement']} is not one of "
            f"convergence.space.refinements {SPACE_SERIES['refinements']}: the two series "
            f"must share a run"
        )
    # Two series, not their product: the mesh levels at one time step and the time steps
    # on one mesh level (errors in space and time add, so each series measures its own).
    SWEEP_DEFINITIONS["convergence"] = {
        "base": CONVERGENCE["base"],
        "set": CONVERGENCE.get("set", {}),
        "vary": {
            "mesh.refinement": SPACE_SERIES["refinements"],
            "time.step": TIME_SERIES["time_steps"],
        },
        "grids": [
            {
                "mesh.refinement": SPACE_SERIES["refinements"],
                "time.step": [SPACE_SERIES["time_step"]],
            },
            {
                "mesh.refinement": [TIME_SERIES["refinement"]],
                "time.step": TIME_SERIES["time_steps"],
            },
        ],
    }
    SWEEP_PLACES["convergence"] = "convergence"
# The stability maps: config's stress (the paper's case) and stress_physiological (the
# physiological scene), each a study of maps in results/<study>/, each map a sweep named
# <study>_<map>.
STRESS_STUDIES = {
    study: config[study]
    for study in ("stress", "stress_physiological")
    if config.get(study) is not None
}
STRESS_MAPS = {study: {} for study in STRESS_STUDIES}  # study -> map name -> sweep
for study, stress in STRESS_STUDIES.items():
    for name, stress_map in stress["maps"].items():
        for entry in stress_map.get("must_finish", {}):
            if entry not in stress_map["vary"]:
                raise ValueError(
                    f"{study}.maps.{name}.must_finish.{entry}: not one of the map's "
                    f"varied entries ({', '.join(stress_map['vary'])})"
                )
        sweep_name = f"{study}_{name}"
        if sweep_name in SWEEP_DEFINITIONS:
            raise ValueError(
                f"sweeps.{sweep_name}: the name is taken by the stability map's "
                f"{study}.maps.{name}"
            )
        SWEEP_DEFINITIONS[sweep_name] = {
            "base": stress["base"],
            "set": {**stress.get("set", {}), **stress_map.get("set", {})},
            "vary": stress_map["vary"],
        }
        SWEEP_PLACES[sweep_name] = f"{study}.maps.{name}"
        STRESS_MAPS[study][name] = sweep_name
STRESS = STRESS_STUDIES.get("stress")
SWEEPS = {
    name: sweep_points(name, sweep, SWEEP_PLACES.get(name))
    for name, sweep in SWEEP_DEFINITIONS.items()
}
for name, points in SWEEPS.items():
    CASES.update({case_id: data for case_id, (data, _) in points.items()})
if config.get("default_sweep") is not None and config["default_sweep"] not in SWEEPS:
    raise ValueError(f"default_sweep: no sweep {config['default_sweep']!r} in sweeps")


def point_time_limit(case):
    """Wall-time limit [s] of a case's solve: its study's time_limit for a point of a
    stability map, 0 (none) for any other case."""
    parts = case.split("/")
    if len(parts) == 3 and parts[0] == "sweeps":
        for study, maps in STRESS_MAPS.items():
            if parts[1] in maps.values():
                return f"{STRESS_STUDIES[study]['time_limit']:g}"
    return "0"


# How a solve on more than one MPI process is started (config's mpi_launcher, {processes}
# standing for their number); without the entry, Open MPI's mpirun on this machine.
MPI_LAUNCHER = config.get("mpi_launcher", "mpirun -np {processes} --oversubscribe")


def case_processes(case):
    """MPI processes [1] of a case's solve: its parallel.processes, 1 without it."""
    return int(CASES.get(case, {}).get("parallel", {}).get("processes", 1))


def solve_cores(case):
    """The cores [1] a case's solve takes (its threads, as Snakemake counts them): two
    threads of one process, or one core per MPI process, so that a local run starts
    nothing beside an MPI solve that fills the machine."""
    processes = case_processes(case)
    return 2 if processes == 1 else processes


def mpi_launcher(case):
    """The command that starts a case's solve on its MPI processes, or None for a solve
    on one: that one needs no launcher (the solver initialises MPI by itself), and must
    have no `mpi` resource, by which the SLURM executor tells an MPI job (one it starts
    without srun, its --ntasks from `tasks`, which must then exceed 1)."""
    processes = case_processes(case)
    if processes == 1:
        return None
    return launcher_of(processes)


def launcher_of(processes):
    """config's mpi_launcher for this many processes."""
    return MPI_LAUNCHER.replace("{processes}", str(processes))


def stress_outputs(study):
    """A stability study's dataset, results/<study>/stress.nc, and its figures' folder
    (one outcome map per map, <map>.png); nothing for a study config does not have."""
    if study not in STRESS_STUDIES:
        return []
    return [f"results/{study}/stress.nc", f"results/{study}/figures"]


def swept_parameters(name):
    """Name, units and long name of each varied entry of a sweep (units from the case
    schema's description of the entry)."""
    result = []
    for dotted in SWEEP_DEFINITIONS[name]["vary"]:
        geometry = CASES[SWEEP_DEFINITIONS[name]["base"]].get("geometry")
        description = entry_schema(dotted, geometry).get("description", "1")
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
        t
        for t in PAPER["figure_times"]
        if t not in CASES["paper"].get("output", {}).get("times", [])
    ]
    if missing:
        raise ValueError(
            f"paper.figure_times: {missing} s are not among the case's output times"
        )


def check_figure_times(case):
    """The paper's figures look for a snapshot at exactly each figure time [s]; the solver
    writes it at the time step nearest the output time, so a figure time between two
    steps would fail the figure job after the whole run."""
    step = CASES[case].get("time", {}).get("step")
    for t in PAPER["figure_times"] if step else []:
        k = snapshot_step(t, step)
        if abs(t - k * step) > 1e-9 * max(1.0, t):
            raise ValueError(
                f"paper.figure_times: {t:g} s is not a time step of case {case} "
                f"(time.step = {step:g} s): its snapshot would be the one at "
                f"{k * step:g} s"
            )


if PAPER is not None:
    check_figure_times("paper")


# The cost of a time step (rules/benchmarks.smk): its case at each resolution, run as
# case step_cost/<resolution> once per variant of the solver's settings.
STEP_COST = config.get("step_cost")
if STEP_COST is not None:
    if STEP_COST["judged"] not in STEP_COST["variants"]:
        raise ValueError(
            f"config: step_cost.judged: no variant {STEP_COST['judged']!r} in "
            f"step_cost.variants (there are: {', '.join(STEP_COST['variants'])})"
        )
    for name, level in STEP_COST["resolutions"].items():
        entries = {**STEP_COST.get("set", {}), "mesh.refinement": level}
        CASES[f"step_cost/{name}"] = check_case(
            derived_case(STEP_COST["base"], entries, "step_cost"),
            f"step_cost.resolutions.{name}",
        )


# What the solver costs as its cases grow (rules/benchmarks.smk): each study's case at each
# resolution, run as case scaling/<study>/<resolution> once per variant (solver settings)
# and process count, in results/scaling/<study>/<resolution>/<variant>_np<processes>/. A
# study with a start time first runs each resolution from rest to that time (its spin-up,
# results/scaling/<study>/<resolution>/spin_up/) and starts its runs from that checkpoint.
SCALING = config.get("scaling")
SCALING_STUDIES = {}
if SCALING is not None:
    SCALING_STUDIES = SCALING["studies"]
    chosen = config.get("scaling_studies")
    if chosen is not None:  # the studies the target runs (--config scaling_studies=a,b)
        chosen = chosen.split(",") if isinstance(chosen, str) else list(chosen)
        unknown = [s for s in chosen if s not in SCALING_STUDIES]
        if unknown:
            raise ValueError(
                f"config: scaling_studies: no study {', '.join(map(repr, unknown))} in "
                f"scaling.studies (there are: {', '.join(SCALING_STUDIES)})"
            )
        SCALING_STUDIES = {s: SCALING_STUDIES[s] for s in chosen}
    for study, definition in SCALING["studies"].items():
        where = f"scaling.studies.{study}"
        levels = sorted(definition["resolutions"].values())
        if levels != list(range(levels[0], levels[0] + len(levels))):
            raise ValueError(
                f"config: {where}.resolutions: the mesh levels {levels} are not "
                f"consecutive (the growth is judged per refinement)"
            )
        for name, level in definition["resolutions"].items():
            # refined by the solver, every level reads the coarsest level's mesh
            solver = definition.get("refined_by", "mesh") == "solver"
            mesh_level = levels[0] if solver else level
            entries = {**definition.get("set", {}), "mesh.refinement": mesh_level}
            case = check_case(
                derived_case(definition["base"], entries, where),
                f"{where}.resolutions.{name}",
            )
            start = definition.get("start")
            if start is not None:
                step, end = case["time"]["step"], case["time"]["end"]
                if (
                    not 0 < start < end
                    or abs(start / step - round(start / step)) > 1e-6
                ):
                    raise ValueError(
                        f"config: {where}.start: {start:g} s is not a time step of the "
                        f"case before its end (time.step = {step:g} s, time.end = "
                        f"{end:g} s)"
                    )
                if solver and case.get("rupture"):
                    raise ValueError(
                        f"config: {where}.refined_by: solver with a start: the case's "
                        f"failure zones (rupture) let a run start only from a checkpoint "
                        f"on its own mesh, not from the coarsest level's (refined_by: mesh "
                        f"spins up every level)"
                    )
            CASES[f"scaling/{study}/{name}"] = case


def scaling_runs():
    """(study, resolution, variant, processes) of every run of the chosen scaling
    studies."""
    return [
        (study, r, v, p)
        for study, definition in SCALING_STUDIES.items()
        for r in definition["resolutions"]
        for v, variant in definition["variants"].items()
        for p in variant.get("processes", [1])
    ]


def scaling_folder(study, resolution, variant, processes):
    """Where a run of a scaling study writes (its solver output folder)."""
    return f"results/scaling/{study}/{resolution}/{variant}_np{processes}"


def scaling_source(study, resolution):
    """The resolution whose mesh (and spin-up) a run reads, and the refinements [1] p4est
    makes of that mesh: the run's own and none for a study refined by Gmsh, the coarsest
    and the level above it for one refined by the solver."""
    definition = SCALING["studies"][study]
    if definition.get("refined_by", "mesh") == "mesh":
        return resolution, 0
    levels = definition["resolutions"]
    coarsest = min(levels, key=levels.get)
    return coarsest, levels[resolution] - levels[coarsest]


def scaling_spin_up(wildcards):
    """The checkpoint a study's runs start from (its spin-up's), none without a start. A
    study refined by the solver spins up its coarsest level only: the finer levels start
    from that state interpolated onto their cells (Time/Initial state of a coarser mesh).
    """
    if SCALING["studies"][wildcards.study].get("start") is None:
        return []
    source, _ = scaling_source(wildcards.study, wildcards.resolution)
    return f"results/scaling/{wildcards.study}/{source}/spin_up/checkpoint.bin"


def scaling_spin_up_steps(wildcards):
    """The steps [1] from rest to the study's start: the spin-up checkpoints after them."""
    study = SCALING["studies"][wildcards.study]
    case = CASES[f"scaling/{wildcards.study}/{wildcards.resolution}"]
    return round(study["start"] / case["time"]["step"])


def scaling_command(wildcards):
    """The launcher of the run's processes (none for one), its solver entries (the
    variant's, and the start from the spin-up's checkpoint) and its threads per process.
    """
    study = SCALING["studies"][wildcards.study]
    processes = int(wildcards.processes)
    launcher = launcher_of(processes) if processes > 1 else ""
    entries = dict(study["variants"][wildcards.variant].get("settings", {}))
    source, refinements = scaling_source(wildcards.study, wildcards.resolution)
    if refinements:  # the coarsest level's mesh, as the spin-up it starts from read it
        entries["Mesh/File"] = f"results/scaling/{wildcards.study}/{source}/mesh.msh"
        entries["Mesh/Global refinements"] = refinements
    start = scaling_spin_up(wildcards)
    if start:
        entries["Time/Initial state"] = start
    return launcher, solver_set_options(entries), 2 if processes == 1 else 1


def step_cost_runs():
    """(resolution, variant) of every run of the step-cost study."""
    if STEP_COST is None:
        return []
    return [(r, v) for r in STEP_COST["resolutions"] for v in STEP_COST["variants"]]


def step_cost_settings(wildcards):
    """The variant's solver entries as the solver's --set options (quoted for the shell)."""
    return solver_set_options(STEP_COST["variants"][wildcards.variant])


def solver_set_options(entries):
    """Solver entries {'Subsection/Entry': value} as --set options (quoted for the shell)."""

    def text(value):  # the PRM spelling of a YAML value (0 is not false)
        return str(value).lower() if isinstance(value, bool) else str(value)

    return " ".join(
        f"--set {shlex.quote(f'{key}={text(value)}')}" for key, value in entries.items()
    )


def case_where(case):
    """Where a case comes from, as the messages name it."""
    path = CASE_DIR / f"{case}.yaml"
    return str(path) if path.is_file() else case


def case_source(case):
    """The case file a case is read from, if it has one of its own (an input function:
    an unknown case is refused here, when the DAG is built)."""
    if case not in CASES:
        raise ValueError(
            f"case {case!r}: no case file {CASE_DIR / f'{case}.yaml'}, and no sweep "
            f"point or paper case of that name"
        )
    path = CASE_DIR / f"{case}.yaml"
    return [path] if path.is_file() else []


def solver_case(wildcards):
    """The case file rule parameters makes the solver's parameter file from, once the
    case is one the solver side can run (an input function, so that this is checked when
    the DAG is built, before any job starts; a case that is only meshed needs none of it):
    solver_parameters.py has boundary conditions for the channel and the tube, and needs
    the case's physics, inflow and time."""
    case = CASES.get(wildcards.case)
    if case is not None:
        where = case_where(wildcards.case)
        if case["geometry"] not in ("channel", "tube", "tbad"):
            raise ValueError(
                f"{where}: geometry: only channel, tube and tbad cases can be solved, got "
                f"{case['geometry']!r} (its mesh can be made: "
                f"results/{wildcards.case}/mesh.msh)"
            )
        for section in ("physics", "inflow", "time"):
            if section not in case:
                raise ValueError(
                    f"{where}: {section}: missing; the solver needs the case's physics, "
                    f"inflow and time"
                )
    return f"results/{wildcards.case}/case.yaml"


def cycles_of(case):
    """A pulsatile case's cycle analysis, (period [s], probe roles, the flap's unit normal
    [1] or None, the probe sections, a list), or None for a case without a waveform or
    without output.probe_roles."""
    data = CASES[case]
    waveform = data.get("inflow", {}).get("waveform")
    output = data.get("output", {})
    roles = output.get("probe_roles")
    if waveform is None or roles is None:
        return None
    return (
        float(waveform["period"]),
        roles,
        output.get("flap_normal"),
        output.get("probe_sections", []),
    )


def vector_option(normal):
    """A normal [1] as a command-line option's NX,NY,NZ, each component exactly (repr)."""
    return ",".join(repr(float(c)) for c in normal)


def cycles_options(case):
    """The cycles command's options for the flap's normal and the probe sections:
    --flap-normal NX,NY,NZ and one --section FLAP,TLW,FLW,TL,FL per section, with
    :NX,NY,NZ after it where the section has a normal of its own ("" without a normal).
    """
    _, _, normal, sections = cycles_of(case)
    if normal is None:
        return ""
    options = f"--flap-normal {vector_option(normal)}"
    for section in sections:
        indices = ",".join(str(section[role]) for role in SECTION_PROBE_ROLES)
        options += f" --section {indices}"
        if "normal" in section:
            options += f":{vector_option(section['normal'])}"
    return options


def flap_figure_of(case):
    """The flap figure of a 3D case with output.flap_normal and output.times, (its time
    [s], the normal [1]), or None: the time the solver writes the first listed output
    time's snapshot at, that of the time step nearest it (the output time itself with
    adaptive steps, which land on it)."""
    data = CASES[case]
    output = data.get("output", {})
    normal, times = output.get("flap_normal"), output.get("times")
    if data["geometry"] not in ("tube", "tbad") or normal is None or not times:
        return None
    time = data.get("time", {})
    if "step" in time and time.get("adaptive") is None:
        return snapshot_step(times[0], time["step"]) * time["step"], normal
    return times[0], normal


def flap_figure_options(case):
    """The flap figure command's --time T [s] and --normal NX,NY,NZ [1] of a case, or a
    ValueError naming what the case lacks."""
    figure = flap_figure_of(case)
    if figure is None:
        raise ValueError(
            f"{case_where(case)}: output.flap_normal: the flap figure is for a 3D case "
            f"(tube, tbad) with the flap's normal and output.times"
        )
    time, normal = figure
    options = f"--time {time:.12g} --normal {vector_option(normal)}"
    bend_radius = CASES[case]["mesh"].get("bend_radius")  # m
    if bend_radius:
        # tbad's arc: about (-R_b, 0, 0) in the x-z plane (meshing/tbad.py, bend)
        # "=": the value starts with a minus sign, which argparse would take for an option
        options += f" --bend-center={vector_option([-bend_radius, 0.0, 0.0])}"
        options += f" --bend-axis={vector_option([0.0, 1.0, 0.0])}"
    return options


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
    if cycles_of(case) is not None:
        outputs += [f"results/{case}/cycles.csv", f"results/{case}/figures/cycles.png"]
    if (CASES[case].get("rupture") or {}).get("criteria"):
        outputs.append(f"results/{case}/figures/front.png")
    if CASES[case]["geometry"] in ("tube", "tbad") and CASES[case].get(
        "output", {}
    ).get("times"):
        outputs.append(f"results/{case}/figures/slices.png")
    if flap_figure_of(case) is not None:
        outputs.append(f"results/{case}/figures/flap.png")
    if PAPER is not None and all(
        t in CASES[case].get("output", {}).get("times", [])
        for t in PAPER["figure_times"]
    ):
        check_figure_times(case)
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
# A sweep's heat maps: figure name -> (the dataset's variable, its reduction over time, the
# probe of a quantity per probe). The peak pressure and the worst det F are the start-up's,
# the same at every failure speed; the flap's motion over the run (its RMS, converged to
# 1.3 % on the default mesh, where its value at one instant is not) and the cells
# converted by the end respond to the stiffness and the speed.
SWEEP_FIGURES = {
    # the peak pressure of the run
    "p_max": {"variable": "p_max", "reduce": "max"},
    # the worst mesh quality of the run
    "min_J_fluid": {"variable": "min_J_fluid", "reduce": "min"},
    # the false lumen's area at the end
    "false_lumen_area_cur": {"variable": "false_lumen_area_cur", "reduce": "last"},
    # the flap's motion: probe 0 of the case
    "flap_uy_rms": {"variable": "probe_uy", "reduce": "rms", "probe": 0},
    # how far the tear has grown
    "converted_cells": {"variable": "converted_cells", "reduce": "last"},
}


def sweep_figures(name):
    """A sweep's heat maps, name -> its spec (variable, reduce, and probe, minus_probe,
    since where given): the sweep's own figures, or SWEEP_FIGURES."""
    return SWEEP_DEFINITIONS[name].get("figures", SWEEP_FIGURES)


def sweep_figure_options(spec):
    """The command-line options of `figures sweep` for a heat map's spec."""
    options = f"--quantity {spec['variable']} --reduce {spec['reduce']}"
    for key in ("probe", "minus_probe", "since"):
        if key in spec:
            options += f" --{key.replace('_', '-')} {spec[key]}"
    return options


def sweep_outputs(name):
    """sweep.nc, and its heat maps, which have an axis for each of two varied entries:
    a sweep over one entry, or three, has its dataset only."""
    outputs = [f"results/sweeps/{name}/sweep.nc"]
    if len(SWEEP_DEFINITIONS[name]["vary"]) == 2:
        outputs += [
            f"results/sweeps/{name}/figures/{quantity}.png"
            for quantity in sweep_figures(name)
        ]
    return outputs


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
