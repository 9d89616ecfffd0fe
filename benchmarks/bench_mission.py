"""Benchmark: a scenario through FMUs against the same scenario in-process (the baseline, same run).

Run on demand: `python benchmarks/bench_mission.py [SCENARIO]` (default: the 1 kg sampling mission).
Prints both wall times, the ratio FMU / in-process (what the FMI layer and fmpy cost), and where the
time goes: each unit's doStep and the master's own share (exchange, events, recording).
"""
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402


def run(path, mode, out):
    result = run_mission(build_system(load(path), mode=mode), out)
    assert result.complete, result.error
    return result


def main(path=ROOT / "scenarios" / "sampling_1kg.yaml"):
    with tempfile.TemporaryDirectory() as tmp:
        build_system(load(path), mode="fmu")           # builds the FMUs if needed, outside the timing
        inproc = run(path, "in-process", Path(tmp) / "inproc.csv")
        fmu = run(path, "fmu", Path(tmp) / "fmu.csv")
    print(f"{path.name}: {inproc.simulated:g} s simulated")
    for label, result in (("in-process (baseline)", inproc), ("through FMUs", fmu)):
        busy = sum(result.unit_time.values())
        units = ", ".join(f"{k} {v:.2f}" for k, v in result.unit_time.items())
        print(f"  {label:22s} {result.wall:6.2f} s wall (RTF {result.real_time_factor:.1f}); doStep {units}; "
              f"master {result.wall - busy:.2f} s")
    print(f"  ratio FMU / in-process {fmu.wall / inproc.wall:.2f}")


if __name__ == "__main__":
    main(*(Path(a) for a in sys.argv[1:]))
