"""Stress: many fresh `cosim run` processes under artificial CPU load, with the allocator's checks on, to
reproduce a heap corruption (issue 17: one fresh run of the 1 kg mission through FMUs on a heavily loaded
machine died with glibc's "corrupted double-linked list"; 24 runs after it were clean) or to show, by the
count of clean runs, that it is gone.

    python benchmarks/stress_heap.py [--runs N] [--load K] [--stop S] [--mode fmu|in-process|both]

Each run is a child process with PYTHONMALLOC=debug (CPython's guarded allocator: overruns and
use-after-free of Python's memory are caught at the next check), MALLOC_CHECK_=3 and MALLOC_PERTURB_
(glibc's checks of its own heap, freed memory poisoned), and faulthandler on (a fatal signal prints every
thread's Python stack), with K busy processes competing for the cores. The mission is cut to `--stop`
seconds. Printed: per run its exit status and, for a failed run, the last lines of its stderr; at the
end the count of clean runs and of failures by kind.
"""
import argparse
import multiprocessing
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def busy(stop_at):
    while time.time() < stop_at:
        sum(i * i for i in range(10_000))


def short_scenario(folder, stop):
    text = (ROOT / "scenarios" / "sampling_1kg.yaml").read_text()
    text = re.sub(r"(?m)^stop: .*$", f"stop: {stop}", text)
    text = re.sub(r"(?m)^events:\n(  - .*\n)+", "", text)
    path = Path(folder) / "stress.yaml"
    path.write_text(text.replace("file: results/sampling_1kg.csv", f"file: {folder}/stress.csv"))
    return path


def one_run(scenario, mode, env):
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-X", "faulthandler", "-m", "cosim", "run", str(scenario),
                           f"--{mode}"], cwd=ROOT, env=env, capture_output=True, text=True)
    kind = "clean" if proc.returncode == 0 else (
        "heap" if re.search(r"corrupt|double free|free\(\)|malloc", proc.stderr) else
        "fatal signal" if "Fatal Python error" in proc.stderr or proc.returncode < 0 else "error")
    return kind, proc.returncode, time.monotonic() - started, proc.stderr


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--load", type=int, default=2, help="busy processes beside the runs")
    parser.add_argument("--stop", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--mode", choices=["fmu", "in-process", "both"], default="both")
    args = parser.parse_args()
    modes = ["fmu", "in-process"] if args.mode == "both" else [args.mode]
    env = dict(os.environ, PYTHONMALLOC="debug", MALLOC_CHECK_="3", MALLOC_PERTURB_="165",
               PYTHONFAULTHANDLER="1")
    kinds = Counter()
    with tempfile.TemporaryDirectory(prefix="stress_heap_") as folder:
        scenario = short_scenario(folder, args.stop)
        subprocess.run([sys.executable, "-m", "cosim", "build"], cwd=ROOT, check=True, capture_output=True)
        load = [multiprocessing.Process(target=busy, args=(time.time() + 10 ** 6,), daemon=True)
                for _ in range(args.load)]
        for p in load:
            p.start()
        try:
            for k in range(args.runs):
                mode = modes[k % len(modes)]
                kind, code, wall, stderr = one_run(scenario, mode, env)
                kinds[(mode, kind)] += 1
                print(f"run {k + 1:3d} {mode:10s} {kind:12s} exit {code:4d}  {wall:6.1f} s", flush=True)
                if kind != "clean":
                    print("    " + "\n    ".join(stderr.strip().splitlines()[-25:]), flush=True)
        finally:
            for p in load:
                p.terminate()
    print("summary:", ", ".join(f"{mode} {kind}: {n}" for (mode, kind), n in sorted(kinds.items())))


if __name__ == "__main__":
    main()
