"""Bad input is refused with a message naming the entry, before any job or assembly starts,
and nothing that looks finished is written: NaN and infinity anywhere in a case file or
the config, output times outside the run, and the entries that are each in range but do
not fit together (time step and end time, probes and failure front outside the channel,
sweeps whose points would collide).

Most cases go through the workflow's own validation code (workflow/rules/common.smk, run
as Snakemake runs it at parse time, in milliseconds); a few go through `snakemake` itself,
`python -m meshing` and `python workflow/scripts/solver_parameters.py`, end to end."""

from __future__ import annotations

import copy
import math
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from conftest import ROOT
from meshing import EntryError
from test_workflow import _jobs, make_workdir, snakemake

NAN, INF = math.nan, math.inf
# The tiny case of make_workdir: time.end 0.003 s in steps of 0.001 s, output at 0.003 s,
# the paper's channel (0.05 m long, 0.0315 m high) on a tiny mesh.
TINY_SWEEP = {"base": "tiny", "vary": {"rupture.failure_speed": [0.0045, 0.02],  # m/s
                                       "physics.solid.youngs_modulus": [4.0e5, 8.0e5]}}  # Pa


@pytest.fixture
def workdir(tmp_path) -> Path:
    return make_workdir(tmp_path)


def files_under(folder: Path) -> set[Path]:
    return {p.relative_to(folder) for p in folder.rglob("*")}


def validate(workdir: Path) -> dict:
    """Run the workflow's validation (common.smk) on ``workdir`` as Snakemake does when it
    reads the Snakefile, and return what it defines (CASES, SWEEPS, ...)."""
    config = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    names = {"config": config, "workflow": SimpleNamespace(basedir=str(ROOT)),
             "__name__": "common_smk"}
    source = ROOT / "workflow" / "rules" / "common.smk"
    cwd = os.getcwd()
    os.chdir(workdir)  # the case files are read from config/cases/, relative to it
    try:
        exec(compile(source.read_text(), str(source), "exec"), names)
    finally:
        os.chdir(cwd)
    return names


def refused(workdir: Path, *message: str) -> str:
    """Validation fails with a message holding each of ``message``, and writes nothing."""
    before = files_under(workdir)
    with pytest.raises(ValueError) as err:
        validate(workdir)
    for words in message:
        assert words in str(err.value), str(err.value)
    assert files_under(workdir) == before
    return str(err.value)


def edit_case(workdir: Path, edit, name: str = "tiny") -> None:
    path = workdir / "config" / "cases" / f"{name}.yaml"
    case = yaml.safe_load(path.read_text())
    edit(case)
    path.write_text(yaml.safe_dump(case))


def set_entry(case: dict, dotted: str, value) -> None:
    *parents, last = dotted.split(".")
    for key in parents:
        case = case[key]
    case[last] = value


def add_config(workdir: Path, entries: dict) -> None:
    path = workdir / "config" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config.update(entries)
    path.write_text(yaml.safe_dump(config, sort_keys=False))


def test_the_tiny_case_itself_is_accepted(workdir):
    """The baseline every test below changes one entry of."""
    add_config(workdir, {"sweeps": {"s": TINY_SWEEP}})
    names = validate(workdir)
    assert "tiny" in names["CASES"] and len(names["SWEEPS"]["s"]) == 4


# --------------------------------------------------------------- NaN and infinity

NON_FINITE = [
    # (entry of the case, value, what the message names)
    ("rupture.failure_speed", NAN, "rupture.failure_speed: must be a finite number, got nan"),
    ("rupture.front_start", -INF, "rupture.front_start: must be a finite number, got -inf"),
    ("physics.solid.youngs_modulus", INF, "physics.solid.youngs_modulus: must be a finite number, got inf"),
    ("physics.fluid.density", NAN, "physics.fluid.density: must be a finite number"),
    ("time.end", INF, "time.end: must be a finite number, got inf"),
    ("inflow.ramp_time", NAN, "inflow.ramp_time: must be a finite number"),
    ("output.times", [0.001, NAN], "output.times[1]: must be a finite number, got nan"),
    ("output.probes", [[0.025, 0.02855], [NAN, 0.01]], "output.probes[1][0]: must be a finite"),
    ("mesh.length", NAN, "mesh.length: must be a finite number, got nan"),
    ("mesh.max_growth", INF, "mesh.max_growth: must be a finite number, got inf"),
]


@pytest.mark.parametrize("entry,value,message", NON_FINITE, ids=[c[0] for c in NON_FINITE])
def test_non_finite_case_entry_is_named(workdir, entry, value, message):
    edit_case(workdir, lambda case: set_entry(case, entry, value))
    refused(workdir, f"tiny.yaml: {message}")


def test_nan_in_a_case_file_stops_snakemake_before_any_job(workdir):
    """As a user types it: YAML's .nan, through snakemake itself. Without the check the
    whole chain ran to a summary.txt."""
    path = workdir / "config" / "cases" / "tiny.yaml"
    path.write_text(path.read_text().replace("failure_speed: 0.0045", "failure_speed: .nan"))
    assert "failure_speed: .nan" in path.read_text()
    run = snakemake(workdir)
    assert run.returncode != 0
    assert "tiny.yaml: rupture.failure_speed: must be a finite number, got nan" in run.output
    assert not (workdir / "results").exists()


@pytest.mark.parametrize("where,sweep,message", [
    ("vary", {**TINY_SWEEP, "vary": {"rupture.failure_speed": [0.0045, NAN]}},
     "config: sweeps.s.vary.rupture.failure_speed[1]: must be a finite number, got nan"),
    ("set", {**TINY_SWEEP, "set": {"physics.fluid.density": INF}},
     "config: sweeps.s.set.physics.fluid.density: must be a finite number, got inf"),
])
def test_non_finite_sweep_entry_is_named(workdir, where, sweep, message):
    add_config(workdir, {"sweeps": {"s": sweep}})
    refused(workdir, message)


def test_nan_in_a_sweep_stops_snakemake_before_any_job(workdir):
    config = workdir / "config" / "config.yaml"
    config.write_text(config.read_text() + "sweeps:\n  s:\n    base: tiny\n    vary:\n"
                      "      rupture.failure_speed: [0.0045, .nan]\n"
                      "      physics.solid.youngs_modulus: [4.0e+5, 8.0e+5]\n")
    run = snakemake(workdir, "sweep")
    assert run.returncode != 0
    assert "sweeps.s.vary.rupture.failure_speed[1]: must be a finite number, got nan" in run.output
    assert not (workdir / "results").exists()


def test_meshing_refuses_nan_and_writes_no_mesh(workdir, tmp_path):
    """python -m meshing channel --config CASE --section mesh, as the mesh job runs it."""
    case = workdir / "config" / "cases" / "tiny.yaml"
    case.write_text(case.read_text().replace("length: 0.05", "length: .nan"))
    mesh = tmp_path / "out" / "mesh.msh"
    run = subprocess.run([sys.executable, "-m", "meshing", "channel", "--config", str(case),
                          "--section", "mesh", "-o", str(mesh)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2
    assert "meshing: error: channel.length: must be a finite number, got nan" in run.stderr
    assert not (tmp_path / "out").exists()  # neither mesh nor sidecar, not even the folder


def test_solver_parameters_script_refuses_nan_and_writes_nothing(workdir, tmp_path):
    """python workflow/scripts/solver_parameters.py CASE MESH OUT_DIR > case.prm: no
    parameter file text at all, so a redirected case.prm stays empty."""
    case = workdir / "config" / "cases" / "tiny.yaml"
    case.write_text(case.read_text().replace("failure_speed: 0.0045", "failure_speed: .inf"))
    job = tmp_path / "job"
    job.mkdir()
    run = subprocess.run([sys.executable, str(ROOT / "workflow" / "scripts" / "solver_parameters.py"),
                          str(case), str(job / "mesh.msh"), str(job / "out")],
                         capture_output=True, text=True, cwd=job)
    assert run.returncode == 2
    assert f"{case}: rupture.failure_speed: must be a finite number, got inf" in run.stderr
    assert run.stdout == ""
    assert list(job.iterdir()) == []


def test_write_case_script_refuses_nan_and_writes_no_case_file(tmp_path):
    """Rule case_file's script, with the snakemake object it gets: the case as run is
    never written with a NaN in it."""
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection.yaml").read_text())
    case["rupture"]["failure_speed"] = NAN
    out, log = tmp_path / "case.yaml", tmp_path / "case_file.log"
    job = SimpleNamespace(output=[str(out)], log=[str(log)], params=SimpleNamespace(case=case))
    script = ROOT / "workflow" / "scripts" / "write_case.py"
    with pytest.raises(EntryError, match=r"^rupture\.failure_speed: must be a finite number"):
        exec(compile(script.read_text(), str(script), "exec"), {"snakemake": job})
    assert not out.exists() and not log.exists()


# ----------------------------------------------------- output times and time steps

def test_output_time_past_the_end_is_refused_before_any_job(workdir):
    """The solver writes no snapshot for it, and exits 0."""
    edit_case(workdir, lambda case: case["output"].update(times=[0.001, 0.004]))
    run = snakemake(workdir)
    assert run.returncode != 0
    assert ("tiny.yaml: output.times[1]: 0.004 s lies outside the run, [0, 0.003] s "
            "(time.end = 0.003 s)") in run.output
    assert not (workdir / "results").exists()


def test_sweep_setting_an_end_before_the_base_output_time_is_refused(workdir):
    """set: {time.end: 0.002} leaves the base case's snapshot at 0.003 s past every
    point's end; checked after set and vary are applied."""
    add_config(workdir, {"sweeps": {"s": {**TINY_SWEEP, "set": {"time.end": 0.002}}},
                         "default_sweep": "s"})
    message = refused(workdir, "sweeps.s, point ",
                      "output.times[0]: 0.003 s lies outside the run, [0, 0.002] s "
                      "(time.end = 0.002 s)")
    assert "failure_speed=0.0045_youngs_modulus=400000" in message
    run = snakemake(workdir, "sweep")
    assert run.returncode != 0 and "output.times[0]: 0.003 s lies outside the run" in run.output
    assert not (workdir / "results").exists()


def test_sweep_that_also_sets_the_output_times_is_accepted(workdir):
    """The fix for the sweep above: set the snapshots the shorter runs can write."""
    add_config(workdir, {"sweeps": {"s": {**TINY_SWEEP, "set": {"time.end": 0.002,
                                                                "output.times": [0.002]}}}})
    assert len(validate(workdir)["SWEEPS"]["s"]) == 4


BAD_CASES = [
    # (id, edit of the tiny case, words of the message, the entry first)
    ("step longer than the run", lambda c: c["time"].update(step=0.01),
     "time.step: 0.01 s is longer than the run, time.end = 0.003 s"),
    ("end not positive", lambda c: c["time"].update(end=0.0),
     "time.end: 0.0 is less than or equal to the minimum of 0"),
    ("end between two steps", lambda c: c["time"].update(end=0.0035),
     "time.end: 0.0035 s is not a whole number of time steps (time.step = 0.001 s): the "
     "solver would run to 0.004 s"),
    ("negative output time", lambda c: c["output"].update(times=[-0.001]),
     "output.times[0]: -0.001 is less than the minimum of 0"),
    ("two output times on one step", lambda c: c["output"].update(times=[0.002, 0.0021]),
     "output.times[1]: 0.0021 s falls on the same time step as output.times[0] = 0.002 s "
     "(t = 0.002 s, time.step = 0.001 s)"),
    ("an output time twice", lambda c: c["output"].update(times=[0.003, 0.003]),
     "output.times[1]: 0.003 s falls on the same time step as output.times[0]"),
    # the channel: x in [0, 0.05] m, y in [0, 0.003 + 0.0255 + 0.003] m
    ("probe past the outlet", lambda c: c["output"].update(probes=[[0.025, 0.02855], [0.06, 0.01]]),
     "output.probes[1]: (0.06, 0.01) m lies outside the channel, [0, 0.05] x [0, 0.0315] m"),
    ("probe below the lower wall", lambda c: c["output"].update(probes=[[0.01, -0.001]]),
     "output.probes[0]: (0.01, -0.001) m lies outside the channel"),
    ("probe with three coordinates", lambda c: c["output"].update(probes=[[0.01, 0.01, 0.0]]),
     "output.probes[0]: the channel is 2D: give x, y in m, got 3 coordinates"),
    ("front past the outlet", lambda c: c["rupture"].update(front_start=0.06),
     "rupture.front_start: 0.06 m lies at or past the outlet (mesh.length = 0.05 m)"),
    ("front never reaching the inlet", lambda c: c["rupture"].update(front_start=-0.01),
     "rupture.front_start: the failure front x = front_start + failure_speed t stays behind "
     "the inlet (x = 0 m) for the whole run"),
    ("entry tear failing without a tear", lambda c: c["rupture"].update(
        materials=["rupturable_layer", "entry_tear"]),
     "rupture.materials: lists entry_tear, but the mesh has none (mesh.entry_tear is null)"),
    ("a failing material twice", lambda c: c["rupture"].update(
        materials=["rupturable_layer", "rupturable_layer"]),
     "rupture.materials: ['rupturable_layer', 'rupturable_layer'] has non-unique elements"),
    ("tear past the outlet", lambda c: c["mesh"].update(entry_tear={"x_start": 0.06, "x_end": 0.07}),
     "mesh.entry_tear.x_start: 0.06 m lies outside the channel's interior (0, 0.05) m"),
    ("tear ending past the outlet", lambda c: c["mesh"].update(entry_tear={"x_start": 0.04, "x_end": 0.07}),
     "mesh.entry_tear.x_end: 0.07 m must lie between x_start = 0.04 m and the outlet at 0.05 m"),
    ("zero fluid density", lambda c: c["physics"]["fluid"].update(density=0.0),
     "physics.fluid.density: 0.0 is less than or equal to the minimum of 0"),
    ("negative viscosity", lambda c: c["physics"]["fluid"].update(kinematic_viscosity=-3.5e-6),
     "physics.fluid.kinematic_viscosity: -3.5e-06 is less than or equal to the minimum of 0"),
    ("negative solid density", lambda c: c["physics"]["solid"].update(density=-1200.0),
     "physics.solid.density: -1200.0 is less than or equal to the minimum of 0"),
    ("zero Young's modulus", lambda c: c["physics"]["solid"].update(youngs_modulus=0),
     "physics.solid.youngs_modulus: 0 is less than or equal to the minimum of 0"),
    ("incompressible Poisson ratio", lambda c: c["physics"]["solid"].update(poisson_ratio=0.5),
     "physics.solid.poisson_ratio: 0.5 is greater than or equal to the maximum of 0.5"),
    ("zero alpha_u", lambda c: c["physics"]["mesh_motion"].update(alpha_u=0),
     "physics.mesh_motion.alpha_u: 0 is less than or equal to the minimum of 0"),
    ("unknown entry", lambda c: c["time"].update(ende=1.0),
     "time: Additional properties are not allowed ('ende' was unexpected)"),
    ("adaptive without tolerances", lambda c: c["time"].update(adaptive={}),
     "time.adaptive: 'velocity_tolerance' is a required property"),
    ("zero velocity tolerance", lambda c: c["time"].update(
        adaptive={"velocity_tolerance": 0.0, "displacement_tolerance": 1e-6}),
     "time.adaptive.velocity_tolerance: 0.0 is less than or equal to the minimum of 0"),
    ("largest adaptive step below the smallest", lambda c: c["time"].update(
        adaptive={"velocity_tolerance": 1e-2, "displacement_tolerance": 1e-6,
                  "maximum_step": 1e-6}),
     "time.adaptive.maximum_step: 1e-06 s is below the smallest step, time.minimum_step = "
     "1e-05 s"),
    ("safety factor of 1", lambda c: c["time"].update(
        adaptive={"velocity_tolerance": 1e-2, "displacement_tolerance": 1e-6,
                  "safety_factor": 1.0}),
     "time.adaptive.safety_factor: 1.0 is greater than or equal to the maximum of 1"),
    ("waveform with no period", lambda c: c["inflow"].update(waveform={"period": 0.0}),
     "inflow.waveform.period: 0.0 is less than or equal to the minimum of 0"),
    ("waveform as table and series", lambda c: c["inflow"].update(waveform={
        "period": 1.0, "mean": 1.0, "table": [[0.0, 1.0], [0.3, 2.0], [0.6, 1.0]]}),
     "inflow.waveform.table: give the table or the series (mean), not both"),
    ("waveform table past its period", lambda c: c["inflow"].update(waveform={
        "period": 1.0, "table": [[0.0, 1.0], [0.5, 2.0], [1.0, 1.0]]}),
     "inflow.waveform.table: the times [0.0, 0.5, 1.0] s must increase within [0, period = 1 s)"),
    ("waveform harmonics without a table", lambda c: c["inflow"].update(waveform={
        "period": 1.0, "cos": [0.5], "harmonics": 3}),
     "inflow.waveform.harmonics: is for a table; there is none"),
    ("negative support stiffness", lambda c: c.update(support={"stiffness": -1.0}),
     "support.stiffness: -1.0 is less than the minimum of 0"),
    ("support of nothing", lambda c: c.update(support={"stiffness": 0.0, "damping": 0.0}),
     "support: needs a stiffness or a damping above 0"),
    ("negative backflow beta", lambda c: c.update(outlet={"backflow_stabilization": -0.2}),
     "outlet.backflow_stabilization: -0.2 is less than the minimum of 0"),
    ("negative Windkessel resistance", lambda c: c.update(outlet={"windkessel": {
        **{"proximal_resistance": 6.4e5, "compliance": 1.3e-7, "distal_resistance": 1.0e7}, "proximal_resistance": -1.0}}),
     "outlet.windkessel.proximal_resistance: -1.0 is less than the minimum of 0"),
    ("Windkessel without compliance", lambda c: c.update(outlet={"windkessel": {
        **{"proximal_resistance": 6.4e5, "compliance": 1.3e-7, "distal_resistance": 1.0e7}, "compliance": 0.0}}),
     "outlet.windkessel.compliance: 0.0 is less than or equal to the minimum of 0"),
    ("Windkessel without distal resistance", lambda c: c.update(outlet={"windkessel": {
        "proximal_resistance": 1.0, "compliance": 1.0}}),
     "outlet.windkessel: 'distal_resistance' is a required property"),
    ("pressure ramp without a Windkessel", lambda c: c.update(outlet={"pressure_ramp_time": 0.1}),
     "outlet.pressure_ramp_time: ramps Windkessel pressures, and there is none"),
    ("resistance scale without a Windkessel", lambda c: c.update(outlet={"resistance_scale": 2.0}),
     "outlet.resistance_scale: scales Windkessel resistances, and there is none"),
    ("resistance scale not positive", lambda c: c.update(outlet={"resistance_scale": 0.0}),
     "outlet.resistance_scale: 0.0 is less than or equal to the minimum of 0"),
    ("waveform table past its table period", lambda c: c["inflow"].update(waveform={
        "period": 0.5, "table_period": 1.0, "table": [[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]]}),
     "inflow.waveform.table: the times [0.0, 0.5, 1.0] s must increase within [0, table_period = 1 s)"),
    ("table period without a table", lambda c: c["inflow"].update(waveform={
        "period": 0.5, "table_period": 1.0, "mean": 1.0}),
     "inflow.waveform.table_period: is for a table; there is none"),
    ("open false lumen that also fails", lambda c: c.update(false_lumen={"open": True}),
     "rupture.materials: lists rupturable_layer, which an open false lumen (false_lumen) makes "
     "fluid from the start"),
    ("open false lumen without a tear", lambda c: (c.pop("rupture"), c.update(false_lumen={"open": True})),
     "false_lumen: an open false lumen needs an entry tear (mesh.entry_tear)"),
    ("re-entry tear without the hoop spring", lambda c: (c.pop("rupture"), c["mesh"].update(
        entry_tear={"x_start": 0.01, "x_end": 0.015}, reentry_tear={"x_start": 0.03, "x_end": 0.035}),
        c.update(false_lumen={"open": True})),
     "mesh.reentry_tear: cuts the flap between the two tears loose from the walls"),
    ("false lumen closed by false_lumen", lambda c: c.update(false_lumen={"open": False}),
     "false_lumen.open: True was expected"),
    ("unknown failure criterion", lambda c: c["rupture"].update(criteria=[
        {"materials": ["flap"], "measure": "von_mises", "strength": 1e4}]),
     "rupture.criteria[0].measure: 'von_mises' is not one of ['max_principal_stress', "
     "'strain_energy_density']"),
    ("zero strength", lambda c: c["rupture"].update(criteria=[
        {"materials": ["flap"], "measure": "max_principal_stress", "strength": 0.0}]),
     "rupture.criteria[0].strength: 0.0 is less than or equal to the minimum of 0"),
    ("negative nonlocal length", lambda c: c["rupture"].update(nonlocal_length=-1e-3),
     "rupture.nonlocal_length: -0.001 is less than the minimum of 0"),
    ("two criteria on one material", lambda c: c["rupture"].update(criteria=[
        {"materials": ["flap"], "measure": "max_principal_stress", "strength": 1e4},
        {"materials": ["flap"], "measure": "strain_energy_density", "strength": 1.0}]),
     "rupture.criteria[1].materials: lists flap, which rupture.criteria[0].materials gives a "
     "criterion already"),
    ("criterion on a tear the mesh lacks", lambda c: c["rupture"].update(criteria=[
        {"materials": ["entry_tear"], "measure": "max_principal_stress", "strength": 1e4}]),
     "rupture.criteria[0].materials: lists entry_tear, but the mesh has none"),
    ("criterion on an open false lumen", lambda c: (c.pop("rupture"), c["mesh"].update(
        entry_tear={"x_start": 0.02, "x_end": 0.03}), c.update(false_lumen={"open": True}, rupture={
            "criteria": [{"materials": ["rupturable_layer"], "measure": "max_principal_stress",
                          "strength": 1e4}]})),
     "rupture.criteria[0].materials: lists rupturable_layer, which an open false lumen"),
    ("front without its materials", lambda c: c["rupture"].pop("materials"),
     "rupture: 'materials' is a dependency of 'front_start'"),
    ("probe role without its probe", lambda c: c["output"].update(
        probe_roles={"flap": 0, "true_lumen": 0, "false_lumen": 3}),
     "output.probe_roles.false_lumen: probe 3 does not exist: output.probes has"),
    ("no MPI process", lambda c: c.update(parallel={"processes": 0}),
     "parallel.processes: 0 is less than the minimum of 1"),
    ("MPI processes in words", lambda c: c.update(parallel={"processes": "two"}),
     "parallel.processes: 'two' is not of type 'integer'"),
    ("half an MPI process", lambda c: c.update(parallel={"processes": 1.5}),
     "parallel.processes: 1.5 is not of type 'integer'"),
]


def test_a_waveform_table_is_fitted_by_its_fourier_series(workdir):
    """A table sampled from a known series gives that series back (up to the error of
    linear interpolation between 200 samples, ~(2 pi 2 / 200)^2 / 8 of the amplitude)."""
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    period = 0.8  # s
    t = [period * k / 200 for k in range(200)]
    g = [1.0 + 0.5 * math.cos(2 * math.pi * s / period) + 0.2 * math.sin(4 * math.pi * s / period)
         for s in t]
    mean, cos, sin = solver_parameters.fourier_coefficients(
        {"period": period, "table": [list(p) for p in zip(t, g)], "harmonics": 3})
    assert mean == pytest.approx(1.0, abs=1e-4)
    assert cos == pytest.approx([0.5, 0.0, 0.0], abs=1e-3)
    assert sin == pytest.approx([0.0, 0.2, 0.0], abs=1e-3)


def test_a_table_of_another_cycle_is_stretched_to_the_period(workdir):
    """A table of a 1 s cycle at a period of 0.5 s (120 per minute) is the same waveform
    in half the time: the same coefficients, the frequency doubled; the mean flow stays."""
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    table = [[0.0, 0.0], [0.1, 1.0], [0.35, -0.1], [0.6, 0.05]]
    one = solver_parameters.fourier_coefficients({"period": 1.0, "table": table, "harmonics": 6})
    half = solver_parameters.fourier_coefficients(
        {"period": 0.5, "table_period": 1.0, "table": table, "harmonics": 6})
    assert half[0] == pytest.approx(one[0], rel=1e-12)
    assert half[1] == pytest.approx(one[1], rel=1e-9) and half[2] == pytest.approx(one[2], rel=1e-9)
    assert "2*pi/0.5*t" in solver_parameters.waveform_expression(
        {"period": 0.5, "table_period": 1.0, "table": table, "harmonics": 6})


def test_the_resistance_scale_multiplies_both_resistances_of_every_outlet(workdir):
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    rcr = {"proximal_resistance": 6.4e5, "compliance": 1.8e-7, "distal_resistance": 1.05e7,
           "initial_pressure": 1.07e4}
    assert solver_parameters.windkessel_numbers(rcr, 2.0) == "1280000, 1.8e-07, 21000000, 0, 10700"
    assert solver_parameters.windkessel_numbers(rcr) == "640000, 1.8e-07, 10500000, 0, 10700"


def test_waveform_support_and_backflow_reach_the_solver(workdir):
    """The waveform multiplies the inflow (after the ramp), the support goes onto both outer
    surfaces, beta onto the outlet; the solver runs the tiny case with them."""
    edit_case(workdir, lambda c: (
        c["inflow"].update(waveform={"period": 0.002, "mean": 1.0, "cos": [0.5], "sin": [0.25]}),
        c.update(support={"stiffness": 2.0e7, "damping": 1.0e3},
                 outlet={"backflow_stabilization": 1.0})))
    case = validate(workdir)["CASES"]["tiny"]
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    prm = solver_parameters.channel_prm(case, "mesh.msh", "out")
    assert "*(1+0.5*cos(1*2*pi/0.002*t)+0.25*sin(1*2*pi/0.002*t))" in prm
    assert "set Robin support = outer_top: 20000000, 1000; outer_bottom: 20000000, 1000" in prm
    assert "set Backflow stabilization = 1" in prm
    run = snakemake(workdir, "--cores", "2", "results/tiny/solver/statistics.txt")
    assert run.returncode == 0, run.output


def test_open_false_lumen_and_windkessels_reach_the_solver(workdir):
    """false_lumen.open makes the layer and the entry tear fluid; the lumen's outlet and the
    false lumen's get their Windkessels (R_p, C, R_d, P_ref, P_0 in SI units) and the ramp;
    the solver runs the tiny case with them, and its table has each outlet's flow and
    pressures."""
    rcr = {"proximal_resistance": 6.4e5, "compliance": 1.3e-7, "distal_resistance": 1.0e7,
           "initial_pressure": 1.0e3}
    edit_case(workdir, lambda c: (
        c.pop("rupture"), c["mesh"].update(entry_tear={"x_start": 0.02, "x_end": 0.03}),
        c.update(false_lumen={"open": True, "windkessel": {**rcr, "reference_pressure": 10.0}},
                 outlet={"windkessel": rcr, "pressure_ramp_time": 0.002,
                         "backflow_stabilization": 1.0})))
    case = validate(workdir)["CASES"]["tiny"]
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    prm = solver_parameters.channel_prm(case, "mesh.msh", "out")
    for line in ("set Material ids = fluid, rupturable_layer, entry_tear",
                 "set Material ids = lower_wall, flap, outer_wall",
                 "set Do-nothing outflow = outlet, layer_outlet_end",
                 "set Windkessel = outlet: 640000, 1.3e-07, 10000000, 0, 1000; "
                 "layer_outlet_end: 640000, 1.3e-07, 10000000, 10, 1000",
                 "set Windkessel ramp time = 0.002"):
        assert line in prm
    assert "layer_outlet_end: 0, 0; lower_wall_inlet_end" not in prm.split("set Velocity")[1] \
        .split("\n")[0], "the false lumen's outlet is no wall"
    run = snakemake(workdir, "--cores", "2", "results/tiny/solver/statistics.txt")
    assert run.returncode == 0, run.output
    header = (workdir / "results/tiny/solver/statistics.txt").read_text().split("\n")[0].split()
    for column in ("outlet_flow_outlet[m^2/s]", "outlet_pressure_outlet[Pa]",
                   "distal_pressure_outlet[Pa]", "outlet_flow_layer_outlet_end[m^2/s]",
                   "probe0_pressure[Pa]"):
        assert column in header


def test_failure_criteria_reach_the_solver(workdir):
    """rupture.criteria and their settings become the solver's Rupture entries, beside the
    prescribed front; the solver runs the tiny case with them, and its table has the
    front and the failure index."""
    edit_case(workdir, lambda c: c["rupture"].update(
        criteria=[{"materials": ["flap", "outer_wall"], "measure": "strain_energy_density",
                   "strength": 2.5}], failure_measure="quadrature_maximum",
        nonlocal_length=0.004, max_conversions_per_step=3))
    case = validate(workdir)["CASES"]["tiny"]
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    prm = solver_parameters.channel_prm(case, "mesh.msh", "out")
    for line in ("set Failure zones = rupturable_layer: x - front_start - failure_speed*t",
                 "set Failure criteria = flap, outer_wall: strain_energy_density, 2.5",
                 "set Failure measure = quadrature maximum", "set Nonlocal length = 0.004",
                 "set Maximum conversions per step = 3"):
        assert line in prm
    run = snakemake(workdir, "--cores", "2", "results/tiny/timeseries.nc")
    assert run.returncode == 0, run.output
    import xarray as xr
    with xr.open_dataset(workdir / "results/tiny/timeseries.nc") as ds:
        assert ds.front_position.attrs["units"] == "m" and ds.front_speed.attrs["units"] == "m s-1"
        assert ds.front_failure_index.attrs["units"] == "1"
        assert float(ds.front_failure_index.max()) < 1, "the tiny load fails no wall cell"


def test_adaptive_steps_reach_the_solver_and_need_no_whole_number_of_steps(workdir):
    """time.adaptive becomes the solver's Time entries; an end between two steps and two
    output times within one step are fine, since adaptive steps land on both."""
    edit_case(workdir, lambda c: (c["time"].update(
        end=0.0035, adaptive={"velocity_tolerance": 1e-2, "displacement_tolerance": 1e-6,
                              "maximum_step": 2e-3}), c["output"].update(times=[0.002, 0.0021])))
    names = validate(workdir)
    assert "tiny" in names["CASES"]
    case = names["CASES"]["tiny"]
    sys.path.insert(0, str(workdir / "workflow" / "scripts"))
    import solver_parameters
    prm = solver_parameters.channel_prm(case, "mesh.msh", "out")
    for line in ("set Adaptive = true", "set Velocity tolerance = 0.01",
                 "set Displacement tolerance = 1e-06", "set Maximum time step = 0.002"):
        assert line in prm



@pytest.mark.parametrize("edit,message", [c[1:] for c in BAD_CASES], ids=[c[0] for c in BAD_CASES])
def test_bad_case_entry_is_named(workdir, edit, message):
    edit_case(workdir, edit)
    refused(workdir, f"tiny.yaml: {message}")


def _as_tube(case, **changes):
    """The tiny case made the 3D case of config/cases/dissection_3d.yaml, then changed."""
    tube = yaml.safe_load((ROOT / "config" / "cases" / "dissection_3d.yaml").read_text())
    case.clear()
    case.update(tube)
    for section, value in changes.items():
        case[section].update(value)


@pytest.mark.parametrize("edit,message", [
    (lambda c: _as_tube(c, output={"probes": [[0.0, 0.0]]}),
     "output.probes[0]: the tube is 3D: give x, y, z in m, got 2 coordinates"),
    (lambda c: _as_tube(c, output={"probes": [[0.02, 0.0, 0.01]]}),
     "output.probes[0]: (0.02, 0, 0.01) m lies outside the vessel, radius 0.01575 m"),
    (lambda c: _as_tube(c, physics={"solid": {**c["physics"]["solid"], "hoop_radius": 0.012}}),
     "physics.solid.hoop_radius: a 3D vessel carries its hoop stress itself"),
    (lambda c: _as_tube(c, rupture={"front_start": 0.06}),
     "rupture.front_start: 0.06 m lies at or past the outlet"),
], ids=["2D probe", "probe outside", "hoop spring", "front past the outlet"])
def test_a_bad_tube_entry_is_named_before_any_job(workdir, edit, message):
    edit_case(workdir, edit)
    refused(workdir, f"tiny.yaml: {message}")


# ------------------------------------------------- a septum: the flap's normal, sections

# m: config/cases/dissection_tbad_acute.yaml's probes at z = 45 mm, and three more on the
# line y = 0 along the flap's normal +x: the flap's false-lumen face (x = 3.606 mm), the
# outer wall's inner surface across the true lumen (x = -12 mm) and the false lumen's
SECTION_PROBES = [[0.003606, 0.0, 0.045], [-0.012, 0.0, 0.045], [0.012, 0.0, 0.045]]
SECTION = {"flap": 3, "true_lumen_wall": 4, "false_lumen_wall": 5, "true_lumen": 1,
           "false_lumen": 2}


def _as_tbad(case, **output):
    """The tiny case made config/cases/dissection_tbad_acute.yaml with probes of its own
    (its first three, the probe roles', and SECTION_PROBES, output.probes 3, 4, 5), without
    the flap's normal and probe sections the shipped case may have, then its output entries
    changed."""
    tbad = yaml.safe_load((ROOT / "config" / "cases" / "dissection_tbad_acute.yaml").read_text())
    case.clear()
    case.update(tbad)
    for entry in ("flap_normal", "probe_sections"):
        case["output"].pop(entry, None)
    case["output"]["probes"] = case["output"]["probes"][:3] + SECTION_PROBES
    case["output"].update(output)


def test_a_septum_with_its_normal_and_a_section_is_accepted_and_reaches_its_rules(workdir):
    edit_case(workdir, lambda c: _as_tbad(c, flap_normal=[1.0, 0.0, 0.0],
                                          probe_sections=[SECTION]))
    names = validate(workdir)
    period, roles, normal, sections = names["cycles_of"]("tiny")
    assert (period, normal, sections) == (1.0, [1.0, 0.0, 0.0], [SECTION])
    assert names["cycles_options"]("tiny") == "--flap-normal 1.0,0.0,0.0 --section 3,4,5,1,2"
    outputs = names["case_outputs"]("tiny")
    assert "results/tiny/figures/flap.png" in outputs
    assert "results/tiny/figures/slices.png" in outputs
    # the first output time, 1.13 s, is on a step of 2 ms
    assert names["flap_figure_options"]("tiny") == "--time 1.13 --normal 1.0,0.0,0.0"
    # a septum without them: no options, no flap figure, and asking for one is refused
    (workdir / "config" / "cases" / "plain.yaml").write_text(
        (workdir / "config" / "cases" / "tiny.yaml").read_text())
    edit_case(workdir, lambda c: [c["output"].pop(k) for k in ("flap_normal", "probe_sections")],
              "plain")
    names = validate(workdir)
    assert names["cycles_of"]("plain")[2:] == (None, [])
    assert names["cycles_options"]("plain") == ""
    assert "results/plain/figures/flap.png" not in names["case_outputs"]("plain")
    with pytest.raises(ValueError, match="output.flap_normal: the flap figure is for a 3D case"):
        names["flap_figure_options"]("plain")


def test_a_section_with_a_normal_of_its_own_is_accepted_and_passed_on(workdir):
    """A section whose probes lie along a normal of its own, (0.6, 0, 0.8) (as a curved
    vessel's would): its line is checked along it, and the rule gets it after the
    section's indices; the section without one keeps output.flap_normal."""
    tilted = [[0.003606 - 0.6 * d, 0.0, 0.045 - 0.8 * d] for d in (0.005, -0.003)]  # m

    def edit(case):
        _as_tbad(case, flap_normal=[1.0, 0.0, 0.0],
                 probe_sections=[SECTION, {**SECTION, "true_lumen_wall": 6,
                                           "false_lumen_wall": 7, "normal": [0.6, 0.0, 0.8]}])
        case["output"]["probes"] += tilted

    edit_case(workdir, edit)
    names = validate(workdir)
    assert names["cycles_options"]("tiny") == (
        "--flap-normal 1.0,0.0,0.0 --section 3,4,5,1,2 --section 3,6,7,1,2:0.6,0.0,0.8")


SEPTUM_CASES = [
    ("non-unit normal", lambda c: _as_tbad(c, flap_normal=[1.0, 0.0, 0.1]),
     "output.flap_normal: must be a unit vector (its length within 1e-06 of 1): its length "
     "is 1.00498756"),
    ("normal of two components", lambda c: _as_tbad(c, flap_normal=[1.0, 0.0]),
     "output.flap_normal: [1.0, 0.0] is too short"),
    ("normal in 2D", lambda c: c["output"].update(flap_normal=[0.0, 1.0, 0.0]),
     "output.flap_normal: is for a 3D vessel (tube, tbad): a channel case is 2D"),
    ("sections without the normal", lambda c: _as_tbad(c, probe_sections=[SECTION]),
     "output.probe_sections: needs output.flap_normal"),
    ("a section's probe missing", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0], probe_sections=[SECTION, {**SECTION, "false_lumen": 6}]),
     "output.probe_sections[1].false_lumen: probe 6 does not exist: output.probes has 6"),
    ("a section's probe off its line", lambda c: (_as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0], probe_sections=[SECTION]),
        c["output"]["probes"].__setitem__(5, [0.012, 0.001, 0.045])),
     "output.probe_sections[0]: probe 5 (false_lumen_wall) lies 0.001 m off the line through "
     "the flap's probe 3 along output.flap_normal (at most 1e-06 m)"),
    ("a section's walls swapped", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[{**SECTION, "true_lumen_wall": 5, "false_lumen_wall": 4}]),
     "output.probe_sections[0]: its probes must lie in the order true_lumen_wall, flap, "
     "false_lumen_wall along output.flap_normal; they lie at 0.008394, 0 and -0.01561 m"),
    ("a section without its false lumen", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[{k: v for k, v in SECTION.items() if k != "false_lumen"}]),
     "output.probe_sections[0]: 'false_lumen' is a required property"),
    ("a section's non-unit normal", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[SECTION, {**SECTION, "normal": [1.0, 0.0, 0.1]}]),
     "output.probe_sections[1].normal: must be a unit vector (its length within 1e-06 of "
     "1): its length is 1.00498756"),
    ("a section's normal of two components", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[SECTION, {**SECTION, "normal": [1.0, 0.0]}]),
     "output.probe_sections[1].normal: [1.0, 0.0] is too short"),
    # the section's probes lie along +x, not along its own normal
    ("a section's probes off the line along its normal", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[SECTION, {**SECTION, "normal": [0.6, 0.0, 0.8]}]),
     "output.probe_sections[1]: probe 4 (true_lumen_wall) lies 0.0125 m off the line "
     "through the flap's probe 3 along output.probe_sections[1].normal (at most 1e-06 m)"),
    ("a section's normal backwards", lambda c: _as_tbad(
        c, flap_normal=[1.0, 0.0, 0.0],
        probe_sections=[{**SECTION, "normal": [-1.0, 0.0, 0.0]}]),
     "output.probe_sections[0]: its probes must lie in the order true_lumen_wall, flap, "
     "false_lumen_wall along output.probe_sections[0].normal; they lie at 0.01561, 0 and "
     "-0.008394 m"),
]


@pytest.mark.parametrize("edit,message", [c[1:] for c in SEPTUM_CASES],
                         ids=[c[0] for c in SEPTUM_CASES])
def test_a_bad_septum_entry_is_named_before_any_job(workdir, edit, message):
    edit_case(workdir, edit)
    refused(workdir, f"tiny.yaml: {message}")


def test_probe_outside_the_channel_stops_snakemake_before_any_job(workdir):
    edit_case(workdir, lambda case: case["output"].update(probes=[[0.025, 0.04]]))
    run = snakemake(workdir)
    assert run.returncode != 0
    assert "tiny.yaml: output.probes[0]: (0.025, 0.04) m lies outside the channel" in run.output
    assert not (workdir / "results").exists()


# ---------------------------------------------------------------------------- sweeps

BAD_SWEEPS = [
    ("empty vary list", {**TINY_SWEEP, "vary": {"rupture.failure_speed": []}},
     "config: sweeps.s.vary.rupture.failure_speed: [] should be non-empty"),
    ("a value twice", {**TINY_SWEEP, "vary": {"rupture.failure_speed": [0.02, 0.0045, 0.02]}},
     "sweeps.s.vary.rupture.failure_speed: 0.02 and 0.02 would be the same point, "
     "failure_speed=0.02"),
    ("values alike to 6 digits", {**TINY_SWEEP, "vary": {
        "physics.solid.youngs_modulus": [400000.1, 400000.2]}},
     "sweeps.s.vary.physics.solid.youngs_modulus: 400000.1 and 400000.2 would be the same "
     "point, youngs_modulus=400000"),
    ("two entries of one name", {**TINY_SWEEP, "vary": {"physics.fluid.density": [1000.0],
                                                         "physics.solid.density": [1200.0]}},
     "sweeps.s.vary: physics.fluid.density and physics.solid.density would both be named "
     "'density'"),
    ("set and varied", {**TINY_SWEEP, "set": {"rupture.failure_speed": 0.01}},
     "sweeps.s.set.rupture.failure_speed: also varied (sweeps.s.vary.rupture.failure_speed)"),
    ("a point out of range", {**TINY_SWEEP, "vary": {"physics.solid.poisson_ratio": [0.3, 0.5]}},
     "sweeps.s, point poisson_ratio=0.5: physics.solid.poisson_ratio: 0.5 is greater than "
     "or equal to the maximum of 0.5"),
    ("a time step longer than the run", {**TINY_SWEEP, "vary": {"time.step": [0.001, 0.005]}},
     "sweeps.s, point step=0.005: time.step: 0.005 s is longer than the run"),
]


@pytest.mark.parametrize("sweep,message", [c[1:] for c in BAD_SWEEPS], ids=[c[0] for c in BAD_SWEEPS])
def test_bad_sweep_entry_is_named(workdir, sweep, message):
    add_config(workdir, {"sweeps": {"s": sweep}})
    refused(workdir, message)


def test_sweep_name_that_is_no_folder_name(workdir):
    add_config(workdir, {"sweeps": {"my sweep": TINY_SWEEP}})
    refused(workdir, "config: sweeps: 'my sweep' does not match '^[A-Za-z0-9_-]+$'")


def test_sweep_over_one_entry_plans_its_dataset_without_heat_maps(tmp_path):
    """The heat maps need two varied entries; a one-entry sweep used to run every point
    and then fail in its figure job."""
    workdir = make_workdir(tmp_path)
    # a stand-in for the solver's build: a dry run only needs the files to exist
    (workdir / "build" / "solver").unlink()
    (workdir / "build" / "solver").mkdir()
    for exe in ("aortic_solver", "mesh_info"):
        (workdir / "build" / "solver" / exe).write_text("")
    add_config(workdir, {"sweeps": {"s": {"base": "tiny",
                                          "vary": {"rupture.failure_speed": [0.0045, 0.02]}}},
                         "default_sweep": "s"})
    run = snakemake(workdir, "-n", "sweep")
    assert run.returncode == 0, run.output
    assert _jobs(run, "solve") == 2 and _jobs(run, "sweep_dataset") == 1
    assert _jobs(run, "sweep_figure") == 0
    assert not (workdir / "results").exists()


# ----------------------------------------------------------- the paper and the targets

def test_paper_figure_time_between_two_steps_is_refused(workdir):
    """The solver writes the snapshot of 0.0015 s at 0.001 s; the figure job would find
    none at 0.0015 s after the whole run."""
    add_config(workdir, {"paper": {"base": "tiny", "set": {"output.times": [0.0015, 0.003]},
                                   "figure_times": [0.0015, 0.003]}})
    refused(workdir, "paper.figure_times: 0.0015 s is not a time step of case paper "
                     "(time.step = 0.001 s): its snapshot would be the one at 0.001 s")


def test_unknown_case_target_is_named_before_any_job(workdir):
    run = snakemake(workdir, "results/nothing_here/mesh.msh")
    assert run.returncode != 0
    assert "case 'nothing_here': no case file config/cases/nothing_here.yaml" in run.output
    assert not (workdir / "results").exists()


@pytest.mark.parametrize("case,message", [
    ({"geometry": "turek-hron", "mesh": {}},
     "geometry: only channel, tube and tbad cases can be solved, got 'turek-hron'"),
    ({"geometry": "channel", "mesh": {}},
     "physics: missing; the solver needs the case's physics, inflow and time"),
])
def test_case_the_solver_cannot_run_is_refused_before_any_job(workdir, case, message):
    """Accepted as a case (its mesh can be made), but solving it failed in the parameters
    job, after the mesh job; now refused when the DAG is built."""
    (workdir / "config" / "cases" / "other.yaml").write_text(yaml.safe_dump(case))
    run = snakemake(workdir, "results/other/summary.txt")
    assert run.returncode != 0
    assert f"config/cases/other.yaml: {message}" in run.output
    assert not (workdir / "results").exists()


def test_a_curved_vessels_probes_are_checked_along_its_arc(workdir):
    """config/cases/dissection_tbad_acute_curved.yaml (the axis an arc of 60 mm radius) as
    shipped passes; a probe is inside when its distance from the arc and its arc length
    are, so the straight case's point (0.003106, 0, 0.045), not bent, is 17.5 mm from the
    arc (3.5 mm outside the 14 mm wall) at 37.2 mm along it: named with where it is."""
    curved = yaml.safe_load(
        (ROOT / "config" / "cases" / "dissection_tbad_acute_curved.yaml").read_text())

    def as_curved(case, probe=None):
        case.clear()
        case.update(copy.deepcopy(curved))
        if probe is not None:
            case["output"]["probes"][0] = probe

    edit_case(workdir, as_curved)
    names = validate(workdir)
    assert names["cycles_options"]("tiny").count(":") == 3  # each section its own normal
    # the flap figure's normal turns with the arc about (-0.06, 0, 0) and the y-axis
    assert names["flap_figure_options"]("tiny").endswith(
        " --bend-center=-0.06,0.0,0.0 --bend-axis=0.0,1.0,0.0")
    edit_case(workdir, lambda c: as_curved(c, [0.003106, 0.0, 0.045]))
    refused(workdir, "tiny.yaml: output.probes[0]: (0.003106, 0, 0.045) m lies outside the "
                     "vessel, radius 0.014 m",
            "arc length along its axis (mesh.bend_radius 0.06 m) in [0, 0.08] m: it is "
            "0.0175072 m from the axis at 0.0371673 m")
