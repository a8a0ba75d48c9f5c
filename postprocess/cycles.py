"""A pulsatile case, cycle by cycle: what a user of a physiological scene reads per
cardiac cycle (systolic, diastolic and mean pressures in both lumens and at the outlets,
the pressure difference across the flap, the flap's motion, the flow split between the
lumens), and how much each changes from one cycle to the next: the periodicity, which says
how far the run is from its periodic state.

Pressures in Pa (and mmHg where printed), displacements in m; flows in m^2/s per unit
depth in 2D (the channel), in m^3/s in 3D (the tube). The flap's motion is u_y in 2D and
the radial displacement u_r at the probe's reference position in 3D, or, given the flap's
unit normal n (a septum, the tbad geometry), the displacement along it, u_n = u . n.

With probe sections (a septum's cross-sections: a probe on the flap's false-lumen face,
two on the outer wall's inner surface across the true and the false lumen on the line
through it along n, and a pressure probe in each lumen) each cycle also has, per section,
the flap's u_n there, the flap movement index of Minami et al. 1999 (Kobe J Med Sci
45:1-11) and the TL - FL pressure difference there. A section may have a normal of its own
(a curved vessel, whose flap turns with its axis); without one it uses n.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .figures import PLOT_STYLE, FigureError, _save  # noqa: E402

MMHG = 133.322387415  # Pa per mmHg
NORMAL_TOLERANCE = 1e-6  # 1, how far the flap normal's length may be from 1


def check_normal(normal) -> tuple[float, float, float]:
    """The flap's unit normal as three floats [1], or a FigureError: three finite
    components whose length is 1 within NORMAL_TOLERANCE."""
    try:
        n = tuple(float(c) for c in normal)
    except (TypeError, ValueError):
        raise FigureError(f"the flap's normal must be three numbers nx, ny, nz, got "
                          f"{normal!r}") from None
    if len(n) != 3:
        raise FigureError(f"the flap's normal must have three components nx, ny, nz, got "
                          f"{len(n)}")
    length = float(np.sqrt(sum(c * c for c in n)))
    if not np.isfinite(length) or abs(length - 1) > NORMAL_TOLERANCE:
        raise FigureError(f"the flap's normal must be a unit vector (|n| within "
                          f"{NORMAL_TOLERANCE:g} of 1): its length is {length:.9g}")
    return n


@dataclass(frozen=True)
class Section:
    """A probe section across a septum (indices into the case's output.probes): ``flap`` on
    the flap's false-lumen face, ``true_lumen_wall`` and ``false_lumen_wall`` on the outer
    wall's inner surface across the true and the false lumen, on the line through the flap
    probe along the flap's normal there; ``true_lumen`` and ``false_lumen`` pressure probes
    in the two lumens at that section. ``normal`` [1], the flap's unit normal at the
    section (reference coordinates, into the false lumen), where it differs from the
    flap probe's (a curved vessel); None: the section uses Probes.normal."""
    flap: int
    true_lumen_wall: int
    false_lumen_wall: int
    true_lumen: int
    false_lumen: int
    normal: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class Probes:
    """Which probe is where: in the flap, on the true lumen's and the false lumen's centre
    lines (indices into the case's output.probes); the flap's unit normal n [1] in
    reference coordinates, pointing into the false lumen (3D, a septum: the flap's motion
    is then u . n), and the probe sections across the vessel (which need n, the normal of
    every section that has none of its own)."""
    flap: int
    true_lumen: int
    false_lumen: int
    normal: tuple[float, float, float] | None = None
    sections: tuple[Section, ...] = ()

    def normal_at(self, section: Section) -> tuple[float, float, float] | None:
        """The flap's unit normal [1] at ``section``: its own, else the flap probe's."""
        return self.normal if section.normal is None else section.normal


def check_probes(ds: xr.Dataset, probes: Probes) -> None:
    """What a dataset must have for these probes: every probe index, a 3D run for the
    flap's normal, the normal for sections, unit normals (the sections' own too); a
    FigureError otherwise."""
    have = {int(k) for k in ds.probe.values} if "probe" in ds.coords else set()
    named = [("flap", probes.flap), ("true_lumen", probes.true_lumen),
             ("false_lumen", probes.false_lumen)]
    for j, section in enumerate(probes.sections):
        named += [(f"section {j}'s {role}", getattr(section, role))
                  for role in ("flap", "true_lumen_wall", "false_lumen_wall", "true_lumen",
                               "false_lumen")]
    for role, k in named:
        if k not in have:
            raise FigureError(f"probe {k} ({role}) is not in the time series, whose probes "
                              f"are {sorted(have)}")
    if probes.normal is not None:
        check_normal(probes.normal)
        if not _is_3d(ds):
            raise FigureError("the flap's normal is for a 3D run; in 2D the flap's motion "
                              "is u_y")
    if probes.sections and probes.normal is None:
        raise FigureError("probe sections need the flap's normal (output.flap_normal)")
    for j, section in enumerate(probes.sections):
        if section.normal is not None:
            try:
                check_normal(section.normal)
            except FigureError as e:
                raise FigureError(f"section {j}: {e}") from None


def _outlets(ds: xr.Dataset) -> list[str]:
    """The Windkessel outlets of the run, by their boundary names."""
    return sorted(name[len("outlet_flow_"):] for name in ds.data_vars
                  if name.startswith("outlet_flow_")
                  and f"outlet_pressure_{name[len('outlet_flow_'):]}" in ds)


def _is_3d(ds: xr.Dataset) -> bool:
    return "probe_uz" in ds


def displacement(ds: xr.Dataset, probe: int) -> np.ndarray:
    """The displacement at a probe of a 3D run, (time, 3) [m]."""
    return np.stack([ds[f"probe_u{axis}"].sel(probe=probe).values for axis in "xyz"], axis=1)


def position(ds: xr.Dataset, probe: int) -> np.ndarray:
    """A probe's reference position X, (3,) [m]."""
    return np.array([float(ds[f"probe_{axis}"].sel(probe=probe)) for axis in "xyz"])


def normal_displacement(ds: xr.Dataset, probe: int, normal) -> np.ndarray:
    """u . n at a probe over time [m], n the flap's unit normal [1]."""
    return displacement(ds, probe) @ np.asarray(normal, dtype=float)


def fd_ad_ratio(ds: xr.Dataset, section: Section, normal) -> np.ndarray:
    """FD / AD over time [1] at a probe section: the false lumen's diameter FD(t) = n . (X_flw
    + u_flw - X_flap - u_flap) over the aorta's AD(t) = n . (X_flw + u_flw - X_tlw - u_tlw)
    [both m], X the probes' reference positions, u their displacements (flw, tlw: the false
    and the true lumen's wall probe; flap: the flap's, on its false-lumen face), n the
    flap's unit normal [1] at the section."""
    n = np.asarray(normal, dtype=float)

    def along(probe):  # n . (X + u) [m]
        return float(position(ds, probe) @ n) + normal_displacement(ds, probe, n)

    flw = along(section.false_lumen_wall)
    false_lumen_diameter = flw - along(section.flap)
    aorta_diameter = flw - along(section.true_lumen_wall)
    if np.any(aorta_diameter <= 0) or np.any(false_lumen_diameter <= 0):
        raise FigureError(f"probe section (flap {section.flap}): the false lumen's or the "
                          "aorta's diameter along the flap's normal is not positive at some "
                          "step (are the probes in the order TL wall, flap, FL wall along n?)")
    return false_lumen_diameter / aorta_diameter


def flap_motion(ds: xr.Dataset, probe: int, normal=None) -> tuple[np.ndarray, str, str]:
    """The flap's displacement across itself at the probe [m], its column stem and its
    symbol: u_y in 2D (the flap lies along x), the radial u_r in 3D (the tube's flap is a
    cylinder about z), at the probe's reference position; given the flap's unit normal
    ``normal`` [1] (3D, a septum), u_n = u . n."""
    if normal is not None:
        if not _is_3d(ds):
            raise FigureError("the flap's normal is for a 3D run; in 2D the flap's motion "
                              "is u_y")
        return normal_displacement(ds, probe, check_normal(normal)), "flap_un", "u_n"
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
    check_probes(ds, probes)
    p = ds.probe_pressure
    flap, stem, _ = flap_motion(ds, probes.flap, probes.normal)
    p_tl = p.sel(probe=probes.true_lumen).values
    p_fl = p.sel(probe=probes.false_lumen).values
    # per section, along its own normal where it has one: u_n at its flap probe [m],
    # FD / AD [1], TL - FL [Pa]
    sections = [(normal_displacement(ds, s.flap, probes.normal_at(s)),
                 fd_ad_ratio(ds, s, probes.normal_at(s)),
                 p.sel(probe=s.true_lumen).values - p.sel(probe=s.false_lumen).values)
                for s in probes.sections]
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
        for j, (u_n, ratio, dp_j) in enumerate(sections):
            row.update(section_quantities(j, u_n[inside], ratio[inside], dp_j[inside]))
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
        if "front_failure_index" in ds:
            # the largest failure index (measure / strength) of the intact cells beside
            # fluid (Rupture/Failure criteria): >= 1, the tissue fails and the tear grows
            row["front_failure_index_largest"] = float(ds.front_failure_index.values[inside].max())
        if "inlet_power" in ds:
            row.update(energy_balance(ds, k * period, (k + 1) * period, outlets))
        rows.append(row)
    return rows


def _largest(values: np.ndarray) -> float:
    """The signed value of largest magnitude."""
    return float(values[np.argmax(np.abs(values))])


def flap_movement_index(ratio: np.ndarray) -> float:
    """The flap movement index [1] of Minami et al. 1999 (Kobe J Med Sci 45:1-11) over one
    cycle's steps: [(FD/AD)_max - (FD/AD)_min] / (FD/AD)_min, FD the false lumen's and AD
    the aorta's diameter. Minami's (FD/AD)_max is FD_max / AD_max, their ratio at the
    false lumen's largest extent; it is read here as the largest ratio over the cycle (and
    the smallest likewise), which it equals when FD and AD peak together and exceeds
    otherwise."""
    return float((ratio.max() - ratio.min()) / ratio.min())


def section_quantities(j: int, u_n: np.ndarray, ratio: np.ndarray, dp: np.ndarray) -> dict:
    """Section j's columns over one cycle's steps: the flap's u_n at its probe [m] (peak to
    peak, and its signed value of largest magnitude), the flap movement index [1] from
    FD / AD [1], and the TL - FL pressure difference dp [Pa] (largest, mean)."""
    return {f"section{j}_flap_un_peak_to_peak": float(u_n.max() - u_n.min()),
            f"section{j}_flap_un_largest": _largest(u_n),
            f"section{j}_flap_movement_index": flap_movement_index(ratio),
            f"section{j}_lumen_pressure_difference_largest": _largest(dp),
            f"section{j}_lumen_pressure_difference_mean": float(dp.mean())}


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


UNITS = {"cycle": "1", "false_lumen_flow_fraction": "1", "energy_balance_residual": "1",
         "front_failure_index_largest": "1",
         "flap_movement_index": "1"}
_SECTION = re.compile(r"^section(?P<j>\d+)_(?P<rest>.+)$")


def _unit(name: str, three_d: bool = False) -> str:
    section = _SECTION.match(name)
    if section:
        name = section["rest"]  # a section's column has the unit of its kind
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
    that swings about zero would otherwise look far from periodic). A probe section's
    flap columns are read against that section's peak to peak, its pressure differences
    against its largest, its flap movement index against itself."""
    if len(rows) < 2:
        return {}
    last, before = rows[-1], rows[-2]
    change = {}
    for name, value in last.items():
        if name == "cycle":
            continue
        section = _SECTION.match(name)
        if section:
            j, rest = section["j"], section["rest"]
            if rest.startswith("flap_un"):
                scale = last[f"section{j}_flap_un_peak_to_peak"]
            elif rest.startswith("lumen_pressure_difference"):
                scale = abs(last[f"section{j}_lumen_pressure_difference_largest"])
            else:  # the flap movement index
                scale = abs(value)
        elif name.startswith("lumen_pressure_difference"):
            scale = abs(last["lumen_pressure_difference_largest"])
        elif name.startswith("flap_u"):
            stem = name[:len("flap_u") + 1]  # flap_uy, flap_ur or flap_un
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
    _, stem, symbol = flap_motion(ds, probes.flap, probes.normal)
    lines.append(f"  flap: mean {symbol} {last[f'{stem}_mean'] * 1e3:.4g} mm, peak to peak "
                 f"{last[f'{stem}_peak_to_peak'] * 1e3:.4g} mm")
    for j, section in enumerate(probes.sections):
        z = 1e3 * float(ds.probe_z.sel(probe=section.flap))  # mm
        lines.append(
            f"  section {j} (z = {z:.4g} mm): u_n peak to peak "
            f"{last[f'section{j}_flap_un_peak_to_peak'] * 1e3:.4g} mm, flap movement index "
            f"{100 * last[f'section{j}_flap_movement_index']:.3g} %, TL - FL largest "
            f"{last[f'section{j}_lumen_pressure_difference_largest'] / MMHG:.3g} mmHg, mean "
            f"{last[f'section{j}_lumen_pressure_difference_mean'] / MMHG:.3g} mmHg")
    if "front_failure_index_largest" in last:
        lines.append(f"  the largest failure index beside fluid: "
                     f"{last['front_failure_index_largest']:.3g} (1: the tissue fails)")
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
    (mm) and the outlets' flows over time; PNG and PDF. With probe sections, the TL - FL
    difference and the flap's u_n at each section (by the z of its flap probe), and a
    fifth panel with each section's FD / AD [1]."""
    ds = dataset if isinstance(dataset, xr.Dataset) else xr.open_dataset(dataset)
    check_probes(ds, probes)
    t = ds.time.values
    p = ds.probe_pressure
    outlets = _outlets(ds)
    names = {"outlet": "true-lumen outlet", "layer_outlet_end": "false-lumen outlet"}
    # each section's label: the z of its flap probe [mm]
    labels = [f"z = {1e3 * float(ds.probe_z.sel(probe=s.flap)):.4g} mm" for s in probes.sections]
    with plt.rc_context(PLOT_STYLE):
        panels = 5 if probes.sections else 4
        fig, axes = plt.subplots(panels, 1, sharex=True, figsize=(7, 9 + 2 * (panels - 4)),
                                 constrained_layout=True)
        ax = axes[0]
        ax.plot(t, p.sel(probe=probes.true_lumen) / MMHG, label="true lumen (probe)")
        ax.plot(t, p.sel(probe=probes.false_lumen) / MMHG, label="false lumen (probe)")
        for outlet in outlets:
            ax.plot(t, ds[f"outlet_pressure_{outlet}"] / MMHG, "--", lw=0.8,
                    label=names.get(outlet, outlet))
        ax.set_ylabel("pressure [mmHg]")
        ax.legend(fontsize=7, ncol=2)
        ax = axes[1]
        if probes.sections:
            for section, label in zip(probes.sections, labels):
                ax.plot(t, p.sel(probe=section.true_lumen) - p.sel(probe=section.false_lumen),
                        label=label)
            ax.legend(fontsize=7)
        else:
            ax.plot(t, p.sel(probe=probes.true_lumen) - p.sel(probe=probes.false_lumen))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_ylabel("TL - FL pressure [Pa]")
        ax = axes[2]
        if probes.sections:
            for section, label in zip(probes.sections, labels):
                ax.plot(t, 1e3 * normal_displacement(ds, section.flap,
                                                     probes.normal_at(section)),
                        label=label)
            ax.legend(fontsize=7)
            ax.set_ylabel("flap displacement $u_n$ [mm]")
        else:
            flap, _, symbol = flap_motion(ds, probes.flap, probes.normal)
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
        if probes.sections:
            ax = axes[4]
            for section, label in zip(probes.sections, labels):
                ax.plot(t, fd_ad_ratio(ds, section, probes.normal_at(section)),
                        label=label)
            ax.set_ylabel("false lumen / aorta\ndiameter FD/AD [1]")
            ax.legend(fontsize=7)
        axes[-1].set_xlabel("time [s]")
        return _save(fig, output)
