"""The convergence study's arithmetic against an exact model, q(h, dt) = q* + a h^2 + b dt
(second order in space, first in time), on a full grid and on the study's two series, and
the study on the tiny case through the workflow: its runs, its table, its figure."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
import xarray as xr

from postprocess.convergence import convergence_rows, observed_order, richardson, Quantity
from test_workflow import make_workdir, snakemake


def model(levels, steps, exact=3.0, a=0.8, b=-40.0):
    h = np.array([0.1 / 2 ** l for l in levels])
    dt = np.array(steps)
    values = exact + a * h[:, None] ** 2 + b * dt[None, :]
    coords = {"refinement": levels, "step": steps}
    return (xr.DataArray(values, dims=("refinement", "step"), coords=coords),
            xr.DataArray(np.ones_like(values), dims=("refinement", "step"), coords=coords))


def test_observed_orders_and_richardson_recover_the_model():
    values, wall = model([0, 1, 2], [2e-3, 1e-3, 5e-4])
    rows = convergence_rows(values, wall, Quantity("q", "1", "q"))
    assert rows[0]["order_space"] == pytest.approx(2.0, abs=1e-9)
    assert rows[0]["order_time"] == pytest.approx(1.0, abs=1e-9)
    # both extrapolations together give the exact value, so each run's estimated error is
    # its true error
    for r in rows:
        assert r["extrapolated"] == pytest.approx(3.0, rel=1e-12)
        h, dt = 0.1 / 2 ** r["refinement"], r["time_step"]
        assert r["estimated_error"] == pytest.approx(abs(0.8 * h ** 2 - 40.0 * dt), rel=1e-9)
        assert r["asymptotic"] == "yes"


def test_two_series_sharing_a_run_recover_the_model():
    """Mesh levels at dt = 1e-3 s and time steps on level 1, the grid's other points not
    run (NaN): the orders, the exact value and every run's true error are recovered."""
    values, wall = model([0, 1, 2], [2e-3, 1e-3, 5e-4])
    runs = (values.refinement == 1) | (values.step == 1e-3)
    rows = convergence_rows(values.where(runs), wall, Quantity("q", "1", "q"),
                            space_step=1e-3, time_level=1)
    assert {(r["refinement"], r["time_step"]) for r in rows} == {
        (0, 1e-3), (1, 1e-3), (2, 1e-3), (1, 2e-3), (1, 5e-4)}
    for r in rows:
        assert r["order_space"] == pytest.approx(2.0, abs=1e-9)
        assert r["order_time"] == pytest.approx(1.0, abs=1e-9)
        assert r["extrapolated"] == pytest.approx(3.0, rel=1e-12)
        h, dt = 0.1 / 2 ** r["refinement"], r["time_step"]
        assert r["estimated_error"] == pytest.approx(abs(0.8 * h ** 2 - 40.0 * dt), rel=1e-9)


def test_differences_that_do_not_shrink_are_not_extrapolated():
    values, wall = model([0, 1, 2], [2e-3, 1e-3, 5e-4])
    values.loc[{"refinement": 1}] += 0.5  # an outlier: no observed order
    rows = convergence_rows(values, wall, Quantity("q", "1", "q"))
    assert all(r["asymptotic"].startswith("no") and math.isnan(r["extrapolated"]) for r in rows)
    finest = float(values.sel(refinement=2, step=5e-4))
    assert all(r["estimated_error"] == pytest.approx(abs(r["value"] - finest)) for r in rows)
    assert math.isnan(observed_order(1.0, 1.0, 1.0))
    assert richardson(1.0, 1.25, 2.0) == pytest.approx(1.25 + 0.25 / 3)


TINY_CONVERGENCE = """
convergence:
  base: tiny
  set:
    output.probes: [[0.025, 0.02855], [0.01, 0.01575], [0.02, 0.028], [0.02, 0.02865]]
    output.times: [0.004]
    time.end: 0.004
  space: {refinements: [0, 1, 2], time_step: 1.0e-3}
  time: {time_steps: [2.0e-3, 1.0e-3, 5.0e-4], refinement: 1}
  times: [0.004]
  probes: {flap: 0, true_lumen: 2, false_lumen: 3}
"""


def test_tiny_convergence_study(tmp_path):
    """Five short runs of the tiny case (three levels at 1 ms, three steps on level 1):
    the table has every quantity for every run, with orders, and the work-precision figure
    is drawn; the grid's other points are not run."""
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + TINY_CONVERGENCE)
    run = snakemake(workdir, "--cores", "2", "convergence")
    assert run.returncode == 0, run.output
    with open(workdir / "results" / "convergence" / "convergence.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    names = {r["quantity"] for r in rows}
    assert {"flap_uy_rms", "p_max", "min_J_fluid", "flap_uy_0.004s",
            "tl_fl_pressure_difference_0.004s", "outlet_flow_rate_0.004s"} <= names
    assert len(rows) == 5 * len(names)
    runs = {(int(r["refinement"]), float(r["time_step"])) for r in rows}
    assert runs == {(0, 1e-3), (1, 1e-3), (2, 1e-3), (1, 2e-3), (1, 5e-4)}
    assert not (workdir / "results" / "sweeps" / "convergence" / "refinement=2_step=0.002").exists()
    for r in rows:
        assert math.isfinite(float(r["value"])) and float(r["wall_time"]) > 0
        assert r["units"]
    assert (workdir / "results" / "convergence" / "work_precision.png").is_file()
    assert "order in space" in run.output


def test_a_convergence_study_needs_three_levels(tmp_path):
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + TINY_CONVERGENCE.replace("[0, 1, 2]", "[0, 1]"))
    run = snakemake(workdir, "-n", "convergence")
    assert run.returncode != 0 and "refinements" in run.output, run.output


@pytest.mark.parametrize("change, entry", [
    ("time_step: 1.0e-3}", "convergence.space.time_step"),
    ("refinement: 1}", "convergence.time.refinement"),
])
def test_the_two_series_must_share_a_run(tmp_path, change, entry):
    workdir = make_workdir(tmp_path)
    config = workdir / "config" / "config.yaml"
    wrong = change.replace("1.0e-3", "3.0e-3").replace("1}", "4}")
    config.write_text(config.read_text() + TINY_CONVERGENCE.replace(change, wrong))
    run = snakemake(workdir, "-n", "convergence")
    assert run.returncode != 0 and entry in run.output, run.output
