"""Throughput (issue 20's targets), every figure from one run of this script on this machine:

- sweeps/monte_carlo.yaml, all 200 cases (or --cases N), each sweep a `python -m cosim sweep` process of
  its own as a user runs it (imports, checks, cluster start and close, table and plots included), in the
  order: this code on 2 workers, today's sweep (the project's code at --before, default af28cc7, the last
  commit before issue 20, taken by `git archive`) on 2 workers, this code on 1 worker, this code on 2
  workers again. This machine's speed drifts over minutes, so this code's two 2-worker sweeps bracket the
  others and their mean is what both are compared with:
  - cases per minute against today's sweep (target >= 3) and the 2-worker sweep's wall time (target
    < 4 min for 200 cases);
  - 2 workers against 1 (target >= 1.8), beside what the cores give now (the same CPU-bound work in 2
    processes against 1);
  - per-case overhead in a warm worker: the median case's set-up and the rest (metrics, results)
    against its initialisation and time loop, from the 2-worker sweeps' tables (target <= 10 %);
- the in-process time loop of the 1 kg mission, us per step (target <= 60, against 156 for today's code),
  and the FMU path's, as `cosim run` makes them (initialisation included, the CSV written, doSteps timed),
  each in fresh processes, interleaved with today's code's in-process loop, --loop-rounds (default 3)
  rounds of 2 runs each before the sweeps and as many after: the fastest (timeit's rule: the others are what the machine took from the code) and the
  median, today's against this code's (the target's own ratio is 156 / 60 = 2.6), whether the in-process
  and FMU CSVs are byte-identical, and the FMI call floors measured on our FMUs through fmpy (doStep,
  getReal of 12, setReal of 6).

`--cold` of `cosim sweep` (FMUs loaded afresh for every case) keeps the behaviour before issue 20 reachable;
`--before none` skips today's sweep (a copy without git history). A standalone run of each code first
builds its FMUs and fills numba's cache, so no figure pays for compiling. About 20-35 minutes for 200 cases.
Usage: python benchmarks/bench_throughput.py [--cases 200] [--before af28cc7] [--loop-rounds 3]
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
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

MISSION = ROOT / "scenarios" / "sampling_1kg.yaml"


BEFORE = "af28cc7"          # the last commit before issue 20: "today's sweep" of the issue


def monte_carlo_copy(folder, cases, name, root=ROOT):
    """sweeps/monte_carlo.yaml as `cases` missions (its seed, its base made absolute in the project at
    `root`), its results in `folder / name`."""
    text = (root / "sweeps" / "monte_carlo.yaml").read_text()
    text = text.replace("samples: 200", f"samples: {cases}").replace("base: ../scenarios/", f"base: {root}/scenarios/")
    path = folder / f"{name}.yaml"
    path.write_text(text + f"output: {folder / name}\n")
    return path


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


def timed_sweep_command(tree, path, workers):
    """(wall s, the table's rows) of `python -m cosim sweep path --workers N` by the code in `tree`, in a
    process of its own; the rows are None for a code whose table this script does not read."""
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "cosim", "sweep", str(path), "--workers", str(workers),
                           "--no-progress"], cwd=tree, capture_output=True, text=True)
    wall = time.perf_counter() - started
    if done.returncode:
        sys.exit(f"`cosim sweep {path.name}` by the code in {tree} failed:\n{done.stdout}{done.stderr}")
    if tree != ROOT:
        return wall, None
    import pyarrow.parquet as pq
    rows = pq.read_table(path.parent / path.stem / "table.parquet").to_pylist()
    assert all(r["status"] == "ok" for r in rows), [r["case"] for r in rows if r["status"] != "ok"][:3]
    return wall, rows


# Run in a process of its own, in the project folder given as its working directory: 3 missions, of
# which the first (loading the cached kernels or the FMUs) is not counted; prints us per step.
LOOP = """
import sys, tempfile
from pathlib import Path
from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission
figures = []
for _ in range(3):
    with tempfile.TemporaryDirectory() as tmp:
        result = run_mission(build_system(load(Path("scenarios/sampling_1kg.yaml")), mode=sys.argv[1]),
                             Path(tmp) / "a.csv")
    figures.append(1e6 * result.wall / round(result.simulated / 0.01))
print(" ".join(str(f) for f in figures[1:]))
"""


def loop_us_per_step(tree, mode):
    """us per step of two 1 kg missions' initialisation and time loop, as `cosim run` makes them (the CSV
    written, doSteps timed), by the code in `tree`, in a fresh process."""
    done = subprocess.run([sys.executable, "-c", LOOP, mode], cwd=tree, capture_output=True, text=True,
                          check=True)
    return [float(f) for f in done.stdout.split()]


def csv_of(mode):
    """The CSV of the 1 kg mission run in this process (its first run also builds the FMUs)."""
    with tempfile.TemporaryDirectory() as tmp:
        run_mission(build_system(load(MISSION), mode=mode), Path(tmp) / "a.csv")
        return Path(tmp, "a.csv").read_bytes()


def loop_rounds(loops, tree, rounds):
    """Add `rounds` of interleaved loop measurements to `loops` {key: [us per step]}: this code in
    process and through FMUs, today's code (in `tree`, if any) in process."""
    for _ in range(rounds):
        loops["in-process"] += loop_us_per_step(ROOT, "in-process")
        if tree is not None:
            loops["before"] += loop_us_per_step(tree, "in-process")
        loops["fmu"] += loop_us_per_step(ROOT, "fmu")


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
    parser.add_argument("--loop-rounds", type=int, default=3, help="rounds of loop runs before the sweeps and "
                        "after (default 3: 12 runs of each loop; this machine's speed drifts over minutes)")
    parser.add_argument("--before", default=BEFORE, help=f"the revision of today's sweep (default {BEFORE}; "
                        "none: skip)")
    args = parser.parse_args()
    identical = csv_of("in-process") == csv_of("fmu")        # also builds the FMUs and fills numba's cache
    load_before = os.getloadavg()[0]
    loops = {"in-process": [], "before": [], "fmu": []}
    with tempfile.TemporaryDirectory(prefix="bench_throughput_") as tmp:
        folder = Path(tmp)
        tree = None if args.before == "none" else code_before(args.before, folder)
        loop_rounds(loops, tree, args.loop_rounds)
        wall_a, rows_a = timed_sweep_command(ROOT, monte_carlo_copy(folder, args.cases, "now_2a"), 2)
        before_wall = None
        if tree is not None:
            before_wall, _ = timed_sweep_command(tree, monte_carlo_copy(folder, args.cases, "before", root=tree), 2)
        one_wall, _ = timed_sweep_command(ROOT, monte_carlo_copy(folder, args.cases, "now_1"), 1)
        capacity = machine_ratio()
        wall_b, rows_b = timed_sweep_command(ROOT, monte_carlo_copy(folder, args.cases, "now_2b"), 2)
        loop_rounds(loops, tree, args.loop_rounds)
    two_wall, warm = (wall_a + wall_b) / 2, rows_a + rows_b
    in_process, through_fmus = min(loops["in-process"]), min(loops["fmu"])
    before_loop = min(loops["before"]) if loops["before"] else None
    floors = fmi_floors()
    load_after = os.getloadavg()[0]

    def per_minute(wall):
        return 60.0 * args.cases / wall

    overhead = statistics.median((r["wall_s"] - r["loop_s"]) / r["loop_s"] for r in warm)
    figures = {
        "cases": args.cases, "two_workers_s": [round(wall_a, 1), round(wall_b, 1)],
        "two_workers_cases_per_min": round(per_minute(two_wall), 1),
        "one_worker_s": round(one_wall, 1), "one_worker_cases_per_min": round(per_minute(one_wall), 1),
        "workers_ratio": round(one_wall / two_wall, 2), "machine_ratio_2_processes": round(capacity, 2),
        "before": None if before_wall is None else args.before,
        "before_sweep_s": None if before_wall is None else round(before_wall, 1),
        "before_cases_per_min": None if before_wall is None else round(per_minute(before_wall), 1),
        "throughput_ratio_now_before": None if before_wall is None else round(before_wall / two_wall, 2),
        "warm_task_median_s": round(statistics.median(r["wall_s"] for r in warm), 3),
        "warm_setup_median_s": round(statistics.median(r["setup_s"] for r in warm), 3),
        "warm_loop_median_s": round(statistics.median(r["loop_s"] for r in warm), 3),
        "warm_overhead_vs_loop": round(overhead, 4),
        "loop_in_process_us_per_step": round(in_process, 1), "loop_fmu_us_per_step": round(through_fmus, 1),
        "loop_before_us_per_step": None if before_loop is None else round(before_loop, 1),
        "loop_ratio_before_now": None if before_loop is None else round(before_loop / in_process, 2),
        "loop_us_per_step_runs": {mode: [round(v, 1) for v in runs] for mode, runs in loops.items()},
        "loop_csv_in_process_equals_fmu": identical,
        "fmi_floor_us": {k: round(v, 2) for k, v in floors.items()},
        "cores": os.cpu_count(), "load_average_before_after": [load_before, load_after],
    }
    print(f"Monte Carlo, {args.cases} cases, `python -m cosim sweep` on 2 workers: {wall_a:.1f} s and {wall_b:.1f} s "
          f"({figures['two_workers_cases_per_min']} cases per minute); the sweep in {two_wall / 60:.2f} min "
          f"(target < 4 for 200 cases)")
    if before_wall is not None:
        print(f"today's sweep (the code at {args.before}, before issue 20), 2 workers: {before_wall:.1f} s "
              f"({figures['before_cases_per_min']} cases per minute): this code gives "
              f"{figures['throughput_ratio_now_before']} times its throughput (target >= 3)")
    print(f"1 worker: {one_wall:.1f} s ({figures['one_worker_cases_per_min']} cases per minute): 2 workers give "
          f"{figures['workers_ratio']} times its throughput (target >= 1.8); the cores give {capacity:.2f} for 2 "
          f"processes now")
    print(f"a warm case (median) {figures['warm_task_median_s']} s: set-up {figures['warm_setup_median_s']} s, "
          f"initialisation and time loop {figures['warm_loop_median_s']} s; set-up and the rest against the loop "
          f"{100 * overhead:.1f} % (target <= 10 %)")
    print(f"1 kg mission time loop, the fastest of {len(loops['fmu'])} runs: in process {in_process:.1f} us per step "
          f"(target <= 60; median {statistics.median(loops['in-process']):.1f}), through FMUs {through_fmus:.1f} "
          f"(median {statistics.median(loops['fmu']):.1f}); the CSVs of the two byte-identical: {identical}")
    if before_loop is not None:
        print(f"today's loop (the code at {args.before}) in the same runs: {before_loop:.1f} us per step (median "
              f"{statistics.median(loops['before']):.1f}): this code's is {before_loop / in_process:.2f} times faster "
              f"(the target's own ratio: 156 / 60 = 2.6)")
    print("FMI calls through fmpy: " + ", ".join(f"{k} {v:.2f} us" for k, v in floors.items()))
    print(f"{os.cpu_count()} cores, load average {load_before:.1f} before and {load_after:.1f} after")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
