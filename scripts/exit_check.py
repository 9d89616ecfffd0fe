"""Crashes and valgrind invalid reads at process exit of FMI hosts running our FMUs (issue 29).

For each host and each set of 1, 3 and 6 of our FMUs, `--runs` plain runs count the runs that do not
exit 0 (e.g. glibc's "corrupted double-linked list", status 134), and `--valgrind-runs` runs under
valgrind count the invalid reads (the loader's own strncmp false positives suppressed:
tests/fixtures/valgrind.supp), with those whose stack passes through finalizePythonInterpreter apart.

Hosts:
- fmpy: a Python process instantiating, stepping and freeing the FMUs with fmpy's FMU2Slave;
- libcosim: libcosimpy running the SSP export of a scenario of that many units, in a child process;
- oms: OMSimulator's command line on the same SSP, with no LD_PRELOAD, PYTHONHOME or PYTHONPATH (unless
  --host-env: FMUs built before the shim need them).
`--fmus DIR` takes the FMUs of another build (e.g. one without the shim), also inside the SSPs.

The kernels run as numpy code (UVMS_NO_JIT=1) unless --jit: numba's compiler under valgrind takes minutes
and the exit, not the model, is measured.

Usage: python scripts/exit_check.py [--fmus build/fmus] [--hosts fmpy,libcosim,oms] [--runs 20]
           [--valgrind-runs 2] [--host-env] [--jit] [--oms /work/oms/install/bin/OMSimulator] [--out build/exit_check]
       python scripts/exit_check.py --child fmpy FMU ...      (one fmpy run, used by the above and the tests)
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SUPPRESSIONS = ROOT / "tests" / "fixtures" / "valgrind.supp"
# n FMUs: the scenario whose SSP export has exactly those units (fmpy loads the same FMUs)
SETS = {1: "vehicle_payload", 3: "thrust_allocator", 6: "sampling_1kg_realistic"}
STOP = {1: 1.0, 3: 1.0, 6: 1.0}          # s of simulated time per run: the exit is what is measured


def fmpy_child(paths, steps=5, h=0.01):
    """Instantiate, step and free each FMU with fmpy, then return normally (the exit is the test)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    fmus = []
    for k, path in enumerate(paths):
        md = read_model_description(path)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=f"u{k}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmus.append(fmu)
    for n in range(steps):
        for fmu in fmus:
            fmu.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
    for fmu in fmus:
        fmu.terminate()
        fmu.freeInstance()


def libcosim_child(ssp, stop):
    from cosim.ssp._libcosim_check import run_libcosim
    run_libcosim(ssp, [], stop=stop, isolated=False)


def _scenario_units(name):
    from cosim.scenario import load
    return load(ROOT / "scenarios" / f"{name}.yaml")


def fmu_paths(fmu_dir, n):
    from cosim.catalog import CATALOG
    from cosim.build import fmu_path
    scenario = _scenario_units(SETS[n])
    return [str(fmu_path(CATALOG[spec.builtin], fmu_dir)) for spec in scenario.spec.units.values()]


def export_ssp(n, out, fmu_dir):
    """The SSP export of the n-unit scenario, its FMUs replaced by those of `fmu_dir` (e.g. an older build)."""
    import zipfile
    from cosim import ssp
    scenario = _scenario_units(SETS[n])
    exported = out / f"{SETS[n]}.exported.ssp"
    ssp.export(scenario, exported)
    target = out / f"{SETS[n]}.ssp"
    with zipfile.ZipFile(exported) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            replacement = Path(fmu_dir) / Path(item.filename).name
            if item.filename.endswith(".fmu") and replacement.is_file():
                dst.write(replacement, item.filename)
            else:
                dst.writestr(item, src.read(item))
    return target


def count_reads(log):
    """(invalid reads, those in finalizePythonInterpreter) in a valgrind log."""
    records = re.split(r"\n==\d+== \n", log)
    reads = [r for r in records if "Invalid read" in r]
    return len(reads), sum("finalizePythonInterpreter" in r for r in reads)


def _commands(host, n, fmu_dir, out, oms):
    if host == "fmpy":
        return [sys.executable, __file__, "--child", "fmpy", *fmu_paths(fmu_dir, n)], None
    ssp = export_ssp(n, out, fmu_dir)
    if host == "libcosim":
        return [sys.executable, __file__, "--child", "libcosim", str(ssp), str(STOP[n])], None
    work = out / f"oms_{n}"
    work.mkdir(exist_ok=True)
    return [oms, str(ssp), f"--stopTime={STOP[n]}", f"--resultFile={work / 'result.csv'}"], work


def measure(host, n, args):
    command, cwd = _commands(host, n, args.fmus, args.out, args.oms)
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONHOME", "PYTHONPATH")}
    env["UVMS_NO_JIT"] = "0" if args.jit else "1"
    if args.host_env:
        from cosim.host_env import host_environment
        env.update(host_environment())
    crashes, statuses, began = 0, [], time.perf_counter()
    for _ in range(args.runs):
        run = subprocess.run(command, capture_output=True, text=True, env=env, cwd=cwd, timeout=900)
        if run.returncode != 0:
            crashes += 1
            statuses.append(run.returncode)
            if crashes == 1:
                print(f"  a failed run ({run.returncode}) ends: {run.stderr.strip()[-300:] or run.stdout.strip()[-300:]}")
    plain = time.perf_counter() - began
    reads, in_finalize = [], []
    for _ in range(args.valgrind_runs):
        run = subprocess.run(["valgrind", "--leak-check=no", f"--suppressions={SUPPRESSIONS}", *command],
                             capture_output=True, text=True, env=env, cwd=cwd, timeout=3600)
        total, finalize = count_reads(run.stderr)
        reads.append(total)
        in_finalize.append(finalize)
    print(f"{host:9s} {n} FMU(s): {crashes}/{args.runs} runs failed {sorted(set(statuses))} ({plain / max(args.runs, 1):.1f} s "
          f"a run); valgrind, {args.valgrind_runs} runs: invalid reads {reads}, in finalizePythonInterpreter "
          f"{in_finalize}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", nargs="+")
    parser.add_argument("--fmus", type=Path, default=ROOT / "build" / "fmus")
    parser.add_argument("--hosts", default="fmpy,libcosim,oms")
    parser.add_argument("--counts", default="1,3,6")
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--valgrind-runs", type=int, default=2)
    parser.add_argument("--oms", default="/work/oms/install/bin/OMSimulator")
    parser.add_argument("--host-env", action="store_true",
                        help="run with the LD_PRELOAD, PYTHONHOME and PYTHONPATH of `cosim host-env` (FMUs without the shim)")
    parser.add_argument("--jit", action="store_true", help="compile the kernels with numba (slow under valgrind)")
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "exit_check")
    args = parser.parse_args()
    if args.child:
        kind, *rest = args.child
        sys.path.insert(0, str(ROOT))
        fmpy_child(rest) if kind == "fmpy" else libcosim_child(rest[0], float(rest[1]))
        return
    sys.path.insert(0, str(ROOT))
    args.out = args.out.resolve()            # the OMSimulator runs start in a folder of their own
    args.out.mkdir(parents=True, exist_ok=True)
    if "oms" in args.hosts and not shutil.which(args.oms):
        raise SystemExit(f"no OMSimulator at {args.oms}: give --oms or leave oms out of --hosts")
    for host in args.hosts.split(","):
        for n in (int(c) for c in args.counts.split(",")):
            measure(host, n, args)


if __name__ == "__main__":
    main()
