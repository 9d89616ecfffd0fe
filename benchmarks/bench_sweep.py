"""Sweep throughput and overhead (issue 11's targets), all figures from one run of this script:

- a sweep of 8 full 1 kg missions (payload 0.25 to 2 kg) with 1 worker and with 2 workers, each a fresh
  output folder and LocalCluster: throughput ratio = wall(1 worker) / wall(2 workers), target >= 1.7 on
  2 cores;
- what the machine's cores give at the time: a fixed CPU-bound loop in 2 processes against 1 (the
  ceiling of the ratio above while other processes share the cores);
- per-case overhead of the sweep (cluster start, scheduling, shipping the FMUs, loading them): the
  1-worker sweep's wall time per case against a standalone `python -m cosim run` process of the same
  case (its resolved scenario), target <= 10 %; also each task's time in its worker against the
  standalone run's own wall time (initialisation and time loop).

A standalone run before the measurements builds the FMUs and fills numba's cache, so no figure pays
for compiling. Usage: python benchmarks/bench_sweep.py [--cases 8]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.sweep import run_sweep  # noqa: E402
from cosim.sweep.cases import resolve  # noqa: E402
from cosim.sweep.spec import load_sweep  # noqa: E402


def _spin(seconds_hint):
    """A CPU-bound loop of fixed work (pure Python, no I/O); returns its wall time."""
    started = time.perf_counter()
    total = 0
    for i in range(int(seconds_hint * 2e7)):
        total += i * i
    return time.perf_counter() - started


def machine_ratio():
    """What the cores give right now: the same fixed work in 2 processes at once against 1 alone
    (2.0 on 2 idle cores; less when other processes run or the cores are hyperthreads of one)."""
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_spin, [0.1, 0.1]))                  # start both processes
        alone = pool.submit(_spin, 1.0).result()
        started = time.perf_counter()
        list(pool.map(_spin, [1.0, 1.0]))
        both = time.perf_counter() - started
    return 2 * alone / both


def sweep_file(folder, cases, name):
    masses = [round(0.25 * (i + 1), 2) for i in range(cases)]
    path = folder / f"{name}.yaml"
    path.write_text(f"name: {name}\nbase: {ROOT / 'scenarios' / 'sampling_1kg.yaml'}\noutput: {folder / name}\n"
                    f"grid:\n  payload_kg: {{key: 'events[vehicle.payload_mass].value', values: {masses}}}\n")
    return path


def standalone(case_file, folder):
    """(process wall s, the run's own wall s) of `python -m cosim run` of a case's scenario."""
    started = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "cosim", "run", str(case_file), "-o", str(folder / "alone.csv"),
                           "--no-progress"], cwd=ROOT, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - started
    return wall, float(re.search(r"simulated in ([\d.]+) s wall time", proc.stdout).group(1))


def timed_sweep(path, workers):
    started = time.perf_counter()
    table = run_sweep(path, workers=workers, echo=lambda line: None)
    wall = time.perf_counter() - started
    assert table.column("status").to_pylist() == ["ok"] * table.num_rows, table.column("error").to_pylist()
    return wall, table.column("wall_s").to_pylist()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        folder = Path(tmp)
        probe = load_sweep(sweep_file(folder, args.cases, "probe"))
        case_file = resolve(probe)[0].path
        standalone(case_file, folder)                       # builds the FMUs, fills numba's cache
        alone_wall, alone_run = standalone(case_file, folder)
        load_before = os.getloadavg()[0]
        capacity = machine_ratio()
        one, one_tasks = timed_sweep(sweep_file(folder, args.cases, "one"), 1)
        two, two_tasks = timed_sweep(sweep_file(folder, args.cases, "two"), 2)
        load_after = os.getloadavg()[0]
    per_case = one / args.cases
    figures = {
        "cases": args.cases, "standalone_process_s": round(alone_wall, 2), "standalone_run_s": round(alone_run, 2),
        "sweep_1_worker_s": round(one, 2), "sweep_2_workers_s": round(two, 2),
        "throughput_ratio": round(one / two, 3),
        "per_case_1_worker_s": round(per_case, 2),
        "overhead_vs_standalone_process": round(per_case / alone_wall - 1, 4),
        "task_median_s": round(statistics.median(one_tasks), 2),
        "task_overhead_vs_standalone_run": round(statistics.median(one_tasks) / alone_run - 1, 4),
        "task_median_2_workers_s": round(statistics.median(two_tasks), 2),
        "machine_ratio_2_processes": round(capacity, 3), "cores": os.cpu_count(), "load_average_before_after": [load_before, load_after],
    }
    print(f"{args.cases} full 1 kg missions: 1 worker {one:.1f} s, 2 workers {two:.1f} s: throughput ratio "
          f"{one / two:.2f} (target >= 1.7)")
    print(f"per case with 1 worker {per_case:.2f} s against a standalone `cosim run` process {alone_wall:.2f} s: "
          f"overhead {100 * (per_case / alone_wall - 1):+.1f} % (target <= 10 %)")
    print(f"a task in its worker (median) {statistics.median(one_tasks):.2f} s against the standalone run's own "
          f"wall time {alone_run:.2f} s: {100 * figures['task_overhead_vs_standalone_run']:+.1f} %")
    print(f"a task with 2 workers (median) {statistics.median(two_tasks):.2f} s; {os.cpu_count()} cores, load "
          f"average {load_before:.1f} before the sweeps and {load_after:.1f} after; the same CPU-bound work in 2 "
          f"processes at once gives {capacity:.2f} times the throughput of 1 on this machine now")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
