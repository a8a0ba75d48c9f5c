"""Post-processing of solver runs: a CF netCDF time series per case (timeseries.nc), one
dataset per sweep (sweep.nc), and the figures (fields on the domain, time series, sweeps).

    python -m postprocess case RESULT_DIR -o timeseries.nc
    python -m postprocess sweep sweep.yaml -o sweep.nc
    python -m postprocess figures paper RESULT_DIR --out figures/
"""

from .solver_output import SolverOutputError
from .sweep import SweepCase, SweptParameter, write_sweep
from .timeseries import case_dataset, write_case

__all__ = ["SolverOutputError", "SweepCase", "SweptParameter", "case_dataset", "write_case",
           "write_sweep"]
