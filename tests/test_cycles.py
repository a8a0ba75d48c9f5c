"""The cycle-by-cycle analysis of a pulsatile case (postprocess/cycles.py) on time series
whose answers are known: sinusoids of known mean and amplitude, exactly periodic (the
periodicity must be 0) or with a mean that drifts by a known amount per cycle."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from postprocess.__main__ import main
from postprocess.cycles import MMHG, Probes, Section, cycle_quantities, cycles_figure, \
    periodicity, write_cycles
from postprocess.figures import FigureError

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


# ------------------------------------------------ a septum: the flap's normal, probe sections

N = np.array([2.0, 1.0, 2.0]) / 3  # 1, a tilted unit normal (|n| = 1 exactly)
TANGENT = np.array([1.0, 0.0, -1.0]) / np.sqrt(2)  # 1, a direction across it (n . t = 0)
SECTIONS = (Section(flap=3, true_lumen_wall=4, false_lumen_wall=5, true_lumen=1, false_lumen=2),
            Section(flap=6, true_lumen_wall=7, false_lumen_wall=8, true_lumen=9,
                    false_lumen=10))
SEPTUM = Probes(flap=0, true_lumen=1, false_lumen=2, normal=tuple(N), sections=SECTIONS)


def septum_dataset() -> xr.Dataset:
    """dataset()'s three cycles in 3D with 11 probes and the flap's normal N, s = sin(2 pi
    t / PERIOD), c = cos(2 pi t / PERIOD):
    - probe 0 (the flap's, probe_roles) moves by u = (1 s, 2 c, 0.5) mm: u . n =
      (2 s + 2 c + 1) / 3 mm = (2 sqrt 2 sin(2 pi t / PERIOD + pi / 4) + 1) / 3 mm;
    - section 0 near z = 45 mm (its three probes 1 mm across n from (0, 0, 45 mm)): the TL
      wall 16 mm before the flap's probe along n and the FL wall 8 mm beyond it, both
      fixed, the flap's probe moving by -1 mm s along n (and 3 mm s across it): FD = 8 mm +
      1 mm s, AD = 24 mm; its pressure probes 1, 2 (TL - FL = 50 Pa);
    - section 1 at (0, 0, 60 mm): the TL wall 14 mm before its flap's probe, the FL wall
      6 mm beyond, the FL wall moving by 1 mm s along n and the flap's probe by 0.5 mm s:
      FD = 6 mm + 0.5 mm s, AD = 20 mm + 1 mm s; its pressure probes 9, 10 (TL - FL =
      200 Pa + 100 Pa s)."""
    ds = dataset()
    t = ds.time.values
    s = np.sin(2 * np.pi * t / PERIOD)[:, None]
    c = np.cos(2 * np.pi * t / PERIOD)[:, None]
    X = np.zeros((11, 3))  # m, reference positions
    u = np.zeros((11, t.size, 3))  # m
    X[0] = (0.003, 0.0, 0.045)
    u[0] = 1e-3 * np.hstack([s, 2 * c, 0.5 + 0 * s])
    c0 = np.array([0.0, 0.0, 0.045]) + 1e-3 * TANGENT
    X[3], X[4], X[5] = c0, c0 - 16e-3 * N, c0 + 8e-3 * N
    u[3] = -1e-3 * s * N + 3e-3 * s * TANGENT
    c1 = np.array([0.0, 0.0, 0.060])
    X[6], X[7], X[8] = c1, c1 - 14e-3 * N, c1 + 6e-3 * N
    u[6] = 0.5e-3 * s * N
    u[8] = 1e-3 * s * N
    X[1], X[2], X[9], X[10] = (-0.004, 0, 0.045), (0.007, 0, 0.045), (-0.004, 0, 0.06), \
        (0.007, 0, 0.06)
    p_tl = ds.probe_pressure.sel(probe=1).values
    pressure = np.zeros((11, t.size))  # Pa
    pressure[1], pressure[2] = p_tl, p_tl - 50.0
    pressure[9], pressure[10] = p_tl, p_tl - 200.0 - 100.0 * s[:, 0]
    out = xr.Dataset(coords={"time": t, "probe": np.arange(11)})
    out = out.assign_coords({f"probe_{axis}": ("probe", X[:, d]) for d, axis in enumerate("xyz")})
    out["probe_pressure"] = (("probe", "time"), pressure)
    for d, axis in enumerate("xyz"):
        out[f"probe_u{axis}"] = (("probe", "time"), u[:, :, d])
    for name in ds.data_vars:
        if name.startswith(("outlet_", "distal_")):
            out[name] = ds[name]
    return out


def test_the_flap_moves_along_its_normal():
    """u_n = u . n at the flap's probe, n tilted out of every axis: its known projection,
    peak to peak 4 sqrt 2 / 3 mm about a mean of 1/3 mm; the radial u_r is not read."""
    rows = cycle_quantities(septum_dataset(), PERIOD, Probes(0, 1, 2, normal=tuple(N)))
    last = rows[-1]
    assert "flap_ur_mean" not in last and "flap_uy_mean" not in last
    assert not [name for name in last if name.startswith("section")]
    assert last["flap_un_mean"] == pytest.approx(1e-3 / 3, rel=1e-9)
    # the extremes fall on steps (t = T / 8 and 5 T / 8), so they are exact
    assert last["flap_un_peak_to_peak"] == pytest.approx(4 * np.sqrt(2) / 3 * 1e-3, rel=1e-12)


def test_sections_flap_movement_index_and_pressure_differences_are_the_known_ones():
    """Section 0: FD = 8 mm + 1 mm sin, AD = 24 mm; section 1: FD = 6 + 0.5 sin mm, AD =
    20 + sin mm. The ratio's extremes fall on steps (sin = +-1), so they are exact."""
    last = cycle_quantities(septum_dataset(), PERIOD, SEPTUM)[-1]
    # (9/24 - 7/24) / (7/24)
    assert last["section0_flap_movement_index"] == pytest.approx(2 / 7, rel=1e-12)
    assert last["section0_flap_un_peak_to_peak"] == pytest.approx(2e-3, rel=1e-12)
    # +-1 mm: the signed value of largest magnitude is one of them
    assert abs(last["section0_flap_un_largest"]) == pytest.approx(1e-3, rel=1e-12)
    assert last["section0_lumen_pressure_difference_largest"] == pytest.approx(50.0)
    assert last["section0_lumen_pressure_difference_mean"] == pytest.approx(50.0)
    # (6.5/21 - 5.5/19) / (5.5/19) = 16/231; u_n = 0.5 mm sin, its largest -0.5 mm or 0.5
    assert last["section1_flap_movement_index"] == pytest.approx(16 / 231, rel=1e-12)
    assert last["section1_flap_un_peak_to_peak"] == pytest.approx(1e-3, rel=1e-12)
    assert abs(last["section1_flap_un_largest"]) == pytest.approx(0.5e-3, rel=1e-12)
    assert last["section1_lumen_pressure_difference_largest"] == pytest.approx(300.0, rel=1e-12)
    assert last["section1_lumen_pressure_difference_mean"] == pytest.approx(200.0, rel=1e-9)
    # the probe roles' columns are there as before, the flap's along n
    assert last["lumen_pressure_difference_mean"] == pytest.approx(50.0)
    assert "flap_un_peak_to_peak" in last


def test_moving_a_section_as_a_whole_or_across_n_leaves_its_index():
    """All three displacement probes of section 0 moved by the same 2 mm sin along n and
    by 1 mm cos across it: FD and AD stay, and so does the index, 2/7."""
    ds = septum_dataset()
    t = ds.time.values
    shift = 2e-3 * np.sin(2 * np.pi * t / PERIOD)[:, None] * N \
        + 1e-3 * np.cos(2 * np.pi * t / PERIOD)[:, None] * TANGENT  # m
    for k in (3, 4, 5):
        for d, axis in enumerate("xyz"):
            ds[f"probe_u{axis}"].loc[{"probe": k}] = ds[f"probe_u{axis}"].sel(probe=k) \
                + shift[:, d]
    last = cycle_quantities(ds, PERIOD, SEPTUM)[-1]
    assert last["section0_flap_movement_index"] == pytest.approx(2 / 7, rel=1e-12)


def test_a_periodic_septum_has_no_change_and_the_2d_columns_stay():
    rows = cycle_quantities(septum_dataset(), PERIOD, SEPTUM)
    change = periodicity(rows)
    new = [name for name in change if name.startswith(("section", "flap_un"))]
    assert len(new) == 2 * 5 + 2
    assert max(change[name] for name in new) < 1e-9
    # without the normal, a 2D run's columns are as they were
    plain = cycle_quantities(dataset(), PERIOD, PROBES)[-1]
    assert [n for n in plain if "flap" in n] == ["flap_uy_mean", "flap_uy_peak_to_peak"]


def test_a_drifting_section_is_read_against_its_own_scales():
    """Section 1's TL - FL difference grows by 30 Pa per cycle (at its largest, 300 Pa):
    its change is 30 Pa over the last cycle's largest; section 0's stays 0."""
    ds = septum_dataset()
    ds["probe_pressure"].loc[{"probe": 10}] = (ds.probe_pressure.sel(probe=10)
                                              - 30.0 * ds.time / PERIOD)
    rows = cycle_quantities(ds, PERIOD, SEPTUM)
    change = periodicity(rows)
    largest = rows[-1]["section1_lumen_pressure_difference_largest"]
    assert change["section1_lumen_pressure_difference_mean"] == pytest.approx(30.0 / largest,
                                                                           rel=1e-6)
    assert change["section0_lumen_pressure_difference_mean"] < 1e-9


def test_septum_table_summary_figure_and_command_line(tmp_path, capsys):
    ds = septum_dataset()
    path, text = write_cycles(ds, PERIOD, SEPTUM, tmp_path / "cycles.csv")
    header = path.read_text().splitlines()[0].split(",")
    for column in ("flap_un_peak_to_peak[m]", "section0_flap_un_peak_to_peak[m]",
                   "section0_flap_un_largest[m]", "section0_flap_movement_index[1]",
                   "section1_lumen_pressure_difference_largest[Pa]",
                   "section1_lumen_pressure_difference_mean[Pa]"):
        assert column in header
    assert "flap: mean u_n 0.3333 mm" in text
    # section 0's flap probe at z = 45 mm - 1 mm / sqrt 2 (its offset across n)
    assert "section 0 (z = 44.29 mm): u_n peak to peak 2 mm, flap movement index 28.6 %" in text
    assert f"section 1 (z = 60 mm): u_n peak to peak 1 mm, flap movement index 6.93 %, " \
           f"TL - FL largest {300 / MMHG:.3g} mmHg, mean {200 / MMHG:.3g} mmHg" in text
    figures = cycles_figure(ds, SEPTUM, tmp_path / "cycles")
    assert all(p.stat().st_size > 0 for p in figures)
    # the command line, as the workflow's rule calls it
    nc = tmp_path / "timeseries.nc"
    ds.to_netcdf(nc)
    normal = ",".join(repr(float(c)) for c in N)
    args = ["cycles", str(nc), "--period", str(PERIOD), "--flap-probe", "0",
            "--true-lumen-probe", "1", "--false-lumen-probe", "2", "-o",
            str(tmp_path / "cli.csv")]
    assert main(args + ["--flap-normal", normal, "--section", "3,4,5,1,2",
                        "--section", "6,7,8,9,10"]) == 0
    assert (tmp_path / "cli.csv").read_text() == path.read_text()
    assert main(args + ["--section", "3,4,5,1,2"]) == 2
    assert "--section needs --flap-normal" in capsys.readouterr().err
    assert main(args + ["--flap-normal", normal, "--section", "3,4,5,1,99"]) == 2
    assert "probe 99 (section 0's false_lumen) is not in the time series" in \
        capsys.readouterr().err
    for bad, words in (("1,0,0.1", "its length is 1.00498756"), ("1,0", "three components"),
                       ("1,0,x", "three numbers")):
        with pytest.raises(SystemExit) as exit_:
            main(args + ["--flap-normal", bad])
        assert exit_.value.code == 2
        assert words in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(args + ["--flap-normal", normal, "--section", "3,4,5"])
    assert "five probe indices FLAP,TLW,FLW,TL,FL" in capsys.readouterr().err


# 1, a section's own normal, as a curved vessel's flap has (cos psi, 0, sin psi), and a
# direction across it in the same plane; N . M_TANGENT = -0.4/3, so that motion along it
# shows in u . N but not in u . M
M = np.array([0.6, 0.0, 0.8])
M_TANGENT = np.array([-0.8, 0.0, 0.6])


def curved_dataset() -> xr.Dataset:
    """septum_dataset() with section 1 turned to M: its probes on the line along M through
    (0, 0, 60 mm), the TL wall 14 mm before the flap's probe and the FL wall 6 mm beyond,
    the FL wall moving by 1 mm s along M and the flap's probe by 0.5 mm s along M and
    2 mm s across it (M_TANGENT): along M, FD = 6 mm + 0.5 mm s, AD = 20 mm + 1 mm s as
    before, and u . M = 0.5 mm s at the flap; along N (M . N = 2.8/3), u . N = (1.4 -
    0.8)/3 mm s = 0.2 mm s there."""
    ds = septum_dataset()
    s = np.sin(2 * np.pi * ds.time.values / PERIOD)
    c1 = np.array([0.0, 0.0, 0.060])  # m
    X = {6: c1, 7: c1 - 14e-3 * M, 8: c1 + 6e-3 * M}  # m
    u = {6: np.outer(s, 0.5e-3 * M + 2e-3 * M_TANGENT), 7: np.zeros((s.size, 3)),
         8: np.outer(s, 1e-3 * M)}  # m
    positions = {axis: ds[f"probe_{axis}"].values.copy() for axis in "xyz"}
    for k in X:
        for d, axis in enumerate("xyz"):
            positions[axis][k] = X[k][d]
            ds[f"probe_u{axis}"].loc[{"probe": k}] = u[k][:, d]
    return ds.assign_coords({f"probe_{axis}": ("probe", positions[axis]) for axis in "xyz"})


CURVED = Probes(flap=0, true_lumen=1, false_lumen=2, normal=tuple(N),
                sections=(SECTIONS[0], Section(6, 7, 8, 9, 10, normal=tuple(M))))


def test_a_section_with_its_own_normal_is_read_along_it():
    """Section 1 along its own normal M: u . M peak to peak 1 mm, the index (6.5/21 -
    5.5/19) / (5.5/19) = 16/231; the motion across M is not read. Section 0, without a
    normal of its own, is read along the flap's N as before (2/7), and so is the flap
    probe's u . N."""
    ds = curved_dataset()
    last = cycle_quantities(ds, PERIOD, CURVED)[-1]
    assert last["section1_flap_un_peak_to_peak"] == pytest.approx(1e-3, rel=1e-12)
    assert abs(last["section1_flap_un_largest"]) == pytest.approx(0.5e-3, rel=1e-12)
    assert last["section1_flap_movement_index"] == pytest.approx(16 / 231, rel=1e-12)
    assert last["section0_flap_movement_index"] == pytest.approx(2 / 7, rel=1e-12)
    assert last["section0_flap_un_peak_to_peak"] == pytest.approx(2e-3, rel=1e-12)
    assert last["flap_un_peak_to_peak"] == pytest.approx(4 * np.sqrt(2) / 3 * 1e-3, rel=1e-12)
    # read along N instead, section 1's flap moves by 0.2 mm s, and its index differs
    along_n = cycle_quantities(ds, PERIOD, Probes(0, 1, 2, tuple(N), SECTIONS))[-1]
    assert along_n["section1_flap_un_peak_to_peak"] == pytest.approx(0.4e-3, rel=1e-12)
    assert along_n["section1_flap_movement_index"] != pytest.approx(16 / 231, rel=1e-3)
    # a section given the flap's normal as its own reads as one without
    same = Probes(0, 1, 2, tuple(N), (Section(3, 4, 5, 1, 2, normal=tuple(N)), SECTIONS[1]))
    assert cycle_quantities(septum_dataset(), PERIOD, same) == \
        cycle_quantities(septum_dataset(), PERIOD, SEPTUM)


def test_a_section_normal_on_the_command_line_and_in_the_figure(tmp_path, capsys):
    ds = curved_dataset()
    path, _ = write_cycles(ds, PERIOD, CURVED, tmp_path / "cycles.csv")
    assert all(p.stat().st_size > 0 for p in cycles_figure(ds, CURVED, tmp_path / "cycles"))
    nc = tmp_path / "timeseries.nc"
    ds.to_netcdf(nc)
    args = ["cycles", str(nc), "--period", str(PERIOD), "--flap-probe", "0",
            "--true-lumen-probe", "1", "--false-lumen-probe", "2",
            "--flap-normal", ",".join(repr(float(c)) for c in N), "-o",
            str(tmp_path / "cli.csv"), "--section", "3,4,5,1,2"]
    assert main(args + ["--section", "6,7,8,9,10:0.6,0.0,0.8"]) == 0
    assert (tmp_path / "cli.csv").read_text() == path.read_text()
    for bad, words in (("0.6,0,0.9", "its length is 1.08166538"), ("0.6,0.8", "three components")):
        with pytest.raises(SystemExit) as exit_:
            main(args + ["--section", f"6,7,8,9,10:{bad}"])
        assert exit_.value.code == 2
        assert words in capsys.readouterr().err
    # given otherwise than on the command line, a section's normal is checked too
    bad = Probes(0, 1, 2, tuple(N), (Section(3, 4, 5, 1, 2, normal=(0.6, 0.0, 0.9)),))
    with pytest.raises(FigureError, match="section 0: the flap's normal must be a unit vector"):
        cycle_quantities(ds, PERIOD, bad)


def test_a_normal_is_for_3d_and_sections_need_it():
    with pytest.raises(FigureError, match="the flap's normal is for a 3D run"):
        cycle_quantities(dataset(), PERIOD, Probes(0, 1, 2, normal=(0.0, 1.0, 0.0)))
    with pytest.raises(FigureError, match="probe sections need the flap's normal"):
        cycle_quantities(septum_dataset(), PERIOD, Probes(0, 1, 2, sections=SECTIONS))
    with pytest.raises(FigureError, match="its length is 2"):
        cycle_quantities(septum_dataset(), PERIOD, Probes(0, 1, 2, normal=(0.0, 2.0, 0.0)))
    # the probes in the wrong order along n: the diameters are not positive
    backwards = Probes(0, 1, 2, normal=tuple(-N), sections=SECTIONS)
    with pytest.raises(FigureError, match="diameter along the flap's normal is not positive"):
        cycle_quantities(septum_dataset(), PERIOD, backwards)


# ------------------------------------------------------------- the flap at a snapshot

def write_snapshots(folder, times=(0.25, 0.5)):
    """A solver folder with a snapshot per time [s], laid out as the solver writes them:
    every cell with points of its own, the arrays velocity [m/s], displacement [m],
    pressure [Pa], J [1], and cell_state [1] and material_id [1] as point data constant on
    each cell (meshing/tags.json's ids: fluid 1, flap 3, outer_wall 5, entry_tear 6).
    A box x in [-12, 12] mm, y in [-6, 6] mm, z in [0, 20] mm: the flap the cells with x in
    [2.606, 3.606] mm, the outer wall |x| > 8 mm, fluid between. At t = 0.5 s the flap's
    points move by u = g n_f + 2 mm t_f (n_f = FLAP_NORMAL, t_f across it),
    g = -(1 + 0.5 (x - 2.606 mm) / 1 mm) (1 - (y / 6 mm)^2) sin(pi z / 20 mm) mm:
    u . n_f is largest in magnitude, -1.5 mm, at (3.606, 0, 10) mm; the fluid and the wall
    move by 5 mm along n_f, a flap cell converted to fluid (cell_state 2) and an open
    entry_tear cell (fluid) by 4 mm, none of which is the flap. At 0.25 s everything by
    half of that."""
    import pyvista as pv

    from meshing.tags import MATERIALS

    mm = 1e-3
    grid = pv.RectilinearGrid(np.array([-12, -8, -4, 2.606, 3.606, 8, 12]) * mm,
                              np.array([-6, -3, 0, 3, 6]) * mm,
                              np.array([0, 5, 10, 15, 20]) * mm)
    mesh = grid.cast_to_unstructured_grid().separate_cells()
    centres = mesh.cell_centers().points
    material = np.full(mesh.n_cells, MATERIALS["fluid"])
    state = np.zeros(mesh.n_cells)
    flap = (centres[:, 0] > 2.606 * mm) & (centres[:, 0] < 3.606 * mm)
    wall = np.abs(centres[:, 0]) > 8 * mm
    material[flap], state[flap] = MATERIALS["flap"], 1
    material[wall], state[wall] = MATERIALS["outer_wall"], 1
    # not the flap: a converted flap cell and an open tear at z in [15, 20] mm
    far = flap & (centres[:, 2] > 15 * mm)
    converted = far & (centres[:, 1] > 0)
    tear = far & (centres[:, 1] < 0)
    state[converted] = 2
    material[tear], state[tear] = MATERIALS["entry_tear"], 0
    cell_of_point = np.repeat(np.arange(mesh.n_cells), 8)  # each cell's own 8 points
    assert (mesh.cell_connectivity == np.arange(8 * mesh.n_cells)).all()
    x, y, z = (mesh.points[:, d] for d in range(3))
    n = np.asarray(FLAP_NORMAL)
    across = np.array([-n[1], n[0], 0.0])
    g = -(1 + 0.5 * (x - 2.606 * mm) / mm) * (1 - (y / (6 * mm)) ** 2) * np.sin(np.pi * z / (20 * mm)) * mm
    on_flap = flap[cell_of_point]
    u = np.where(on_flap[:, None], g[:, None] * n + 2 * mm * across, 5 * mm * n)
    u[(converted | tear)[cell_of_point]] = 4 * mm * n
    folder.mkdir(parents=True, exist_ok=True)
    records = []
    for k, t in enumerate(times):
        snapshot = mesh.copy()
        snapshot.point_data["velocity"] = np.zeros((mesh.n_points, 3))
        snapshot.point_data["displacement"] = u * t / times[-1]
        snapshot.point_data["pressure"] = np.zeros(mesh.n_points)
        snapshot.point_data["J"] = np.ones(mesh.n_points)
        snapshot.point_data["cell_state"] = state[cell_of_point]
        snapshot.point_data["material_id"] = material[cell_of_point].astype(float)
        name = f"solution-{k:04d}.vtu"
        snapshot.save(folder / name)
        records.append(f'    <DataSet timestep="{t}" group="" part="0" file="{name}"/>')
    (folder / "solution.pvd").write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        + "\n".join(records) + "\n  </Collection>\n</VTKFile>\n")
    return folder


FLAP_NORMAL = (0.6, 0.8, 0.0)  # 1, tilted in x-y: u . n is what is read, not u_x


def test_the_flap_figure_finds_the_largest_displacement_along_the_normal(tmp_path, capsys):
    from postprocess.figures import flap_figure

    folder = write_snapshots(tmp_path / "solver")
    paths, largest = flap_figure(folder, tmp_path / "figures" / "flap", 0.5, FLAP_NORMAL)
    # m, the flap's alone (the points are float32 in the VTU)
    assert largest == pytest.approx(-1.5e-3, rel=1e-6)
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.stat().st_size > 0 for p in paths)
    # the command line: an unknown time and a normal that is no unit vector are refused
    args = ["figures", "flap", str(folder), "-o", str(tmp_path / "cli")]
    assert main(args + ["--time", "0.3", "--normal", "0.6,0.8,0"]) == 2
    assert "no snapshot at t = 0.3 s (snapshots at: 0.25, 0.5 s)" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(args + ["--time", "0.5", "--normal", "1,1,0"])
    assert "its length is 1.41421356" in capsys.readouterr().err


def test_the_largest_failure_index_of_each_cycle(tmp_path):
    """With failure criteria the table gets each cycle's largest failure index: 0.5 + 0.2
    sin peaks at 0.7 on a step (t = T/4), in every cycle, so its periodicity is 0."""
    ds = dataset()
    ds["front_failure_index"] = ("time", 0.5 + 0.2 * np.sin(2 * np.pi * ds.time.values / PERIOD))
    rows = cycle_quantities(ds, PERIOD, PROBES)
    assert [r["front_failure_index_largest"] for r in rows] == pytest.approx([0.7] * 3, rel=1e-12)
    assert periodicity(rows)["front_failure_index_largest"] < 1e-12
    table, summary = write_cycles(ds, PERIOD, PROBES, tmp_path / "cycles.csv")
    assert "front_failure_index_largest[1]" in table.read_text().splitlines()[0].split(",")
    assert "the largest failure index beside fluid: 0.7" in summary
    assert "front_failure_index_largest" not in cycle_quantities(dataset(), PERIOD, PROBES)[0]


def test_the_flap_figure_of_a_curved_vessel_reads_u_along_the_local_normal(tmp_path):
    """In a vessel bent about the arc's axis y through C = (-40, 0, 0) mm, the flap's
    normal at a point is the direction from that axis. Each point displaced by
    1 mm times it (and 0.5 mm along y, across the normal) has u . n = 1 mm everywhere on
    the flap with the bend, and at most cos(53 - 25 degrees) = 0.88 mm with the single
    normal of a section 53 degrees along the arc (the flap's points lie within 25)."""
    import pyvista as pv

    from postprocess.figures import bent_normals, flap_figure

    mm = 1e-3  # m
    folder = write_snapshots(tmp_path / "solver")
    center, axis = (-40 * mm, 0.0, 0.0), (0.0, 1.0, 0.0)
    for vtu in sorted(folder.glob("solution-*.vtu")):
        snapshot = pv.read(vtu)
        radial = bent_normals(snapshot.points, (1.0, 0.0, 0.0), (center, axis))
        assert np.allclose(np.linalg.norm(radial, axis=1), 1, atol=1e-6)
        assert np.allclose(radial[:, 1], 0)  # normal to the arc's axis
        snapshot.point_data["displacement"] = 1 * mm * radial + 0.5 * mm * np.array(axis)
        snapshot.save(vtu)
    # the normal of a section at 53 degrees along the arc; the flap spans 0-25 degrees
    normal = (0.6, 0.0, 0.8)
    _, bent = flap_figure(folder, tmp_path / "bent", 0.5, normal, (center, axis))
    assert bent == pytest.approx(1 * mm, rel=1e-5)
    _, straight = flap_figure(folder, tmp_path / "straight", 0.5, normal)
    assert abs(straight) < 0.95 * bent
    # the command line takes both or neither
    args = ["figures", "flap", str(folder), "--time", "0.5", "--normal", "1,0,0",
            "-o", str(tmp_path / "cli")]
    assert main(args + ["--bend-center=-0.04,0,0", "--bend-axis", "0,1,0"]) == 0
    assert main(args + ["--bend-center=-0.04,0,0"]) == 2
