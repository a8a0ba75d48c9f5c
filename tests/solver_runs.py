"""Short, real solver runs of the layered channel for the post-processing tests: the
paper's case file on a tiny mesh, meshed with meshing/, translated into a parameter file
as the workflow does it, run by the solver's executable."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from conftest import BUILD_DIR, ROOT
from meshing import load_params, write_mesh

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402  (the workflow's case -> parameter file translation)

# The paper's inflow profile v1(Y) [m/s], as polynomial coefficients in Y [m].
INFLOW = (-11072.66, 348.79, -0.95)
LUMEN = (0.003, 0.0285)  # m
RAMP = 0.01  # s, inflow ramped up smoothly from 0 over this time

TINY_MESH = {"cells": {"along": 20, "lower_wall": 4, "lumen": 12, "flap": 1,
                       "rupturable_layer": 1, "outer_wall": 4}, "max_growth": 3.0}

PROBES = [(0.025, 0.0286), (0.01, 0.015)]


def inflow_ramp(t: float) -> float:
    """The workflow's smooth start of the inflow, (1 - cos(pi t / RAMP)) / 2 up to RAMP [1]."""
    return 0.5 * (1.0 - np.cos(np.pi * t / RAMP)) if t < RAMP else 1.0


def inflow_rate(t: float, scale: float = 1.0) -> float:
    """Exact flux of the prescribed inflow through the inlet, m^2/s (per unit depth)."""
    antiderivative = np.polyint(INFLOW)
    full = np.polyval(antiderivative, LUMEN[1]) - np.polyval(antiderivative, LUMEN[0])
    return scale * inflow_ramp(t) * full


def channel_case(*, youngs_modulus: float = 4e5, scale: float = 1.0, end_time: float = 0.005,
                 time_step: float = 1e-3, output_times=(0.002, 0.005),
                 blow_up_after: float | None = None, failure_speed: float | None = None) -> dict:
    """The paper's case (config/cases/dissection.yaml) on a tiny mesh for a few steps."""
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection.yaml").read_text())
    a, b, c = INFLOW
    profile = f"{scale}*({a}*y*y + {b}*y + {c})"
    if blow_up_after is not None:  # an inflow that jumps a thousandfold: the run must fail
        profile = f"({profile})*(t > {blow_up_after} ? 1000 : 1)"
    case["mesh"].update(TINY_MESH)
    case["physics"]["solid"]["youngs_modulus"] = youngs_modulus
    case["inflow"] = {"profile": profile, "ramp_time": RAMP}
    case["time"].update(end=end_time, step=time_step)
    if failure_speed is not None:
        case["rupture"]["failure_speed"] = failure_speed  # m/s
    case["newton"] = {"max_iterations": 12}
    case["output"] = {"times": list(output_times), "probes": [list(p) for p in PROBES]}
    return case


def run_channel(folder: Path, *, solver_args: tuple[str, ...] = (), launcher: list[str] = (),
                env: dict | None = None, **kwargs) -> subprocess.CompletedProcess:
    """Mesh a tiny channel in ``folder``, run the solver on it into ``folder/out`` (with
    ``solver_args`` after the parameter file, and ``launcher``, e.g. mpirun -np 2, before
    the solver)."""
    folder.mkdir(parents=True, exist_ok=True)
    case = channel_case(**kwargs)
    mesh = folder / "mesh.msh"
    if not mesh.exists():
        write_mesh("channel", load_params("channel", case["mesh"]), mesh)
    prm = folder / "case.prm"
    prm.write_text(solver_parameters.channel_prm(case, mesh, folder / "out"))
    exe = BUILD_DIR / "aortic_solver"
    assert exe.is_file(), f"{exe} is missing: build the solver first (make setup)"
    return subprocess.run([*launcher, str(exe), str(prm), *solver_args], capture_output=True,
                          text=True, cwd=folder, env=env)
