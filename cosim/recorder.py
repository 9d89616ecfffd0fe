"""Recording: the CSV of a run, streamed while it runs and never left half-written (an observer).

Rows go to `<file>.part` as they come: the start, then every `output.interval` and the stop time.
At the end the recorder renames the file to its final name and writes the sidecar `<stem>.meta.json`
(scenario, its SHA-256, versions, status, and the summary other observers added to the result). A run
that fails is closed as `<stem>.incomplete.csv` with its sidecar saying why and a stale complete result
of an earlier run is removed; a run that completes removes a stale incomplete one, so no file ever
looks complete when it is not, or the other way round. Floats are written with repr() (shortest
round-trip form): the same run gives a bit-identical file.
"""
import csv
import json
import os
from importlib import metadata
from pathlib import Path

import numpy as np

from .errors import CosimError
from .observer import Observer
from .system import TICKS_PER_SECOND
from .units import check_finite


def versions():
    found = {}
    for package in ("uvms-cosim", "fmpy", "pythonfmu", "numpy"):
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = None
    return found


def run_meta(system):
    """What the sidecar says about the run before it starts: the scenario, the scheme, units, events."""
    return {"scenario": str(system.scenario.path), "scenario_sha256": system.scenario.sha256,
            "step": system.scenario.spec.step, "algorithm": system.scheme, "order": system.order,
            "units": {n: {"kind": u.adapter, "source": u.source} for n, u in system.units.items()},
            "events": [event.describe(TICKS_PER_SECOND) for event in system.events]}


class CsvRecorder(Observer):
    """Records the system's `record` variables (Reals) into `path`; opens the file at once."""

    def __init__(self, path, system):
        self.path = Path(path)
        self.system = system
        self._variables = {}
        for unit, var in system.record:
            self._variables.setdefault(unit, []).append(var)
        self.columns = ["time"] + [f"{unit}.{var.name}" for unit, vs in self._variables.items() for var in vs]
        self.meta = run_meta(system)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(self.path.name + ".part")
        self._file = open(self._part, "w", newline="")
        self._file.write(",".join(self.columns) + "\n")
        self.rows = []
        self._stride = system.record_every * system.step_ticks
        self._reads = None

    def simulation_initialized(self, execution, time):
        units = self.system.units
        self._reads = [(name, units[name].getter("Real"), [v.vr for v in vs], vs)
                       for name, vs in self._variables.items()]
        self.record(time)

    def step_complete(self, execution, time):
        ticks = execution.tick - self.system.start_ticks
        if ticks % self._stride == 0 or execution.tick == self.system.stop_ticks:
            self.record(time)

    def record(self, time):
        """Sample every recorded variable now and write the row; a non-finite value stops the run."""
        row = [float(time)]
        for name, get, vrs, variables in self._reads:
            got = get(vrs)
            check_finite(name, "recording", time, variables, got)
            row += [float(v) for v in got]
        self.rows.append(row)
        self._file.write(",".join(map(float.__repr__, row)) + "\n")

    def simulation_ended(self, execution, result):
        result.output = self.close(result.complete, None if result.error is None else str(result.error),
                                   result.summary)
        result.columns, result.rows = self.columns, self.rows

    def close(self, complete, error=None, summary=None):
        """Finish the file under its final name (or the .incomplete name) and write the sidecar."""
        self._file.close()
        final = self.path if complete else self.path.with_name(f"{self.path.stem}.incomplete.csv")
        stale = self.path.with_name(f"{self.path.stem}.incomplete.csv") if complete else self.path
        for path in (stale, stale.with_suffix(".meta.json")):
            if path.exists():
                path.unlink()
        meta = dict(self.meta, complete=complete, rows=len(self.rows), error=error,
                    summary=summary, versions=versions())
        sidecar = final.with_suffix(".meta.json")
        tmp = sidecar.with_name(sidecar.name + ".part")
        tmp.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        os.replace(self._part, final)
        os.replace(tmp, sidecar)
        return final


def read_results(path):
    """(header, data array with time first, sidecar dict or {}) of a results CSV written by the recorder."""
    path = Path(path)
    if not path.is_file():
        raise CosimError(f"results file {str(path)!r} does not exist", hint="run a scenario first")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][0] != "time":
        raise CosimError(f"{str(path)!r} is not a results CSV of this project (no 'time' column)")
    try:
        data = np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(rows[0]))
    except ValueError as exc:
        raise CosimError(f"{str(path)!r} holds a row that is not numeric: {exc}") from None
    meta_path = path.with_suffix(".meta.json")
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    return rows[0], data, meta
