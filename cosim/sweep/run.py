"""A whole sweep: resolve its cases, check the ones still to run, run them on the cluster with a progress
bar, keep each result as it comes, and write the table and the sweep file's plots."""
import statistics
import time
from collections import Counter

from tqdm import tqdm

from ..build import DEFAULT_OUT, fmu_path
from ..catalog import CATALOG
from ..errors import Interrupted
from .cases import check, resolve
from .execute import Cluster, execute
from .labels import table_lines
from .plot import plot_table
from .spec import Sweep, load_sweep
from .table import build_table, load_records, parameter_names, save_record, write_table

# the table's columns the console shows when the sweep draws no plot: the mission's headline numbers
DEFAULT_METRICS = ("max_heave_error_m", "max_pitch_error_deg", "rms_position_error_moving_m",
                   "pickups.0.peak_heave_deviation_m", "thrusters.peak_thrust_fraction.max")


def check_sweep(sweep, fmu_dir=DEFAULT_OUT, progress=False, cold=False):
    """Resolve and check every case (nothing runs); return (cases, the distinct warnings)."""
    sweep = sweep if isinstance(sweep, Sweep) else load_sweep(sweep)
    cases = resolve(sweep, cold)
    warnings = dict.fromkeys(sweep.warnings)
    for case in tqdm(cases, desc="checking", unit="case", disable=not progress, leave=False):
        warnings.update(dict.fromkeys(check(case, sweep, fmu_dir)))
    return cases, list(warnings)


def run_sweep(sweep, scheduler=None, workers=None, fmu_dir=DEFAULT_OUT, series=None, retry_failed=False,
              progress=False, echo=print, dashboard=None, cold=False):
    """Run a sweep (a path or a loaded Sweep) and return its table (a pyarrow Table, one row per case).

    Cases already finished in the sweep's output folder are skipped (failed ones too, unless
    `retry_failed`); the others are checked, then run on a LocalCluster of `workers` processes (default:
    one per core; Dask's dashboard served at the address `dashboard`, if given) or on the Dask scheduler
    at `scheduler`. `series` saves every case's time series
    (default: the sweep file's `series`). Ctrl-C keeps what is done and raises a CosimError.
    """
    sweep = sweep if isinstance(sweep, Sweep) else load_sweep(sweep)
    output = sweep.output
    cases = resolve(sweep, cold)
    records = load_records(output)
    pending = {}                       # key -> case still to run (two cases of the same key run once)
    for case in cases:
        if case.key not in records or (retry_failed and records[case.key]["status"] == "failed"):
            pending.setdefault(case.key, case)
    pending = list(pending.values())
    warnings = dict.fromkeys(sweep.warnings)
    for case in tqdm(pending, desc="checking", unit="case", disable=not progress, leave=False):
        warnings.update(dict.fromkeys(check(case, sweep, fmu_dir)))
    for warning in warnings:
        echo(f"warning: {warning}")
    done = len(cases) - len(pending)
    echo(f"{sweep.name}: {len(cases)} cases, {done} already done, {len(pending)} to run; results in {output}")
    interrupted, cost = False, None
    if pending:
        started, pool = time.perf_counter(), {}
        try:
            _run(sweep, pending, records, fmu_dir, sweep.spec.series if series is None else series,
                 scheduler, workers, dashboard, progress, echo, total=len(cases), done=done, pool=pool, cold=cold)
        except KeyboardInterrupt:
            interrupted = True
        cost = describe_cost([records.get(c.key) for c in pending], time.perf_counter() - started,
                             pool.get("workers"))
    table = build_table(cases, records)
    path = write_table(table, output)
    status = Counter(table.column("status").to_pylist())
    echo(f"table: {path} and {path.with_suffix('.csv')} ("
         + ", ".join(f"{n} {s}" for s, n in sorted(status.items())) + ")")
    shown = [spec.metric for spec in sweep.spec.plots] or DEFAULT_METRICS
    for line in table_lines(table, parameter_names(cases), shown):
        echo(f"  {line}")
    for case in cases:
        record = records.get(case.key)
        if record and record["status"] == "failed":
            error = (record["error"] or "no message").replace("\n", "\n    ")
            echo(f"  case {case.index} ({', '.join(f'{k} = {v}' for k, v in case.params.items())}) failed: {error}")
    if cost:
        echo(cost)
    if interrupted:
        raise Interrupted(f"with {status['ok'] + status['failed']} of {len(cases)} cases done, kept in {path}; "
                          "the same command again runs only the others")
    for spec in sweep.spec.plots if status["ok"] else ():
        target = plot_table(table, spec.metric, spec.x, by=spec.by, y=spec.y, hline=spec.hline,
                            out=output / f"{spec.metric}_vs_{spec.x}.png")
        echo(f"plot: {target}")
    return table


def describe_cost(records, wall, workers):
    """The line on what the cases run now cost: throughput, parallel efficiency (the tasks' time over
    workers x wall, cluster start included) and the median case's split into set-up and time loop."""
    done = [r for r in records if r and r.get("wall_s") is not None]
    if not done or not workers:
        return None
    busy = sum(r["wall_s"] for r in done)
    line = (f"cost: {len(done)} cases in {wall:.1f} s on {workers} workers: {60 * len(done) / wall:.1f} cases per "
            f"minute, parallel efficiency {busy / (workers * wall):.2f}")
    split = [r for r in done if r.get("setup_s") is not None and r.get("loop_s") is not None]
    if split:
        setup, loop = (statistics.median(r[k] for r in split) for k in ("setup_s", "loop_s"))
        task = statistics.median(r["wall_s"] for r in split)
        line += (f"; the median case {task:.2f} s: set-up {setup:.2f} s, initialisation and time loop {loop:.2f} s, "
                 f"the rest (metrics, results) {task - setup - loop:.2f} s")
    return line


def _run(sweep, pending, records, fmu_dir, series, scheduler, workers, dashboard, progress, echo, total, done,
         pool, cold=False):
    """Run the pending cases on the cluster, saving each record as it finishes; `pool` gets the number of
    workers; `cold`: every task as before issue 20 (FMUs, its CSV written, its units timed)."""
    builtins = sorted({b for case in pending for b in case.fmus.values()})
    fmus = {fmu_path(CATALOG[b], fmu_dir).name: fmu_path(CATALOG[b], fmu_dir).read_bytes() for b in builtins}
    tasks = [{"index": c.index, "key": c.key, "name": c.name, "text": c.parsed[0],
              "fmus": {unit: fmu_path(CATALOG[b], fmu_dir).name for unit, b in c.fmus.items()}, "cold": cold}
             for c in pending]
    with Cluster(scheduler, workers, dashboard) as cluster:
        pool["workers"] = cluster.workers
        count = pool["workers"]
        echo(f"cluster: {count} worker{'s' * (count != 1)}"
             + (f", dashboard {cluster.dashboard}" if cluster.dashboard else ""))
        failed = 0
        with tqdm(total=total, initial=done, desc=sweep.name, unit="case", disable=not progress) as bar:
            def finished(record):
                nonlocal failed
                save_record(sweep.output, record)
                records[record["key"]] = record
                failed += record["status"] == "failed"
                bar.set_postfix(failed=failed)
                bar.update()
            execute(cluster, tasks, fmus, series, finished)
