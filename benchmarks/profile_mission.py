"""Profile: where the time of a mission goes, per unit and per role of the master (cProfile).

Run on demand: `python benchmarks/profile_mission.py [SCENARIO] [--fmu] [--top N]` (default: the 1 kg
sampling mission, in-process). Runs the mission once without the profiler (its wall time and the
per-unit doStep times of the step timer), once under cProfile, and prints the share of each part:
each unit's doStep, the exchange (reading outputs, writing inputs), the recorder (sampling, formatting
and writing rows), the events, and the rest of the loop; then the N functions with the most own time.
cProfile slows call-heavy code more than array code, so the shares are read from the profiled run and
scaled to the unprofiled wall time, as an estimate.
"""
import argparse
import cProfile
import pstats
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

# (part, file suffix, function name): cumulative time of these functions, outermost first
PARTS = [
    ("exchange: read outputs", "cosim/exchange.py", "read"),
    ("exchange: write inputs", "cosim/exchange.py", "write"),
    ("recorder: sample and write rows", "cosim/observers/recorder.py", "record"),
    ("events", "cosim/events.py", "step_commencing"),
]


def cumulative(stats, suffix, name):
    return sum(row[3] for (path, _, func), row in stats.stats.items() if path.endswith(suffix) and func == name)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios" / "sampling_1kg.yaml")
    parser.add_argument("--fmu", action="store_true", help="run our units as FMUs")
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args()
    mode = "fmu" if args.fmu else "in-process"
    with tempfile.TemporaryDirectory() as tmp:
        plain = run_mission(build_system(load(args.scenario), mode=mode), Path(tmp) / "a.csv")
        system = build_system(load(args.scenario), mode=mode)
        profiler = cProfile.Profile()
        profiler.enable()
        profiled = run_mission(system, Path(tmp) / "b.csv")
        profiler.disable()
    assert plain.complete and profiled.complete
    stats = pstats.Stats(profiler)
    total = profiled.wall
    steps = round(plain.simulated / load(args.scenario).spec.step)
    print(f"{args.scenario.name}, {mode}: {plain.wall:.2f} s wall without the profiler "
          f"({1e6 * plain.wall / steps:.0f} us per step, real-time factor {plain.real_time_factor:.1f}); "
          f"{total:.2f} s under cProfile")
    print(f"  {'part':34s} {'share':>6s} {'us/step':>8s}")
    rows = [(f"doStep {name}", seconds) for name, seconds in profiled.unit_time.items()]
    rows += [(label, cumulative(stats, suffix, name)) for label, suffix, name in PARTS]
    rows.append(("rest of the loop and set-up", total - sum(s for _, s in rows)))
    for label, seconds in rows:
        share = seconds / total
        print(f"  {label:34s} {100 * share:5.1f}% {1e6 * share * plain.wall / steps:8.1f}")
    print(f"\n  the {args.top} functions with the most own time (profiled run):")
    stats.sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
