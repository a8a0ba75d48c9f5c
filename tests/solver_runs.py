"""Short, real solver runs of the layered channel for the post-processing and workflow
tests: mesh with meshing/, a parameter file, the solver's executable."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from conftest import BUILD_DIR
from meshing import load_params, write_mesh

# The paper's inflow profile v1(Y) [m/s] (SPEC §4), as polynomial coefficients in Y [m].
INFLOW = (-11072.66, 348.79, -0.95)
LUMEN = (0.003, 0.0285)  # m
RAMP = 0.01  # s, inflow ramped linearly from 0 over this time

TINY_MESH = {"cells": {"along": 20, "lower_wall": 4, "lumen": 12, "flap": 1,
                       "rupturable_layer": 1, "outer_wall": 4}, "max_growth": 3.0}

SOLID_ENDS = [f"{part}_{end}_end" for part in ("lower_wall", "flap", "layer", "outer_wall")
              for end in ("inlet", "outlet")]
PROBES = [(0.025, 0.0286), (0.01, 0.015)]


def inflow_rate(t: float, scale: float = 1.0) -> float:
    """Exact flux of the prescribed inflow through the inlet, m^2/s (per unit depth)."""
    antiderivative = np.polyint(INFLOW)
    full = np.polyval(antiderivative, LUMEN[1]) - np.polyval(antiderivative, LUMEN[0])
    return scale * min(t / RAMP, 1.0) * full


def channel_prm(mesh: Path, out: Path, *, youngs_modulus: float = 4e5, scale: float = 1.0,
                end_time: float = 0.005, time_step: float = 1e-3,
                output_times: str = "0.002, 0.005", blow_up_after: float | None = None) -> str:
    a, b, c = INFLOW
    profile = f"{scale}*({a}*y*y + {b}*y + {c})*min(t/{RAMP}, 1)"
    if blow_up_after is not None:  # an inflow that jumps a thousandfold: the run must fail
        profile = f"({profile})*(t > {blow_up_after} ? 1000 : 1)"
    fixed = "; ".join(f"{b}: 0, 0" for b in SOLID_ENDS)
    probes = "; ".join(f"{x}, {y}" for x, y in PROBES)
    return f"""
subsection Mesh
  set File = {mesh}
end
subsection Fluid
  set Density = 1000
  set Kinematic viscosity = 3.5e-6
  set Material ids = fluid
end
subsection Solid
  set Density = 1200
  set Young's modulus = {youngs_modulus}
  set Poisson's ratio = 0.48
  set Material ids = lower_wall, flap, rupturable_layer, outer_wall
end
subsection Boundary conditions
  set Velocity = inlet: {profile}, 0; {fixed}
  set Displacement = inlet: 0, 0; outlet: 0, 0; {fixed}
  set Do-nothing outflow = outlet
end
subsection Time
  set Steady = false
  set End time = {end_time}
  set Time step = {time_step}
end
subsection Newton
  set Max iterations = 12
end
subsection Output
  set Directory = {out}
  set Output times = {output_times}
  set Probe points = {probes}
  set Verbose = false
end
"""


def run_channel(folder: Path, **kwargs) -> subprocess.CompletedProcess:
    """Mesh a tiny channel in ``folder``, run the solver on it into ``folder/out``."""
    folder.mkdir(parents=True, exist_ok=True)
    mesh = folder / "mesh.msh"
    if not mesh.exists():
        write_mesh("channel", load_params("channel", TINY_MESH), mesh)
    prm = folder / "case.prm"
    prm.write_text(channel_prm(mesh, folder / "out", **kwargs))
    exe = BUILD_DIR / "aortic_solver"
    assert exe.is_file(), f"{exe} is missing: build the solver first (make setup)"
    return subprocess.run([str(exe), str(prm)], capture_output=True, text=True, cwd=folder)
