"""Recording: the CSV of a run, streamed while it runs and never left half-written.

Rows go to `<file>.part` as they come; closing the recorder renames it to the final name and writes
the sidecar `<stem>.meta.json` (scenario, its SHA-256, versions, status). A run that fails is closed
as `<stem>.incomplete.csv` with its sidecar saying why, and a stale result of an earlier run under the
final name is removed, so no file ever looks complete when it is not. Floats are written with repr()
(shortest round-trip form): the same run gives a bit-identical file.
"""
import json
import os
from importlib import metadata
from pathlib import Path


def versions():
    found = {}
    for package in ("uvms-cosim", "fmpy", "pythonfmu", "numpy"):
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = None
    return found


class CsvRecorder:
    def __init__(self, path, columns, meta):
        self.path = Path(path)
        self.columns = ["time"] + list(columns)
        self.meta = dict(meta)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(self.path.name + ".part")
        self._file = open(self._part, "w", newline="")
        self._file.write(",".join(self.columns) + "\n")
        self.rows = []
        self.closed_path = None

    def record(self, time, values):
        row = [float(time)] + [float(v) for v in values]
        self.rows.append(row)
        self._file.write(",".join(map(float.__repr__, row)) + "\n")

    def close(self, complete, error=None, summary=None):
        """Finish the file under its final name (or the .incomplete name) and write the sidecar."""
        self._file.close()
        final = self.path if complete else self.path.with_name(f"{self.path.stem}.incomplete.csv")
        for stale in (self.path, self.path.with_suffix(".meta.json")):
            if not complete and stale.exists():
                stale.unlink()
        meta = dict(self.meta, complete=complete, rows=len(self.rows), error=error,
                    summary=summary, versions=versions())
        sidecar = final.with_suffix(".meta.json")
        tmp = sidecar.with_name(sidecar.name + ".part")
        tmp.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        os.replace(self._part, final)
        os.replace(tmp, sidecar)
        self.closed_path = final
        return final
