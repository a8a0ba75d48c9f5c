"""One case's netCDF time series (CF conventions): what the solver's table has, taken
from it, and what needs the fields, computed from the snapshots."""

from __future__ import annotations

import datetime as _dt
import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr

from . import fields
from .columns import describe
from .solver_output import (PARAMETERS, PVD, TABLE, SolverOutputError, case_files,
                            read_parameters, read_snapshots, read_table)

CONVENTIONS = "CF-1.10"
REFERENCE = ("Schussnig, Pacheco, Fries (2019), A concept for aortic dissection with "
             "fluid-structure-crack interaction, PAMM, doi:10.1002/pamm.201900100")

def long_name(column: str) -> str:
    """The long_name of a table column: what postprocess/columns.py, the table of the
    solver's columns, says of it; a column it does not know keeps its name."""
    return describe(column) or column.replace("_", " ")


SNAPSHOT_VARIABLES = {
    # name: (long_name, unit for dim 2, unit for dim 3)
    "pressure_max": ("maximum pressure over the fluid", "Pa", "Pa"),
    "pressure_min": ("minimum pressure over the fluid", "Pa", "Pa"),
    "pressure_mean": ("area (volume) average of the pressure over the fluid", "Pa", "Pa"),
    "velocity_magnitude_max": ("maximum velocity magnitude over the fluid", "m s-1", "m s-1"),
    "inlet_flow_rate": ("volume flux through the inlet", "m2 s-1", "m3 s-1"),
    "outlet_flow_rate": ("volume flux through the outlet", "m2 s-1", "m3 s-1"),
    "converted_cells_from_snapshot": ("number of converted cells in the snapshot", "1", "1"),
    "false_lumen_size_reference": ("false-lumen area (3D: volume), reference configuration",
                                   "m2", "m3"),
    "false_lumen_size_current": ("false-lumen area (3D: volume), current configuration",
                                 "m2", "m3"),
}
# The parts as the solver's table names them (fields.snapshot_quantities): fluid includes
# the converted cells.
_PARTS = {"fluid": "the fluid cells, converted cells included", "solid": "the solid cells",
          "converted": "the converted cells"}
for _part, _cells in _PARTS.items():
    SNAPSHOT_VARIABLES[f"det_F_min_{_part}"] = (f"minimum of det F over {_cells}", "1", "1")
    for _q in fields.PERCENTILES:
        SNAPSHOT_VARIABLES[f"det_F_p{_q:g}_{_part}"] = (
            f"{_q:g}{'st' if _q == 1 else 'th'} percentile of det F over the nodes of {_cells}",
            "1", "1")

_PROBE_COLUMN = re.compile(r"^probe(?P<k>\d+)_(?P<quantity>.+)$")


def _attr_name(path: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", path).strip("_").lower()


def _number(value: str) -> float | None:
    try:
        return float(value)
    except ValueError:
        return None


def _probe_points(params) -> np.ndarray:
    entry = params.get("Output/Probe points")
    if entry is None or not entry.value.strip():
        return np.zeros((0, 2))
    return np.array([[float(c) for c in p.split(",")] for p in entry.value.split(";") if p.strip()])


def _solver_commit(folder: Path) -> str:
    """The project commit the run was made with: from the workflow's provenance.json
    beside the solver's folder when there is one, else the commit of this checkout."""
    for candidate in (folder / "provenance.json", folder.parent / "provenance.json"):
        if candidate.is_file():
            commit = json.loads(candidate.read_text()).get("project_commit", "unknown")
            return f"{commit} (at run time)"
    try:
        run = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True,
                             text=True, cwd=Path(__file__).parent, timeout=10)
        return f"{run.stdout.strip() or 'unknown'} (at post-processing time)"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def case_dataset(folder: str | Path, title: str | None = None) -> xr.Dataset:
    """The time series of the finished case in ``folder``."""
    folder = case_files(folder)
    columns, data = read_table(folder / TABLE)
    params = read_parameters(folder / PARAMETERS)
    snapshots = read_snapshots(folder)
    probes = _probe_points(params)
    dim = probes.shape[1] if len(probes) else _dimension(snapshots)

    # Simulated time since the start of the run: a duration, not a date, so no CF
    # standard_name "time" (which needs "<unit> since <epoch>").
    time = xr.Variable("time", data[:, 0], {"units": "s",
                                             "long_name": "simulated time since the start"})
    ds = xr.Dataset(coords={"time": time})
    probe_columns: dict[str, dict[int, tuple[np.ndarray, str]]] = {}
    for column, values in zip(columns[1:], data.T[1:]):
        match = _PROBE_COLUMN.match(column.name)
        if match:
            probe_columns.setdefault(match["quantity"], {})[int(match["k"])] = (values, column.cf_unit)
            continue
        ds[column.name] = ("time", values, {
            "units": column.cf_unit,
            "long_name": long_name(column.name)})
    if "front_position" in ds:
        ds["front_speed"] = ("time", front_speed(ds.time.values, ds.front_position.values), {
            "units": "m s-1",
            "long_name": "speed of the tear's front: its advance over the time since its last "
                         "advance (NaN before the first and after the last)"})
    if len(probes):
        ds = ds.assign_coords(probe=("probe", np.arange(len(probes)),
                                     {"long_name": "probe index", "units": "1"}))
        for d, axis in enumerate("xyz"[:probes.shape[1]]):
            ds = ds.assign_coords({f"probe_{axis}": ("probe", probes[:, d], {
                "units": "m", "long_name": f"{axis} of the probe in the reference configuration"})})
    for quantity, per_probe in probe_columns.items():
        if sorted(per_probe) != list(range(len(probes))):
            raise SolverOutputError(f"{folder / TABLE}: probe columns for {quantity} do not match "
                                    f"the {len(probes)} probe points of {PARAMETERS}")
        values = np.stack([per_probe[k][0] for k in range(len(probes))], axis=0)
        # the column table's meaning of the kind of column (probe0_ux: its displacement)
        meaning = describe(f"probe0_{quantity}")
        ds[f"probe_{quantity}"] = (("probe", "time"), values, {
            "units": per_probe[0][1],
            "long_name": meaning or f"{quantity.replace('_', ' ')} at the probe"})

    if snapshots:
        degree = params.get("Finite elements/Polynomial degree")
        subdivisions = int(degree.value) if degree is not None else 1
        ds = _add_snapshot_quantities(ds, snapshots, dim, probes, subdivisions)

    ds.attrs = _global_attributes(folder, params, title)
    return ds


def front_speed(time: np.ndarray, front_position: np.ndarray) -> np.ndarray:
    """The front's speed [m/s] from its position [m] over time [s]. A front that moves by
    cell conversion jumps a cell at a time, so its speed is the jump over the time since
    the previous jump, given to every step of that interval; NaN where no jump bounds an
    interval (before the second position, after the last jump)."""
    speed = np.full(time.shape, np.nan)
    known = np.isfinite(front_position)
    jumps = [i for i in range(1, len(time))
             if known[i] and (not known[i - 1] or front_position[i] > front_position[i - 1])]
    start = int(np.argmax(known)) if known.any() else None
    for i in jumps:
        if start is None or i == start:
            continue
        speed[start + 1:i + 1] = ((front_position[i] - front_position[start])
                                  / (time[i] - time[start]))
        start = i
    return speed


def _dimension(snapshots) -> int:
    if not snapshots:
        return 2
    import pyvista as pv

    bounds = pv.read(snapshots[0][1]).bounds
    return 3 if bounds[5] - bounds[4] > 0 else 2


def _add_snapshot_quantities(ds, snapshots, dim, probes, subdivisions) -> xr.Dataset:
    times = np.array([t for t, _ in snapshots])
    ds = ds.assign_coords(snapshot_time=("snapshot_time", times, {
        "units": "s", "long_name": "simulated time of the snapshot since the start"}))
    rows = [fields.snapshot_quantities(path, dim, probes, subdivisions) for _, path in snapshots]
    for name, (long_name, unit2, unit3) in SNAPSHOT_VARIABLES.items():
        values = np.array([row.get(name, np.nan) for row in rows], dtype=float)
        ds[name] = ("snapshot_time", values, {"units": unit2 if dim == 2 else unit3,
                                              "long_name": long_name})
    if len(probes):
        ds["snapshot_probe_pressure"] = (
            ("probe", "snapshot_time"),
            np.array([r["probe_pressure"] for r in rows], dtype=float).T,
            {"units": "Pa", "long_name": "pressure at the probe"})
        ds["snapshot_probe_velocity_magnitude"] = (
            ("probe", "snapshot_time"),
            np.array([r["probe_velocity_magnitude"] for r in rows], dtype=float).T,
            {"units": "m s-1", "long_name": "velocity magnitude at the probe"})
    return ds


def _global_attributes(folder: Path, params, title: str | None) -> dict:
    now = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    attrs = {
        "Conventions": CONVENTIONS,
        # The workflow's layout is results/<case>/solver/: the case is the parent's name.
        "title": title or f"Aortic dissection FSI case "
                          f"{folder.parent.name if folder.name == 'solver' else folder.name}",
        "institution": "aortic-fsci project",
        "source": f"aortic_solver (deal.II monolithic ALE FSI), project commit {_solver_commit(folder)}",
        "history": f"{now}: python -m postprocess case {folder}",
        "references": REFERENCE,
        "comment": "Physical parameters of the run as attributes <subsection>_<entry>, "
                   "each with its unit in <subsection>_<entry>_units.",
    }
    for key, p in sorted(params.items()):
        value = _number(p.value)
        name = _attr_name(key)
        if value is not None and p.unit is not None:
            attrs[name] = value
            attrs[f"{name}_units"] = p.unit
        elif p.value:
            attrs[name] = p.value
    return attrs


def write_dataset(ds: xr.Dataset, output: str | Path) -> Path:
    """Compressed netCDF-4, written to a temporary name and renamed when complete."""
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.name}.partial-{os.getpid()}")
    encoding = {name: {"zlib": True, "complevel": 4} for name, da in ds.variables.items()
                if np.issubdtype(da.dtype, np.number)}
    for name in ds.coords:  # CF: coordinate variables carry no _FillValue
        encoding.setdefault(name, {})["_FillValue"] = None
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
        os.replace(tmp, output)
    finally:
        tmp.unlink(missing_ok=True)
    return output


def write_case(folder: str | Path, output: str | Path, title: str | None = None) -> Path:
    """Build and write one case's time series; nothing is written if the folder is bad."""
    return write_dataset(case_dataset(folder, title), output)


def run_summary(ds: xr.Dataset) -> str:
    """A few lines on how a run went: steps and wall time, Newton work, time-step cuts, the
    smallest det F and when, and the false lumen (what a user checks before the fields)."""
    t = ds["time"].values
    if t.size == 0:
        return "no time steps"

    def at(name: str, reduce) -> str:
        values = ds[name].values
        finite = np.isfinite(values)
        if not finite.any():
            return "-"
        k = int(np.flatnonzero(finite)[reduce(values[finite])])
        return f"{values[k]:.4g} at t = {t[k]:.4g} s"

    lines = [f"title            {ds.attrs.get('title', '')}".rstrip()]
    dt = np.diff(np.concatenate([[0.0], t]))
    lines.append(f"simulated        0 to {t[-1]:.6g} s in {t.size} steps (dt {np.median(dt):.3g} s)")
    if "wall_time" in ds:
        wall = ds["wall_time"].values
        lines.append(f"wall time        {wall.sum():.1f} s ({wall.mean():.3g} s per step, "
                     f"slowest {at('wall_time', np.argmax)})")
    if "newton_iterations" in ds:
        its = ds["newton_iterations"].values
        jac = f", {ds['jacobian_builds'].values.mean():.2g} Jacobians" if "jacobian_builds" in ds else ""
        lines.append(f"Newton           {its.mean():.2g} iterations per step{jac} "
                     f"(most: {at('newton_iterations', np.argmax)})")
    if "error_estimate" in ds:
        lines.append(f"adaptive steps   dt {dt.min():.3g} to {dt.max():.3g} s, "
                     f"{int(ds['rejected_steps'].values.sum())} rejected, largest error "
                     f"estimate {np.nanmax(ds['error_estimate'].values):.3g} of the tolerance")
    if "time_step_cuts" in ds:
        cuts = ds["time_step_cuts"].values
        lines.append(f"time-step cuts   {int(cuts.sum())} in {int((cuts > 0).sum())} steps")
    for part in ("fluid", "solid", "converted"):
        name = f"min_J_{part}"
        if name in ds:
            # fluid as the solver's table means it: every fluid cell, converted ones too
            note = " (converted cells included)" if part == "fluid" else ""
            lines.append(f"min det F {part:<9} {at(name, np.argmin)}{note}")
    if "converted_cells" in ds:
        n = ds["converted_cells"].values
        lines.append(f"converted cells  {int(n[0])} after the first step, {int(n[-1])} at the end")
    if "false_lumen_area_cur" in ds and "false_lumen_area_ref" in ds:
        ref, cur = ds["false_lumen_area_ref"].values, ds["false_lumen_area_cur"].values
        unit = ds["false_lumen_area_cur"].attrs.get("units", "")
        with np.errstate(invalid="ignore", divide="ignore"):
            change = np.where(ref > 0, cur / ref - 1.0, np.nan)
        lines.append(f"false lumen      {cur[-1]:.4g} {unit} at the end, reference {ref[-1]:.4g} "
                     f"{unit}; largest change {np.nanmax(np.abs(change)) * 100:.2g} %"
                     if np.isfinite(change).any() else "false lumen      none")
    return "\n".join(lines)
