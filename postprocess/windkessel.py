"""Sizing of three-element Windkessel (RCR) outlets for a target pressure.

The solver's outlet obeys C dP_c/dt = Q - (P_c - P_ref)/R_d, P = P_c + R_p Q (Q the flux
out; R_p, R_d [Pa s/m^3], C [m^3/Pa] in 3D, per unit depth in 2D: Q [m^2/s], R [Pa s/m^2],
C [m^2/Pa]). Given the mean pressure P_mean and the pulse pressure (systolic - diastolic)
wanted, the mean flow Q_mean, the inflow's waveform g(t) [1] of the case and the split of
the flow between the outlets (fractions f_i, summing to 1):

- the total resistance R = (P_mean - P_ref) / Q_mean, its proximal_fraction (6 % by
  default) proximal: R_p = f_p R, R_d = (1 - f_p) R;
- the total compliance C such that the periodic solution of that RCR, driven by
  Q(t) = Q_mean g(t) / mean(g), has the pulse pressure wanted: a 1-D root find. The
  pulse pressure falls from R (Q_max - Q_min) at C -> 0 as C grows, to a smallest value
  at R_d C of tens of periods (4400 Pa for the 3D scene at 97 mmHg, at R_d C = 26 s), and
  rises again to R_p (Q_max - Q_min) as C -> infinity; the smallest C that gives the
  pulse pressure is taken;
- each outlet i: R_i = R / f_i (split as R is), C_i = f_i C. Every outlet then has the
  same time constant R_d,i C_i = R_d C and the impedance Z / f_i: in parallel they are
  the total RCR, each passes f_i of the flow and all have the same pressure.

The periodic solution is exact, through the Fourier series of the flow:
P(t) = P_ref + sum_k Z(k w) Q_k e^{i k w t}, Z(w) = R_p + R_d / (1 + i w R_d C), on a fine
grid of the cycle (its extremes refined by a parabola through the three samples about
each). Its P_c at the start of the cycle is the initial pressure to give the solver, so
that a run starts near its periodic state.

What it leaves out: the vessel in front of the outlets (its walls' compliance lowers the
pulse pressure the run gives, the fluid's inertia and resistance change it a little).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from meshing import EntryError, require_finite

from .cycles import MMHG
from .waveform import fourier_coefficients

PROXIMAL_FRACTION = 0.06  # 1: the share of each outlet's resistance that is proximal
SAMPLES = 8192  # per cycle, for the periodic solution's extremes
SPLIT_TOLERANCE = 1e-6  # 1: how far the fractions' sum may be from 1


class WindkesselError(EntryError):
    """An input of the sizing, named by its command-line option (``--pulse-pressure``) or
    case file entry (``inflow.waveform``), is wrong, or its target cannot be reached."""


@dataclass(frozen=True)
class Flow:
    """Q(t) = mean + sum_k cos[k-1] cos(k w t) + sin[k-1] sin(k w t) over one period [s];
    Q in m^3/s (3D) or m^2/s (2D)."""
    period: float
    mean: float
    cos: tuple[float, ...]
    sin: tuple[float, ...]

    @classmethod
    def from_waveform(cls, waveform: dict, mean_flow: float) -> "Flow":
        """Q(t) = mean_flow g(t) / mean(g) of a case's inflow.waveform (a table of one
        cycle or Fourier coefficients, as the solver is given it)."""
        if not isinstance(waveform, dict):
            raise WindkesselError("inflow.waveform", "the case has none: the pulse pressure "
                                  "needs the inflow's waveform (a table of one cycle or "
                                  "Fourier coefficients)")
        try:
            period = float(waveform["period"])
        except KeyError:
            raise WindkesselError("inflow.waveform.period", "missing: the cycle [s]") from None
        except (TypeError, ValueError):
            raise WindkesselError("inflow.waveform.period",
                                  f"{waveform['period']!r} is not a number [s]") from None
        if not period > 0:
            raise WindkesselError("inflow.waveform.period", f"{period:g} s: must be positive")
        try:
            g_mean, cos, sin = fourier_coefficients(waveform)
        except EntryError as e:
            raise WindkesselError(e.entry, str(e).removeprefix(f"{e.entry}: ")) from None
        except (KeyError, TypeError, ValueError) as e:
            raise WindkesselError("inflow.waveform", f"cannot be read ({e!r}): a table of "
                                  "[t s, g 1] rows, or mean, cos and sin") from None
        entry = "inflow.waveform.table" if "table" in waveform else "inflow.waveform.mean"
        if not g_mean > 0:
            raise WindkesselError(entry, f"the waveform's mean g is {g_mean:.4g}: it must be "
                                  "positive for a mean flow out of the outlets")
        scale = mean_flow / g_mean
        return cls(period, mean_flow, tuple(scale * a for a in cos), tuple(scale * b for b in sin))

    @property
    def harmonics(self) -> np.ndarray:
        """Q_k, k = 1..K: Q(t) = mean + Re sum_k Q_k e^{i k w t}."""
        n = max(len(self.cos), len(self.sin))
        a = np.zeros(n)
        b = np.zeros(n)
        a[:len(self.cos)] = self.cos
        b[:len(self.sin)] = self.sin
        return a - 1j * b


def impedance(omega, proximal_resistance: float, compliance: float, distal_resistance: float):
    """Z(w) = R_p + R_d / (1 + i w R_d C) [Pa s/m^3, or Pa s/m^2 in 2D] of an RCR at the
    angular frequencies omega [1/s]: P - P_ref = Z Q for each harmonic."""
    omega = np.asarray(omega, dtype=float)
    tau = distal_resistance * compliance
    return proximal_resistance + distal_resistance / (1 + 1j * omega * tau)


def _samples(mean: float, harmonics: np.ndarray, n: int) -> np.ndarray:
    """mean + Re sum_k H_k e^{2 pi i k j / n} at j = 0..n-1 (n > 2 K)."""
    spectrum = np.zeros(n // 2 + 1, dtype=complex)
    spectrum[0] = n * mean
    spectrum[1:len(harmonics) + 1] = n * harmonics / 2
    return np.fft.irfft(spectrum, n)


def _extremes(values: np.ndarray) -> tuple[float, float]:
    """Largest and smallest value of a periodic function sampled evenly over its period,
    each refined by the vertex of the parabola through its sample and the two beside it."""
    out = []
    for j in (int(np.argmax(values)), int(np.argmin(values))):
        left, mid, right = values[j - 1], values[j], values[(j + 1) % len(values)]
        curvature = left - 2 * mid + right
        out.append(mid - (right - left) ** 2 / (8 * curvature) if curvature != 0 else mid)
    return out[0], out[1]


@dataclass(frozen=True)
class PeriodicSolution:
    """The periodic state of an RCR driven by a flow: on time [s] over one cycle from
    t = 0, the flow Q, the outlet pressure P and the distal pressure P_c [Pa]; its
    systolic (largest), diastolic (smallest) and mean pressure and the pulse pressure [Pa]."""
    time: np.ndarray
    flow: np.ndarray
    pressure: np.ndarray
    distal_pressure: np.ndarray
    systolic: float
    diastolic: float
    mean: float

    @property
    def pulse(self) -> float:
        return self.systolic - self.diastolic


def periodic_solution(flow: Flow, proximal_resistance: float, compliance: float,
                      distal_resistance: float, reference_pressure: float = 0.0,
                      samples: int = SAMPLES) -> PeriodicSolution:
    """The periodic solution of C dP_c/dt = Q - (P_c - P_ref)/R_d, P = P_c + R_p Q with
    Q = ``flow``, exactly through the flow's Fourier series, sampled ``samples`` times
    over the cycle (at least 4 per period of the highest harmonic)."""
    q = flow.harmonics
    samples = max(samples, 8 * len(q) + 8)
    omega = 2 * np.pi / flow.period * np.arange(1, len(q) + 1)
    z = impedance(omega, proximal_resistance, compliance, distal_resistance)
    z_distal = z - proximal_resistance
    pressure = reference_pressure + _samples((proximal_resistance + distal_resistance) * flow.mean,
                                             z * q, samples)
    distal = reference_pressure + _samples(distal_resistance * flow.mean, z_distal * q, samples)
    systolic, diastolic = _extremes(pressure)
    return PeriodicSolution(time=np.arange(samples) * flow.period / samples,
                            flow=_samples(flow.mean, q, samples), pressure=pressure,
                            distal_pressure=distal, systolic=systolic, diastolic=diastolic,
                            mean=reference_pressure + (proximal_resistance + distal_resistance)
                            * flow.mean)


@dataclass(frozen=True)
class OutletSizing:
    """One outlet's Windkessel, as a case file's windkessel section takes it: R_p, R_d
    [Pa s/m^3 in 3D, Pa s/m^2 in 2D], C [m^3/Pa, m^2/Pa], P_ref and P_0 [Pa]; the share of
    the mean flow it passes [1]."""
    name: str
    fraction: float
    proximal_resistance: float
    compliance: float
    distal_resistance: float
    reference_pressure: float
    initial_pressure: float

    @property
    def time_constant(self) -> float:
        """R_d C [s]."""
        return self.distal_resistance * self.compliance


@dataclass(frozen=True)
class Sizing:
    """The outlets sized, the total RCR they make in parallel (R = R_p + R_d [Pa s/m^3],
    C [m^3/Pa]; per unit depth in 2D) and its periodic solution (the pressure at every
    outlet)."""
    outlets: tuple[OutletSizing, ...]
    resistance: float
    compliance: float
    proximal_fraction: float
    flow: Flow
    reference_pressure: float
    solution: PeriodicSolution

    @property
    def time_constant(self) -> float:
        """R_d C [s], the same at every outlet."""
        return (1 - self.proximal_fraction) * self.resistance * self.compliance

    @property
    def initial_pressure(self) -> float:
        """P_c at the cycle's start in the periodic state [Pa]."""
        return float(self.solution.distal_pressure[0])


def _number(value, option: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise WindkesselError(option, f"{value!r} is not a number") from None
    if not math.isfinite(value):
        raise WindkesselError(option, f"{value}: must be finite")
    return value


def check_split(split: dict[str, float]) -> dict[str, float]:
    """The outlets' shares of the mean flow: each positive, together 1 (to 1e-6)."""
    if not split:
        raise WindkesselError("--split", "no outlet: give NAME=FRACTION for each outlet, "
                              "e.g. outlet=1 or TL=0.63,FL=0.37")
    split = {name: _number(f, "--split") for name, f in split.items()}
    bad = [f"{name}={f:g}" for name, f in split.items() if not f > 0]
    if bad:
        raise WindkesselError("--split", f"{', '.join(bad)}: every outlet's share of the flow "
                              "must be positive")
    total = sum(split.values())
    if abs(total - 1) > SPLIT_TOLERANCE:
        raise WindkesselError("--split", f"the fractions sum to {total:.9g}, not 1 "
                              f"({', '.join(f'{n}={f:g}' for n, f in split.items())})")
    return split


def size_windkessel(waveform: dict, mean_pressure: float, pulse_pressure: float,
                    mean_flow: float, split: dict[str, float],
                    proximal_fraction: float = PROXIMAL_FRACTION,
                    reference_pressure: float = 0.0, samples: int = SAMPLES) -> Sizing:
    """The outlets' RCRs for the mean and pulse pressure [Pa] wanted, at the mean flow
    [m^3/s, or m^2/s per unit depth in 2D] shaped by the case's inflow.waveform and split
    between the outlets as ``split`` ({name: fraction of the flow}); WindkesselError naming
    the option or entry when an input is wrong or the pulse pressure cannot be reached."""
    mean_pressure = _number(mean_pressure, "--mean-pressure")
    pulse_pressure = _number(pulse_pressure, "--pulse-pressure")
    mean_flow = _number(mean_flow, "--mean-flow")
    proximal_fraction = _number(proximal_fraction, "--proximal-fraction")
    reference_pressure = _number(reference_pressure, "--reference-pressure")
    if not mean_flow > 0:
        raise WindkesselError("--mean-flow", f"{mean_flow:g}: the mean flow out of the "
                              "outlets must be positive")
    if not mean_pressure > reference_pressure:
        raise WindkesselError("--mean-pressure", f"{mean_pressure:g} Pa: must be above the "
                              f"reference pressure ({reference_pressure:g} Pa) for a flow out")
    if not 0 <= proximal_fraction < 1:
        raise WindkesselError("--proximal-fraction", f"{proximal_fraction:g}: must be in "
                              "[0, 1) (R_d = 0 leaves the compliance nothing to do)")
    if not pulse_pressure > 0:
        raise WindkesselError("--pulse-pressure", f"{pulse_pressure:g} Pa: the systolic minus "
                              "the diastolic pressure must be positive")
    split = check_split(split)
    flow = Flow.from_waveform(waveform, mean_flow)

    resistance = (mean_pressure - reference_pressure) / mean_flow
    rp, rd = proximal_fraction * resistance, (1 - proximal_fraction) * resistance

    def pulse(tau: float) -> float:  # of R_d C = tau [s]
        return periodic_solution(flow, rp, tau / rd, rd, reference_pressure, samples).pulse

    # The pulse pressure falls from R (Q_max - Q_min) at C -> 0 as C grows, to a smallest
    # value at R_d C of some periods, and rises from there to R_p (Q_max - Q_min) at
    # C -> infinity (P_c then constant): scan R_d C over 12 decades, 8 points to the decade,
    # for the first value below the target and bisect on the logarithm of R_d C there: the
    # smallest C that gives the pulse pressure.
    q_max, q_min = _extremes(_samples(flow.mean, flow.harmonics,
                                      max(samples, 8 * len(flow.harmonics) + 8)))
    if not q_max > q_min:
        raise WindkesselError("inflow.waveform", "the flow is steady (no harmonics): it has "
                              "no pulse pressure to size the compliance for")
    taus = flow.period * np.logspace(-6, 6, 97)
    pulses = np.array([pulse(tau) for tau in taus])
    below = np.flatnonzero(pulses < pulse_pressure)
    reach = (f"with R = {resistance:.4g} and the waveform's flow from {q_min:.4g} to "
             f"{q_max:.4g}, the pulse pressure is at most {pulses[0]:.6g} Pa "
             f"({pulses[0] / MMHG:.4g} mmHg, C -> 0: R (Q_max - Q_min)) and at least about "
             f"{pulses.min():.6g} Pa ({pulses.min() / MMHG:.4g} mmHg, at R_d C = "
             f"{taus[pulses.argmin()]:.3g} s; C -> infinity gives R_p (Q_max - Q_min) = "
             f"{rp * (q_max - q_min):.6g} Pa)")
    if not pulses[0] > pulse_pressure or below.size == 0:
        raise WindkesselError("--pulse-pressure", f"{pulse_pressure:.6g} Pa "
                              f"({pulse_pressure / MMHG:.4g} mmHg) cannot be reached: {reach}")
    low, high = taus[below[0] - 1], taus[below[0]]
    while high / low - 1 > 1e-12:
        middle = math.sqrt(low * high)
        if pulse(middle) > pulse_pressure:
            low = middle
        else:
            high = middle
    compliance = math.sqrt(low * high) / rd
    solution = periodic_solution(flow, rp, compliance, rd, reference_pressure, samples)
    initial = float(solution.distal_pressure[0])
    outlets = tuple(OutletSizing(name, f, rp / f, compliance * f, rd / f, reference_pressure,
                                 initial) for name, f in split.items())
    return Sizing(outlets, resistance, compliance, proximal_fraction, flow, reference_pressure,
                  solution)


def parse_split(text: str) -> dict[str, float]:
    """NAME=FRACTION,NAME=FRACTION,... as {name: fraction}."""
    split = {}
    for item in text.split(","):
        name, eq, value = (s.strip() for s in item.partition("="))
        if not (name and eq and value):
            raise WindkesselError("--split", f"takes NAME=FRACTION,... (e.g. TL=0.63,FL=0.37 "
                                  f"or outlet=1), got {text!r}")
        if name in split:
            raise WindkesselError("--split", f"the outlet {name!r} is named twice in {text!r}")
        split[name] = _number(value, "--split")
    return split


UNITS = {  # geometry: flow, resistance, compliance
    "channel": ("m^2/s", "Pa s/m^2", "m^2/Pa"),  # 2D, per unit depth
    "tube": ("m^3/s", "Pa s/m^3", "m^3/Pa"),
    "tbad": ("m^3/s", "Pa s/m^3", "m^3/Pa"),
}


def read_case(path: str | Path) -> dict:
    """A case file, refused (WindkesselError naming --case or the entry) if it cannot be
    read, holds a NaN or an infinity, or is of a geometry without Windkessel outlets."""
    try:
        case = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as e:
        raise WindkesselError("--case", f"{path}: cannot be read ({e})") from None
    if not isinstance(case, dict):
        raise WindkesselError("--case", f"{path}: not a case file (a mapping)")
    try:
        require_finite(case)
    except EntryError as e:
        raise WindkesselError(e.entry, f"{path}: {str(e).removeprefix(f'{e.entry}: ')}") from None
    if case.get("geometry") not in UNITS:
        raise WindkesselError("geometry", f"{path}: {case.get('geometry')!r}: Windkessel "
                              f"outlets are for the {' and '.join(UNITS)} cases")
    return case


def _yaml_number(value: float) -> str:
    """A float as YAML (PyYAML's 1.1 resolver too) reads it back: 4 digits, a dot and a
    signed exponent."""
    return "0.0" if value == 0 else f"{value:.3e}"


def format_sizing(sizing: Sizing, geometry: str, case_name: str = "",
                  resistance_scale: float = 1.0) -> str:
    """The windkessel section of every outlet, ready to paste into a case file (each
    entry with its unit), and what the sizing predicts."""
    flow_unit, r_unit, c_unit = UNITS[geometry]
    s = sizing.solution
    lines = []
    for o in sizing.outlets:
        where = {"outlet": "outlet:", "false_lumen": "false_lumen:"}.get(
            o.name, "its outlet's section (outlet: or false_lumen:)")
        lines += [f"# {o.name}: {100 * o.fraction:.4g} % of the mean flow; paste under {where}",
                  "windkessel:"]
        entries = [("proximal_resistance", o.proximal_resistance, r_unit),
                   ("compliance", o.compliance, c_unit),
                   ("distal_resistance", o.distal_resistance, r_unit),
                   ("reference_pressure", o.reference_pressure, "Pa"),
                   ("initial_pressure", o.initial_pressure,
                    f"Pa ({o.initial_pressure / MMHG:.1f} mmHg): P_c at the cycle's start, "
                    "periodic")]
        for key, value, unit in entries:
            lines.append(f"  {f'{key}: {_yaml_number(value)}':33s} # {unit}")
        lines.append("")
    if resistance_scale != 1.0:
        lines += [f"# note: the case's outlet.resistance_scale, {resistance_scale:g}, multiplies "
                  "both resistances of every outlet in the solver: set it to 1 with these",
                  ""]
    source = f" of {case_name}" if case_name else ""
    harmonics = len(sizing.flow.harmonics)
    lines += [
        f"# sized for: mean flow {sizing.flow.mean:.4g} {flow_unit}, shaped by the waveform"
        f"{source}",
        f"#   ({harmonics} harmonics, period {sizing.flow.period:g} s); proximal fraction "
        f"{sizing.proximal_fraction:g}",
        f"# total: R = {sizing.resistance:.4g} {r_unit}, C = {sizing.compliance:.4g} {c_unit}",
        "# predicted periodic pressure at the outlets (of the RCR alone: the vessel's walls",
        "# add compliance and lower the pulse pressure a run gives):"]
    for label, value in (("systolic", s.systolic), ("diastolic", s.diastolic),
                         ("mean", s.mean), ("pulse", s.pulse),
                         ("initial P_c", sizing.initial_pressure)):
        lines.append(f"#   {label:12s} {value:9.1f} Pa  {value / MMHG:6.1f} mmHg")
    lines.append(f"#   R_d C        {sizing.time_constant:9.3g} s")
    return "\n".join(lines)
