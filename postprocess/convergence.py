"""Convergence of the dissection case under refinement in space and time, and what each
resolution costs: from a sweep over mesh.refinement and time.step (sweep.nc), the
quantities a user reads, their observed orders, Richardson error estimates, a table and a
work-precision figure.

The study is two series that share one run: mesh levels l = 0, 1, 2 (cell size halved per
level) at one time step, and time steps dt, dt/2, dt/4 on one mesh level. A quantity's
error is taken as the sum of a part in space and a part in time, q(h, dt) = q* + e_h(h) +
e_t(dt), so each series measures its own part. Per series the observed order is
p = log2(|q_0 - q_1| / |q_1 - q_2|) and the Richardson extrapolation q_2 + (q_2 - q_1) /
(2^p - 1) removes that part; the converged value is the space series' extrapolation plus
the time series' minus the shared run, q* = X_h + X_t - q(shared), and a run's estimated
error is its distance from q*. Where the differences do not shrink (p undefined or p <=
0.5: not in the asymptotic range), the estimate falls back to the distance from the
finest in both, q(finest mesh) + q(finest step) - q(shared), a lower bound, and the table
says so. A full grid over both (the product) is the special case whose series run at the
finest step and on the finest mesh."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .figures import PLOT_STYLE, _save  # noqa: E402
from .solver_output import SolverOutputError  # noqa: E402

SPACE, TIME = "refinement", "step"
COLUMNS = ["quantity", "units", "refinement", "time_step", "value", "wall_time",
           "order_space", "order_time", "extrapolated", "estimated_error",
           "relative_error", "asymptotic"]


@dataclass(frozen=True)
class Quantity:
    name: str
    units: str
    long_name: str


def _at(ds: xr.Dataset, var: str, time: float, **sel) -> xr.DataArray:
    """var at a snapshot time or step time [its units]; a time the runs do not have is an
    error, not the nearest one."""
    da = ds[var].sel(**sel) if sel else ds[var]
    dim = "snapshot_time" if "snapshot_time" in da.dims else "time"
    try:
        return da.sel({dim: time}, method="nearest", tolerance=1e-9)
    except KeyError:
        raise SolverOutputError(f"{var}: no value at t = {time:g} s (the runs' {dim}s: "
                                f"{ds[dim].values.min():g} to {ds[dim].values.max():g} s)") from None


def quantities(ds: xr.Dataset, times: list[float], flap_probe: int = 0,
               true_lumen_probe: int | None = None,
               false_lumen_probe: int | None = None,
               runs: xr.DataArray | None = None) -> dict[Quantity, xr.DataArray]:
    """Each user-facing quantity over (refinement, step); ``runs`` marks the grid's points
    that are runs (by default all)."""
    out: dict[Quantity, xr.DataArray] = {}
    uy = ds.probe_uy.sel(probe=flap_probe)  # (refinement, step, time)
    shared = (uy.notnull() if runs is None else uy.notnull() | ~runs).all(
        [d for d in uy.dims if d != "time"])
    uy = uy.isel(time=np.nonzero(shared.values)[0])
    # The flap's displacement over the whole run, as an RMS over the times every run has.
    out[Quantity("flap_uy_rms", "m", "RMS over time of the flap probe's uy")] = np.sqrt(
        (uy ** 2).mean("time"))
    out[Quantity("p_max", "Pa", "largest pressure of the run")] = ds.p_max.max("time")
    out[Quantity("p_min", "Pa", "smallest pressure of the run")] = ds.p_min.min("time")
    out[Quantity("min_J_fluid", "1", "smallest det F in the fluid over the run")] = \
        ds.min_J_fluid.min("time")
    if "false_lumen_area_ref" in ds:
        change = abs(ds.false_lumen_area_cur / ds.false_lumen_area_ref - 1)
        out[Quantity("false_lumen_area_change", "1",
                     "largest relative change of the false lumen's area")] = change.max("time")
    for t in times:
        out[Quantity(f"flap_uy_{t:g}s", "m", f"flap probe's uy at t = {t:g} s")] = \
            _at(ds, "probe_uy", t, probe=flap_probe)
        if "outlet_flow_rate" in ds:
            out[Quantity(f"outlet_flow_rate_{t:g}s", "m2 s-1", f"outlet flow rate at {t:g} s")] = \
                _at(ds, "outlet_flow_rate", t)
        if "pressure_max" in ds:
            out[Quantity(f"pressure_max_{t:g}s", "Pa", f"largest pressure at {t:g} s")] = \
                _at(ds, "pressure_max", t)
        if true_lumen_probe is not None and false_lumen_probe is not None:
            tl = _at(ds, "snapshot_probe_pressure", t, probe=true_lumen_probe)
            fl = _at(ds, "snapshot_probe_pressure", t, probe=false_lumen_probe)
            out[Quantity(f"tl_fl_pressure_difference_{t:g}s", "Pa",
                         f"true minus false lumen pressure at {t:g} s")] = tl - fl
    return {q: da.drop_vars([c for c in da.coords if c not in (SPACE, TIME)])
            for q, da in out.items()}


def observed_order(coarse: float, medium: float, fine: float, ratio: float = 2.0) -> float:
    """log_ratio(|coarse - medium| / |medium - fine|); NaN where undefined."""
    d1, d2 = abs(coarse - medium), abs(medium - fine)
    if not (np.isfinite(d1) and np.isfinite(d2)) or d1 == 0 or d2 == 0:
        return math.nan
    return math.log(d1 / d2) / math.log(ratio)


def richardson(medium: float, fine: float, order: float, ratio: float = 2.0) -> float:
    """The converged value that the two finest values and the order extrapolate to."""
    return fine + (fine - medium) / (ratio ** order - 1)


def asymptotic(order: float) -> bool:
    return np.isfinite(order) and order > 0.5


def convergence_rows(values: xr.DataArray, wall: xr.DataArray, quantity: Quantity,
                     space_step: float | None = None,
                     time_level: int | None = None) -> list[dict]:
    """The table's rows of one quantity: every run of the two series (the mesh levels at
    ``space_step`` [s], the time steps on ``time_level``; by default the finest of each)
    with its estimated error."""
    levels = sorted(values[SPACE].values)
    steps = sorted(values[TIME].values, reverse=True)  # coarse to fine
    space_step = steps[-1] if space_step is None else space_step
    time_level = levels[-1] if time_level is None else time_level
    series = {SPACE: [(h, space_step) for h in levels], TIME: [(time_level, t) for t in steps]}

    def at(run):
        return float(values.sel({SPACE: run[0], TIME: run[1]}, method="nearest"))

    shared = at((time_level, space_step))
    orders, extrapolated, finest = {}, shared, shared
    for dim, runs in series.items():
        q = [at(run) for run in runs]
        orders[dim] = observed_order(*q[-3:]) if len(q) >= 3 else math.nan
        finest += q[-1] - shared
        extrapolated += (richardson(q[-2], q[-1], orders[dim]) if asymptotic(orders[dim])
                         else math.nan) - shared
    good = np.isfinite(extrapolated)
    reference = extrapolated if good else finest
    rows = []
    for h, t in dict.fromkeys(series[SPACE] + series[TIME]):
        v = at((h, t))
        error = abs(v - reference)
        rows.append({
            "quantity": quantity.name, "units": quantity.units, "refinement": int(h),
            "time_step": float(t), "value": v,
            "wall_time": float(wall.sel({SPACE: h, TIME: t}, method="nearest")),
            "order_space": orders[SPACE], "order_time": orders[TIME],
            "extrapolated": extrapolated if good else math.nan,
            "estimated_error": error,
            "relative_error": error / abs(reference) if reference != 0 else math.nan,
            "asymptotic": "yes" if good else "no (error vs the finest in space and time, "
                                             "a lower bound)"})
    return rows


def study_runs(ds: xr.Dataset, space_step: float | None,
               time_level: int | None) -> xr.DataArray:
    """Which (refinement, step) of the sweep's grid are runs of the study."""
    steps = ds[TIME].values
    space_step = steps.min() if space_step is None else space_step
    time_level = ds[SPACE].values.max() if time_level is None else time_level
    if not np.isclose(steps, space_step, rtol=1e-9, atol=0).any():
        raise SolverOutputError(f"the sweep has no runs at the space series' time step "
                                f"{space_step:g} s (its steps: {sorted(steps)})")
    if time_level not in ds[SPACE].values:
        raise SolverOutputError(f"the sweep has no runs on the time series' mesh level "
                                f"{time_level} (its levels: {sorted(ds[SPACE].values)})")
    on_step = xr.DataArray(np.isclose(steps, space_step, rtol=1e-9, atol=0),
                           dims=TIME, coords={TIME: steps})
    on_level = ds[SPACE] == time_level
    return on_step | on_level


def convergence_table(ds: xr.Dataset, times: list[float], space_step: float | None = None,
                      time_level: int | None = None, **probes) -> list[dict]:
    if set(ds[SPACE].dims) != {SPACE} or set(ds[TIME].dims) != {TIME}:
        raise SolverOutputError("the sweep must vary mesh.refinement and time.step")
    runs = study_runs(ds, space_step, time_level)
    outcome = ds.outcome if "outcome" in ds else ds.status
    unfinished = [f"refinement {int(h)}, dt {float(t):g} s" for h in ds[SPACE].values
                  for t in ds[TIME].values
                  if runs.sel({SPACE: h, TIME: t})
                  and str(outcome.sel({SPACE: h, TIME: t}).values) != "finished"]
    if unfinished:
        raise SolverOutputError("every run of the convergence study must have finished, not: "
                         + "; ".join(unfinished))
    study = ds.where(runs)  # the grid's other points are NaN: no run
    wall = study.wall_time.sum("time")
    rows = []
    for q, values in quantities(study, times, runs=runs, **probes).items():
        rows += convergence_rows(values, wall, q, space_step, time_level)
    return rows


def write_table(rows: list[dict], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    tmp.replace(path)
    return path


def work_precision(rows: list[dict], output: str | Path) -> list[Path]:
    """Estimated relative error against wall time, one curve per quantity and mesh level
    (points along a curve: the time steps). A run whose estimate is 0 (the finest, where the
    study is not in the asymptotic range and errors are measured against it) is left out."""
    with plt.rc_context(PLOT_STYLE):
        fig, ax = plt.subplots(constrained_layout=True)
        names = sorted({r["quantity"] for r in rows})
        for k, name in enumerate(names):
            for h in sorted({r["refinement"] for r in rows}):
                pts = sorted(((r["wall_time"], r["relative_error"]) for r in rows
                              if r["quantity"] == name and r["refinement"] == h
                              and r["relative_error"] > 0), reverse=True)
                if not pts:
                    continue
                x, y = zip(*pts)
                ax.loglog(x, y, marker="os^v<>"[h % 6],
                          color=plt.cm.tab20(k % 20), label=f"{name}" if h == 0 else None)
        ax.set_xlabel("wall time of the run [s]")
        ax.set_ylabel("estimated relative error [1]")
        ax.set_title("dissection case: error against cost (markers: mesh level 0 o, 1 s, 2 ^)")
        ax.legend(fontsize=7, ncol=2)
        return _save(fig, output)


def summary(rows: list[dict]) -> str:
    lines = []
    for name in dict.fromkeys(r["quantity"] for r in rows):
        mine = [r for r in rows if r["quantity"] == name]
        r0 = mine[0]
        lines.append(f"{name} [{r0['units']}]: order in space {r0['order_space']:.2f}, in time "
                     f"{r0['order_time']:.2f}; {r0['asymptotic']}")
        for r in mine:
            lines.append(f"  refinement {r['refinement']}, dt {r['time_step']:g} s: "
                         f"{r['value']:.6g}, error {100 * r['relative_error']:.2f} %, "
                         f"{r['wall_time']:.0f} s")
    return "\n".join(lines) + "\n"


def write_convergence(sweep: str | Path, times: list[float], folder: str | Path,
                      space_step: float | None = None, time_level: int | None = None,
                      **probes) -> list[Path]:
    """convergence.csv and work_precision.png/.pdf in ``folder``; prints the summary."""
    folder = Path(folder)
    with xr.open_dataset(sweep) as ds:
        rows = convergence_table(ds.load(), times, space_step, time_level, **probes)
    paths = [write_table(rows, folder / "convergence.csv")]
    paths += work_precision(rows, folder / "work_precision")
    print(summary(rows), end="")
    return paths
