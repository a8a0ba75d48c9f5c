"""The columns of the solver's per-step table (statistics.txt), in the order it writes them:
the one table of what each column is, its unit and when a run has it.

The solver writes the header (FSIProblem::table_header, solver/source/fsi_outputs.cc) and
this table says what it means: the netCDF time series takes its long_names from here
(timeseries.long_name), the manual's reference page lists it (docs/_ext/reference.py),
and tests/test_reference.py holds the two against each other (every name the solver's
header writes is here, and every name here is in the solver's header), so that a column
added on one side only fails a test instead of going undocumented.

A name may hold placeholders: ``{k}`` a probe's index (0, 1, ... in the order of
Output/Probe points), ``{axis}`` a component (x, y and in 3D z) and ``{boundary}`` a
Windkessel outlet's boundary, named after its mesh tag (outlet, layer_outlet_end).
"""

from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass(frozen=True)
class TableColumn:
    name: str  # as in the header, with placeholders
    unit_2d: str  # as the header writes it in 2D ("1" or "-": dimensionless)
    unit_3d: str  # and in 3D, where forces, areas, fluxes and energies are not per depth
    present: str  # which runs have the column
    long_name: str  # what it is; {k}, {axis}, {boundary} filled in per column

    @property
    def pattern(self) -> re.Pattern:
        """A concrete column name of this kind (probe1_uy for probe{k}_u{axis})."""
        text = re.escape(self.name)
        for placeholder, regex in (("k", r"(?P<k>\d+)"), ("axis", r"(?P<axis>[xyz])"),
                                   ("boundary", r"(?P<boundary>[A-Za-z0-9_]+?)")):
            text = text.replace(re.escape("{" + placeholder + "}"), regex)
        return re.compile(f"^{text}$")

    def unit(self, dim: int) -> str:
        return self.unit_2d if dim == 2 else self.unit_3d


ALWAYS = "every run"
PROBES = "one per probe point (Output/Probe points)"
RUPTURE = "with failure zones or failure criteria (Rupture/Failure zones, Rupture/Failure criteria)"

COLUMNS = (
    TableColumn("time", "s", "s", ALWAYS,
                "simulated time at the end of the step, since the start"),
    TableColumn("newton_iterations", "1", "1", ALWAYS,
                "Newton iterations of the time step"),
    TableColumn("jacobian_builds", "1", "1", ALWAYS,
                "Jacobian assemblies and factorisations of the time step"),
    TableColumn("residual_l2", "-", "-", ALWAYS,
                "l2 norm of the final nonlinear residual"),
    # The solver's meaning: fluid = every cell that obeys the fluid equations (the ALE
    # mesh quality of the whole fluid region), converted = those converted from solid.
    TableColumn("min_J_fluid", "1", "1", ALWAYS,
                "minimum of det F over the fluid cells, converted cells included"),
    TableColumn("min_J_solid", "1", "1", ALWAYS,
                "minimum of det F over the solid cells"),
    TableColumn("p_min", "Pa", "Pa", ALWAYS, "minimum pressure"),
    TableColumn("p_max", "Pa", "Pa", ALWAYS, "maximum pressure"),
    TableColumn("v_max", "m/s", "m/s", ALWAYS, "maximum velocity magnitude"),
    TableColumn("probe{k}_u{axis}", "m", "m", PROBES + ", per component",
                "displacement component {axis} at the probe (reference coordinates)"),
    # the pressure is pinned to 0 in a solid, so a probe in the wall reads 0
    TableColumn("probe{k}_pressure", "Pa", "Pa", PROBES,
                "pressure at the probe (0 in a solid)"),
    TableColumn("drag", "N/m", "N",
                "with force boundaries or materials (Output/Force boundaries, Output/Force "
                "materials)", "drag force on the force boundaries (x component)"),
    TableColumn("lift", "N/m", "N", "as drag",
                "lift force on the force boundaries (y component)"),
    TableColumn("time_step_cuts", "1", "1", ALWAYS, "time-step cuts needed for the step"),
    TableColumn("linear_iterations", "1", "1",
                "with the iterative solver (Linear solver/Solver = FGMRES)",
                "Krylov iterations of the step's Newton solves"),
    TableColumn("time_step", "s", "s", "with adaptive steps (Time/Adaptive)",
                "time step size"),
    TableColumn("error_estimate", "1", "1", "with adaptive steps (Time/Adaptive)",
                "estimated local error of the step over its tolerance (Time/Adaptive; at "
                "most 1 but at Time/Minimum time step, 0: the first step, not judged)"),
    TableColumn("rejected_steps", "1", "1", "with adaptive steps (Time/Adaptive)",
                "step sizes the error control rejected before this step"),
    TableColumn("converted_cells", "1", "1", RUPTURE,
                "number of cells converted from solid to fluid so far"),
    TableColumn("false_lumen_area_ref", "m^2", "m^3", RUPTURE,
                "false-lumen area (3D: volume), reference configuration"),
    TableColumn("false_lumen_area_cur", "m^2", "m^3", RUPTURE,
                "false-lumen area (3D: volume), current configuration"),
    TableColumn("min_J_converted", "1", "1", RUPTURE,
                "minimum of det F over the converted cells"),
    TableColumn("front_position", "m", "m", RUPTURE,
                "coordinate along the vessel's axis (Rupture/Vessel axis: x in the channel, z "
                "in the tube) of the furthest converted cell's centre (reference "
                "configuration): the tear's front"),
    TableColumn("converted_length", "m", "m", RUPTURE,
                "length along the vessel's axis covered by the converted cells (reference "
                "configuration): the torn length"),
    TableColumn("front_failure_index", "1", "1",
                "with failure criteria (Rupture/Failure criteria)",
                "largest failure measure over strength of the intact cells at the front "
                "(beside fluid, where the tear may grow; 1: failure)"),
    TableColumn("front_damage", "1", "1",
                "with failure criteria and Rupture/Damage time > 0",
                "largest damage of the intact cells at the front (1: failure)"),
    TableColumn("outlet_flow_{boundary}", "m^2/s", "m^3/s",
                "one set per Windkessel outlet (Boundary conditions/Windkessel)",
                "volume flux out through the Windkessel outlet {boundary} (2D: per unit depth)"),
    TableColumn("outlet_pressure_{boundary}", "Pa", "Pa", "as outlet_flow_{boundary}",
                "pressure p_out = P_c + R_p Q the Windkessel applies on the outlet {boundary}"),
    TableColumn("distal_pressure_{boundary}", "Pa", "Pa", "as outlet_flow_{boundary}",
                "distal (capacitor) pressure P_c of the Windkessel on the outlet {boundary}"),
    TableColumn("kinetic_energy", "J/m", "J", "with Output/Energy balance",
                "kinetic energy rho/2 |v|^2 of fluid (current configuration) and solid"),
    TableColumn("elastic_energy", "J/m", "J", "with Output/Energy balance",
                "elastic energy: the St. Venant-Kirchhoff strain energy, the foundation's and "
                "the support's springs"),
    TableColumn("dissipation_rate", "W/m", "W", "with Output/Energy balance",
                "dissipation rate: 2 mu eps:eps in the fluid, the wall's and the support's "
                "dashpots"),
    TableColumn("inlet_power", "W/m", "W", "with Output/Energy balance",
                "power put in through the Dirichlet-velocity boundaries, (sigma n) . v - "
                "rho/2 |v|^2 v . n"),
    TableColumn("outlet_power", "W/m", "W", "with Output/Energy balance",
                "the same through the do-nothing boundaries (< 0: out)"),
    TableColumn("wall_time", "s", "s", ALWAYS, "wall-clock time of the time step"),
)


def column_of(name: str) -> tuple[TableColumn, dict[str, str]] | None:
    """The table entry a concrete header name is of, and its placeholders' values (k,
    axis, boundary), or None for a name the table does not know. Names without
    placeholders first, so that outlet_pressure is never read as a Windkessel's."""
    ordered = sorted(COLUMNS, key=lambda c: "{" in c.name)
    for column in ordered:
        match = column.pattern.match(name)
        if match:
            return column, {key: value for key, value in match.groupdict().items()
                            if value is not None}
    return None


def describe(name: str) -> str | None:
    """The long_name of a concrete column name (probe0_pressure: pressure at probe 0), or
    None for a name the table does not know."""
    found = column_of(name)
    if found is None:
        return None
    column, values = found
    return column.long_name.format(**values)
