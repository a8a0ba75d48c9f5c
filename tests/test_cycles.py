"""The cycle-by-cycle analysis of a pulsatile case (postprocess/cycles.py) on time series
whose answers are known: sinusoids of known mean and amplitude, exactly periodic (the
periodicity must be 0) or with a mean that drifts by a known amount per cycle."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from postprocess.cycles import MMHG, Probes, cycle_quantities, cycles_figure, periodicity, \
    write_cycles

PERIOD = 0.8  # s
STEPS = 400  # per cycle


def dataset(drift: float = 0.0) -> xr.Dataset:
    """Three cycles: the true lumen at 93 +- 20 mmHg, the false lumen 50 Pa below it, the
    flap at 1 mm +- 0.2 mm, the outlets passing 2e-3 and 1e-3 m^2/s on average; every
    pressure rising by ``drift`` [Pa] per cycle."""
    t = np.arange(1, 3 * STEPS + 1) * PERIOD / STEPS
    phase = 2 * np.pi * t / PERIOD
    p_tl = 93 * MMHG + 20 * MMHG * np.sin(phase) + drift * t / PERIOD
    p_fl = p_tl - 50.0
    uy = 1e-3 + 2e-4 * np.sin(phase)
    ds = xr.Dataset(coords={"time": t, "probe": [0, 1, 2]})
    ds["probe_pressure"] = (("probe", "time"), np.stack([0 * t, p_tl, p_fl]))
    ds["probe_uy"] = (("probe", "time"), np.stack([uy, 0 * t, 0 * t]))
    for name, q, p in (("outlet", 2e-3, p_tl), ("layer_outlet_end", 1e-3, p_fl)):
        ds[f"outlet_flow_{name}"] = ("time", q * (1 + np.sin(phase)))
        ds[f"outlet_pressure_{name}"] = ("time", p)
        ds[f"distal_pressure_{name}"] = ("time", p)
    return ds


PROBES = Probes(flap=0, true_lumen=1, false_lumen=2)


def test_cycle_quantities_are_the_known_ones():
    rows = cycle_quantities(dataset(), PERIOD, PROBES)
    assert [r["cycle"] for r in rows] == [1, 2, 3]
    last = rows[-1]
    # 400 samples a cycle resolve a sinusoid's extremes to 1 - cos(pi/400) ~ 3e-5
    assert last["true_lumen_pressure_systolic"] == pytest.approx(113 * MMHG, rel=1e-6)
    assert last["true_lumen_pressure_diastolic"] == pytest.approx(73 * MMHG, rel=1e-6)
    assert last["true_lumen_pressure_mean"] == pytest.approx(93 * MMHG, rel=1e-9)
    assert last["lumen_pressure_difference_mean"] == pytest.approx(50.0)
    assert last["flap_uy_peak_to_peak"] == pytest.approx(4e-4, rel=1e-4)
    assert last["outlet_flow_outlet_mean"] == pytest.approx(2e-3, rel=1e-9)
    assert last["false_lumen_flow_fraction"] == pytest.approx(1 / 3, rel=1e-9)


def test_a_periodic_run_has_no_change_and_a_drifting_one_its_drift():
    assert max(periodicity(cycle_quantities(dataset(), PERIOD, PROBES)).values()) < 1e-9
    drift = 80.0  # Pa per cycle, against a systolic-diastolic range of 40 mmHg = 5333 Pa
    rows = cycle_quantities(dataset(drift), PERIOD, PROBES)
    change = periodicity(rows)
    # read against the last cycle's own range (the drift narrows it a little)
    scale = rows[-1]["true_lumen_pressure_systolic"] - rows[-1]["true_lumen_pressure_diastolic"]
    assert scale == pytest.approx(40 * MMHG, rel=2e-2)
    assert change["true_lumen_pressure_mean"] == pytest.approx(drift / scale, rel=1e-9)
    assert change["flap_uy_mean"] < 1e-9


def with_energy(ds: xr.Dataset, dissipated_share: float) -> xr.Dataset:
    """Energy terms that balance exactly when ``dissipated_share`` is 0.3: the inlet puts in
    P(t) = 1 - cos(w t) W/m (0 at t = 0: a run from rest), the outlets take out 0.6 P, the
    energy grows by 0.1 P."""
    t = ds.time.values
    w = 2 * np.pi / PERIOD
    power = 1 - np.cos(w * t)
    ds = ds.copy()
    ds["inlet_power"] = ("time", power)
    ds["outlet_power"] = ("time", -0.6 * power)
    ds["dissipation_rate"] = ("time", dissipated_share * power)
    ds["kinetic_energy"] = ("time", 0.1 * (t - np.sin(w * t) / w))  # 0 at t = 0
    ds["elastic_energy"] = ("time", 0 * t)
    return ds


def test_the_energy_balance_closes_when_it_should_and_shows_what_is_missing():
    rows = cycle_quantities(with_energy(dataset(), 0.3), PERIOD, PROBES)
    for row in rows:  # the trapezoidal rule's error over 400 steps: ~1e-5 of the work
        assert abs(row["energy_balance_residual"]) < 1e-5
        assert row["inlet_work"] == pytest.approx(PERIOD, rel=1e-9)  # the mean of P is 1
    # the Windkessels take p_out Q: the true lumen's outlet, 93 mmHg x 2e-3 m^2/s on average
    assert rows[-1]["windkessel_work"] > 0
    leaky = cycle_quantities(with_energy(dataset(), 0.35), PERIOD, PROBES)
    assert leaky[-1]["energy_balance_residual"] == pytest.approx(-0.05, rel=1e-3)


def test_written_table_summary_and_figure(tmp_path):
    path, text = write_cycles(dataset(), PERIOD, PROBES, tmp_path / "cycles.csv")
    lines = path.read_text().splitlines()
    assert lines[0].startswith("cycle[1],true_lumen_pressure_systolic[Pa]")
    assert len(lines) == 1 + 3 + 1 and lines[-1].startswith("change,")
    assert "113.0 /  73.0 mmHg" in text and "33.3 %" in text
    figures = cycles_figure(dataset(), PROBES, tmp_path / "cycles")
    assert all(p.stat().st_size > 0 for p in figures)


def test_a_run_shorter_than_a_cycle_is_refused():
    short = dataset().isel(time=slice(0, STEPS // 2))
    with pytest.raises(ValueError, match="before one cycle"):
        cycle_quantities(short, PERIOD, PROBES)


def test_in_3d_the_flap_moves_radially_and_flows_are_volume_fluxes(tmp_path):
    """A tube's flap probe at 45 degrees, its wall moving outward by 1 mm +- 0.2 mm along
    the radius (u_x = u_y = u_r / sqrt 2, u_z unrelated): the cycles read u_r, not u_y, and
    the flows are in m^3/s."""
    ds = dataset()
    u_r = ds.probe_uy.values.copy()
    ds = ds.assign_coords(probe_x=("probe", [0.01, 0.0, 0.0]), probe_y=("probe", [0.01, 0.0, 0.02]))
    ds["probe_ux"] = (("probe", "time"), u_r / np.sqrt(2))
    ds["probe_uy"] = (("probe", "time"), u_r / np.sqrt(2))
    ds["probe_uz"] = (("probe", "time"), 5 * u_r)
    last = cycle_quantities(ds, PERIOD, PROBES)[-1]
    assert "flap_uy_mean" not in last
    assert last["flap_ur_mean"] == pytest.approx(1e-3, rel=1e-9)
    assert last["flap_ur_peak_to_peak"] == pytest.approx(4e-4, rel=1e-4)
    table, summary = write_cycles(ds, PERIOD, PROBES, tmp_path / "cycles.csv")
    header = table.read_text().splitlines()[0].split(",")
    assert "flap_ur_peak_to_peak[m]" in header and "outlet_flow_outlet_mean[m^3/s]" in header
    assert "flap: mean u_r 1 mm" in summary
