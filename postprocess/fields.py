"""Quantities that need the fields: computed from the solver's VTU snapshots with pyvista.

The snapshots hold the reference configuration (the displacement is a field on it), with
point data velocity [m/s], displacement [m], pressure [Pa], J = det F [1] and cell data
cell_state (0 fluid, 1 solid, 2 converted from solid to fluid) and material_id.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyvista as pv

FLUID, SOLID, CONVERTED = 0, 1, 2
PERCENTILES = (1.0, 5.0)  # low percentiles of det F reported, in %


def cell_states(mesh: pv.UnstructuredGrid) -> np.ndarray:
    """cell_state of each VTK cell. deal.II writes cell-wise data as point data that is
    constant on each cell's patch, so the patch average is the cell's value exactly."""
    if "cell_state" in mesh.cell_data:
        return np.rint(np.asarray(mesh.cell_data["cell_state"])).astype(int)
    averaged = mesh.point_data_to_cell_data(pass_point_data=False)
    return np.rint(np.asarray(averaged.cell_data["cell_state"])).astype(int)


def _cells(mesh: pv.UnstructuredGrid, wanted, states: np.ndarray):
    """The VTK cells whose state is one of ``wanted``, or None if there are none."""
    ids = np.flatnonzero(np.isin(states, wanted))
    return mesh.extract_cells(ids) if len(ids) else None


def _measure(mesh: pv.DataSet, dim: int) -> float:
    """Area (2D, m^2) or volume (3D, m^3) of all cells."""
    sizes = mesh.compute_cell_sizes(length=False, area=dim == 2, volume=dim == 3)
    return float(np.sum(sizes.cell_data["Area" if dim == 2 else "Volume"]))


def flow_rate(mesh: pv.UnstructuredGrid, dim: int, at_max: bool) -> float:
    """Flux of the velocity through the inlet (at_max False) or outlet end of the domain,
    the plane normal to the flow axis (x in 2D, z in 3D) at the domain's end, in m^2/s per
    unit depth (2D) or m^3/s (3D). The walls' ends there are fixed (v = 0), so the whole
    cross-section gives the lumen's flux."""
    axis = 0 if dim == 2 else 2
    bounds = mesh.bounds
    lo, hi = bounds[2 * axis], bounds[2 * axis + 1]
    inset = 1e-6 * (hi - lo)  # just inside, so that the plane cuts cells
    origin = list(mesh.center)
    origin[axis] = hi - inset if at_max else lo + inset
    normal = [0.0, 0.0, 0.0]
    normal[axis] = 1.0
    cut = mesh.slice(normal=normal, origin=origin)
    if cut.n_points == 0:
        return float("nan")
    cut.point_data["normal_velocity"] = np.asarray(cut.point_data["velocity"])[:, axis]
    integrated = cut.integrate_data()
    return float(np.asarray(integrated.point_data["normal_velocity"])[0])


def snapshot_quantities(path: str | Path, dim: int, probes: np.ndarray,
                        subdivisions: int = 1) -> dict[str, np.ndarray | float]:
    """Everything computed from one snapshot. The solver writes each cell as a patch of
    ``subdivisions``^dim VTK cells (its polynomial degree), so cell counts divide by that."""
    mesh = pv.read(path)
    states = cell_states(mesh)
    out: dict[str, np.ndarray | float] = {}
    fluid = _cells(mesh, [FLUID, CONVERTED], states)
    if fluid is not None:
        p = np.asarray(fluid.point_data["pressure"])
        out["pressure_max"] = float(p.max())
        out["pressure_min"] = float(p.min())
        integrated = fluid.integrate_data()
        measure = _measure(fluid, dim)
        out["pressure_mean"] = float(np.asarray(integrated.point_data["pressure"])[0]) / measure
        speed = np.linalg.norm(np.asarray(fluid.point_data["velocity"]), axis=1)
        out["velocity_magnitude_max"] = float(speed.max())
    # "fluid" as the solver's table means it (min_J_fluid): every cell that obeys the fluid
    # equations, converted cells included, i.e. the ALE mesh quality of the whole fluid
    # region; "converted" is those cells alone.
    for name, kinds in (("fluid", [FLUID, CONVERTED]), ("solid", [SOLID]),
                        ("converted", [CONVERTED])):
        part = _cells(mesh, kinds, states)
        if part is None:
            out[f"det_F_min_{name}"] = np.nan
            for q in PERCENTILES:
                out[f"det_F_p{q:g}_{name}"] = np.nan
            continue
        J = np.asarray(part.point_data["J"])
        out[f"det_F_min_{name}"] = float(J.min())
        for q in PERCENTILES:
            out[f"det_F_p{q:g}_{name}"] = float(np.percentile(J, q))
    converted = _cells(mesh, [CONVERTED], states)
    out["converted_cells_from_snapshot"] = (
        0 if converted is None else converted.n_cells // subdivisions**dim)
    if converted is None:
        out["false_lumen_size_reference"] = 0.0
        out["false_lumen_size_current"] = 0.0
    else:
        out["false_lumen_size_reference"] = _measure(converted, dim)
        moved = converted.copy()
        moved.points = moved.points + padded(np.asarray(converted.point_data["displacement"]))
        out["false_lumen_size_current"] = _measure(moved, dim)
    out["inlet_flow_rate"] = flow_rate(mesh, dim, at_max=False)
    out["outlet_flow_rate"] = flow_rate(mesh, dim, at_max=True)
    if len(probes):
        points = pv.PolyData(padded(probes))
        sampled = points.sample(mesh)
        valid = np.asarray(sampled.point_data["vtkValidPointMask"]).astype(bool)
        p = np.where(valid, np.asarray(sampled.point_data["pressure"]), np.nan)
        v = np.linalg.norm(np.asarray(sampled.point_data["velocity"]), axis=1)
        out["probe_pressure"] = p
        out["probe_velocity_magnitude"] = np.where(valid, v, np.nan)
    return out


def padded(x: np.ndarray) -> np.ndarray:
    """Points or vectors with 3 components, as VTK stores them."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    if x.shape[1] == 3:
        return x
    return np.hstack([x, np.zeros((len(x), 3 - x.shape[1]))])
