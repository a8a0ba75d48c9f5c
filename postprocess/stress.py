"""The stability map: the points of each map (a sweep over two entries of a stressed case)
by how they ended, in one dataset with a figure per map and a text summary.

Each map ``<name>`` contributes ``<name>_outcome`` (a CF flag variable: 0 finished,
1 newton failed, 2 non-finite, 3 mesh inverted, 4 time limit, 5 ended early, 6 no output,
the flags of outcomes.py's table; flags of this dataset, not the solver's exit codes),
``<name>_outcome_detail`` (the solver's message) and ``<name>_end_time`` [s], over the
dimensions ``<name>_<entry>`` (the map's two entries, with their units)."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402

from .figures import PLOT_STYLE, _label, _save  # noqa: E402
from .solver_output import SolverOutputError  # noqa: E402
from .outcomes import flagged  # noqa: E402
from .timeseries import CONVENTIONS, write_dataset  # noqa: E402

# stress.nc's flag values: outcomes.py's, finished 0 to no output 6
CATEGORIES = flagged()
COLOURS = ("#4daf4a", "#e41a1c", "#984ea3", "#ff7f00", "#377eb8", "#a65628", "#999999")


def stress_dataset(maps: dict[str, str | Path]) -> xr.Dataset:
    """The maps' sweep datasets (name -> sweep.nc) as one dataset."""
    out = xr.Dataset()
    for name, path in maps.items():
        path = Path(path)
        if not path.is_file():
            raise SolverOutputError(f"{path}: no sweep dataset for the map {name!r}")
        with xr.open_dataset(path) as ds:
            swept = ds.attrs.get("swept_parameters", "").split()
            if len(swept) != 2 or "outcome" not in ds:
                raise SolverOutputError(f"{path}: not a sweep over two entries with outcomes")
            rename = {p: f"{name}_{p}" for p in swept}
            part = ds[["outcome", "outcome_detail", "end_time"]].load().rename(rename)
        unknown = set(np.unique(part.outcome.values)) - set(CATEGORIES)
        if unknown:
            raise SolverOutputError(f"{path}: unknown outcomes {sorted(unknown)}")
        codes = np.vectorize(CATEGORIES.index)(part.outcome.values).astype(np.int8)
        out[f"{name}_outcome"] = (part.outcome.dims, codes, {
            "long_name": f"how each point of the map {name} ended",
            "flag_values": np.arange(len(CATEGORIES), dtype=np.int8),
            "flag_meanings": " ".join(c.replace(" ", "_").replace("-", "_") for c in CATEGORIES)})
        out[f"{name}_outcome_detail"] = part.outcome_detail
        out[f"{name}_end_time"] = part.end_time
        for p in swept:
            out = out.assign_coords({f"{name}_{p}": part[f"{name}_{p}"]})
    now = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    out.attrs = {"Conventions": CONVENTIONS, "title": "Aortic dissection FSI stability map",
                 "history": f"{now}: python -m postprocess stress ({len(maps)} maps)",
                 "maps": " ".join(maps)}
    return out


def outcomes(ds: xr.Dataset, name: str) -> xr.DataArray:
    """The map's outcomes as their names."""
    codes = ds[f"{name}_outcome"]
    return xr.DataArray(np.array(CATEGORIES, dtype=object)[codes.values], dims=codes.dims,
                        coords=codes.coords)


def stress_figure(ds: xr.Dataset, name: str, output: str | Path) -> list[Path]:
    """The map as a grid of its two entries, each point coloured by how it ended and
    labelled with the simulated time it reached."""
    codes = ds[f"{name}_outcome"]
    y, x = codes.dims
    cmap = ListedColormap(COLOURS)
    norm = BoundaryNorm(np.arange(len(CATEGORIES) + 1) - 0.5, cmap.N)
    with plt.rc_context(PLOT_STYLE):
        fig, ax = plt.subplots(constrained_layout=True)
        mesh = ax.pcolormesh(np.arange(ds.sizes[x] + 1), np.arange(ds.sizes[y] + 1),
                             codes.transpose(y, x).values, cmap=cmap, norm=norm)
        ax.set_xticks(np.arange(ds.sizes[x]) + 0.5, [f"{v:g}" for v in ds[x].values])
        ax.set_yticks(np.arange(ds.sizes[y]) + 0.5, [f"{v:g}" for v in ds[y].values])
        ax.set_xlabel(_label(ds[x]))
        ax.set_ylabel(_label(ds[y]))
        end = ds[f"{name}_end_time"].transpose(y, x).values
        names = outcomes(ds, name).transpose(y, x).values
        for j in range(end.shape[0]):
            for i in range(end.shape[1]):
                reached = "" if np.isnan(end[j, i]) else f"\nt = {end[j, i]:.3g} s"
                ax.text(i + 0.5, j + 0.5, f"{names[j, i]}{reached}", ha="center",
                        va="center", fontsize=8)
        bar = fig.colorbar(mesh, ax=ax, ticks=np.arange(len(CATEGORIES)))
        bar.ax.set_yticklabels(CATEGORIES)
        ax.set_title(f"stability map {name}: how each run ended, and the time it reached")
        return _save(fig, output)


def stress_summary(ds: xr.Dataset) -> str:
    """Per map: how many points ended how, then every point that did not finish."""
    lines = []
    for name in ds.attrs["maps"].split():
        names = outcomes(ds, name)
        counts = {c: int((names == c).sum()) for c in CATEGORIES if (names == c).any()}
        lines.append(f"map {name}: " + ", ".join(f"{n} {c}" for c, n in counts.items()))
        detail = ds[f"{name}_outcome_detail"]
        for index in zip(*np.nonzero(names.values != "finished")):
            where = ", ".join(f"{d[len(name) + 1:]} = {float(ds[d].values[k]):g}"
                              for d, k in zip(names.dims, index))
            lines.append(f"  {where}: {names.values[index]}  {detail.values[index]}".rstrip())
    return "\n".join(lines) + "\n"


def unfinished_where_required(ds: xr.Dataset,
                               required: list[tuple[str, str, float]]) -> list[str]:
    """Each point that did not finish although a requirement (map, entry, least value: every
    point of the map whose entry is at least that must finish) covers it; the entry as
    its last dotted part (youngs_modulus), the map's dimension's name."""
    missed = []
    for name, entry, least in required:
        dim = f"{name}_{entry.split('.')[-1]}"
        if f"{name}_outcome" not in ds or dim not in ds[f"{name}_outcome"].dims:
            raise SolverOutputError(f"must finish: the map {name!r} has no entry {entry!r}")
        names = outcomes(ds, name)
        inside = names.where(ds[dim] >= least * (1 - 1e-12))
        for index in zip(*np.nonzero((inside.values != "finished") & (inside.notnull().values))):
            where = ", ".join(f"{d[len(name) + 1:]} = {float(ds[d].values[k]):g}"
                              for d, k in zip(names.dims, index))
            missed.append(f"{name}: {where} ended as {names.values[index]} "
                          f"(every point with {entry} >= {least:g} must finish)")
    return missed


def write_stress(maps: dict[str, str | Path], folder: str | Path,
                 required: list[tuple[str, str, float]] = ()) -> tuple[list[Path], list[str]]:
    """stress.nc, figures/<map>.png and .pdf in ``folder``; prints the summary. Also the
    points that a requirement says must finish and did not (unfinished_where_required)."""
    folder = Path(folder)
    ds = stress_dataset(maps)
    paths = [write_dataset(ds, folder / "stress.nc")]
    for name in maps:
        paths += stress_figure(ds, name, folder / "figures" / name)
    print(stress_summary(ds), end="")
    return paths, unfinished_where_required(ds, list(required))
