"""The solver in 3D: the tube of meshing/ (lumen, flap, rupturable layer, outer wall), with
the rupture of the paper's case along the vessel, for three steps of 1 ms.

Checked against what holds independently of the discretisation: which cells convert (the
layer cells whose centre has z <= 0.025 m, counted from the mesh's own layout), that the
mesh stays valid, and that the closed false lumen keeps its volume (the fluid is
incompressible; the tolerance 1e-3 relative is the time-discretisation error of the
flap's motion, measured 9e-5 after three steps), with the inflow reaching the lumen.
"""

from __future__ import annotations

import subprocess

import numpy as np

from conftest import BUILD_DIR
from meshing import load_params, write_mesh
from postprocess.solver_output import read_table

# The coarsest tube: 8 cells around, 4 along (12.5 mm), one cell across flap and layer.
TUBE = {"cells": {"quarter": 2, "lumen": 3, "flap": 1, "rupturable_layer": 1,
                  "outer_wall": 2, "along": 4}, "max_growth": 70.0}
WALL_ENDS = [f"{part}_{end}_end" for part in ("flap", "layer", "outer_wall")
             for end in ("inlet", "outlet")]

PRM = """
subsection Mesh
  set File = {mesh}
end
subsection Fluid
  set Density = 1000
  set Kinematic viscosity = 3.5e-06
  set Material ids = fluid
end
subsection Solid
  set Density = 1200
  set Young's modulus = 400000
  set Poisson's ratio = 0.48
  set Material ids = flap, rupturable_layer, outer_wall
end
subsection Boundary conditions
  # Poiseuille inflow of peak 1 m/s along z, started smoothly over 10 ms (m, s).
  set Constants = R=0.01275, U=0.5, T=0.01
  set Velocity = inlet: 0, 0, 2*U*(1 - (x*x + y*y)/(R*R))*(t < T ? 0.5*(1 - cos(pi*t/T)) : 1); {fixed_v}
  set Displacement = inlet: 0, 0, 0; outlet: 0, 0, 0; {fixed_u}
  set Do-nothing outflow = outlet
end
subsection Time
  set Steady = false
  set End time = 0.003
  set Time step = 0.001
end
subsection Rupture
  set Failure zones = rupturable_layer: z - 0.025
end
subsection Output
  set Directory = {out}
  set Output times = 0.003
  set Probe points = 0, 0.0128, 0.025
  set Threads = 2
end
"""


def test_tube_in_3d_with_rupture(tmp_path):
    mesh = tmp_path / "tube.msh"
    sidecar = write_mesh("tube", load_params("tube", TUBE), mesh)
    fixed = "; ".join(f"{b}: 0, 0, 0" for b in WALL_ENDS)
    prm = tmp_path / "tube.prm"
    prm.write_text(PRM.format(mesh=mesh, out=tmp_path / "out", fixed_v=fixed, fixed_u=fixed))
    run = subprocess.run([str(BUILD_DIR / "aortic_solver"), str(prm)], capture_output=True,
                         text=True, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr
    assert "(Q2^3 x Q2^3 x P1disc)" in run.stdout

    columns, data = read_table(tmp_path / "out" / "statistics.txt")
    col = {c.name: data[:, k] for k, c in enumerate(columns)}
    assert np.allclose(col["time"], [0.001, 0.002, 0.003])
    # half of the layer's cells (4 along, the first two with centre z < 0.025 m) have failed
    layer_cells = sidecar["summary"]["cells_per_material"]["rupturable_layer"]
    assert (col["converted_cells"] == layer_cells // 2).all()
    for part in ("fluid", "solid", "converted"):
        assert (col[f"min_J_{part}"] > 0.9).all(), part
    volume = col["false_lumen_area_cur"] / col["false_lumen_area_ref"] - 1
    assert np.abs(volume).max() < 1e-3
    assert col["v_max"][-1] > 0.1  # m/s: the flow has started (0.2 m/s peak at 3 ms)
