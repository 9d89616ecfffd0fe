"""The realistic mission under Jacobi exchange in libcosim, from its SSP export, against our own Jacobi run.

Exports scenarios/sampling_1kg_realistic_jacobi.yaml (or the scenario given), runs it through our FMUs in
this master and in libcosim (libcosimpy, from the archive and its OSP scenario of events), and prints the
largest difference of the vehicle's position and the tracking metrics of both runs.

Usage: python scripts/libcosim_jacobi.py [SCENARIO] [--out results/libcosim_jacobi]
"""
import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import ssp  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.ssp._libcosim_check import run_libcosim  # noqa: E402
from cosim.system import TICKS_PER_SECOND, build_system  # noqa: E402
from mission import metrics, run_mission  # noqa: E402
from mission.pickup import pickup_times  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=ROOT / "scenarios" / "sampling_1kg_realistic_jacobi.yaml")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "libcosim_jacobi")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenario = load(args.scenario)
    archive = args.out / f"{scenario.name}.ssp"
    for line in ssp.export(scenario, archive).lines():
        print(line)
    ours = run_mission(build_system(scenario, mode="fmu"), args.out / f"{scenario.name}.ours.csv")
    if not ours.complete:
        raise SystemExit(f"our run failed: {ours.error}")
    run = run_libcosim(archive, ours.columns[1:], scenario_json=archive.with_name(f"{archive.stem}.scenario.json"))
    theirs = np.array([run.columns[c] for c in ours.columns[1:]]).T
    mine = np.array(ours.rows)[1:, 1:]
    rows = np.column_stack([run.time, theirs])
    pickups = pickup_times(build_system(scenario, mode="fmu").events, TICKS_PER_SECOND)
    theirs_metrics = metrics.compute(ours.columns, np.vstack([ours.rows[0], rows]), pickups)
    position = [ours.columns.index(f"vehicle.{n}") - 1 for n in ("x", "y", "z")]
    print(f"largest difference of the vehicle's position, libcosim against this master: "
          f"{1000 * np.abs(theirs[:, position] - mine[:, position]).max():.4g} mm over {len(run.time)} steps")
    for name, m in (("this master", ours.metrics), ("libcosim", theirs_metrics)):
        print(f"{name}: " + "; ".join(metrics.describe(m)))


if __name__ == "__main__":
    main()
