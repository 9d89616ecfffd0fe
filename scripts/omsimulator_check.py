"""An exported mission in OMSimulator, against this master's run of the same scenario through the same FMUs.

Exports the scenario (default scenarios/sampling_1kg_realistic_jacobi.yaml) as an SSP, runs it through our
FMUs in this master, then in OMSimulator's Python API in a child process: the archive imported as it is,
its OSP scenario's overrides applied at their times (stepUntil, setReal: OMSimulator reads no event file),
the result file written as CSV. Prints the largest difference of the vehicle's position, the metrics of
both runs and every line of OMSimulator's log that names an algebraic loop, a dropped connector or
parameter, a warning or an error.

OMSimulator is not on PyPI in a form that installs here (docs/ssp.md); build it from its source and give
the folder of its Python package:

Usage: python scripts/omsimulator_check.py [SCENARIO] --oms-python /tmp/oms/install/lib/x86_64-linux-gnu
                                           [--out results/omsimulator]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import ssp  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import TICKS_PER_SECOND, build_system  # noqa: E402
from mission import metrics, run_mission  # noqa: E402
from mission.pickup import pickup_times  # noqa: E402

NOTABLE = ("alg. loop", "warning", "error", "failed", "unknown", "dropped")


def run_in_omsimulator(archive, events, stop, step, result, log):
    """The child's work: import, instantiate, initialise, step to each override, set it, step to the end.
    OMSimulator's stepUntil(t) steps while its summed time is below t, so stepUntil(71.0) from 70.99
    can end at 71.01: half a step short of the event's time ends on it."""
    from OMSimulator import OMSimulator

    oms = OMSimulator()
    oms.setLogFile(str(log))
    oms.setTempDirectory(str(result.parent / "oms_temp"))
    model, status = oms.importFile(str(archive))
    if status != oms.status_ok:
        raise SystemExit(f"OMSimulator could not import {archive} (status {status}); see {log}")
    oms.setResultFile(model, str(result), 1)
    oms.setStopTime(model, stop)
    for call in (oms.instantiate, oms.initialize):
        if call(model) not in (oms.status_ok, oms.status_warning):
            raise SystemExit(f"OMSimulator: {call.__name__} failed; see {log}")
    for event in sorted(events, key=lambda e: e["time"]):
        oms.stepUntil(model, event["time"] - step / 2)
        oms.setReal(f"{model}.root.{event['model']}.{event['variable']}", float(event["value"]))
    status = oms.stepUntil(model, stop)
    oms.terminate(model)
    oms.delete(model)
    if status not in (oms.status_ok, oms.status_warning):
        raise SystemExit(f"OMSimulator: the run failed (status {status}); see {log}")


def read_result(path, model, columns):
    """OMSimulator's CSV result: time and the columns ("unit.var") asked for, one row per time."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.strip() for h in rows[0]]
    data = np.array([[float(v) for v in row] for row in rows[1:] if row])
    index = {name: i for i, name in enumerate(header)}
    missing = [c for c in columns if f"{model}.root.{c}" not in index]
    if missing:
        raise SystemExit(f"OMSimulator's result has no {missing[:5]}")
    ticks = np.round(data[:, index["time"]] * TICKS_PER_SECOND)
    # it emits a time more than once (before and after the transfer, and around a stepUntil, not always
    # in time order): the last row of each time, in time order
    _, from_end = np.unique(ticks[::-1], return_index=True)
    last = len(ticks) - 1 - from_end
    time = data[last, index["time"]]
    return time, np.column_stack([data[last, index[f"{model}.root.{c}"]] for c in columns])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path,
                        default=ROOT / "scenarios" / "sampling_1kg_realistic_jacobi.yaml")
    parser.add_argument("--oms-python", type=Path, required=True,
                        help="the folder holding OMSimulator's Python package (OMSimulator/__init__.py)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "omsimulator")
    parser.add_argument("--child", nargs=5, metavar=("ARCHIVE", "EVENTS", "STOP", "STEP", "RESULT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        archive, events, stop, step, result = args.child
        run_in_omsimulator(Path(archive), json.loads(Path(events).read_text())["events"], float(stop), float(step),
                           Path(result), Path(result).with_suffix(".log"))
        return
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = load(args.scenario)
    archive = (args.out / f"{scenario.name}.ssp").resolve()
    for line in ssp.export(scenario, archive).lines():
        print(line)
    ours = run_mission(build_system(scenario, mode="fmu"), args.out / f"{scenario.name}.ours.csv")
    if not ours.complete:
        raise SystemExit(f"our run failed: {ours.error}")
    result = (args.out / f"{scenario.name}.oms.csv").resolve()
    events = archive.with_name(f"{archive.stem}.scenario.json")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(args.oms_python.resolve()),
                                                       os.environ.get("PYTHONPATH", "")]))
    child = subprocess.run([sys.executable, __file__, "--oms-python", str(args.oms_python), "--child", str(archive),
                            str(events), repr(float(scenario.spec.stop)), repr(float(scenario.spec.step)),
                            str(result)], env=env, cwd=args.out)
    log = result.with_suffix(".log")
    notable = [line.rstrip() for line in log.read_text(errors="replace").splitlines()
               if any(word in line.lower() for word in NOTABLE)] if log.exists() else []
    print(f"OMSimulator's log {log}: {len(notable)} notable line(s)" + "".join(f"\n  {n}" for n in notable[:20]))
    if child.returncode != 0:
        raise SystemExit(f"OMSimulator's run ended with status {child.returncode}")
    names = ours.columns[1:]
    time, theirs = read_result(result, scenario.name, names)
    mine = np.array(ours.rows)
    common = np.isin(np.round(time * TICKS_PER_SECOND), np.round(mine[:, 0] * TICKS_PER_SECOND))
    time, theirs = time[common], theirs[common]
    mine = mine[np.isin(np.round(mine[:, 0] * TICKS_PER_SECOND), np.round(time * TICKS_PER_SECOND))]
    if len(time) != len(mine):
        raise SystemExit(f"OMSimulator's result has {len(time)} rows at our times, ours {len(mine)}")
    position = [names.index(f"vehicle.{n}") for n in ("x", "y", "z")]
    print(f"largest difference of the vehicle's position, OMSimulator against this master: "
          f"{1000 * np.abs(theirs[:, position] - mine[:, 1:][:, position]).max():.4g} mm over {len(time)} rows")
    pickups = pickup_times(build_system(scenario, mode="fmu").events, TICKS_PER_SECOND)
    theirs_metrics = metrics.compute(ours.columns, np.column_stack([time, theirs]), pickups)
    for name, m in (("this master", ours.metrics), ("OMSimulator", theirs_metrics)):
        print(f"{name}: " + "; ".join(metrics.describe(m)))


if __name__ == "__main__":
    main()
