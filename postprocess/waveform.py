"""The inflow's waveform g(t) [1] of a case file (``inflow.waveform``) as a Fourier series:
the one place that turns a table of one cycle into the series the solver is given
(workflow/scripts/solver_parameters.py) and the Windkessel sizing is driven by
(postprocess/windkessel.py).

g(t) = mean + sum_k cos_k cos(k w t) + sin_k sin(k w t), w = 2 pi / period [1/s].
"""

from __future__ import annotations

import numpy as np

from meshing import EntryError


def fourier_coefficients(waveform: dict) -> tuple[float, list[float], list[float]]:
    """mean, cos and sin coefficients of a waveform: as given, or the first `harmonics`
    of its table of one cycle (linear between the samples, periodic), by the FFT of 1024
    samples of that interpolant."""
    if "table" not in waveform:
        return (float(waveform.get("mean", 1.0)), [float(a) for a in waveform.get("cos", [])],
                [float(b) for b in waveform.get("sin", [])])
    period = float(waveform["period"])
    t, g = np.array(waveform["table"], dtype=float).T
    t = t * period / float(waveform.get("table_period", period))  # stretched to the period
    n, harmonics = 1024, int(waveform.get("harmonics", 10))
    if harmonics > n // 4:
        raise EntryError("inflow.waveform.harmonics", f"{harmonics}: at most {n // 4}")
    samples = np.interp(np.arange(n) * period / n, t, g, period=period)
    c = np.fft.rfft(samples) / n
    return (float(c[0].real), [float(2 * c[k].real) for k in range(1, harmonics + 1)],
            [float(-2 * c[k].imag) for k in range(1, harmonics + 1)])
