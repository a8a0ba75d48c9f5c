"""A pulsatile case, cycle by cycle: what a user of a physiological scene reads per
cardiac cycle (systolic, diastolic and mean pressures in both lumens and at the outlets,
the pressure difference across the flap, the flap's motion, the flow split between the
lumens), and how much each changes from one cycle to the next: the periodicity, which says
how far the run is from its periodic state.

Pressures in Pa (and mmHg where printed), displacements in m; flows in m^2/s per unit
depth in 2D (the channel), in m^3/s in 3D (the tube). The flap's motion is u_y in 2D and
the radial displacement u_r at the probe's reference position in 3D.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .figures import PLOT_STYLE, FigureError, _save  # noqa: E402

MMHG = 133.322387415  # Pa per mmHg


@dataclass(frozen=True)
class Probes:
    """Which probe is where: in the flap, on the true lumen's and the false lumen's centre
    lines (indices into the case's output.probes)."""
    flap: int
    true_lumen: int
    false_lumen: int


def _outlets(ds: xr.Dataset) -> list[str]:
    """The Windkessel outlets of the run, by their boundary names."""
    return sorted(name[len("outlet_flow_"):] for name in ds.data_vars
                  if name.startswith("outlet_flow_")
                  and f"outlet_pressure_{name[len('outlet_flow_'):]}" in ds)


def _is_3d(ds: xr.Dataset) -> bool:
    return "probe_uz" in ds


def flap_motion(ds: xr.Dataset, probe: int) -> tuple[np.ndarray, str, str]:
    """The flap's displacement across itself at the probe [m], its column stem and its
    symbol: u_y in 2D (the flap lies along x), the radial u_r in 3D (the tube's flap is a
    cylinder about z), at the probe's reference position."""
    if not _is_3d(ds):
        return ds.probe_uy.sel(probe=probe).values, "flap_uy", "u_y"
    x, y = float(ds.probe_x.sel(probe=probe)), float(ds.probe_y.sel(probe=probe))
    r = np.hypot(x, y)
    if r == 0:
        raise FigureError(f"probe {probe} (the flap's) lies on the tube's axis, where the "
                          "radial direction is not defined")
    u_r = (x * ds.probe_ux.sel(probe=probe).values + y * ds.probe_uy.sel(probe=probe).values) / r
    return u_r, "flap_ur", "u_r"


def cycle_quantities(ds: xr.Dataset, period: float, probes: Probes) -> list[dict]:
    """One row per complete cycle: its number (1 for the first), and each quantity [SI]."""
    t = ds.time.values
    n_cycles = int(np.floor(t[-1] / period + 1e-9))
    if n_cycles < 1:
        raise FigureError(f"the run ends at {t[-1]:g} s, before one cycle of {period:g} s")
    p = ds.probe_pressure
    flap, stem, _ = flap_motion(ds, probes.flap)
    p_tl = p.sel(probe=probes.true_lumen).values
    p_fl = p.sel(probe=probes.false_lumen).values
    outlets = _outlets(ds)
    rows = []
    for k in range(n_cycles):
        # the steps that end in the cycle (k T, (k + 1) T]; steps are even, so plain means
        # are time averages
        inside = (t > k * period + 1e-9 * period) & (t <= (k + 1) * period + 1e-9 * period)
        row = {"cycle": k + 1}
        for name, values in (("true_lumen_pressure", p_tl), ("false_lumen_pressure", p_fl)):
            v = values[inside]
            row[f"{name}_systolic"] = float(v.max())
            row[f"{name}_diastolic"] = float(v.min())
            row[f"{name}_mean"] = float(v.mean())
        dp = (p_tl - p_fl)[inside]
        row["lumen_pressure_difference_mean"] = float(dp.mean())
        row["lumen_pressure_difference_largest"] = float(dp[np.argmax(np.abs(dp))])
        u = flap[inside]
        row[f"{stem}_mean"] = float(u.mean())
        row[f"{stem}_peak_to_peak"] = float(u.max() - u.min())
        flows = {}
        for outlet in outlets:
            q = ds[f"outlet_flow_{outlet}"].values[inside]
            pressure = ds[f"outlet_pressure_{outlet}"].values[inside]
            flows[outlet] = float(q.mean())
            row[f"outlet_flow_{outlet}_mean"] = flows[outlet]
            row[f"outlet_pressure_{outlet}_systolic"] = float(pressure.max())
            row[f"outlet_pressure_{outlet}_diastolic"] = float(pressure.min())
        if len(flows) > 1 and sum(flows.values()) != 0:
            others = [q for name, q in flows.items() if name != "outlet"]
            row["false_lumen_flow_fraction"] = float(sum(others) / sum(flows.values()))
        if "inlet_power" in ds:
            row.update(energy_balance(ds, k * period, (k + 1) * period, outlets))
        rows.append(row)
    return rows


def energy_balance(ds: xr.Dataset, start: float, end: float, outlets: list[str]) -> dict:
    """The balance of mechanical energy over [start, end] [s] from the solver's energy
    terms (Output/Energy balance), integrated by the trapezoidal rule over the steps (the
    run starts from rest: every term is 0 at t = 0):
    work in through the inlet + work through the outlets (< 0: out) = dissipated energy +
    change of kinetic and elastic energy, the residual relative to the inlet's work; and
    the work done on the Windkessels, sum p_out Q, which is most of the outlets' part (the
    rest is the kinetic energy carried out and the viscous traction there). In J/m (2D)
    or J (3D)."""
    t = np.concatenate([[0.0], ds.time.values])

    def series(name):
        return np.concatenate([[0.0], ds[name].values])

    window = (t >= start - 1e-9 * end) & (t <= end + 1e-9 * end)
    if window.sum() < 2 or abs(t[window][0] - start) > 1e-6 * end:
        raise FigureError(f"the energy terms have no step at t = {start:g} s")
    tw = t[window]

    def work(values):
        v = values[window]
        return float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(tw)))

    energy = series("kinetic_energy") + series("elastic_energy")
    inflow, outflow = work(series("inlet_power")), work(series("outlet_power"))
    dissipated = work(series("dissipation_rate"))
    change = float(energy[window][-1] - energy[window][0])
    windkessel = sum(work(series(f"outlet_pressure_{o}") * series(f"outlet_flow_{o}"))
                     for o in outlets)
    return {"inlet_work": inflow, "outlet_work": outflow, "windkessel_work": windkessel,
            "dissipated_energy": dissipated, "energy_change": change,
            "energy_balance_residual": (inflow + outflow - dissipated - change) / inflow}


UNITS = {"cycle": "1", "false_lumen_flow_fraction": "1", "energy_balance_residual": "1"}


def _unit(name: str, three_d: bool = False) -> str:
    if name in UNITS:
        return UNITS[name]
    if "pressure" in name:
        return "Pa"
    if name.startswith("outlet_flow"):
        return "m^3/s" if three_d else "m^2/s"
    if name.startswith("flap_u"):
        return "m"
    if name.endswith(("_work", "_energy", "energy_change")):
        return "J" if three_d else "J/m"
    return "1"


def periodicity(rows: list[dict]) -> dict[str, float]:
    """The change of each quantity from the cycle before the last to the last, in 1,
    relative to the scale it is read against in the last cycle: a pressure to the
    systolic-diastolic range at its place, the TL - FL difference to its largest value,
    the flap's displacement to its peak-to-peak motion, a flow or share to itself (a mean
    that swings about zero would otherwise look far from periodic)."""
    if len(rows) < 2:
        return {}
    last, before = rows[-1], rows[-2]
    change = {}
    for name, value in last.items():
        if name == "cycle":
            continue
        if name.startswith("lumen_pressure_difference"):
            scale = abs(last["lumen_pressure_difference_largest"])
        elif name.startswith("flap_u"):
            stem = "flap_ur" if name.startswith("flap_ur") else "flap_uy"
            scale = last[f"{stem}_peak_to_peak"]
        elif name.endswith(("_work", "_energy", "energy_change")):
            scale = abs(last["inlet_work"])  # every energy read against the work put in
        elif name == "energy_balance_residual":
            scale = 1.0
        elif "pressure" in name:
            stem = name.rsplit("_", 1)[0]
            scale = abs(last[f"{stem}_systolic"] - last[f"{stem}_diastolic"])
        else:
            scale = abs(value)
        change[name] = abs(value - before[name]) / scale if scale > 0 else 0.0
    return change


def write_cycles(dataset: str | Path | xr.Dataset, period: float, probes: Probes,
                 output: str | Path) -> tuple[Path, str]:
    """cycles.csv (one row per cycle, a last row 'change' with the periodicity) and a
    printable summary."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    rows = cycle_quantities(ds, period, probes)
    change = periodicity(rows)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    names = list(rows[0])
    with output.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([f"{n}[{_unit(n, _is_3d(ds))}]" for n in names])
        for row in rows:
            writer.writerow([f"{row[n]:.6g}" for n in names])
        if change:
            writer.writerow(["change"] + [f"{change[n]:.3g}" for n in names[1:]])
    last = rows[-1]
    lines = [f"cycle {last['cycle']} of {period:g} s (of {len(rows)}):"]
    for lumen in ("true_lumen", "false_lumen"):
        lines.append(
            f"  {lumen.replace('_', ' '):11s} pressure {last[f'{lumen}_pressure_systolic'] / MMHG:6.1f}"
            f" / {last[f'{lumen}_pressure_diastolic'] / MMHG:5.1f} mmHg, mean "
            f"{last[f'{lumen}_pressure_mean'] / MMHG:5.1f} mmHg")
    lines.append(f"  TL - FL pressure: mean {last['lumen_pressure_difference_mean']:.4g} Pa, "
                 f"largest {last['lumen_pressure_difference_largest']:.4g} Pa")
    _, stem, symbol = flap_motion(ds, probes.flap)
    lines.append(f"  flap: mean {symbol} {last[f'{stem}_mean'] * 1e3:.4g} mm, peak to peak "
                 f"{last[f'{stem}_peak_to_peak'] * 1e3:.4g} mm")
    if "false_lumen_flow_fraction" in last:
        lines.append(f"  false lumen's share of the outflow: "
                     f"{100 * last['false_lumen_flow_fraction']:.3g} %")
    if "inlet_work" in last:
        lines.append(
            f"  energy: inlet work {last['inlet_work']:.4g} J/m = dissipated "
            f"{last['dissipated_energy']:.4g} + out through the outlets "
            f"{-last['outlet_work']:.4g} (on the Windkessels {last['windkessel_work']:.4g}) "
            f"+ change {last['energy_change']:.4g}, residual "
            f"{100 * last['energy_balance_residual']:.3g} % of the inlet work")
    if change:
        worst = max(change, key=change.get)
        lines.append(f"  periodicity: the largest change from cycle {last['cycle'] - 1} is "
                     f"{100 * change[worst]:.3g} % ({worst})")
    return output, "\n".join(lines)


def cycles_figure(dataset: str | Path | xr.Dataset, probes: Probes,
                  output: str | Path) -> list[Path]:
    """Lumen and outlet pressures (mmHg), the TL - FL difference (Pa), the flap's motion
    (mm) and the outlets' flows over time; PNG and PDF."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    t = ds.time.values
    p = ds.probe_pressure
    outlets = _outlets(ds)
    names = {"outlet": "true-lumen outlet", "layer_outlet_end": "false-lumen outlet"}
    with plt.rc_context(PLOT_STYLE):
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7, 9), constrained_layout=True)
        ax = axes[0]
        ax.plot(t, p.sel(probe=probes.true_lumen) / MMHG, label="true lumen (probe)")
        ax.plot(t, p.sel(probe=probes.false_lumen) / MMHG, label="false lumen (probe)")
        for outlet in outlets:
            ax.plot(t, ds[f"outlet_pressure_{outlet}"] / MMHG, "--", lw=0.8,
                    label=names.get(outlet, outlet))
        ax.set_ylabel("pressure [mmHg]")
        ax.legend(fontsize=7, ncol=2)
        ax = axes[1]
        ax.plot(t, p.sel(probe=probes.true_lumen) - p.sel(probe=probes.false_lumen))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel("TL - FL pressure [Pa]")
        ax = axes[2]
        flap, _, symbol = flap_motion(ds, probes.flap)
        ax.plot(t, 1e3 * flap)
        ax.set_ylabel(f"flap displacement ${symbol}$ [mm]")
        ax = axes[3]
        # 2D: per unit depth in 10^-3 m^2/s; 3D: in mL/s (10^-6 m^3/s)
        flow_scale, flow_label = ((1e6, "outflow [mL/s]") if _is_3d(ds) else
                                  (1e3, "outflow [10$^{-3}$ m$^2$/s]"))
        for outlet in outlets:
            ax.plot(t, flow_scale * ds[f"outlet_flow_{outlet}"], label=names.get(outlet, outlet))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel(flow_label)
        ax.legend(fontsize=7)
        ax.set_xlabel("time [s]")
        return _save(fig, output)
