"""Post-processing, on real short solver runs made here: the per-case netCDF time series,
the sweep dataset, the figures, and bad input."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import pyvista as pv
import xarray as xr
from PIL import Image

from postprocess import SolverOutputError, SweepCase, SweptParameter, write_case, write_sweep
from postprocess.figures import FigureError, paper_figures, sweep_figure, timeseries_figure
from solver_runs import INFLOW, LUMEN, inflow_ramp, inflow_rate, run_channel

END, DT = 0.005, 1e-3  # s


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("finished")
    run = run_channel(folder, end_time=END, output_times=(0.002, 0.005))
    assert run.returncode == 0, run.stdout + run.stderr
    return folder / "out"


@pytest.fixture(scope="module")
def timeseries(finished, tmp_path_factory) -> Path:
    return write_case(finished, tmp_path_factory.mktemp("nc") / "timeseries.nc")


def test_opens_with_xarray_and_netcdf4_and_everything_has_units(timeseries):
    ds = xr.open_dataset(timeseries)
    with netCDF4.Dataset(timeseries) as nc:
        for name, var in nc.variables.items():
            assert "units" in var.ncattrs(), f"{name} has no units"
            assert "long_name" in var.ncattrs(), f"{name} has no long_name"
            if var.dimensions and name not in nc.dimensions:
                assert var.filters()["zlib"], f"{name} is not compressed"
    assert ds.time.attrs["units"] == "s"
    for attr in ("Conventions", "title", "source", "history", "references"):
        assert ds.attrs[attr]
    # the case's physical parameters, each with its unit
    assert ds.attrs["solid_young_s_modulus"] == 4e5
    assert ds.attrs["solid_young_s_modulus_units"] == "Pa"
    assert ds.attrs["fluid_kinematic_viscosity_units"] == "m^2/s"
    # one meaning of "fluid" for det F, the solver's: converted cells included
    for name in ("min_J_fluid", "det_F_min_fluid", "det_F_p1_fluid"):
        assert "converted cells included" in ds[name].attrs["long_name"], name


def test_time_series_equal_the_solver_table(finished, timeseries):
    ds = xr.open_dataset(timeseries)
    header = (finished / "statistics.txt").read_text().splitlines()[0].split()
    table = np.loadtxt(finished / "statistics.txt", skiprows=1)
    assert len(ds.time) == round(END / DT) == len(table)
    for j, token in enumerate(header):
        name = token.split("[")[0]
        if name == "time":
            np.testing.assert_array_equal(ds.time.values, table[:, j])
        elif name.startswith("probe"):
            k, quantity = name[len("probe"):].split("_", 1)
            np.testing.assert_array_equal(ds[f"probe_{quantity}"].sel(probe=int(k)).values, table[:, j])
        else:
            np.testing.assert_array_equal(ds[name].values, table[:, j])


def test_snapshot_values_agree_with_direct_pyvista_evaluation(finished, timeseries):
    ds = xr.open_dataset(timeseries)
    for t, vtu in ((0.002, "solution-000002.vtu"), (0.005, "solution-000005.vtu")):
        mesh = pv.read(finished / vtu)
        state = np.asarray(mesh.point_data["cell_state"])
        fluid_points = (state == 0) | (state == 2)  # fluid and converted cells' nodes
        p = np.asarray(mesh.point_data["pressure"])[fluid_points]
        row = ds.sel(snapshot_time=t)
        assert float(row.pressure_max) == pytest.approx(p.max(), rel=1e-6)
        assert float(row.pressure_min) == pytest.approx(p.min(), rel=1e-6)
        speed = np.linalg.norm(np.asarray(mesh.point_data["velocity"]), axis=1)[fluid_points]
        assert float(row.velocity_magnitude_max) == pytest.approx(speed.max(), rel=1e-6)
        J = np.asarray(mesh.point_data["J"])
        assert float(row.det_F_min_solid) == pytest.approx(J[state == 1].min(), rel=1e-6)
        # det F over the fluid as the solver's table means it (min_J_fluid): every cell that
        # obeys the fluid equations, converted cells included, whose own minimum
        # (min_J_converted) it never exceeds. The snapshot's nodes are among the solver's det
        # F sample points (the element's nodes), so where the minimum lies on a node, as
        # here in a converted cell, the two agree to the VTU file's single precision; over
        # the originally-fluid cells alone (state 0) it would be larger by far.
        step = ds.sel(time=t)
        assert float(row.det_F_min_fluid) == pytest.approx(J[fluid_points].min(), rel=1e-6)
        assert float(row.det_F_min_fluid) == pytest.approx(float(step.min_J_fluid), rel=1e-6)
        assert float(row.det_F_min_fluid) <= float(row.det_F_min_converted)
        assert float(step.min_J_fluid) <= float(step.min_J_converted)
        assert J[state == 0].min() > float(step.min_J_fluid) + 1e-3  # the two meanings differ
        # inlet flux by another route: sample the velocity along the inlet and integrate
        line = mesh.sample_over_line((1e-9, 0, 0), (1e-9, mesh.bounds[3], 0), resolution=20000)
        y = np.asarray(line.points[:, 1])
        vx = np.asarray(line.point_data["velocity"])[:, 0]
        assert float(row.inlet_flow_rate) == pytest.approx(np.trapezoid(vx, y), rel=2e-3)
        # the paper's failure front: what the snapshot shows converted is what the solver
        # counted, and its area (pyvista's polygons) is the solver's quadrature of it, up to
        # the VTU file's single-precision coordinates: 6e-8 relative on y ~ 0.03 m is 2e-9 m
        # on 0.1 mm thin cells, 2e-5 relative. In the current configuration the snapshot's
        # sub-cells are straight while the solver integrates J over the curved Q2 cells: a
        # geometric discretisation difference, measured 8e-4 here.
        assert int(row.converted_cells_from_snapshot) == int(step.converted_cells) > 0
        assert float(row.false_lumen_size_reference) == pytest.approx(
            float(step.false_lumen_area_ref), rel=1e-4)
        assert float(row.false_lumen_size_current) == pytest.approx(
            float(step.false_lumen_area_cur), rel=5e-3)


def test_summary_says_what_fluid_means(timeseries):
    """python -m postprocess summary, as the workflow's summary.txt has it."""
    run = _cli("summary", timeseries)
    assert run.returncode == 0, run.stderr
    ds = xr.open_dataset(timeseries)
    k = int(np.argmin(ds.min_J_fluid.values))
    line = next(l for l in run.stdout.splitlines() if l.startswith("min det F fluid"))
    assert line == (f"min det F fluid     {ds.min_J_fluid.values[k]:.4g} at t = "
                    f"{ds.time.values[k]:.4g} s (converted cells included)")


def test_inlet_flux_is_the_prescribed_one(finished, timeseries):
    """The inlet flux of the snapshots equals the exact flux of the prescribed profile,
    within the error of integrating the quadratic profile piecewise linearly between the
    snapshot's nodes: sum h^3 |v''| / 12 (plus the two corner nodes, which the fixed wall
    ends set to 0 where the profile is -3.3 mm/s)."""
    ds = xr.open_dataset(timeseries)
    mesh = pv.read(finished / "solution-000005.vtu")
    at_inlet = np.isclose(mesh.points[:, 0], 0.0)
    y = np.unique(np.round(mesh.points[at_inlet, 1], 12))
    y = y[(y >= LUMEN[0] - 1e-12) & (y <= LUMEN[1] + 1e-12)]
    h = np.diff(y)
    for t in ds.snapshot_time.values:
        ramp = inflow_ramp(t)
        bound = ramp * (np.sum(h**3) * abs(2 * INFLOW[0]) / 12
                        + 2 * abs(np.polyval(INFLOW, LUMEN[0])) * h.max() / 2)
        assert abs(float(ds.inlet_flow_rate.sel(snapshot_time=t)) - inflow_rate(t)) <= bound


def test_cf_compliance(timeseries):
    """The IOOS compliance checker's CF 1.10 suite: no failed check but one. That one asks
    the coordinate 'time' for standard_name 'time', which CF allows only with units
    '<unit> since <epoch>'; simulated time is a duration since the start of the run, kept
    in plain seconds on purpose (so that xarray does not turn it into dates)."""
    checker = Path(sys.executable).parent / "compliance-checker"
    run = subprocess.run([str(checker), "--test=cf:1.10", "-f", "json", "-o", "-", str(timeseries)],
                         capture_output=True, text=True, timeout=300)
    report = json.loads(run.stdout)["cf:1.10"]
    failed = []
    for priority in ("high_priorities", "medium_priorities"):
        for check in report[priority]:
            if check["value"][0] < check["value"][1]:
                msgs = [m for m in check["msgs"]
                        if m != "Coordinate variable 'time' should have standard_name='time', found: 'None'"]
                if msgs:
                    failed.append((check["name"], msgs))
    assert not failed, failed


# ----------------------------------------------------------------------------- sweep

E_VALUES, SCALES = (4e5, 8e5), (0.5, 1.0)
FAILING = (8e5, 1.0)  # its inflow jumps after 2.5 ms: the solver stops after step 2


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    cases = []
    for E in E_VALUES:
        for scale in SCALES:
            folder = root / f"E{E:g}_s{scale:g}"
            failing = (E, scale) == FAILING
            run = run_channel(folder, youngs_modulus=E, scale=scale, end_time=END,
                              output_times=(0.005,) if not failing else (),
                              blow_up_after=0.0025 if failing else None)
            assert (run.returncode != 0) == failing, run.stdout + run.stderr
            cases.append(SweepCase(folder / "out", {"youngs_modulus": E, "inflow_scale": scale}))
    # and a case that failed before its first step: no output at all
    empty = root / "empty" / "out"
    empty.mkdir(parents=True)
    params = [SweptParameter("youngs_modulus", "Pa", "Young's modulus of the wall"),
              SweptParameter("inflow_scale", "1", "scale of the inflow profile")]
    return params, cases, empty


def test_sweep_aggregates_with_failed_case(sweep, tmp_path):
    params, cases, _ = sweep
    path = write_sweep(params, cases, tmp_path / "sweep.nc")
    ds = xr.open_dataset(path)
    assert ds.p_max.dims == ("youngs_modulus", "inflow_scale", "time")
    assert list(ds.youngs_modulus.values) == list(E_VALUES)
    assert ds.youngs_modulus.attrs["units"] == "Pa"
    for case in cases:
        key = dict(case.values)
        own = xr.open_dataset(write_case(case.folder, tmp_path / "own.nc"))
        row = ds.sel(**key)
        n = len(own.time)
        np.testing.assert_array_equal(row.p_max.values[:n], own.p_max.values)
        if (key["youngs_modulus"], key["inflow_scale"]) == FAILING:
            assert str(row.status.values) == "ended early"
            assert float(row.end_time) == pytest.approx(0.002)
            assert np.all(np.isnan(row.p_max.values[n:])) and n == 2
        else:
            assert str(row.status.values) == "finished"
            assert float(row.end_time) == pytest.approx(END)
            assert not np.any(np.isnan(row.p_max.values))


def test_sweep_case_without_output_is_nan_not_dropped(sweep, tmp_path):
    params, cases, empty = sweep
    with_empty = cases + [SweepCase(empty, {"youngs_modulus": 1.2e6, "inflow_scale": 0.5})]
    ds = xr.open_dataset(write_sweep(params, with_empty, tmp_path / "sweep.nc"))
    row = ds.sel(youngs_modulus=1.2e6, inflow_scale=0.5)
    assert str(row.status.values) == "no output"
    assert np.all(np.isnan(row.p_max.values))
    # a combination that was never run is "no output" too
    assert str(ds.sel(youngs_modulus=1.2e6, inflow_scale=1.0).status.values) == "no output"


# --------------------------------------------------------------------------- figures

def _check_image(path: Path, size: tuple[int, int]) -> None:
    image = np.asarray(Image.open(path).convert("RGB")).astype(float)
    assert image.shape[1::-1] == size
    assert image.std() > 10, f"{path} looks blank"
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50, f"{path} has hardly any colours"


def test_paper_figures(finished, tmp_path):
    fig1, fig1_pdf, fig2, fig2_pdf = paper_figures(finished, tmp_path, fig1_time=0.002,
                                                   fig2_time=0.005)
    _check_image(fig1, (1600, 700))
    _check_image(fig2, (1600, 1400))
    for pdf in (fig1_pdf, fig2_pdf):
        assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 10_000


def test_paper_figures_with_fixed_colour_limits_are_reproducible(finished, tmp_path):
    """Same data and limits, same picture, pixel for pixel."""
    clims = {"pressure": (-50.0, 300.0), "velocity_magnitude": (0.0, 0.2)}
    a = paper_figures(finished, tmp_path / "a", 0.002, 0.005, clims)
    b = paper_figures(finished, tmp_path / "b", 0.002, 0.005, clims)
    for pa, pb in zip(a[::2], b[::2]):
        assert np.array_equal(np.asarray(Image.open(pa)), np.asarray(Image.open(pb)))


def test_time_series_and_sweep_figures(timeseries, sweep, tmp_path):
    for path in timeseries_figure(timeseries, tmp_path / "ts"):
        assert path.stat().st_size > 10_000
    _check_image(tmp_path / "ts.png", (1200, 840))
    params, cases, _ = sweep
    nc = write_sweep(params, cases, tmp_path / "sweep.nc")
    for path in sweep_figure(nc, "p_max", tmp_path / "sweep_pmax", reduce="max"):
        assert path.stat().st_size > 5_000
    _check_image(tmp_path / "sweep_pmax.png", (1200, 840))
    # a quantity per probe, as its RMS over the run; the probe must be named and exist
    for path in sweep_figure(nc, "probe_uy", tmp_path / "sweep_flap", reduce="rms", probe=0):
        assert path.stat().st_size > 5_000
    with pytest.raises(FigureError, match="say which"):
        sweep_figure(nc, "probe_uy", tmp_path / "x", reduce="rms")
    with pytest.raises(FigureError, match="no probe 7"):
        sweep_figure(nc, "probe_uy", tmp_path / "x", reduce="rms", probe=7)


# ------------------------------------------------------------------------- bad input

def _cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "postprocess", *map(str, args)],
                          capture_output=True, text=True)


def test_folder_without_solver_output(tmp_path):
    out = tmp_path / "ts.nc"
    run = _cli("case", tmp_path, "-o", out)
    assert run.returncode == 2
    assert "no solver output (statistics.txt is missing)" in run.stderr
    assert not out.exists()


def test_truncated_table(finished, tmp_path):
    broken = tmp_path / "case"
    shutil.copytree(finished, broken)
    table = broken / "statistics.txt"
    lines = table.read_text().splitlines()
    table.write_text("\n".join(lines[:-1] + [" ".join(lines[-1].split()[:5])]) + "\n")
    out = tmp_path / "ts.nc"
    run = _cli("case", broken, "-o", out)
    assert run.returncode == 2
    assert f"statistics.txt:{len(lines)}:" in run.stderr and "truncated" in run.stderr
    assert not out.exists() and list(tmp_path.glob("*.nc*")) == []


def test_unfinished_run(finished, tmp_path):
    running = tmp_path / "case"
    shutil.copytree(finished, running)
    (running / "statistics.txt").rename(running / "statistics.txt.tmp")
    with pytest.raises(SolverOutputError, match="has not finished"):
        write_case(running, tmp_path / "ts.nc")
    assert not (tmp_path / "ts.nc").exists()


def test_missing_snapshot_for_figure_time(finished, tmp_path):
    """The figure times are checked before anything is drawn: no file at all."""
    run = _cli("figures", "paper", finished, "--out", tmp_path / "figs", "--fig1-time", "0.7")
    assert run.returncode == 2
    assert "no snapshot at t = 0.7 s (snapshots at: 0.002, 0.005 s)" in run.stderr
    assert not (tmp_path / "figs").exists()
    with pytest.raises(FigureError):
        paper_figures(finished, tmp_path / "figs2", fig1_time=0.002, fig2_time=0.9)
    assert not (tmp_path / "figs2").exists()
