"""The Windkessel sizing (postprocess/windkessel.py, `python -m postprocess windkessel`)
against references it does not use itself: the sized outlets' ODE integrated in time, the
closed form of an RCR driven by one harmonic, the numbers the 2D physiological case was
sized with by hand, and bad input refused naming the option or entry."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT
from postprocess.__main__ import main
from postprocess.cycles import MMHG
from postprocess.windkessel import (Flow, WindkesselError, periodic_solution, read_case,
                                    size_windkessel)

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402

CASES = ROOT / "config" / "cases"
CASE_2D = CASES / "dissection_physiological.yaml"
CASE_3D = CASES / "dissection_physiological_3d.yaml"
PULSE = 40 * MMHG  # Pa
MEAN = 12.9e3  # Pa


def inflow_shape(case: dict):
    """g(t) [1] as the solver is given it: the muparser expression of the case's parameter
    file (workflow/scripts/solver_parameters.py), evaluated with numpy."""
    expression = solver_parameters.waveform_expression(case["inflow"]["waveform"])
    return lambda t: eval(expression, {"cos": np.cos, "sin": np.sin, "pi": np.pi, "t": t})


def integrate(outlets, flow, period: float, cycles: int, start, steps: int = 2000):
    """Each outlet's P_c' = (Q_i - (P_c - P_ref) / R_d) / C with the classical RK4 at
    period / steps, Q_i = f_i flow(t); the outlet pressures P = P_c + R_p Q_i over the
    last cycle (steps samples, from its start) and P_c at the end."""
    f = np.array([o.fraction for o in outlets])
    rp = np.array([o.proximal_resistance for o in outlets])
    c = np.array([o.compliance for o in outlets])
    rd = np.array([o.distal_resistance for o in outlets])
    p_ref = np.array([o.reference_pressure for o in outlets])
    dt = period / steps
    q = flow(np.arange(2 * steps + 1) * dt / 2)  # at the half steps of one cycle
    pc = np.array(start, dtype=float)
    last = np.empty((steps, len(outlets)))

    def rate(pc, qt):
        return (f * qt - (pc - p_ref) / rd) / c

    for _ in range(cycles):
        for n in range(steps):
            last[n] = pc + rp * f * q[2 * n]
            q0, q1, q2 = q[2 * n], q[2 * n + 1], q[2 * n + 2]
            k1 = rate(pc, q0)
            k2 = rate(pc + dt / 2 * k1, q1)
            k3 = rate(pc + dt / 2 * k2, q1)
            k4 = rate(pc + dt * k3, q2)
            pc = pc + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return last, pc


@pytest.mark.parametrize("case_file, mean_flow, split", [
    (CASE_3D, 2.75e-5, {"outlet": 1.0}),
    (CASE_2D, 1.74e-3, {"TL": 2 / 3, "FL": 1 / 3}),
])
def test_the_sized_outlets_integrated_in_time_give_the_target(case_file, mean_flow, split):
    """The sized RCRs, integrated with RK4 over 40 cycles from P_c = P_ref + R_d,i Q_i
    (the mean, not the sizing's initial pressure), have the target mean and pulse
    pressure at every outlet in the last cycle. Tolerance: the start's deviation from
    the periodic state (< 3 kPa, the swing of P_c) decays as exp(-t / R_d C), by
    exp(-40 / 3.26) = 5e-6 to 0.02 Pa; RK4's error at T/2000 is far below; the peaks are
    read at the samples, off by at most max|P''| dt^2 / 8 each, and
    |P''| <= R sum_k |Q_k| (k w)^2 (|Z| <= R): bounded below and added to 0.05 Pa."""
    case = yaml.safe_load(case_file.read_text())
    sizing = size_windkessel(case["inflow"]["waveform"], MEAN, PULSE, mean_flow, split)
    period = float(case["inflow"]["waveform"]["period"])
    g = inflow_shape(case)
    t = np.arange(4096) * period / 4096
    g_mean = g(t).mean()  # exact for a trigonometric polynomial of 16 harmonics
    flow = lambda s: mean_flow * g(s) / g_mean  # noqa: E731
    # the peaks' sampling error bound
    steps = 2000
    _, cos, sin = solver_parameters.fourier_coefficients(case["inflow"]["waveform"])
    w = 2 * np.pi / period
    curvature = sizing.resistance * sum(mean_flow / g_mean * math.hypot(a, b) * (k * w) ** 2
                                        for k, (a, b) in enumerate(zip(cos, sin), start=1))
    peak_error = curvature * (period / steps) ** 2 / 8
    assert peak_error < 5.0  # Pa: the bound is tight enough to mean something

    start = [o.reference_pressure + o.distal_resistance * o.fraction * mean_flow
             for o in sizing.outlets]
    last, _ = integrate(sizing.outlets, flow, period, 40, start, steps)
    for i, outlet in enumerate(sizing.outlets):
        p = last[:, i]
        assert p.mean() == pytest.approx(MEAN, abs=0.05), outlet.name
        assert p.max() - p.min() == pytest.approx(PULSE, abs=0.05 + 2 * peak_error), outlet.name
        assert p.max() == pytest.approx(sizing.solution.systolic, abs=0.05 + peak_error)
        assert p.min() == pytest.approx(sizing.solution.diastolic, abs=0.05 + peak_error)
    # every outlet passes its share of the flow at the same pressure: R_d C is one
    assert len({round(o.time_constant, 12) for o in sizing.outlets}) == 1


def test_the_initial_pressure_starts_a_run_in_its_periodic_state():
    """From P_c(0) = the suggested initial pressure, one cycle ends where it started (to
    0.01 Pa; a start at the mean P_c would be off by the swing times exp(-T / R_d C))
    and already has the periodic pulse pressure."""
    case = yaml.safe_load(CASE_3D.read_text())
    sizing = size_windkessel(case["inflow"]["waveform"], MEAN, PULSE, 2.75e-5, {"outlet": 1})
    g = inflow_shape(case)
    g_mean = g(np.arange(4096) / 4096).mean()
    initial = sizing.outlets[0].initial_pressure
    assert initial == sizing.initial_pressure
    assert sizing.solution.diastolic - 50 < initial < sizing.solution.diastolic + 50
    last, end = integrate(sizing.outlets, lambda s: 2.75e-5 * g(s) / g_mean, 1.0, 1, [initial])
    assert end[0] == pytest.approx(initial, abs=0.01)
    assert last[:, 0].max() - last[:, 0].min() == pytest.approx(PULSE, abs=1.0)


def test_one_harmonic_has_the_closed_form_periodic_solution():
    """Q = Q_m (g0 + a cos wt + b sin wt) / g0 through an RCR: P_c = P_ref + R_d Q_m +
    (Q_m / g0) R_d [a (cos + x sin) + b (sin - x cos)] / (1 + x^2), x = w R_d C, and
    P = P_c + R_p (Q - Q_m) + R_p Q_m; its pulse pressure 2 |Q_1| |Z(w)|, from which the
    compliance that gives a pulse pressure follows in closed form:
    |Z|^2 = R_p^2 + (2 R_p R_d + R_d^2) / (1 + x^2)."""
    period, g0, a, b = 0.8, 0.5, 0.2, 0.1
    waveform = {"period": period, "mean": g0, "cos": [a], "sin": [b]}
    q_m, p_ref, rp, c, rd = 2e-5, 500.0, 3e7, 5e-9, 4e8
    w = 2 * np.pi / period
    x = w * rd * c
    sol = periodic_solution(Flow.from_waveform(waveform, q_m), rp, c, rd, p_ref)
    t = sol.time
    pc = p_ref + rd * q_m + q_m / g0 * rd * (a * (np.cos(w * t) + x * np.sin(w * t))
                                             + b * (np.sin(w * t) - x * np.cos(w * t))) / (1 + x**2)
    q = q_m * (g0 + a * np.cos(w * t) + b * np.sin(w * t)) / g0
    scale = rd * q_m
    assert np.abs(sol.flow - q).max() < 1e-12 * q_m
    assert np.abs(sol.distal_pressure - pc).max() < 1e-12 * scale
    assert np.abs(sol.pressure - (pc + rp * q)).max() < 1e-12 * scale
    amplitude = q_m / g0 * math.hypot(a, b) * abs(rp + rd / (1 + 1j * x))
    assert sol.mean == pytest.approx(p_ref + (rp + rd) * q_m, rel=1e-14)
    assert sol.systolic == pytest.approx(sol.mean + amplitude, rel=1e-10)
    assert sol.diastolic == pytest.approx(sol.mean - amplitude, rel=1e-10)

    # the sizing's compliance for a pulse pressure, against the closed form
    mean, pulse, fp = 12e3, 4e3, 0.1
    sizing = size_windkessel(waveform, mean, pulse, q_m, {"outlet": 1}, fp, p_ref)
    r = (mean - p_ref) / q_m
    rp, rd = fp * r, (1 - fp) * r
    z2 = (pulse / (2 * q_m / g0 * math.hypot(a, b))) ** 2
    x = math.sqrt((2 * rp * rd + rd**2) / (z2 - rp**2) - 1)
    assert sizing.compliance == pytest.approx(x / (w * rd), rel=1e-9)
    assert sizing.solution.pulse == pytest.approx(pulse, rel=1e-10)
    assert sizing.time_constant == pytest.approx(x / w, rel=1e-9)


def test_the_2d_case_resistances_are_the_ones_it_was_sized_with():
    """dissection_physiological.yaml: 12.9 kPa over 1.74e-3 m^2/s is 7.4e6 Pa s/m^2 in
    all; 1.1e7 at the true lumen's outlet (2/3 of the flow) and 2.2e7 at the false
    lumen's, 6 % proximal, R_d C the same at both (as the case's comments and its outlets
    say, to the 2 digits given)."""
    case = read_case(CASE_2D)
    sizing = size_windkessel(case["inflow"]["waveform"], MEAN, PULSE, 1.74e-3,
                             {"TL": 2 / 3, "FL": 1 / 3})
    assert f"{sizing.resistance:.1e}" == "7.4e+06"
    tl, fl = sizing.outlets
    shipped = {name: case[section]["windkessel"] for name, section in (("TL", "outlet"),
                                                                       ("FL", "false_lumen"))}
    total = {name: float(w["proximal_resistance"]) + float(w["distal_resistance"])
             for name, w in shipped.items()}
    parallel = 1 / sum(1 / r for r in total.values())
    assert f"{parallel:.1e}" == f"{sizing.resistance:.1e}"
    for outlet, digits in ((tl, "1.1e+07"), (fl, "2.2e+07")):
        r = outlet.proximal_resistance + outlet.distal_resistance
        assert f"{r:.1e}" == digits == f"{total[outlet.name]:.1e}"
        assert outlet.proximal_resistance / r == pytest.approx(0.06, rel=1e-12)
    assert tl.time_constant == pytest.approx(fl.time_constant, rel=1e-12)
    assert tl.compliance == pytest.approx(2 * fl.compliance, rel=1e-12)
    assert tl.compliance + fl.compliance == pytest.approx(sizing.compliance, rel=1e-12)


def run(capsys, *args) -> tuple[int, str, str]:
    code = main(["windkessel", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


ARGS_3D = ["--case", CASE_3D, "--mean-pressure", 12900, "--pulse-pressure", 5333,
           "--mean-flow", 2.75e-5, "--split", "outlet=1"]


def test_the_command_prints_a_windkessel_section_the_case_file_reader_takes(capsys):
    code, out, err = run(capsys, *ARGS_3D)
    assert code == 0 and err == ""
    section = yaml.safe_load(out)["windkessel"]
    assert set(section) == {"proximal_resistance", "compliance", "distal_resistance",
                            "reference_pressure", "initial_pressure"}
    assert all(isinstance(v, float) for v in section.values())  # YAML 1.1 floats, not strings
    numbers = [float(v) for v in solver_parameters.windkessel_numbers(section).split(",")]
    sizing = size_windkessel(read_case(CASE_3D)["inflow"]["waveform"], 12900, 5333, 2.75e-5,
                             {"outlet": 1})
    o = sizing.outlets[0]
    assert numbers == pytest.approx([o.proximal_resistance, o.compliance, o.distal_resistance,
                                     0.0, o.initial_pressure], rel=1e-3)
    assert "# Pa s/m^3" in out and "# m^3/Pa" in out and "mmHg" in out and "R_d C" in out
    # the same in mmHg
    code, out_mmhg, _ = run(capsys, *ARGS_3D[:2], "--mean-pressure", 12900 / MMHG,
                            "--pulse-pressure", 5333 / MMHG, *ARGS_3D[6:], "--mmhg")
    assert code == 0 and yaml.safe_load(out_mmhg) == yaml.safe_load(out)


def test_two_outlets_print_one_section_each_in_2d_units(capsys):
    code, out, _ = run(capsys, "--case", CASE_2D, "--mean-pressure", 12900, "--pulse-pressure",
                       5333, "--mean-flow", 1.74e-3, "--split", "TL=0.63,FL=0.37")
    assert code == 0
    sections = [yaml.safe_load(block)["windkessel"] for block in out.split("\n\n")[:2]]
    assert sections[0]["compliance"] / sections[1]["compliance"] == pytest.approx(63 / 37,
                                                                                  rel=1e-3)
    assert "# Pa s/m^2" in out and "# m^2/Pa" in out and "Pa s/m^3" not in out


def _case(tmp_path: Path, change) -> Path:
    case = yaml.safe_load(CASE_3D.read_text())
    change(case)
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(case))
    return path


def _shift(case, by):
    case["inflow"]["waveform"]["table"] = [[t, g + by] for t, g in
                                           case["inflow"]["waveform"]["table"]]


BAD = [
    ("pulse pressure above C -> 0", {"--pulse-pressure": 1e6}, None,
     "--pulse-pressure: 1e+06 Pa (7501 mmHg) cannot be reached"),
    ("pulse pressure below the smallest", {"--pulse-pressure": 4000}, None,
     "--pulse-pressure: 4000 Pa (30 mmHg) cannot be reached"),
    ("no pulse pressure", {"--pulse-pressure": 0}, None, "--pulse-pressure: 0 Pa"),
    ("fractions not summing to 1", {"--split": "TL=0.6,FL=0.3"}, None,
     "--split: the fractions sum to 0.9, not 1"),
    ("a negative fraction", {"--split": "TL=1.2,FL=-0.2"}, None, "--split: FL=-0.2"),
    ("a fraction without a name", {"--split": "0.6,FL=0.4"}, None,
     "--split: takes NAME=FRACTION"),
    ("an outlet twice", {"--split": "TL=0.5,TL=0.5"}, None,
     "--split: the outlet 'TL' is named twice"),
    ("mean pressure 0", {"--mean-pressure": 0}, None, "--mean-pressure: 0 Pa: must be above"),
    ("mean below the reference", {"--reference-pressure": 13000}, None,
     "--mean-pressure: 12900 Pa: must be above the reference pressure (13000 Pa)"),
    ("mean pressure NaN", {"--mean-pressure": "nan"}, None, "--mean-pressure: nan: must be finite"),
    ("no mean flow", {"--mean-flow": 0}, None, "--mean-flow: 0"),
    ("a negative mean flow", {"--mean-flow": "-0.0000275"}, None, "--mean-flow: -2.75e-05"),
    ("all of it proximal", {"--proximal-fraction": 1}, None, "--proximal-fraction: 1"),
    ("a waveform of mean below 0", {}, lambda c: _shift(c, -0.5),
     "inflow.waveform.table: the waveform's mean g is -0.3189"),
    ("a waveform of mean 0", {}, lambda c: c["inflow"].update(
        waveform={"period": 1.0, "mean": 0.0, "cos": [1.0]}), "inflow.waveform.mean"),
    ("no waveform", {}, lambda c: c["inflow"].pop("waveform"),
     "inflow.waveform: the case has none"),
    ("too many harmonics", {}, lambda c: c["inflow"]["waveform"].update(harmonics=300),
     "inflow.waveform.harmonics: 300: at most 256"),
    ("a NaN in the case", {}, lambda c: c["physics"]["fluid"].update(density=math.nan),
     "physics.fluid.density"),
    ("a rigid benchmark", {}, lambda c: c.update(geometry="turek-hron"), "geometry:"),
]


@pytest.mark.parametrize("changes, edit, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_is_refused_naming_the_option(capsys, tmp_path, changes, edit, message):
    args = list(ARGS_3D)
    for option, value in changes.items():
        if option in args:
            args[args.index(option) + 1] = value
        else:
            args += [option, value]
    if edit is not None:
        args[1] = _case(tmp_path, edit)
    code, out, err = run(capsys, *args)
    assert code == 2 and out == ""
    assert err.startswith(f"postprocess: error: {message}"), err


def test_a_missing_case_file_is_refused(capsys, tmp_path):
    code, _, err = run(capsys, *["--case", tmp_path / "no.yaml"], *ARGS_3D[2:])
    assert code == 2 and err.startswith("postprocess: error: --case: ")


def test_the_error_is_an_entry_error_naming_the_option():
    with pytest.raises(WindkesselError, match=r"^--split: ") as e:
        size_windkessel({"period": 1.0, "mean": 1.0, "cos": [0.5]}, 12e3, 4e3, 1e-5,
                        {"a": 0.5, "b": 0.6})
    assert e.value.entry == "--split" and isinstance(e.value, ValueError)
