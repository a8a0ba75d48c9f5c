"""Many cases in one dataset: the swept parameters become dimensions (with coordinates and
units), time the last one. Cases that ended early are NaN after their end, cases that
produced nothing are NaN throughout; each case has a ``status`` and an ``end_time``, so
nothing is dropped silently or padded with zeros."""

from __future__ import annotations

import datetime as _dt
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .outcomes import by_kind, flagged
from .solver_output import SolverOutputError
from .timeseries import CONVENTIONS, case_dataset, write_dataset

# by_kind: endings of outcomes.py's table, so that a name changed there fails at import
FINISHED, ENDED_EARLY, NO_OUTPUT = (by_kind(k).kind for k in ("finished", "ended early",
                                                              "no output"))
# How a run ended, as the workflow's solve step records it in status.txt beside the table
# (workflow/scripts/run_solver.sh) from the solver's exit code, then the solver's words:
# the endings of outcomes.py that are a sweep's result and have an exit code (finished,
# newton failed, non-finite, mesh inverted, time limit), in the order of their flags. Any
# other ending (bad input, error, interrupted) fails the job and is no point of a sweep:
# its record is in the case's failed/ folder.
OUTCOMES = tuple(k for k in flagged() if by_kind(k).codes)
STATUS_FILE = "status.txt"


@dataclass(frozen=True)
class SweptParameter:
    name: str
    units: str
    long_name: str


@dataclass(frozen=True)
class SweepCase:
    folder: Path  # the solver's output folder of this case
    values: dict[str, float]  # swept parameter name -> value


def case_status(ds: xr.Dataset) -> tuple[str, float]:
    """(status, end time in s) of a case's time series: finished when its table reaches
    the run's end time (or it is steady), else ended early."""
    end = float(ds.time.values[-1])
    if str(ds.attrs.get("time_steady", "false")).lower() == "true":
        return FINISHED, end
    target = ds.attrs.get("time_end_time")
    dt = ds.attrs.get("time_time_step", 0.0)
    if target is not None and end >= float(target) - 0.5 * float(dt):
        return FINISHED, end
    return ENDED_EARLY, end


def case_outcome(folder: Path, status: str) -> tuple[str, str]:
    """(outcome, the solver's words) of a case: from the status.txt its solve step wrote, or,
    without one (a folder not run by the workflow), the status its table shows."""
    path = Path(folder) / STATUS_FILE
    if path.is_file():
        kind, _, detail = path.read_text().strip().partition(": ")
        if kind in OUTCOMES:
            return kind, detail
    return status, ""


def sweep_dataset(parameters: list[SweptParameter], cases: list[SweepCase],
                  title: str = "Aortic dissection FSI sweep") -> xr.Dataset:
    names = [p.name for p in parameters]
    for case in cases:
        if set(case.values) != set(names):
            raise ValueError(f"{case.folder}: swept values {sorted(case.values)} do not match "
                             f"the sweep's parameters {names}")
    axes = {n: np.unique([c.values[n] for c in cases]) for n in names}
    datasets: dict[tuple, xr.Dataset | None] = {}
    folders: dict[tuple, Path] = {}
    for case in cases:
        key = tuple(case.values[n] for n in names)
        if key in datasets:
            raise ValueError(f"two cases at {dict(zip(names, key))}")
        folders[key] = case.folder
        try:
            datasets[key] = case_dataset(case.folder)
        except SolverOutputError:
            datasets[key] = None  # the case failed before writing any step

    present = [d for d in datasets.values() if d is not None]
    if not present:
        raise SolverOutputError("no case of the sweep produced any output")
    template = present[0]
    time_dims = [d for d in ("time", "snapshot_time") if d in template.dims]
    times = {d: np.unique(np.concatenate([ds[d].values for ds in present if d in ds.dims]))
             for d in time_dims}
    shape = tuple(len(axes[n]) for n in names)

    coords = {n: (n, axes[n], {"units": p.units, "long_name": p.long_name})
              for n, p in zip(names, parameters)}
    for d in time_dims:
        coords[d] = (d, times[d], dict(template[d].attrs))
    for name, coord in template.coords.items():
        if name not in coords and not set(coord.dims) & set(time_dims):
            coords[name] = (coord.dims, coord.values, dict(coord.attrs))

    status = np.full(shape, NO_OUTPUT, dtype=object)
    outcome = np.full(shape, NO_OUTPUT, dtype=object)
    detail = np.full(shape, "", dtype=object)
    end_time = np.full(shape, np.nan)
    arrays = {}
    for var, da in template.data_vars.items():
        if not set(da.dims) & set(time_dims) or not np.issubdtype(da.dtype, np.number):
            continue
        arrays[var] = (da.dims, np.full(shape + tuple(
            len(times[d]) if d in times else template.sizes[d] for d in da.dims), np.nan),
            dict(da.attrs))
    for key, ds in datasets.items():
        index = tuple(int(np.searchsorted(axes[n], v)) for n, v in zip(names, key))
        outcome[index], detail[index] = case_outcome(folders[key], NO_OUTPUT if ds is None else
                                                     case_status(ds)[0])
        if ds is None:
            continue
        status[index], end_time[index] = case_status(ds)
        ds = ds.reindex({d: times[d] for d in time_dims if d in ds.dims})  # NaN after the end
        for var, (dims, values, _) in arrays.items():
            if var in ds:
                values[index] = ds[var].transpose(*dims).values

    out = xr.Dataset(coords=coords)
    for var, (dims, values, attrs) in arrays.items():
        out[var] = (tuple(names) + dims, values, attrs)
    out["status"] = (tuple(names), status.astype(str), {
        "long_name": "how the case ended: finished, ended early (stopped before its end "
                     "time; values after end_time are NaN) or no output (NaN throughout)"})
    out["outcome"] = (tuple(names), outcome.astype(str), {
        "long_name": "how the run ended: " + ", ".join(OUTCOMES) + " (from the workflow's "
                     "status.txt), or the status where the run has none"})
    out["outcome_detail"] = (tuple(names), detail.astype(str), {
        "long_name": "the solver's message on why the run stopped (empty: finished)"})
    out["end_time"] = (tuple(names), end_time, {
        "units": "s", "long_name": "simulated time of the case's last step"})
    now = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    out.attrs = {
        "Conventions": CONVENTIONS,
        "title": title,
        "source": template.attrs.get("source", ""),
        "history": f"{now}: python -m postprocess sweep ({len(cases)} cases)",
        "references": template.attrs.get("references", ""),
        "swept_parameters": " ".join(names),
    }
    return out


def write_sweep(parameters, cases, output, title: str = "Aortic dissection FSI sweep") -> Path:
    return write_dataset(sweep_dataset(parameters, cases, title), output)


def full_grid(parameters: list[SweptParameter], cases: list[SweepCase]) -> bool:
    """Whether the cases cover every combination of the swept values."""
    names = [p.name for p in parameters]
    axes = [sorted({c.values[n] for c in cases}) for n in names]
    have = {tuple(c.values[n] for n in names) for c in cases}
    return all(combo in have for combo in itertools.product(*axes))
