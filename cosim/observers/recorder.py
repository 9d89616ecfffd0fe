"""Recording: the CSV of a run, streamed while it runs and never left half-written (an observer).

Rows are sampled at the start, then every `output.interval` and at the stop time, into a preallocated
float64 array; every 512 rows a block of it goes to `<file>.part`, written by a thread of the recorder's
own (pyarrow formats without the GIL, so the loop goes on meanwhile: a block takes about 10 ms here, a
whole paced step at 100 Hz), and at the end, however the run ends, the rest.
At the end the recorder renames the file to its final name and writes the sidecar `<stem>.meta.json`
(scenario, its SHA-256, versions, status, and the summary other observers added to the result). A run
that fails or is interrupted is closed as `<stem>.incomplete.csv` with its sidecar saying why, and never
touches a complete result of an earlier run (its sidecar names it, `earlier_complete_result`); only a
run that completes replaces the complete result, and it removes a stale incomplete one. A file that
cannot be written (a full disk) leaves what was there before and says so. Floats are written by pyarrow's CSV writer in
their shortest round-trip form (reading the file back gives the recorded doubles exactly), about 8
times faster than repr() (docs/performance.md): the same run gives a bit-identical file.
"""
import csv
import json
import os
from concurrent.futures import ThreadPoolExecutor
from importlib import metadata
from pathlib import Path

import numpy as np
import pyarrow as pa
from pyarrow import csv as pa_csv

from .. import dependencies
from ..errors import CosimError
from ..connections import assumed_units, conversions
from ..system import TICKS_PER_SECOND
from ..units import check_finite
from .observer import Observer


def versions():
    found = {}
    for package in ("uvms-cosim", "fmpy", "pythonfmu", "numpy"):
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = None
    return found


def _unit_meta(system, name, unit):
    """A unit's adapter and source, and the built-in name and parameters the scenario gives it (the
    figures' titles tell the controller and the navigation from them)."""
    spec = getattr(system.scenario.spec, "units", {}).get(name)     # a scenario of the API may have none
    return {"kind": unit.adapter, "source": unit.source, "builtin": None if spec is None else spec.builtin,
            "parameters": {} if spec is None else dict(spec.parameters)}


def lagging_columns(system):
    """The recorded outputs that depend directly on a connected input of a unit that cannot be refreshed
    at the end of a step (algorithm.py): a row holds them at the inputs of the step's start."""
    fed = dependencies.fed_through(dependencies.declared(system.units), dependencies.links(system.connections))
    return [f"{unit}.{var.name}" for unit, var in system.record
            if not system.units[unit].outputs_follow_inputs and var.name in fed.get(unit, ())]


def run_meta(system):
    """What the sidecar says about the run before it starts: the scenario, the scheme, units, events, the
    unit conversions the connections apply and the units taken by `assume_units`."""
    return {"scenario": str(Path(system.scenario.path).resolve()), "scenario_sha256": system.scenario.sha256,
            "step": system.scenario.spec.step, "algorithm": system.scheme, "order": system.order,
            "units": {n: _unit_meta(system, n, u) for n, u in system.units.items()},
            "events": [event.describe(TICKS_PER_SECOND) for event in system.events],
            "conversions": conversions(system.connections), "assumed_units": assumed_units(system.connections),
            "lagging_columns": lagging_columns(system),
            "overrides": list(getattr(system.scenario, "overrides", {}).values())}


class CsvRecorder(Observer):
    """Records the system's `record` variables (Reals) into `path` (None: into memory only); opens the
    file at once.

    `rows` is the float64 array of the rows recorded so far (time first), `columns` their names.
    """

    BLOCK = 512                # rows per block written to the file

    def __init__(self, path, system):
        self.path = None if path is None else Path(path)      # None: the rows in memory only
        self.system = system
        self._variables = {}
        for unit, var in system.record:
            self._variables.setdefault(unit, []).append(var)
        self.columns = ["time"] + [f"{unit}.{var.name}" for unit, vs in self._variables.items() for var in vs]
        self.meta = run_meta(system)
        n_rows = (system.stop_ticks - system.start_ticks) // (system.record_every * system.step_ticks) + 2
        self._data = np.empty((n_rows, len(self.columns)))
        self._count = self._written = 0
        self._stride = system.record_every * system.step_ticks
        self._reads = None
        self._pending = []          # the blocks submitted to the writer, in order
        if self.path is None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(self.path.name + ".part")
        self._file = pa.OSFile(str(self._part), "wb")
        self._file.write((",".join(self.columns) + "\n").encode())
        self._schema = pa.schema([(c, pa.float64()) for c in self.columns])
        self._options = pa_csv.WriteOptions(include_header=False, quoting_style="none")
        self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="csv-recorder")

    @property
    def rows(self):
        return self._data[:self._count]

    def sampled(self):
        return self._variables

    def simulation_initialized(self, execution, time):
        units, start = self.system.units, 1
        self._reads = []
        for name, vs in self._variables.items():
            columns = slice(start, start + len(vs))
            self._reads.append((name, units[name].real_reader([v.vr for v in vs]), vs, columns))
            start = columns.stop
        self.record(time)

    def step_complete(self, execution, time):
        ticks = execution.tick - self.system.start_ticks
        if ticks % self._stride == 0 or execution.tick == self.system.stop_ticks:
            self.record(time, execution)

    def record(self, time, execution=None):
        """Sample every recorded variable now into the block (taking what the algorithm's reads of this
        step already hold and checked); a non-finite value stops the run."""
        row = self._data[self._count]
        row[0] = time
        values = None if execution is None else execution.samples(self)     # checked by the exchange
        if values is not None:
            row[1:] = values
        else:
            for name, read, variables, columns in self._reads:
                values = read()
                check_finite(name, "recording", time, variables, values)
                row[columns] = values
        self._count += 1
        if self._count - self._written >= self.BLOCK and self.path is not None:
            self._flush()

    def _flush(self):
        """Hand the rows recorded since the last flush to the writer thread (rows once recorded never
        change, so it reads them while the run goes on); a failed earlier block is raised here."""
        for done in [f for f in self._pending if f.done()]:
            self._pending.remove(done)
            done.result()
        if self._count > self._written:
            self._pending.append(self._writer.submit(self._write, self._written, self._count))
            self._written = self._count

    def _write(self, start, stop):
        # one transposing copy, after which pyarrow takes each column without a copy of its own: the part
        # of a block that holds the GIL (and so the loop) went from 0.93 to 0.49 ms (512 rows, 102 columns)
        columns = np.ascontiguousarray(self._data[start:stop].T)
        table = pa.Table.from_arrays([pa.array(column) for column in columns], schema=self._schema)
        pa_csv.write_csv(table, self._file, self._options)

    def simulation_ended(self, execution, result):
        if not result.complete and self.path is not None and self.path.is_file():
            result.summary["earlier_complete_result"] = str(self.path)
        result.output = self.close(result.complete, None if result.error is None else str(result.error),
                                   result.summary)
        result.columns, result.rows = self.columns, self.rows

    def close(self, complete, error=None, summary=None):
        """Finish the file under its final name (or the .incomplete name) and write the sidecar; return
        its path (None when recording into memory only)."""
        if self.path is None:
            return None
        incomplete = self.path.with_name(f"{self.path.stem}.incomplete.csv")
        final = self.path if complete else incomplete
        sidecar = final.with_suffix(".meta.json")
        tmp = sidecar.with_name(sidecar.name + ".part")
        try:
            try:
                self._flush()
                for block in self._pending:
                    block.result()
            finally:
                self._writer.shutdown(wait=True)
                self._file.close()
            meta = dict(self.meta, complete=complete, rows=len(self.rows), error=error,
                        summary=summary, versions=versions())
            tmp.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
            if complete:                 # a stale incomplete result of an earlier run goes
                for path in (incomplete, incomplete.with_suffix(".meta.json")):
                    path.unlink(missing_ok=True)
            os.replace(self._part, final)
            os.replace(tmp, sidecar)
        except OSError as exc:
            for path in (self._part, tmp):
                try:
                    path.unlink(missing_ok=True)
                except OSError:
                    pass
            kept = (f"; {self.path}, a complete result of an earlier run, is kept as it was"
                    if self.path.is_file() else "")
            raise CosimError(f"cannot write the results of this run to {final}: {exc.strerror or exc}",
                             hint=f"free space there, or give -o FILE on another disk{kept}") from None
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
