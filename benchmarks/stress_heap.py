"""Stress: many fresh `cosim run` processes under artificial CPU load, with the allocator's checks on, to
reproduce a heap corruption (issue 17: one fresh run of the 1 kg mission through FMUs on a heavily loaded
machine died with glibc's "corrupted double-linked list"; 24 runs after it were clean) or to show, by the
count of clean runs, that it is gone.

    python benchmarks/stress_heap.py [--runs N] [--load K] [--stop S] [--mode fmu|in-process|both]
    python benchmarks/stress_heap.py --valgrind [--runs N] [--stop S]      # needs valgrind

Each run is a child process with PYTHONMALLOC=debug (CPython's guarded allocator: overruns and
use-after-free of Python's memory are caught at the next check), MALLOC_CHECK_=3 and MALLOC_PERTURB_
(glibc's checks of its own heap, freed memory poisoned), and faulthandler on (a fatal signal prints every
thread's Python stack), with K busy processes competing for the cores. The mission is cut to `--stop`
seconds. Printed: per run its exit status and, for a failed run, the last lines of its stderr; at the
end the count of clean runs and of failures by kind.

With --valgrind each run is a child of valgrind's memcheck instead (Python's own allocator off), and
the invalid reads, writes and frees whose stack passes through an FMU's library (binaries/linux64) are
counted: the abort's cause, pythonfmu 0.7's exit-time use of freed memory in finalizePythonInterpreter
(cosim/units/fmu.py, `_release_pythonfmu_states`), showed as one such read in every run that loaded a
pythonfmu FMU, crash or not; with the release, none.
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


def fmu_library_errors(log):
    """(invalid accesses through an FMU library, those in finalizePythonInterpreter) in a valgrind log:
    the records whose own stack (before "Address ...") passes through binaries/linux64/."""
    records = re.split(r"(?m)^==\d+== (?=Invalid |Mismatched )", Path(log).read_text(errors="replace"))[1:]
    stacks = [record.split(" Address ", 1)[0] for record in records]
    ours = [stack for stack in stacks if "/binaries/linux64/" in stack]
    return len(ours), sum("finalizePythonInterpreter" in stack for stack in ours)


def one_run(scenario, mode, env, valgrind=None):
    started = time.monotonic()
    prefix = ["valgrind", "--error-limit=no", f"--log-file={valgrind}"] if valgrind else []
    proc = subprocess.run(prefix + [sys.executable, "-X", "faulthandler", "-m", "cosim", "run", str(scenario),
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
    parser.add_argument("--valgrind", action="store_true", help="run each under valgrind's memcheck (FMUs)")
    args = parser.parse_args()
    modes = ["fmu"] if args.valgrind else ["fmu", "in-process"] if args.mode == "both" else [args.mode]
    env = dict(os.environ, PYTHONMALLOC="malloc" if args.valgrind else "debug", PYTHONFAULTHANDLER="1",
               **({} if args.valgrind else {"MALLOC_CHECK_": "3", "MALLOC_PERTURB_": "165"}))
    invalid = Counter()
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
                log = Path(folder) / f"valgrind_{k}.txt" if args.valgrind else None
                kind, code, wall, stderr = one_run(scenario, mode, env, log)
                kinds[(mode, kind)] += 1
                found = ""
                if log is not None:
                    n, at_exit = fmu_library_errors(log)
                    invalid["FMU libraries"] += n
                    invalid["finalizePythonInterpreter"] += at_exit
                    found = f"  invalid accesses through FMU libraries {n} ({at_exit} in finalizePythonInterpreter)"
                print(f"run {k + 1:3d} {mode:10s} {kind:12s} exit {code:4d}  {wall:6.1f} s{found}", flush=True)
                if kind != "clean":
                    print("    " + "\n    ".join(stderr.strip().splitlines()[-25:]), flush=True)
        finally:
            for p in load:
                p.terminate()
    print("summary:", ", ".join(f"{mode} {kind}: {n}" for (mode, kind), n in sorted(kinds.items())))
    if args.valgrind:
        print(f"valgrind: invalid accesses through FMU libraries {invalid['FMU libraries']}, of them in "
              f"finalizePythonInterpreter {invalid['finalizePythonInterpreter']}")


if __name__ == "__main__":
    main()
