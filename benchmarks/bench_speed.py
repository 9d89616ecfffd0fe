"""Benchmark: the speed targets of the mission, each a whole fresh `python -m cosim run` process.

Run on demand: `python benchmarks/bench_speed.py [SCENARIO] [--repeat N]` (default: the 1 kg sampling
mission, 2 repeats). In one run, alternating, it times fresh processes (imports, compilation or cache
loading, FMU loading, the run, writing the CSV):
  - through FMUs and in-process, with the compiled kernels (warm cache);
  - the same with UVMS_NO_JIT=1: the numpy evaluation of the same kernels, the baseline;
  - a cold start: in-process with an empty kernel cache (UVMS_CACHE_DIR set to a new folder).
It prints the real-time factors (simulated time / process wall time), the ratios to the baseline, the
FMU / in-process ratio and the cold start's extra seconds, against the targets of docs/performance.md,
and checks that the FMU and in-process CSVs are bit-identical.
"""
import argparse
import filecmp
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGETS = {"fmu": 50.0, "in-process": 150.0}       # real-time factors, fresh process included


def run(scenario, mode, out, env):
    """Wall time (s) of one fresh `python -m cosim run` process."""
    command = [sys.executable, "-m", "cosim", "run", str(scenario), "-o", str(out), "--no-progress",
               "--in-process" if mode == "in-process" else "--fmu"]
    start = time.perf_counter()
    done = subprocess.run(command, cwd=ROOT, env={**os.environ, **env}, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
    return wall


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios" / "sampling_1kg.yaml")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from cosim.scenario import load
    spec = load(args.scenario).spec
    simulated = spec.stop - spec.start
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run(args.scenario, "fmu", tmp / "warmup.csv", {})              # builds the FMUs, fills the cache
        for k in range(args.repeat):
            for label, mode, env in (("fmu", "fmu", {}), ("in-process", "in-process", {}),
                                     ("fmu numpy", "fmu", {"UVMS_NO_JIT": "1"}),
                                     ("in-process numpy", "in-process", {"UVMS_NO_JIT": "1"}),
                                     ("in-process cold", "in-process", {"UVMS_CACHE_DIR": str(tmp / f"cold{k}")})):
                walls.setdefault(label, []).append(run(args.scenario, mode, tmp / f"{label}.{k}.csv", env))
        identical = filecmp.cmp(tmp / "fmu.0.csv", tmp / "in-process.0.csv", shallow=False)
    wall = {label: statistics.median(values) for label, values in walls.items()}
    print(f"{args.scenario.name}: {simulated:g} s simulated; median wall of {args.repeat} fresh processes each")
    for label in ("fmu", "in-process"):
        rtf, base = simulated / wall[label], simulated / wall[f"{label} numpy"]
        print(f"  {label:11s} {wall[label]:6.2f} s  real-time factor {rtf:6.1f} (target {TARGETS[label]:g}); "
              f"numpy baseline {wall[label + ' numpy']:6.2f} s, RTF {base:5.1f}: {rtf / base:4.2f} times faster")
    print(f"  FMU / in-process: {wall['fmu'] / wall['in-process']:.2f} (target <= 1.3)")
    print(f"  cold start, in-process: {wall['in-process cold']:.2f} s, "
          f"{wall['in-process cold'] - wall['in-process']:+.2f} s against a warm start (target <= +3 s)")
    print(f"  FMU and in-process CSVs bit-identical: {'yes' if identical else 'NO'}")


if __name__ == "__main__":
    main()
