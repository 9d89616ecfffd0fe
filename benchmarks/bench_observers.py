"""Benchmark: what an observer's hooks cost per step, against the mission without it (same run).

Run on demand: `python benchmarks/bench_observers.py [SCENARIO] [--repeat N]` (default: the 1 kg
sampling mission, in-process, 3 repeats). Runs the mission as the CLI does (timing, mission metrics,
recorder), then the same with one more observer that overrides every hook and does nothing, in
alternation, and prints the median wall times, the cost of the extra observer's hooks per step
(step_complete once, unit_stepped once per unit) and its share of the mission's wall time.
"""
import argparse
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.observer import Observer  # noqa: E402
from cosim.runner import run_system  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import MissionMetrics  # noqa: E402


class NullObserver(Observer):
    """Overrides every hook and does nothing: the cost of being called."""

    def simulation_initialized(self, execution, time):
        pass

    def step_complete(self, execution, time):
        pass

    def unit_stepped(self, name, seconds):
        pass

    def simulation_ended(self, execution, result):
        pass


def wall(path, extra, out):
    analyses = [MissionMetrics] + ([lambda recorder: NullObserver()] if extra else [])
    result = run_system(build_system(load(path), mode="in-process"), out, analyses=analyses)
    assert result.complete, result.error
    steps = round(result.simulated / load(path).spec.step)
    return result.wall, steps, len(result.unit_time)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios" / "sampling_1kg.yaml")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    plain, observed = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            w, steps, units = wall(args.scenario, False, Path(tmp) / "a.csv")
            plain.append(w)
            observed.append(wall(args.scenario, True, Path(tmp) / "b.csv")[0])
    base, more = statistics.median(plain), statistics.median(observed)
    per_step = (more - base) / steps
    print(f"{args.scenario.name}: {steps} steps, {units} units, in-process, median of {args.repeat}")
    print(f"  as the CLI runs it             {base:6.2f} s wall")
    print(f"  with one more (null) observer  {more:6.2f} s wall")
    print(f"  hooks of one observer: {1e6 * per_step:.2f} us per step "
          f"(step_complete + {units} x unit_stepped), {100 * (more - base) / base:.2f} % of the wall time")


if __name__ == "__main__":
    main()
