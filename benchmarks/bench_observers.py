"""Benchmark: what the observer hooks cost per step, against the mission's own wall time (same run).

Run on demand: `python benchmarks/bench_observers.py [SCENARIO]` (default: the 1 kg sampling mission,
in-process). Runs the mission as the CLI does, then times, on the same system, the hook calls the
execution makes per step with the CLI's observers (each unit's doStep timed and reported to the step
timer; step_complete of the recorder and of the analyses), their bodies replaced by nothing, and the
same with one more observer that overrides every hook. Prints both per step and as a share of the
mission's wall time per step. Whole-mission differences of a few microseconds per step are far below
the run-to-run noise of the mission itself, hence the hooks are timed on their own.
"""
import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.algorithm import make_algorithm  # noqa: E402
from cosim.execution import Execution  # noqa: E402
from cosim.observers.observer import Observer, overrides  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

REPEAT = 200_000


class NullTimer(Observer):
    """Hears each unit's doStep and does nothing (the step timer's hook)."""

    def unit_stepped(self, name, seconds):
        pass


class NullWatcher(Observer):
    """Called after each step and does nothing (the recorder's hook)."""

    def step_complete(self, execution, time):
        pass


class NullBoth(NullTimer, NullWatcher):
    """Both hooks."""


def hook_cost(system, observers):
    """Seconds per step of the execution's hook calls for `observers` (as Execution.run makes them)."""
    execution = Execution(system, make_algorithm(system.scheme), observers=observers)
    execution._setup()                   # instantiates the units and wires on_unit_stepped
    try:
        listener = execution.algorithm._on_unit_stepped
        watchers = [o for o in observers if overrides(o, "step_complete")]
        names = list(system.units)
        clock = time.perf_counter
        start = clock()
        for _ in range(REPEAT):
            if listener is not None:
                for name in names:        # Algorithm.do_step: two clock reads and one report per unit
                    t0 = clock()
                    listener(name, clock() - t0)
            for observer in watchers:
                observer.step_complete(execution, 0.0)
        return (clock() - start) / REPEAT
    finally:
        for unit in system.units.values():
            unit.terminate()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios" / "sampling_1kg.yaml")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        result = run_mission(build_system(load(args.scenario), mode="in-process"), Path(tmp) / "run.csv")
    assert result.complete, result.error
    steps = round(result.simulated / load(args.scenario).spec.step)
    per_step = result.wall / steps
    # the CLI's observers: StepTimer (unit_stepped), MissionMetrics (none per step), CsvRecorder (step_complete)
    cli = [NullTimer(), NullWatcher()]
    more = cli + [NullBoth()]
    base = hook_cost(build_system(load(args.scenario), mode="in-process"), cli)
    extra = hook_cost(build_system(load(args.scenario), mode="in-process"), more) - base
    print(f"{args.scenario.name}: {steps} steps, {len(result.unit_time)} units, in-process: "
          f"{result.wall:.2f} s wall, {1e6 * per_step:.0f} us per step")
    print(f"  hooks of the CLI's observers: {1e6 * base:.2f} us per step ({100 * base / per_step:.2f} % of the wall time)")
    print(f"  one more observer's hooks:    {1e6 * extra:.2f} us per step ({100 * extra / per_step:.2f} %)")


if __name__ == "__main__":
    main()
