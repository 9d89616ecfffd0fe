"""Throughput (issue 20's targets), every figure from one run of this script on this machine:

- sweeps/monte_carlo.yaml's distribution (200 cases, or --cases N), 2 workers: the default warm workers
  (the project's units in each worker's process, kernels and imports kept from case to case) against
  --cold (FMUs loaded afresh for every case, the sweep before issue 20), each as two halves run in
  turn (warm, cold, warm, cold: this machine's speed drifts over minutes), their cluster starts
  included: cases per minute and their ratio (target >= 3), the warm sweeps' wall time (target < 4 min
  for 200 cases);
- per-case overhead in a warm worker: the median task's set-up and the rest (metrics, results) against
  its initialisation and time loop (target <= 10 %);
- 2 workers against 1 on --subset cases (warm), each twice in the order 1, 2, 2, 1: throughput ratio
  (target >= 1.8), beside what the cores give now (the same CPU-bound work in 2 processes against 1);
- today's sweep as the issue found it: the project's code at --before (default af28cc7, the last commit
  before issue 20; taken by `git archive`, its FMUs built and kernels compiled by a short run first) runs
  the same --subset cases on 2 workers through its own `python -m cosim sweep`, against the same command
  of this code (warm) before and after it (their mean), each a process of its own (the ratio of cases per
  minute, target >= 3; --before none skips it);
- the in-process time loop of the 1 kg mission, us per step (target <= 60), and the FMU path's, beside the
  FMI call floors measured on our FMUs through fmpy (doStep, getReal of 12, setReal of 6).

A standalone run in each mode first builds the FMUs and fills numba's cache, so no figure pays for
compiling. Usage: python benchmarks/bench_throughput.py [--cases 200] [--subset 60]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench_sweep import machine_ratio  # noqa: E402
from cosim.build import DEFAULT_OUT, build_unit  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.sweep import run_sweep  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

MISSION = ROOT / "scenarios" / "sampling_1kg.yaml"


BEFORE = "af28cc7"          # the last commit before issue 20: "today's sweep" of the issue


def monte_carlo_copy(folder, cases, name, skip=0, root=ROOT):
    """sweeps/monte_carlo.yaml as `cases` missions (its seed, its base made absolute in the project at
    `root`, results in `folder`); `skip` moves the seed on, so two halves are different draws of the same
    distribution."""
    text = (root / "sweeps" / "monte_carlo.yaml").read_text()
    text = (text.replace("samples: 200", f"samples: {cases}").replace("seed: 2026", f"seed: {2026 + skip}")
            .replace("base: ../scenarios/", f"base: {root}/scenarios/"))
    path = folder / f"{name}.yaml"
    path.write_text(text + f"output: {folder / name}\n")
    return path


def timed_sweep(path, workers, cold=False):
    """(wall s, the table's rows) of one sweep on a fresh LocalCluster."""
    started = time.perf_counter()
    table = run_sweep(path, workers=workers, echo=lambda line: None, dashboard=":0", cold=cold)
    wall = time.perf_counter() - started
    rows = table.to_pylist()
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows if r["status"] != "ok"][:3]
    return wall, rows


def code_before(revision, folder):
    """The project's code at `revision` unpacked into `folder` (git archive), its FMUs built and its
    kernels compiled by a 1 s run; None, with the reason printed, where git cannot give it."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision], capture_output=True)
    if archive.returncode:
        print(f"(no sweep before issue 20: git archive {revision}: {archive.stderr.decode().strip()})")
        return None
    tree = folder / f"code_{revision}"
    tree.mkdir()
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
    subprocess.run([sys.executable, "-m", "cosim", "run", "scenarios/sampling_1kg.yaml", "--stop", "1",
                    "--output", str(folder / "warm_up.csv")], cwd=tree, check=True, capture_output=True)
    return tree


def timed_sweep_command(tree, path):
    """Wall s of `python -m cosim sweep path --workers 2` by the code in `tree`, in a process of its own."""
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cosim", "sweep", str(path), "--workers", "2", "--no-progress"],
                   cwd=tree, check=True, capture_output=True)
    return time.perf_counter() - started


def loop_us_per_step(mode, runs=3):
    """The best of `runs` 1 kg missions' initialisation and time loop, us per step."""
    best = float("inf")
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            result = run_mission(build_system(load(MISSION), mode=mode), Path(tmp) / "a.csv")
        best = min(best, result.wall / round(result.simulated / 0.01))
    return 1e6 * best


def fmi_floors(repeat=20000):
    """us per call through fmpy into our pythonfmu FMUs: the reference's doStep (a cheap step), the
    vehicle's getReal of its 12 states and setReal of its 6 thrust inputs."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    figures = {}
    for name, call in (("reference", "doStep"), ("vehicle", "getReal"), ("vehicle", "setReal")):
        path = build_unit(name, DEFAULT_OUT).path
        md = read_model_description(str(path))
        refs = {v.name: v.valueReference for v in md.modelVariables}
        with tempfile.TemporaryDirectory() as tmp:
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path), tmp),
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            if call == "doStep":
                t = 0.0
                started = time.perf_counter()
                for _ in range(repeat):
                    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
                    t += 0.01
            elif call == "getReal":
                vrs = [refs[n] for n in ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")]
                started = time.perf_counter()
                for _ in range(repeat):
                    fmu.getReal(vrs)
            else:
                vrs, values = [refs[f"tau_{d}"] for d in "XYZKMN"], [0.0] * 6
                started = time.perf_counter()
                for _ in range(repeat):
                    fmu.setReal(vrs, values)
            figures[f"{name} {call}"] = 1e6 * (time.perf_counter() - started) / repeat
            fmu.terminate()
            fmu.freeInstance()
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=200, help="Monte Carlo cases (default: all 200)")
    parser.add_argument("--subset", type=int, default=60, help="cases of the 1-against-2-workers comparison "
                        "and of the comparison with the sweep before issue 20")
    parser.add_argument("--before", default=BEFORE, help=f"the revision of today's sweep (default {BEFORE}; "
                        "none: skip)")
    args = parser.parse_args()
    loop_us_per_step("in-process", 1)                        # fills numba's cache, in process and as FMUs
    loop_us_per_step("fmu", 1)
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench_throughput_") as tmp:
        folder = Path(tmp)
        warm_wall, warm, cold_wall, cold = 0.0, [], 0.0, []
        for part in range(2):      # warm and cold in alternating halves: the machine's speed drifts over minutes
            half = args.cases // 2 if part == 0 else args.cases - args.cases // 2
            wall, rows = timed_sweep(monte_carlo_copy(folder, half, f"warm{part}", skip=part * (args.cases // 2)), 2)
            warm_wall, warm = warm_wall + wall, warm + rows
            wall, rows = timed_sweep(monte_carlo_copy(folder, half, f"cold{part}", skip=part * (args.cases // 2)), 2,
                                     cold=True)
            cold_wall, cold = cold_wall + wall, cold + rows
        capacity = machine_ratio()
        tree = None if args.before == "none" else code_before(args.before, folder)
        before_wall = now_wall = None
        if tree is not None:
            now_wall = timed_sweep_command(ROOT, monte_carlo_copy(folder, args.subset, "now_a")) / 2
            before_wall = timed_sweep_command(tree, monte_carlo_copy(folder, args.subset, "before", root=tree))
            now_wall += timed_sweep_command(ROOT, monte_carlo_copy(folder, args.subset, "now_b")) / 2
        one_wall = two_wall = 0.0
        for order in ((1, 2), (2, 1)):   # 1, 2, 2, 1 workers: a drift of the machine's speed cancels
            for workers in order:
                wall, _ = timed_sweep(monte_carlo_copy(folder, args.subset, f"w{workers}_{order[0]}"), workers)
                one_wall, two_wall = (one_wall + wall, two_wall) if workers == 1 else (one_wall, two_wall + wall)
    in_process, through_fmus = loop_us_per_step("in-process"), loop_us_per_step("fmu")
    floors = fmi_floors()
    load_after = os.getloadavg()[0]

    def per_minute(n, wall):
        return 60.0 * n / wall

    overhead = statistics.median((r["wall_s"] - r["loop_s"]) / r["loop_s"] for r in warm)
    figures = {
        "cases": args.cases, "warm_sweep_s": round(warm_wall, 1), "cold_sweep_s": round(cold_wall, 1),
        "warm_cases_per_min": round(per_minute(args.cases, warm_wall), 1),
        "cold_cases_per_min": round(per_minute(args.cases, cold_wall), 1),
        "throughput_ratio_warm_cold": round(cold_wall / warm_wall, 2),
        "warm_task_median_s": round(statistics.median(r["wall_s"] for r in warm), 3),
        "warm_setup_median_s": round(statistics.median(r["setup_s"] for r in warm), 3),
        "warm_loop_median_s": round(statistics.median(r["loop_s"] for r in warm), 3),
        "cold_task_median_s": round(statistics.median(r["wall_s"] for r in cold), 3),
        "warm_overhead_vs_loop": round(overhead, 4),
        "subset": args.subset, "one_worker_s": round(one_wall, 1), "two_workers_s": round(two_wall, 1),
        "workers_ratio": round(one_wall / two_wall, 2), "machine_ratio_2_processes": round(capacity, 2),
        "before": None if before_wall is None else args.before,
        "before_sweep_s": None if before_wall is None else round(before_wall, 1),
        "now_sweep_s": None if now_wall is None else round(now_wall, 1),
        "throughput_ratio_warm_before": None if before_wall is None else round(before_wall / now_wall, 2),
        "loop_in_process_us_per_step": round(in_process, 1), "loop_fmu_us_per_step": round(through_fmus, 1),
        "fmi_floor_us": {k: round(v, 2) for k, v in floors.items()},
        "cores": os.cpu_count(), "load_average_before_after": [load_before, load_after],
    }
    print(f"Monte Carlo, {args.cases} cases on 2 workers: warm {warm_wall:.1f} s "
          f"({figures['warm_cases_per_min']} cases per minute), cold {cold_wall:.1f} s "
          f"({figures['cold_cases_per_min']}): {figures['throughput_ratio_warm_cold']} times the throughput "
          f"(target >= 3); the warm sweep in {warm_wall / 60:.2f} min (target < 4 for 200 cases)")
    print(f"a warm case (median) {figures['warm_task_median_s']} s: set-up {figures['warm_setup_median_s']} s, "
          f"initialisation and time loop {figures['warm_loop_median_s']} s; set-up and the rest against the loop "
          f"{100 * overhead:.1f} % (target <= 10 %); a cold case {figures['cold_task_median_s']} s")
    print(f"{args.subset} warm cases, twice each: 1 worker {one_wall:.1f} s, 2 workers {two_wall:.1f} s: ratio "
          f"{figures['workers_ratio']} (target >= 1.8); the cores give {capacity:.2f} for 2 processes now")
    if before_wall is not None:
        print(f"{args.subset} cases on 2 workers, `python -m cosim sweep`: today's (the code at {args.before}, "
              f"before issue 20) {before_wall:.1f} s, this code's (warm) {now_wall:.1f} s: "
              f"{figures['throughput_ratio_warm_before']} times the throughput (target >= 3)")
    print(f"1 kg mission time loop: in process {in_process:.1f} us per step (target <= 60), through FMUs "
          f"{through_fmus:.1f}; FMI calls through fmpy: "
          + ", ".join(f"{k} {v:.2f} us" for k, v in floors.items()))
    print(f"{os.cpu_count()} cores, load average {load_before:.1f} before and {load_after:.1f} after")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
