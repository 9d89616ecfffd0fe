"""Sweeps and Monte Carlo runs of a scenario on Dask distributed (docs/sweeps.md).

    from cosim.sweep import run_sweep
    table = run_sweep("sweeps/payload.yaml")      # a pyarrow Table, one row per case; .to_pandas() if wanted

spec: the sweep file; axes: its grid and random points; cases: each point as a checked scenario;
execute: the cluster and the task; table: the records and the table; plot: its figures; run: all of it.
"""
from .plot import plot_table
from .run import check_sweep, run_sweep
from .spec import load_sweep
from .table import read_table

__all__ = ["check_sweep", "load_sweep", "plot_table", "read_table", "run_sweep"]
