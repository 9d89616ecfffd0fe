"""What a sweep keeps: one record per finished case (records/<key>.json, written as it finishes, so an
interrupted sweep loses nothing and a re-run skips it), its time series on request (series/), and the
table of all cases, one row each: case, parameters, status, wall time and every mission metric of the
run summary (nested metrics flattened: `pickups.0.peak_heave_deviation_m`), as Parquet with a CSV copy.
"""
import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.csv
import pyarrow.parquet as pq

from ..errors import CosimError

FINISHED = ("ok", "failed")


def records_dir(output):
    return Path(output) / "records"


def save_record(output, record):
    """Write a case's record (and its series files) atomically under the sweep's output folder."""
    series = record.pop("series", {})
    if series:
        folder = Path(output) / "series"
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in series.items():
            (folder / name).write_bytes(data)
    folder = records_dir(output)
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{record['key']}.json"
    tmp = target.with_name(target.name + ".part")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, target)


def load_records(output):
    """{key: record} of every case finished in this output folder."""
    found = {}
    folder = records_dir(output)
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else ():
        record = json.loads(path.read_text())
        if record.get("status") in FINISHED:
            found[record["key"]] = record
    return found


def flatten(metrics, prefix=""):
    """Nested metrics as {dotted name: number or string}: lists by index, mappings by key in sorted order (as
    the records are saved, so that a record read back gives the table's columns in the same order)."""
    flat = {}
    items = sorted(metrics.items()) if isinstance(metrics, dict) else enumerate(metrics)
    for key, value in items:
        name = f"{prefix}{key}"
        if isinstance(value, (dict, list)):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def parameter_names(cases):
    """The varied parameters of the cases, in their first case's order."""
    return list(dict.fromkeys(name for case in cases for name in case.params))


def build_table(cases, records):
    """The table of `cases` (in their order) with what `records` {key: record} hold; a case not run yet
    has status "pending"."""
    params = parameter_names(cases)
    rows, metric_names = [], {}
    for case in cases:
        record = records.get(case.key, {})
        metrics = flatten(record.get("metrics") or {})
        metric_names.update(dict.fromkeys(metrics))
        rows.append({"case": case.index, **case.params, "status": record.get("status", "pending"),
                     "wall_s": record.get("wall_s"), "setup_s": record.get("setup_s"),
                     "loop_s": record.get("loop_s"), "simulated_s": record.get("simulated_s"),
                     **metrics, "error": record.get("error"), "key": case.key})
    names = ["case", *params, "status", "wall_s", "setup_s", "loop_s", "simulated_s", *metric_names, "error", "key"]
    columns = {}
    for name in names:
        values = [row.get(name) for row in rows]
        try:
            columns[name] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):   # a column of numbers and strings: shown as text
            columns[name] = pa.array([None if v is None else str(v) for v in values])
    return pa.table(columns)


def write_table(table, output):
    """table.parquet and table.csv in the output folder; return the Parquet path."""
    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    target = output / "table.parquet"
    pq.write_table(table, target.with_name("table.parquet.part"))
    os.replace(target.with_name("table.parquet.part"), target)
    pyarrow.csv.write_csv(table, output / "table.csv")
    return target


def read_table(path):
    """A sweep's table (Parquet or its CSV copy) as a pyarrow Table."""
    path = Path(path)
    if path.is_dir():
        path = path / "table.parquet"
    if not path.is_file():
        raise CosimError(f"sweep table {str(path)!r} does not exist",
                         hint="give the table.parquet (or table.csv) a sweep wrote, or its folder")
    try:
        return pq.read_table(path) if path.suffix != ".csv" else pyarrow.csv.read_csv(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise CosimError(f"{str(path)!r} is not a sweep table: {exc}",
                         hint="give the table.parquet or table.csv a sweep wrote") from None
