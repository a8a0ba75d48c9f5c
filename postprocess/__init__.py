"""Post-processing of solver runs: a CF netCDF time series per case (timeseries.nc), one
dataset per sweep (sweep.nc), and the figures (fields on the domain, time series, sweeps).

    python -m postprocess case RESULT_DIR -o timeseries.nc
    python -m postprocess sweep sweep.yaml -o sweep.nc
    python -m postprocess figures paper RESULT_DIR --out figures/
    python -m postprocess windkessel --case CASE.yaml ...   (outlet sizing)
"""

from importlib import import_module

# Where each public name lives. They are imported when first used (PEP 562), so that a
# light submodule (waveform, which the workflow's parameter script imports) does not pull
# in xarray and pyvista.
_PUBLIC = {"SolverOutputError": "solver_output", "SweepCase": "sweep",
           "SweptParameter": "sweep", "write_sweep": "sweep", "case_dataset": "timeseries",
           "write_case": "timeseries"}

__all__ = sorted(_PUBLIC)


def __getattr__(name):
    if name in _PUBLIC:
        return getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
