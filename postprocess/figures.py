"""Figures: fields on the domain (pyvista, off-screen), time series and sweeps
(matplotlib). Sizes, fonts and colour limits are fixed or given, so the same data make
the same picture."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402
import pyvista as pv  # noqa: E402
import xarray as xr  # noqa: E402

from . import fields  # noqa: E402

pv.OFF_SCREEN = True
WINDOW = (1600, 700)  # pixels of one field panel
PLOT_STYLE = {"figure.figsize": (10, 7), "figure.dpi": 120, "font.size": 10,
              "font.family": "DejaVu Sans", "savefig.dpi": 120}

FIELD_LABELS = {
    "pressure": ("pressure [Pa]", "coolwarm"),
    "velocity_magnitude": ("velocity magnitude [m/s]", "viridis"),
    "J": ("det F [1]", "magma"),
}


class FigureError(ValueError):
    """A figure cannot be made from what is there (for example no snapshot at a time)."""


def snapshot_at(folder: str | Path, time: float, tolerance: float = 1e-9):
    """The snapshot written at ``time`` (s), or a FigureError listing those there are."""
    from .solver_output import read_snapshots

    snapshots = read_snapshots(folder)
    for t, path in snapshots:
        if abs(t - time) <= tolerance * max(1.0, abs(time)):
            return path
    have = ", ".join(f"{t:g}" for t, _ in snapshots) or "none"
    raise FigureError(f"{folder}: no snapshot at t = {time:g} s (snapshots at: {have} s)")


def _save_plotter(plotter: pv.Plotter, output: str | Path) -> list[Path]:
    """The picture as PNG and as PDF (vector graphics) beside it; the plotter closed."""
    output = Path(output).with_suffix(".png")
    output.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(output))
    plotter.save_graphic(str(output.with_suffix(".pdf")))
    plotter.close()
    return [output, output.with_suffix(".pdf")]


def field_picture(snapshot: str | Path, output: str | Path, names=("pressure",),
                  deformed: bool = False, clims: dict | None = None, title: str = "") -> list[Path]:
    """One panel per field, fluid coloured by the field, solid in grey, on the reference
    or the deformed (x + u) configuration; PNG, and PDF with vector graphics. Colour
    limits are the data's range unless given in ``clims`` (field name -> (min, max))."""
    mesh = pv.read(snapshot)
    if deformed:
        mesh.points = mesh.points + fields.padded(np.asarray(mesh.point_data["displacement"]))
    mesh.point_data["velocity_magnitude"] = np.linalg.norm(np.asarray(mesh.point_data["velocity"]), axis=1)
    states = fields.cell_states(mesh)
    fluid_ids = np.flatnonzero(states != fields.SOLID)
    solid_ids = np.flatnonzero(states == fields.SOLID)
    plotter = pv.Plotter(off_screen=True, shape=(len(names), 1),
                         window_size=(WINDOW[0], WINDOW[1] * len(names)), border=False)
    for row, name in enumerate(names):
        label, cmap = FIELD_LABELS[name]
        plotter.subplot(row, 0)
        plotter.set_background("white")
        fluid = mesh.extract_cells(fluid_ids)
        values = np.asarray(fluid.point_data[name])
        clim = (clims or {}).get(name) or (float(values.min()), float(values.max()))
        if clim[0] == clim[1]:
            clim = (clim[0] - 1e-12, clim[1] + 1e-12)
        plotter.add_mesh(fluid, scalars=name, cmap=cmap, clim=clim,
                         scalar_bar_args={"title": label, "color": "black", "fmt": "%.3g",
                                          "title_font_size": 22, "label_font_size": 18,
                                          "n_labels": 5, "position_x": 0.2, "width": 0.6})
        if len(solid_ids):
            plotter.add_mesh(mesh.extract_cells(solid_ids), color="lightgrey")
        if title and row == 0:
            plotter.add_text(title, position="upper_edge", font_size=14, color="black")
        plotter.view_xy()
        plotter.camera.zoom(1.0)
    return _save_plotter(plotter, output)


def slices_figure(folder: str | Path, output: str | Path, time: float | None = None,
                  z_section: float | None = None) -> list[Path]:
    """A 3D snapshot (a tube along z) in three panels, on the deformed configuration: the
    longitudinal section y = 0 coloured by the velocity magnitude, the cross-section at
    z_section [m] (default: half way along) by the pressure, and the wall's surface (the
    cells that are solid at that time) by the displacement magnitude. PNG and PDF. The
    snapshot is that at ``time`` [s], by default the last one."""
    from .solver_output import read_snapshots

    snapshots = read_snapshots(folder)
    if not snapshots:
        raise FigureError(f"{folder}: no snapshots (Output/Output times)")
    path = snapshot_at(folder, time) if time is not None else snapshots[-1][1]
    t = time if time is not None else snapshots[-1][0]
    mesh = pv.read(path)
    if mesh.bounds[5] - mesh.bounds[4] <= 0:
        raise FigureError(f"{path}: not a 3D snapshot (slices are for the tube)")
    u = np.asarray(mesh.point_data["displacement"])
    mesh.points = mesh.points + u
    mesh.point_data["velocity_magnitude"] = np.linalg.norm(np.asarray(mesh.point_data["velocity"]), axis=1)
    mesh.point_data["displacement_magnitude"] = np.linalg.norm(u, axis=1)
    states = fields.cell_states(mesh)
    fluid = mesh.extract_cells(np.flatnonzero(states != fields.SOLID))
    solid = mesh.extract_cells(np.flatnonzero(states == fields.SOLID))
    z0, z1 = mesh.bounds[4], mesh.bounds[5]
    z_section = 0.5 * (z0 + z1) if z_section is None else z_section
    if not z0 <= z_section <= z1:
        raise FigureError(f"z_section = {z_section:g} m lies outside the tube, z in "
                          f"[{z0:g}, {z1:g}] m")
    bar = {"color": "black", "fmt": "%.3g", "title_font_size": 20, "label_font_size": 16,
           "n_labels": 4, "position_x": 0.15, "width": 0.7}
    plotter = pv.Plotter(off_screen=True, shape=(1, 3), window_size=(1800, 700), border=False)

    def panel(column, mesh_part, name, label, cmap, view, text):
        plotter.subplot(0, column)
        plotter.set_background("white")
        values = np.asarray(mesh_part.point_data[name])
        clim = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
        if clim[0] == clim[1]:
            clim = (clim[0] - 1e-12, clim[1] + 1e-12)
        plotter.add_mesh(mesh_part, scalars=name, cmap=cmap, clim=clim,
                         scalar_bar_args={**bar, "title": label})
        plotter.add_text(text, position="upper_edge", font_size=11, color="black")
        view()

    section = fluid.slice(normal="y", origin=(0.0, 0.0, 0.0))
    wall_section = solid.slice(normal="y", origin=(0.0, 0.0, 0.0))
    panel(0, section, "velocity_magnitude", "velocity magnitude [m/s]", "viridis",
          plotter.view_xz, f"section y = 0, t = {t:g} s (wall grey)")
    if wall_section.n_points:
        plotter.add_mesh(wall_section, color="lightgrey")
    cross = fluid.slice(normal="z", origin=(0.0, 0.0, z_section))
    panel(1, cross, "pressure", "pressure [Pa]", "coolwarm", plotter.view_xy,
          f"cross-section z = {z_section * 1e3:g} mm (wall grey)")
    wall_cross = solid.slice(normal="z", origin=(0.0, 0.0, z_section))
    if wall_cross.n_points:
        plotter.add_mesh(wall_cross, color="lightgrey")
    surface = solid.extract_surface(algorithm="dataset_surface")
    panel(2, surface, "displacement_magnitude", "displacement magnitude [m]", "magma",
          plotter.view_isometric, "the wall's surface (solid cells)")
    return _save_plotter(plotter, output)


def cell_values(mesh: pv.UnstructuredGrid, name: str) -> np.ndarray:
    """A cell-wise array of a snapshot (cell_state, material_id) per VTK cell. deal.II
    writes it as point data constant on each cell's patch, so the patch average is the
    cell's value exactly; cell data is read as it is."""
    if name in mesh.cell_data:
        return np.asarray(mesh.cell_data[name])
    if name not in mesh.point_data:
        raise FigureError(f"the snapshot has no {name}")
    single = pv.UnstructuredGrid(mesh)  # a shallow copy with that array alone
    single.point_data.clear()
    single.point_data[name] = np.asarray(mesh.point_data[name])
    averaged = single.point_data_to_cell_data(pass_point_data=False)
    return np.asarray(averaged.cell_data[name])


def flap_cells(mesh: pv.UnstructuredGrid) -> np.ndarray:
    """The VTK cells of a snapshot that are the flap: solid cells (cell_state 1) of the
    material flap, and of entry_tear, the part of the flap that may fail or be open,
    while it is solid (material ids from meshing/tags.json, as the mesh writes them and
    the solver's material_id array carries them)."""
    from meshing.tags import MATERIALS

    material = np.rint(cell_values(mesh, "material_id")).astype(int)
    solid = fields.cell_states(mesh) == fields.SOLID
    return np.flatnonzero(solid & np.isin(material, [MATERIALS["flap"],
                                                     MATERIALS["entry_tear"]]))


def bent_normals(points: np.ndarray, normal, bend) -> np.ndarray:
    """The flap's unit normal at each of ``points`` (reference coordinates [m]) of a
    vessel whose axis is an arc: ``bend`` = (centre [m], the arc's own axis [1]), the
    normal the direction from the arc's axis, with the sign of ``normal`` (the flap's
    normal at one section, into the false lumen). ``bend`` None: ``normal`` everywhere."""
    n = np.asarray(normal, dtype=float)
    if bend is None:
        return np.broadcast_to(n, np.shape(points)).copy()
    center, axis = (np.asarray(v, dtype=float) for v in bend)
    axis = axis / np.linalg.norm(axis)
    d = np.asarray(points, dtype=float) - center
    d -= np.outer(d @ axis, axis)
    d /= np.linalg.norm(d, axis=1)[:, None]
    return d if d.mean(axis=0) @ n >= 0 else -d


def flap_figure(folder: str | Path, output: str | Path, time: float,
                normal, bend=None) -> tuple[list[Path], float]:
    """The flap of a 3D snapshot (a septum, the tbad geometry) at ``time`` [s]: its solid
    cells drawn in 3D on the deformed configuration (x + u), coloured by u . n [mm], n
    the flap's unit normal [1] in reference coordinates, pointing into the false lumen
    (in a curved vessel, ``bend`` = (the arc's centre [m], its own axis [1]), the normal
    at each point, ``bent_normals``); the largest |u . n| over the flap's points and
    where it is (reference coordinates, mm) in the title. PNG and PDF. Returns the files
    and the signed u . n of largest magnitude [m]."""
    from .cycles import check_normal  # here, not at the top: cycles imports this module

    n = np.asarray(check_normal(normal))
    path = snapshot_at(folder, time)
    mesh = pv.read(path)
    if mesh.bounds[5] - mesh.bounds[4] <= 0:
        raise FigureError(f"{path}: not a 3D snapshot (the flap figure is for a septum)")
    ids = flap_cells(mesh)
    if not len(ids):
        raise FigureError(f"{path}: no solid cells of the flap (material flap) at "
                          f"t = {time:g} s")
    flap = mesh.extract_cells(ids)
    u = fields.padded(np.asarray(flap.point_data["displacement"]))  # m
    u_n = np.einsum("ij,ij->i", u, bent_normals(np.asarray(flap.points), n, bend))  # m
    k = int(np.argmax(np.abs(u_n)))
    largest, where = float(u_n[k]), 1e3 * np.asarray(flap.points[k])  # m; mm
    flap.point_data["u_n"] = 1e3 * u_n  # mm
    flap.points = np.asarray(flap.points) + u
    # deal.II writes every cell's patch with points of its own: merged, the surface is the
    # flap's outer one, not every cell's faces
    surface = flap.clean().extract_surface(algorithm="dataset_surface")
    bound = max(abs(largest) * 1e3, 1e-12)  # mm, a colour range symmetric about 0
    plotter = pv.Plotter(off_screen=True, window_size=(1400, 800), border=False)
    plotter.set_background("white")
    plotter.add_mesh(surface, scalars="u_n", cmap="coolwarm", clim=(-bound, bound),
                     show_edges=True, edge_color="grey", line_width=0.5,
                     ambient=0.45, diffuse=0.6, specular=0.0,  # colours close to the bar's
                     scalar_bar_args={"title": "u . n [mm]", "color": "black", "fmt": "%.3g",
                                      "title_font_size": 20, "label_font_size": 16,
                                      "n_labels": 5, "position_x": 0.2, "width": 0.6})
    # two lines of plain text: VTK's text renders neither a line break nor | as written
    plotter.add_text(f"the flap at t = {time:g} s, deformed; n = ({n[0]:.3g}, {n[1]:.3g}, "
                     f"{n[2]:.3g})" + (", turning with the arc" if bend is not None else ""),
                     position=(10, 760), font_size=12, color="black")
    plotter.add_text(f"largest magnitude of u . n: {largest * 1e3:.3g} mm at ({where[0]:.4g}, "
                     f"{where[1]:.4g}, {where[2]:.4g}) mm (reference)", position=(10, 728),
                     font_size=12, color="black")
    # seen from the false lumen's side (n), turned along the flap's width
    axis = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    width = np.cross(axis, n)
    width /= np.linalg.norm(width)
    plotter.view_vector(n + 0.6 * width + 0.4 * axis, viewup=width)
    plotter.reset_camera()
    return _save_plotter(plotter, output), largest


def paper_figures(folder: str | Path, out_dir: str | Path, fig1_time: float = 0.7,
                  fig2_time: float = 0.9, clims: dict | None = None) -> list[Path]:
    """The paper's Fig. 1 (pressure at 0.7 s) and Fig. 2 (pressure and velocity magnitude
    on the deformed domain at 0.9 s), PNG and PDF."""
    out_dir = Path(out_dir)
    fig1 = snapshot_at(folder, fig1_time)
    fig2 = snapshot_at(folder, fig2_time)
    return [
        *field_picture(fig1, out_dir / "fig1_pressure.png", ("pressure",), deformed=False,
                       clims=clims, title=f"pressure, t = {fig1_time:g} s"),
        *field_picture(fig2, out_dir / "fig2_pressure_velocity_deformed.png",
                       ("pressure", "velocity_magnitude"), deformed=True, clims=clims,
                       title=f"deformed configuration, t = {fig2_time:g} s"),
    ]


def _label(da: xr.DataArray) -> str:
    return f"{da.attrs.get('long_name', da.name)} [{da.attrs.get('units', '?')}]"


def timeseries_figure(dataset: str | Path | xr.Dataset, output: str | Path) -> list[Path]:
    """Pressure (extremes and at probes), maximum velocity, min det F and converted cells
    over time; PNG and PDF."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    with plt.rc_context(PLOT_STYLE):
        fig, axes = plt.subplots(2, 2, sharex=True, constrained_layout=True)
        ax = axes[0, 0]
        for name in ("p_max", "p_min"):
            if name in ds:
                ax.plot(ds.time, ds[name], label=ds[name].attrs["long_name"])
        if "snapshot_probe_pressure" in ds:
            for k in ds.probe.values:
                ax.plot(ds.snapshot_time, ds.snapshot_probe_pressure.sel(probe=k), "o",
                        label=f"probe {k}")
        ax.set_ylabel("pressure [Pa]")
        ax.legend(fontsize=8)
        ax = axes[0, 1]
        if "v_max" in ds:
            ax.plot(ds.time, ds.v_max)
            ax.set_ylabel(_label(ds.v_max))
        ax = axes[1, 0]
        for name in ("min_J_fluid", "min_J_solid", "min_J_converted"):
            if name in ds:
                part = name.replace("min_J_", "")
                label = "fluid (converted included)" if part == "fluid" else part
                ax.plot(ds.time, ds[name], label=label)
        ax.set_ylabel("min det F [1]")
        ax.legend(fontsize=8)
        ax = axes[1, 1]
        if "converted_cells" in ds:
            ax.step(ds.time, ds.converted_cells, where="post")
        elif "converted_cells_from_snapshot" in ds:
            ax.plot(ds.snapshot_time, ds.converted_cells_from_snapshot, "o-")
        ax.set_ylabel("converted cells [1]")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # a count of cells
        for ax in axes[1]:
            ax.set_xlabel("time [s]")
        return _save(fig, output)


def front_figure(dataset: str | Path | xr.Dataset, output: str | Path) -> list[Path]:
    """The tear's front over time (a case with failure criteria): its position and the torn
    length, its speed, and the largest failure index of the intact cells with the
    pressure at the probes; PNG and PDF."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    if "front_position" not in ds:
        raise FigureError(f"{dataset}: the time series has no front (front_position): the "
                          f"case has no rupture")
    with plt.rc_context(PLOT_STYLE):
        fig, axes = plt.subplots(3, 1, sharex=True, constrained_layout=True,
                                 figsize=(6.4, 7.2))
        ax = axes[0]
        ax.step(ds.time, 1e3 * ds.front_position, where="post", label="front")
        ax.step(ds.time, 1e3 * ds.converted_length, where="post", label="torn length")
        ax.set_ylabel("[mm]")
        ax.legend(fontsize=8)
        ax = axes[1]
        ax.step(ds.time, 1e3 * ds.front_speed, where="pre")
        ax.set_ylabel("front speed [mm/s]")
        ax = axes[2]
        if "front_failure_index" in ds:
            ax.plot(ds.time, ds.front_failure_index, color="k", label="failure index")
            if "front_damage" in ds:
                ax.plot(ds.time, ds.front_damage, color="k", ls="--", label="damage")
            ax.axhline(1.0, color="k", lw=0.6, ls=":")
            ax.set_ylabel("at the front [1]")
            ax.legend(fontsize=8, loc="upper left")
        if "probe_pressure" in ds:
            from .cycles import MMHG  # here, not at the top: cycles imports this module

            twin = ax.twinx()
            for k in ds.probe.values:
                twin.plot(ds.time, ds.probe_pressure.sel(probe=k) / MMHG, lw=0.8,
                          label=f"probe {k}")
            twin.set_ylabel("pressure [mmHg]")
            twin.legend(fontsize=8, loc="lower right")
        ax.set_xlabel("time [s]")
        return _save(fig, output)


def sweep_figure(dataset: str | Path | xr.Dataset, quantity: str, output: str | Path,
                 reduce: str = "last", probe: int | None = None,
                 minus_probe: int | None = None, since: float | None = None) -> list[Path]:
    """``quantity`` over the two swept parameters as a heat map (reduced over time by
    'last' value, 'max', 'min', 'mean' or 'rms', the root mean square over the time
    steps; from ``since`` [s] on if given), at probe ``probe`` for a quantity per probe
    (minus its value at ``minus_probe``: a difference between two probes); failed cases
    are hatched."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    da = ds[quantity]

    def at(k: int) -> tuple[xr.DataArray, str]:
        if "probe" not in da.dims:
            raise FigureError(f"{quantity} is not a quantity per probe")
        if k not in ds.probe.values:
            raise FigureError(f"{quantity}: no probe {k} (there are {ds.sizes['probe']})")
        where = ", ".join(f"{float(ds[c].sel(probe=k)):g}" for c in ("probe_x", "probe_y")
                          if c in ds.coords)
        return da.sel(probe=k, drop=True), f"{k} ({where}) m"

    if probe is not None:
        value, where = at(probe)
        name = f"{da.attrs.get('long_name', quantity)} {where}"
        if minus_probe is not None:
            other, other_where = at(minus_probe)
            value = value - other
            name += f" minus at probe {other_where}"
        value.attrs = {**da.attrs, "long_name": name}
        da = value
    elif "probe" in da.dims:
        raise FigureError(f"{quantity} is a quantity per probe: say which (--probe)")
    elif minus_probe is not None:
        raise FigureError("--minus-probe needs --probe")
    time_dim = "time" if "time" in da.dims else "snapshot_time"
    if since is not None:
        attrs = da.attrs
        da = da.where(da[time_dim] >= since - 1e-9, drop=True)
        if da.sizes[time_dim] == 0:
            raise FigureError(f"{quantity}: no time from {since:g} s on")
        da.attrs = {**attrs, "long_name": f"{attrs.get('long_name', quantity)}, t >= {since:g} s"}
    if reduce == "last":
        # The last finite value: a case that ended early shows where it stopped.
        reduced = da.isel({time_dim: da.notnull().cumsum(time_dim).argmax(time_dim)})
    elif reduce == "rms":
        reduced = np.sqrt((da ** 2).mean(time_dim))
    else:
        reduced = getattr(da, reduce)(time_dim)  # max, min, mean
    swept = [d for d in reduced.dims]
    if len(swept) != 2:
        raise FigureError(f"sweep figure needs two swept parameters, {quantity} has {swept}")
    y, x = swept
    with plt.rc_context(PLOT_STYLE):
        fig, ax = plt.subplots(constrained_layout=True)
        mesh = ax.pcolormesh(np.arange(ds.sizes[x] + 1), np.arange(ds.sizes[y] + 1),
                             reduced.transpose(y, x).values, shading="flat", cmap="viridis")
        ax.set_xticks(np.arange(ds.sizes[x]) + 0.5, [f"{v:g}" for v in ds[x].values])
        ax.set_yticks(np.arange(ds.sizes[y]) + 0.5, [f"{v:g}" for v in ds[y].values])
        ax.set_xlabel(_label(ds[x]))
        ax.set_ylabel(_label(ds[y]))
        if "status" in ds:
            status = ds.status.transpose(y, x).values
            for j in range(status.shape[0]):
                for i in range(status.shape[1]):
                    if status[j, i] != "finished":
                        ax.add_patch(plt.Rectangle((i, j), 1, 1, fill=False, hatch="xx",
                                                   edgecolor="red"))
                        ax.text(i + 0.5, j + 0.5, str(status[j, i]), ha="center", va="center",
                                color="red")
        fig.colorbar(mesh, ax=ax, label=f"{reduce} of {_label(da)}")
        return _save(fig, output)


def _save(fig, output: str | Path) -> list[Path]:
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    paths = [output.with_suffix(".png"), output.with_suffix(".pdf")]
    for path in paths:
        fig.savefig(path, metadata={"CreationDate": None} if path.suffix == ".pdf" else None)
    plt.close(fig)
    return paths
