"""A scenario's `replay:` unit: a recorded time series (CSV or Parquet) as a unit of the system.

`make_replay_unit` reads and checks the data file in the master's process first, so that every problem
is reported at the scenario's line and the data file's line or row, e.g.

    error: scenario.yaml:5: units.joints.replay: data/trial.csv:17: time goes back: time = 1.22 s after 1.23 s
    at line 16; time must be strictly increasing

It bakes the columns and their units (the unit's `units:`, by name or `*` pattern; a column not given
one declares none) and the options into a spec, then runs

- in-process: a subclass of `fmus.replay.slave.Replay` carrying the spec and the table (one per file
  content and spec in a process);
- as an FMU: `build_replay` packs the data file and the spec into the resources of a Replay FMU under
  `build/fmus/replay/<file stem>-<key>.fmu`, the key a hash of the data file's bytes, the spec, the
  replay unit's sources and pythonfmu's version: a second run of the same file and options reuses it,
  a changed file or option builds another. docs/replay.md.
"""
import hashlib
import json
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import native
from .build import BUILD_FORMAT, _stage, source_hash, validate
from .catalog import REPLAY
from .digest import file_sha256
from .errors import CosimError
from .keypaths import matching

LOG = logging.getLogger("cosim.build")
DATA_NAME = "replay_data"          # the data file's name in the FMU's resources (its suffix kept)
_CLASSES = {}                      # (data hash, spec) -> the in-process slave class of that table


def _baked_units(given, columns):
    """{column: unit} of a replay unit's `units:` (names or '*' patterns), a full name over the patterns;
    a unit outside the project's table and columns two patterns disagree on are left out (system.py's
    check of `units:` reports them at their line)."""
    from fmus.common.fmi import UNIT_DEFINITIONS

    chosen, clash = {}, set()
    for pattern, physical in given.items():
        if physical not in UNIT_DEFINITIONS:
            continue
        for column in (matching(pattern, columns) if "*" in pattern else [pattern] if pattern in columns else []):
            earlier = chosen.get(column)
            if earlier is None or "*" in earlier[0] and "*" not in pattern:
                chosen[column] = (pattern, physical)
                clash.discard(column)
            elif "*" in earlier[0] and "*" in pattern and earlier[1] != physical:
                clash.add(column)
    return {column: physical for column, (_, physical) in chosen.items() if column not in clash}


def resolve(scenario, name, spec):
    """(the data file, its checked table, the spec baked into the unit) of a scenario's replay unit;
    every problem a CosimError at the scenario's key and the data file's line."""
    from fmus.replay.model import ReplayError, ReplayTable

    keys = ("units", name)
    path = Path(spec.replay)
    if not path.is_absolute():
        path = scenario.folder / path
    if not path.is_file():
        raise scenario.error(keys + ("replay",), f"the data file {str(path)!r} does not exist",
                             hint="a relative path is read from the scenario's folder")
    options = spec.replay_options()
    try:
        table = ReplayTable.read(path, options["time_column"], options["max_gap"])
    except ReplayError as exc:
        key = "time_column" if "no time column" in str(exc) and spec.time_column is not None else \
            "max_gap" if "max_gap" in str(exc) and spec.max_gap is not None else "replay"
        raise scenario.error(keys + (key,), str(exc), hint="fix the data file or the replay keys "
                             "(docs/replay.md: the format and its checks)") from None
    baked = {
        "data": DATA_NAME + (path.suffix.lower() if path.suffix.lower() in (".parquet", ".pq") else ".csv"),
        "source": path.name,
        "time_column": options["time_column"],
        "hold": options["hold"],
        "time_offset": float(options["time_offset"]),
        "max_gap": table.max_gap,
        "columns": table.names,
        "units": {c: u for c, u in _baked_units(spec.units, table.names).items()},
    }
    return path, table, baked


def make_replay_unit(scenario, name, spec, mode, fmu_dir):
    """The Unit of a scenario's `replay:` unit: in-process, or a Replay FMU built for its data file."""
    from .units import FmuUnit, InProcessUnit

    path, table, baked = resolve(scenario, name, spec)
    data_hash = file_sha256(path)
    if mode == "in-process":
        key = (data_hash, json.dumps(baked, sort_keys=True))
        if key not in _CLASSES:
            from fmus.replay.slave import table_class
            if len(_CLASSES) >= 256:
                _CLASSES.clear()
            _CLASSES[key] = table_class(baked, table)
        return InProcessUnit(name, _CLASSES[key])
    unit = FmuUnit(name, build_replay(path, baked, fmu_dir, data_hash))
    unit.replay_table = table           # for the master's own checks (range_warnings)
    return unit


def replay_key(baked, data_hash):
    """The cache key of a Replay FMU: the data's bytes, the spec, the sources, the build format."""
    digest = hashlib.sha256(f"{BUILD_FORMAT}|{source_hash(REPLAY)}|{data_hash}|".encode())
    digest.update(json.dumps(baked, sort_keys=True).encode())
    return digest.hexdigest()


def build_replay(path, baked, out_dir, data_hash=None):
    """The Replay FMU of the data file at `path` with the spec `baked` (resolve's), built into
    out_dir/replay/ unless it is there already; the freshly built one is checked by fmpy's validation."""
    from .build import bundle_name

    data_hash = data_hash or file_sha256(path)
    key = replay_key(baked, data_hash)
    target = Path(out_dir) / "replay" / f"{Path(path).stem}-{key[:16]}.fmu"
    if target.is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    began = time.perf_counter()
    LOG.info(f"building the Replay FMU of {path} into {target}")
    bundle = bundle_name(REPLAY)
    with tempfile.TemporaryDirectory(prefix=f"{bundle}_") as tmp:
        tmp = Path(tmp)
        script, package = _stage(REPLAY, bundle, tmp)
        extra = tmp / "extra"
        extra.mkdir()
        shutil.copy2(path, extra / baked["data"])
        (extra / "replay.json").write_text(json.dumps(baked, indent=1, sort_keys=True))
        packed = tmp / "Replay.fmu"
        proc = subprocess.run(
            [sys.executable, str(Path(__file__).with_name("packager.py")), str(script), str(package), str(packed),
             str(extra / baked["data"]), str(extra / "replay.json")],
            capture_output=True, text=True, cwd=tmp)
        if proc.returncode != 0:
            raise CosimError(f"building the Replay FMU of {path} failed:\n{proc.stderr.strip()}",
                             hint="check the data file (docs/replay.md)")
        native.add_shim(packed, out_dir)
        problems = validate(packed)
        if problems:
            raise CosimError(f"the Replay FMU of {path} does not pass fmpy validation:\n  " + "\n  ".join(problems),
                             hint="check the column names and units of the data file")
        staged = target.with_suffix(f".fmu.{os.getpid()}.tmp")
        shutil.copy2(packed, staged)
        os.replace(staged, target)
    LOG.info(f"built the Replay FMU in {time.perf_counter() - began:.1f} s")
    return target


def range_warnings(scenario, name, unit, start, stop):
    """A warning when the run reads the table outside its samples (the end values held, in_range 0)."""
    spec = scenario.spec.units[name]
    offset = spec.parameters.get("time_offset", spec.replay_options()["time_offset"])
    table = _table_of(unit)
    if table is None or not isinstance(offset, (int, float)):
        return []
    low, high = start - offset, stop - offset
    if low >= table.first - 1e-9 and high <= table.last + 1e-9:
        return []
    return [f"unit {name!r}: the run reads {Path(spec.replay).name} over [{low:g}, {high:g}] s of its time "
            f"(t - time_offset, time_offset = {offset:g} s) but the table covers [{table.first:g}, "
            f"{table.last:g}] s: outside it the end samples are held and {name}.in_range is 0"]


def _table_of(unit):
    table = getattr(getattr(unit, "slave_class", None), "table", None)
    return table if table is not None else getattr(unit, "replay_table", None)
