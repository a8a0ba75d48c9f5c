"""A stability map's requirement (config's must_finish): every point whose entry is at
least the given value must finish, or `python -m postprocess stress` exits 4 naming the
point; points below it are classified and shown, not judged."""

from __future__ import annotations

import numpy as np
import xarray as xr

from postprocess.__main__ import main


def sweep_nc(path, outcomes):
    """A sweep dataset over E [Pa] x tear end [m] with the given outcome names."""
    E, x = [2.0e5, 4.0e5, 8.0e5], [0.018, 0.035]
    ds = xr.Dataset(
        {"outcome": (("youngs_modulus", "x_end"), np.array(outcomes, dtype=object)),
         "outcome_detail": (("youngs_modulus", "x_end"),
                            np.array([["" for _ in x] for _ in E], dtype=object)),
         "end_time": (("youngs_modulus", "x_end"), np.full((3, 2), 1.35),
                      {"units": "s"})},
        coords={"youngs_modulus": ("youngs_modulus", E, {"units": "Pa"}),
                "x_end": ("x_end", x, {"units": "m"})},
        attrs={"swept_parameters": "youngs_modulus x_end"})
    ds.to_netcdf(path)
    return path


def test_a_failure_inside_the_required_range_fails_the_target(tmp_path, capsys):
    soft_fails = sweep_nc(tmp_path / "a.nc", [["mesh inverted", "finished"],
                                               ["finished", "finished"],
                                               ["finished", "finished"]])
    args = ["stress", f"m={soft_fails}", "-o", str(tmp_path / "out")]
    require = ["--must-finish", "m:physics.solid.youngs_modulus>=3e5"]
    assert main(args + require) == 0  # the failure at 0.2 MPa lies below the range
    stiff_fails = sweep_nc(tmp_path / "b.nc", [["finished", "finished"],
                                                ["finished", "newton failed"],
                                                ["finished", "finished"]])
    args = ["stress", f"m={stiff_fails}", "-o", str(tmp_path / "out")]
    assert main(args) == 0  # no requirement: classified, not judged
    assert main(args + require) == 4
    out = capsys.readouterr().out
    assert "target missed: m: youngs_modulus = 400000, x_end = 0.035 ended as newton failed" in out
    assert main(args + ["--must-finish", "m:physics.solid.poisson_ratio>=0.4"]) == 2
