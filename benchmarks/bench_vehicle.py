"""Benchmark: the vehicle scenario through the master, as FMU and in-process, against the bare model.

Run on demand: `python benchmarks/bench_vehicle.py [SCENARIO]`. The baseline is the same number of
steps of fmus.vehicle.model.VehicleModel called directly, measured in the same run, so the ratios
say what the master and the FMI layer cost on top of the model, whatever the machine.
"""
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.runner import run_system  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from fmus.vehicle.model import VehicleModel  # noqa: E402
from fmus.vehicle.parameters import VehicleParameters  # noqa: E402


def bare_model(steps, h):
    model = VehicleModel(VehicleParameters.from_yaml())
    tau = np.array([10.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    start = time.perf_counter()
    for _ in range(steps):
        model.step(h, tau)
    return time.perf_counter() - start


def through_master(path, mode, out):
    system = build_system(load(path), mode=mode)
    result = run_system(system, out)
    assert result.complete, result.error
    return result.wall


def main(path=ROOT / "scenarios" / "vehicle_payload.yaml"):
    spec = load(path).spec
    steps = round((spec.stop - spec.start) / spec.step)
    with tempfile.TemporaryDirectory() as tmp:
        through_master(path, "fmu", Path(tmp) / "warm.csv")            # builds the FMU if needed
        base = bare_model(steps, spec.step)
        fmu = through_master(path, "fmu", Path(tmp) / "fmu.csv")
        inproc = through_master(path, "in-process", Path(tmp) / "inproc.csv")
    print(f"{path.name}: {steps} steps of {spec.step} s")
    print(f"  bare model        {base:7.2f} s  (baseline, {base / steps * 1e6:.0f} us/step)")
    print(f"  master in-process {inproc:7.2f} s  ratio {inproc / base:.2f}")
    print(f"  master with FMU   {fmu:7.2f} s  ratio {fmu / base:.2f}")


if __name__ == "__main__":
    main(*(Path(a) for a in sys.argv[1:]))
