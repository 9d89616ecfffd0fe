"""A recorded time series replayed as signals: `ReplayTable`, a plain numpy model (no FMI code).

The table is read from a CSV file (a header row of names, one row per sample, comma-separated) or a
Parquet file: one time column (default `time`, in seconds) and any number of data columns, every one
a float. It is checked when it is read, and every problem is a `ReplayError` naming the file and the
line (CSV) or row (Parquet, 1-based data rows): time not strictly increasing (the two times), a value
that is empty, not a number, NaN or infinite (its column), a gap (a time step larger than `max_gap`),
a column name that is not an identifier, a duplicate or reserved name, an empty file.

Evaluation (`ReplayTable.evaluate(t, out)`): the table time is tau = t - time_offset (the table's time
0 lands at simulation time `time_offset`), and

- `linear`: the straight line between the two samples around tau (numpy.interp's values);
- `zoh`: the last sample at or before tau (a sample is "at" tau within half a nanosecond, the
  master's tick, plus a few float64 spacings of tau, so that a communication point that lands on a
  sample time up to rounding takes that sample).

Outside the table (tau before the first sample or after the last) the end sample is held, never
extrapolated, and `out[-1]`, the `in_range` flag, is 0.0 (1.0 inside). The search index is kept
between calls and moved forward, so that a run stepping through time costs O(1) per step; the
evaluation is one `@kernel` (fmus/common/jit.py), replay_point.
docs/replay.md has the format and the rules.
"""
import copy
import csv
import math
import re
from pathlib import Path

import numpy as np

from ..common.jit import kernel

HOLDS = ("linear", "zoh")
RESERVED = ("in_range", "time_offset", "hold")          # the unit's own variables
# a data column's name: an identifier, dotted parts allowed (a results CSV of this master: `vehicle.x`), and an
# index (`q[1]`, `M[1,2]`)
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*(\[[0-9]+(,[0-9]+)*\])?")
GAP_FACTOR = 10.0             # default max_gap: this many times the median time step


class ReplayError(ValueError):
    """A problem with a replay table: the message names the file and the line or row."""


class ReplayTable:
    """times (n,), values (n, m) of the data columns `names`; `where(row)` says where a row is."""

    def __init__(self, path, times, values, names, lines=None):
        self.path = Path(path)
        self.times = np.ascontiguousarray(times, dtype=float)
        self.values = np.ascontiguousarray(values, dtype=float).reshape(len(self.times), len(names))
        self.names = list(names)
        self._lines = lines           # CSV: the file line of each data row; None: Parquet (rows)
        n = len(self.times)
        dt = np.diff(self.times)
        # the slope of each interval (the last row: 0, so the last sample is held by the same formula)
        self.slopes = np.zeros_like(self.values)
        if n > 1:
            self.slopes[:-1] = np.diff(self.values, axis=0) / dt[:, None]
        self.first, self.last = float(self.times[0]), float(self.times[-1])
        self._k = 0                   # the row at or before the last tau evaluated

    # -- reading -----------------------------------------------------------------------------------

    @classmethod
    def read(cls, path, time_column="time", max_gap=None):
        """The checked table of a CSV or Parquet file (by its suffix: .parquet / .pq is Parquet, anything
        else CSV). `max_gap`: the largest time step allowed, s; None: GAP_FACTOR x the median step; 0:
        no gap check."""
        path = Path(path)
        if not path.is_file():
            raise ReplayError(f"{path}: the data file does not exist")
        if path.suffix.lower() in (".parquet", ".pq"):
            names, columns, lines = _read_parquet(path)
        else:
            names, columns, lines = _read_csv(path)
        return cls.from_columns(path, names, columns, time_column, max_gap, lines)

    @classmethod
    def from_columns(cls, path, names, columns, time_column="time", max_gap=None, lines=None):
        """The checked table of named float columns (lines: the CSV line of each row, or None)."""
        path = Path(path)
        names = [str(n) for n in names]
        where = _Where(path, lines)
        if not names:
            raise ReplayError(f"{path}: the file has no header row (a row of column names, e.g. "
                              f"'{time_column},q_1,q_2')")
        seen = set()
        for name in names:
            if name in seen:
                raise ReplayError(f"{path}: the column {name!r} appears twice in the header")
            seen.add(name)
        if time_column not in names:
            raise ReplayError(f"{path}: no time column {time_column!r}; the columns are {', '.join(names)}"
                              + (f" (give `time_column: {names[0]}` if the first one is the time)" if names else ""))
        data = [n for n in names if n != time_column]
        if not data:
            raise ReplayError(f"{path}: there is no data column beside the time column {time_column!r}")
        for name in data:
            if not NAME.fullmatch(name):
                raise ReplayError(f"{path}: the column name {name!r} is not a valid variable name (letters, "
                                  "digits and '_', not starting with a digit; dotted parts such as 'vehicle.x' and an index "
                                  "such as 'q[1]' allowed)")
            if name in RESERVED:
                raise ReplayError(f"{path}: the column name {name!r} is reserved (the replay unit's own "
                                  f"variables are {', '.join(RESERVED)}); rename the column")
        index = {n: i for i, n in enumerate(names)}
        times = np.asarray(columns[index[time_column]], dtype=float)
        if times.size == 0:
            raise ReplayError(f"{path}: the file has a header but no data rows")
        values = np.column_stack([np.asarray(columns[index[n]], dtype=float) for n in data])
        for column, name in [(times, time_column)] + [(values[:, j], n) for j, n in enumerate(data)]:
            bad = np.flatnonzero(~np.isfinite(column))
            if bad.size:
                row = int(bad[0])
                raise ReplayError(f"{where(row)}: {name} = {_shown(column[row])}: every value must be a finite "
                                  "number (no NaN, no infinity, no empty cell)")
        steps = np.diff(times)
        back = np.flatnonzero(steps <= 0.0)
        if back.size:
            row = int(back[0]) + 1
            what = "repeats" if steps[row - 1] == 0.0 else "goes back"
            raise ReplayError(f"{where(row)}: time {what}: {time_column} = {float(times[row])!r} s after "
                              f"{float(times[row - 1])!r} s at {where.short(row - 1)}; time must be strictly increasing")
        if max_gap is None:
            max_gap = GAP_FACTOR * float(np.median(steps)) if steps.size else 0.0
        elif not (max_gap >= 0.0 and math.isfinite(max_gap)):
            raise ReplayError(f"{path}: max_gap = {max_gap!r} must be >= 0 (0: no gap check)")
        if max_gap > 0.0 and steps.size:
            gaps = np.flatnonzero(steps > max_gap * (1.0 + 1e-12))
            if gaps.size:
                row = int(gaps[0]) + 1
                raise ReplayError(f"{where(row)}: a gap of {steps[row - 1]:.6g} s from {time_column} = "
                                  f"{float(times[row - 1])!r} s to {float(times[row])!r} s, larger than max_gap = "
                                  f"{max_gap:.6g} s (default: {GAP_FACTOR:g} x the median step; give "
                                  "`max_gap` in seconds, or 0 to allow any gap)")
        table = cls(path, times, values, data, lines)
        table.max_gap = max_gap
        return table

    def cursor(self):
        """A table sharing these arrays with its own search index (one per unit instance)."""
        other = copy.copy(self)
        other._k = 0
        return other

    def where(self, row):
        """'file:line' (CSV) or 'file: row N' (Parquet) of the data row `row` (0-based)."""
        return _Where(self.path, self._lines)(row)

    # -- evaluation --------------------------------------------------------------------------------

    def evaluate(self, t, time_offset, zoh, out):
        """Write the columns at simulation time t into out[:-1] and the in_range flag into out[-1]."""
        tau = t - time_offset
        self._k = replay_point(self.times, self.values, self.slopes, tau, 5e-10 + 8.0 * math.ulp(abs(tau)),
                               self._k, zoh, out)
        return out

    def value(self, t, time_offset=0.0, hold="linear"):
        """(the columns at simulation time t, in_range) as a new array and a bool (tests, analysis)."""
        check_hold(hold)
        out = np.empty(len(self.names) + 1)
        self.evaluate(t, time_offset, hold == "zoh", out)
        return out[:-1], bool(out[-1])


@kernel
def replay_point(times, values, slopes, tau, eps, k, zoh, out):
    """out[:-1] = the columns at table time tau, out[-1] = in_range; returns the row k at or before tau
    (within eps), searched from the row of the previous call: forward one row at a time for a few rows,
    else by bisection. Linear: values[k] + slopes[k] (tau - times[k]); zoh, or past the last row:
    values[k]; before the first row: values[0] with in_range 0."""
    n1 = times.shape[0] - 1
    x = tau + eps
    if x < times[k] or (k + 8 < n1 and x >= times[k + 8]):
        k = max(int(np.searchsorted(times, x, side="right")) - 1, 0)
    else:
        while k < n1 and x >= times[k + 1]:
            k += 1
    m = values.shape[1]
    if tau < times[0] - eps:
        for j in range(m):
            out[j] = values[0, j]
        out[m] = 0.0
        return k
    out[m] = 1.0 if tau <= times[n1] + eps else 0.0
    if zoh or k == n1:
        for j in range(m):
            out[j] = values[k, j]
    else:
        dt = tau - times[k]
        for j in range(m):
            out[j] = values[k, j] + slopes[k, j] * dt
    return k


def check_hold(hold):
    if hold not in HOLDS:
        raise ReplayError(f"unknown hold {hold!r}; choose {' or '.join(HOLDS)}")
    return hold


def _shown(value):
    return repr(float(value))


class _Where:
    def __init__(self, path, lines):
        self.path, self.lines = path, lines

    def __call__(self, row):
        if self.lines is not None:
            return f"{self.path}:{self.lines[row]}"
        return f"{self.path}: row {row + 1}"

    def short(self, row):
        return f"line {self.lines[row]}" if self.lines is not None else f"row {row + 1}"


def _read_parquet(path):
    try:
        import pyarrow.parquet as pq
        table = pq.read_table(path)
    except Exception as exc:          # pyarrow raises its own errors for a broken file
        raise ReplayError(f"{path}: cannot read the Parquet file: {exc}") from None
    columns = []
    for name, column in zip(table.column_names, table.columns):
        import pyarrow.types as pt
        if not (pt.is_floating(column.type) or pt.is_integer(column.type)):
            raise ReplayError(f"{path}: the column {name!r} is of type {column.type}, not a number")
        if column.null_count:
            row = next(i for i, v in enumerate(column.is_null().to_pylist()) if v)
            raise ReplayError(f"{path}: row {row + 1}: {name} is empty (null); every value must be a finite number")
        columns.append(column.to_numpy().astype(float))
    return [str(n).strip() for n in table.column_names], columns, None


def _read_csv(path):
    """(names, columns, the file line of each data row). pyarrow's reader when it takes the file as it is;
    else (or without pyarrow) Python's csv module, which says where a cell is not a number."""
    try:
        import pyarrow as pa
        import pyarrow.csv as pcsv
    except ImportError:
        pcsv = None
    if pcsv is not None:
        try:
            table = pcsv.read_csv(path, parse_options=pcsv.ParseOptions(newlines_in_values=False),
                                  convert_options=pcsv.ConvertOptions(strings_can_be_null=False))
            if all(pa.types.is_floating(c.type) or pa.types.is_integer(c.type) for c in table.columns) \
                    and not any(c.null_count for c in table.columns):
                names = [n.strip() for n in table.column_names]
                columns = [c.to_numpy().astype(float) for c in table.columns]
                return names, columns, _LazyLines(path, table.num_rows)
        except (pa.ArrowInvalid, pa.ArrowException, OSError, UnicodeDecodeError):
            pass
    return _read_csv_python(path)


def _read_csv_python(path):
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ReplayError(f"{path}: cannot read the CSV file: {exc}") from None
    rows = [(number, row) for number, row in enumerate(csv.reader(text.splitlines()), start=1)
            if row and any(cell.strip() for cell in row)]
    if not rows:
        raise ReplayError(f"{path}: the file is empty (a CSV file starts with a header row of column names)")
    header_line, header = rows[0]
    names = [cell.strip() for cell in header]
    if any(not name for name in names):
        raise ReplayError(f"{path}:{header_line}: an empty column name in the header")
    columns = [[] for _ in names]
    lines = []
    for number, row in rows[1:]:
        if len(row) != len(names):
            raise ReplayError(f"{path}:{number}: {len(row)} values for {len(names)} columns "
                              f"({', '.join(names)})")
        for j, cell in enumerate(row):
            cell = cell.strip()
            try:
                value = float(cell)
            except ValueError:
                what = "empty" if not cell else f"{cell!r}, not a number"
                raise ReplayError(f"{path}:{number}: {names[j]} is {what}; every value must be a finite "
                                  "number") from None
            columns[j].append(value)
        lines.append(number)
    return names, columns, lines


class _LazyLines:
    """The file line of each data row of a CSV that pyarrow read, found only when an error needs one
    (pyarrow skips empty lines: the line of row r is the (r + 2)-th non-empty line)."""

    def __init__(self, path, n):
        self.path, self.n, self._lines = path, n, None

    def __getitem__(self, row):
        if self._lines is None:
            with open(self.path, encoding="utf-8-sig") as f:
                numbers = [i for i, line in enumerate(f, start=1) if line.strip()]
            self._lines = numbers[1:]
        return self._lines[row]

    def __len__(self):
        return self.n
