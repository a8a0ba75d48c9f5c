"""The tear grown by the stress (config/cases/dissection_tear_growth.yaml) as it is, over its
first 0.2 s, in which the flap's swing after the inflow's ramp makes the rupturable layer
fail: the tear grows from the entry tear, as one connected piece of the layer, each cell
later than its neighbour nearer the tear, and its front is a result of the time series
(netCDF, with units) and of a figure."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyvista as pv
import xarray as xr
import yaml

from conftest import BUILD_DIR, ROOT
from meshing import load_params, write_mesh
from meshing.tags import MATERIALS

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import solver_parameters  # noqa: E402

END = 0.2  # s
CELL = 0.002  # m, the cells along the layer on the default mesh
TEAR = 0.025  # m, the centre of the entry tear's one cell (x in [0.024, 0.026] m)


def test_the_tear_grows_from_the_entry_tear_by_the_stress(tmp_path):
    case = yaml.safe_load((ROOT / "config" / "cases" / "dissection_tear_growth.yaml").read_text())
    case["time"]["end"] = END
    case["output"]["times"] = [END]
    mesh = tmp_path / "mesh.msh"
    write_mesh("channel", load_params("channel", case["mesh"]), mesh)
    prm = tmp_path / "case.prm"
    out = tmp_path / "out"
    prm.write_text(solver_parameters.channel_prm(case, mesh, out))
    run = subprocess.run([str(BUILD_DIR / "aortic_solver"), str(prm)], capture_output=True,
                         text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr

    # The converted cells of the layer, by their centre's x, and when each failed. DataOut
    # writes cell data as equal values at the points of each cell's patches (a degree-2
    # cell is 2 x 2 patches): averaged back to the patches, exactly.
    grid = pv.read(sorted(out.glob("solution-*.vtu"))[-1]).point_data_to_cell_data()
    x = grid.cell_centers().points[:, 0]
    layer = np.isclose(grid.cell_data["material_id"], MATERIALS["rupturable_layer"])
    converted = layer & np.isclose(grid.cell_data["cell_state"], 2)
    cells = {}  # the cell's index along the layer -> its conversion time [s]
    for xc, t in zip(x[converted], grid.cell_data["conversion_time"][converted]):
        cells[int(xc // CELL)] = float(t)
    index = sorted(cells)
    assert len(index) >= 3, f"the tear grew by {len(index)} cells by {END} s"
    tear = int(TEAR // CELL)
    assert tear in cells, "it starts under the entry tear"
    assert index == list(range(index[0], index[-1] + 1)), \
        f"the converted cells {index} are one connected piece: the front never jumps"
    for side in (range(tear, index[-1]), range(tear, index[0], -1)):
        for k in side:
            k_next = k + (1 if side.step == 1 else -1)
            assert cells[k_next] >= cells[k], (
                f"cell {k_next} failed at {cells[k_next]} s, before its neighbour {k} nearer "
                f"the tear ({cells[k]} s)")

    # The time series: the front's position, the torn length and its speed, with units.
    nc = tmp_path / "timeseries.nc"
    post = subprocess.run([sys.executable, "-m", "postprocess", "case", str(out), "-o", str(nc)],
                          capture_output=True, text=True, cwd=ROOT)
    assert post.returncode == 0, post.stderr
    with xr.open_dataset(nc) as ds:
        assert ds.front_position.attrs["units"] == "m" and ds.converted_length.attrs["units"] == "m"
        assert ds.front_speed.attrs["units"] == "m s-1"
        assert ds.front_damage.attrs["units"] == "1"
        length = ds.converted_length.values
        assert np.all(np.diff(length) >= 0), "the torn length never decreases"
        assert abs(length[-1] - CELL * len(index)) < 1e-9, "the table's length is the cells'"
        assert np.isclose(float(ds.front_position[-1]), max(CELL * (k + 0.5) for k in index))
        assert np.nanmax(ds.front_speed.values) > 0
    figure = subprocess.run([sys.executable, "-m", "postprocess", "figures", "front", str(nc),
                             "-o", str(tmp_path / "front")], capture_output=True, text=True,
                            cwd=ROOT)
    assert figure.returncode == 0, figure.stderr
    assert (tmp_path / "front.png").stat().st_size > 10_000
