"""FMI 2.0 slave replaying a recorded time series (model.ReplayTable): one Real output per data column.

The outputs depend on the data file, so a Replay FMU is made for one file: the build (cosim/replay.py)
puts the file and a small spec, `replay.json` (the columns, their units, the time column and the
options), into the FMU's resources/ folder, and the slave reads both when it is instantiated. In the
master's process the class made for one table (`table_class`) carries the spec and the table itself
instead, read once. Both run the same code on the same numbers: bit-identical outputs.

After a step from t to t + h the outputs are the columns at t + h (at the start time after
initialisation), tau = t - time_offset in the table's time; `in_range` is 1 while tau lies within the
table's first and last sample, else 0 (the end sample is held). Parameters: `time_offset` (s) and
`hold` (linear or zoh), their start values the scenario's (docs/replay.md).
"""
import json
from pathlib import Path

import numpy as np

from ..common.fmi import UnitSlave
from .model import HOLDS, ReplayError, ReplayTable, check_hold

SPEC_FILE = "replay.json"


def read_spec(resources):
    """The spec and the table of an FMU's resources folder."""
    folder = Path(resources)
    spec = json.loads((folder / SPEC_FILE).read_text())
    table = ReplayTable.read(folder / spec["data"], spec["time_column"], spec["max_gap"])
    if table.names != spec["columns"]:
        raise ReplayError(f"{folder / spec['data']}: its columns {table.names} are not the spec's {spec['columns']}")
    return spec, table


class Replay(UnitSlave):
    """A recorded time series as outputs, one per column, linear or zero-order hold, with a time offset."""

    description = ("Replay of a recorded time series (CSV or Parquet): one output per data column at "
                   "t - time_offset, linear or zero-order hold, the end samples held outside the table "
                   "(in_range = 0 there)")
    spec = None            # set on the class made for one table in the master's process (table_class)
    table = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        spec, table = type(self).spec, type(self).table
        if spec is None and self.resources is not None and (Path(self.resources) / SPEC_FILE).is_file():
            spec, table = read_spec(self.resources)
        if spec is None:               # the class itself (documentation): no column
            spec = {"columns": [], "units": {}, "hold": "linear", "time_offset": 0.0, "source": None,
                    "time_column": "time"}
        self.spec = spec
        self.table = table
        if table is not None:
            table = self.table = table.cursor()
            self.default_stop = max(table.last, table.first + 1e-3)      # the table's span (fmpy simulate)
            steps = np.diff(table.times)
            if steps.size:
                self.default_step = float(f"{np.median(steps):.12g}")
        self.parameter("time_offset", spec["time_offset"], "simulation time of the table's time 0: the "
                       "outputs at t are the table's values at t - time_offset", "s")
        self.parameter("hold", spec["hold"], f"between samples: {' or '.join(HOLDS)} (zero-order hold: the "
                       "last sample at or before t - time_offset)", kind=str)
        columns = spec["columns"]
        self.out = np.zeros(len(columns) + 1)
        self._zoh = spec["hold"] == "zoh"
        source = spec.get("source") or "the data file"
        read = self._values
        for i, name in enumerate(columns):
            unit = spec["units"].get(name)
            self.outputs([name], read, f"column {name} of {source}" + ("" if unit else " (no unit declared)"),
                         unit or "1", depends_on=(), offset=i)
            if unit is None:                # a column without a unit declares none (FMI allows it)
                self._units.pop(name)
        self.outputs(["in_range"], read, "1 while t - time_offset lies within the table's first and last "
                     "sample, else 0 (the end sample is held)", "1", depends_on=(), offset=len(columns))
        self._time = 0.0
        if table is not None:
            self._evaluate(0.0)

    def _values(self):
        return self.out

    def _evaluate(self, t):
        self.table.evaluate(t, self.par["time_offset"], self._zoh, self.out)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = start_time

    def exit_initialization_mode(self):
        self._zoh = check_hold(self.par["hold"]) == "zoh"
        if not np.isfinite(self.par["time_offset"]):
            raise ValueError(f"time_offset = {self.par['time_offset']} must be finite")
        if self.table is not None:
            self._evaluate(self._time)

    def step(self, current_time, step_size):
        self.table.evaluate(current_time + step_size, self.par["time_offset"], self._zoh, self.out)


def table_class(spec, table):
    """A subclass of Replay carrying one spec and its table (the master's in-process unit of a file)."""
    return type("Replay", (Replay,), {"spec": spec, "table": table, "__module__": __name__,
                                      "__doc__": Replay.__doc__})
