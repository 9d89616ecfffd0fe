"""The ideal and the realistic 1 kg missions side by side: heave and pitch tracking errors (figure 3's
quantities) and the vertical thrusts, for the adaptive controller and its PID twin.

Runs the four scenarios in-process (or reads their CSVs with --from-results) and writes one PNG.

Usage: python scripts/compare_missions.py [--out results/ideal_vs_realistic.png] [--from-results]
"""
import argparse
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.observers.recorder import read_results  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

RUNS = {"ideal, adaptive": "sampling_1kg", "ideal, PID": "sampling_1kg_pid",
        "realistic, adaptive": "sampling_1kg_realistic", "realistic, PID": "sampling_1kg_realistic_pid"}


def run(name, folder):
    scenario = load(ROOT / "scenarios" / f"{name}.yaml")
    out = Path(folder) / f"{name}.csv"
    result = run_mission(build_system(scenario, mode="in-process"), out)
    if not result.complete:
        raise SystemExit(f"{name}: {result.error}")
    return out


def series(path):
    header, data, _ = read_results(path)
    col = {name: data[:, i] for i, name in enumerate(header)}
    t = col["time"]
    heave = col["vehicle.z"] - col["reference.z_r"]
    pitch = np.degrees(col["vehicle.theta"] - col["reference.theta_r"])
    vertical = np.column_stack([col[f"thrusters.f_{i}"] for i in (5, 6, 7, 8)])
    return t, heave, pitch, vertical


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "ideal_vs_realistic.png")
    parser.add_argument("--from-results", action="store_true", help="read results/<scenario>.csv instead of running")
    args = parser.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with tempfile.TemporaryDirectory() as tmp:
        if args.from_results:
            paths = [ROOT / "results" / f"{name}.csv" for name in RUNS.values()]
        else:
            with ProcessPoolExecutor(2) as pool:
                paths = list(pool.map(run, RUNS.values(), [tmp] * len(RUNS)))
        curves = {label: series(p) for label, p in zip(RUNS, paths)}
    fig, axes = plt.subplots(3, 2, figsize=(13, 9), sharex=True)
    for column, kind in enumerate(("ideal", "realistic")):
        for label, (t, heave, pitch, vertical) in curves.items():
            if not label.startswith(kind):
                continue
            axes[0, column].plot(t, 100 * heave, lw=0.8, label=label)
            axes[1, column].plot(t, pitch, lw=0.8, label=label)
            if label.endswith("adaptive"):
                axes[2, column].plot(t, vertical, lw=0.6)
        axes[0, column].set_title(f"{kind} loop" + (": bluerov2 sensors 50 ms late, 0.1 m/s beam current"
                                                    if kind == "realistic" else ": true state, still water"))
        axes[0, column].set_ylabel("heave error [cm]")
        axes[1, column].set_ylabel("pitch error [deg]")
        axes[2, column].set_ylabel("vertical thrusts f_5..f_8 [N] (adaptive)")
        axes[2, column].set_xlabel("time [s]")
        for ax in axes[:, column]:
            ax.axvline(71.0, color="k", lw=0.6, ls=":")
            ax.grid(True, alpha=0.3)
        axes[0, column].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
