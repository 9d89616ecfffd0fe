"""Tracking error against measurement latency for both controllers: the delay-margin figure.

Runs scenarios/sampling_1kg_realistic.yaml (adaptive) and its PID twin in-process with the navigation
unit's pure latency set to each value, in parallel, and writes a table (JSON) and a figure of the max
heave error after t = 20 s and the RMS position error while moving against the latency. A run is bounded
when its heave error after 20 s stays <= 3 cm with no thruster saturated (issue 8); the largest latency
up to which every run is bounded is the delay margin. With --design, the adaptive controller is also
redesigned for each given transport latency T (design_latency T + 50 ms on x y z, the mean age of the
10 Hz fixes, and T on phi theta psi) and its delay margin plotted against T.

Usage: python scripts/sweep_latency.py [LATENCY_MS ...] [--design T_MS ...] [--out results/latency_sweep]
"""
import argparse
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

SCENARIOS = {"adaptive": "sampling_1kg_realistic.yaml", "PID": "sampling_1kg_realistic_pid.yaml"}
BOUNDED_HEAVE_M = 0.03


HOLD_S = 0.05      # mean age of a 10 Hz fix (the bluerov2 preset's position, depth and DVL rates)


def trial(controller, latency, design):
    scenario = load(ROOT / "scenarios" / SCENARIOS[controller])
    scenario.spec.units["navigation"].parameters["latency"] = latency
    if design is not None:
        params = scenario.spec.units["controller"].parameters
        for k in range(1, 7):
            params[f"design_latency[{k}]"] = design + (HOLD_S if k <= 3 else 0.0)
    with tempfile.TemporaryDirectory() as tmp:
        result = run_mission(build_system(scenario, mode="in-process"), Path(tmp) / "run.csv")
    m = result.metrics
    heave = m.get("max_heave_error_m") if result.complete else None
    saturated = m.get("thrusters.time_any_saturated_s")
    return {"controller": controller, "latency_s": latency, "design_s": design,
            "complete": result.complete, "max_heave_error_m": heave,
            "max_pitch_error_deg": m.get("max_pitch_error_deg"),
            "rms_position_error_moving_m": m.get("rms_position_error_moving_m"),
            "worst_pitch_error_deg": m.get("max_pitch_error_after_commissioning_deg"),
            "time_any_saturated_s": saturated,
            "bounded": bool(result.complete and heave is not None and heave <= BOUNDED_HEAVE_M
                            and saturated == 0.0)}


def margin(rows, controller, design=None):
    """The largest latency up to which every run of `controller` (with that design) is bounded."""
    best = None
    chosen = (r for r in rows if r["controller"] == controller and r["design_s"] == design)
    for row in sorted(chosen, key=lambda r: r["latency_s"]):
        if not row["bounded"]:
            break
        best = row["latency_s"]
    return best


def plot(rows, designs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3 if designs else 2, figsize=(15 if designs else 10, 4))
    for controller in SCENARIOS:
        pts = sorted((r for r in rows if r["controller"] == controller and r["design_s"] is None),
                     key=lambda r: r["latency_s"])
        lat = [1000 * r["latency_s"] for r in pts]
        heave = [100 * min(r["max_heave_error_m"] or 1e3, 1e3) for r in pts]
        rms = [100 * min(r["rms_position_error_moving_m"] or 1e3, 1e3) if r["complete"] else 1e3 for r in pts]
        axes[0].semilogy(lat, heave, "o-", label=controller)
        axes[1].semilogy(lat, rms, "o-", label=controller)
    axes[0].axhline(100 * BOUNDED_HEAVE_M, color="k", ls="--", lw=0.8, label="bounded (3 cm)")
    axes[0].set_ylabel("max heave error after 20 s [cm]")
    axes[1].set_ylabel("RMS position error while moving [cm]")
    for ax in axes[:2]:
        ax.set_xlabel("measurement latency [ms]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    if designs:
        margins = [margin(rows, "adaptive", d) for d in designs]
        axes[2].plot([1000 * d for d in designs], [1000 * (m or 0.0) for m in margins], "o-", label="adaptive")
        axes[2].plot([0, 1000 * max(designs)], [0, 1000 * max(designs)], "k--", lw=0.8, label="margin = design")
        axes[2].set_xlabel("transport latency designed for [ms]")
        axes[2].set_ylabel("delay margin [ms]")
        axes[2].grid(True, alpha=0.3)
        axes[2].legend()
    fig.suptitle("1 kg mission, bluerov2 sensors, 0.1 m/s beam current: tracking against latency")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("latencies_ms", nargs="*", type=float, default=[0, 20, 40, 50, 60, 70, 80, 100, 120])
    parser.add_argument("--design", nargs="*", type=float, default=[],
                        help="transport latencies (ms) to redesign the adaptive controller for, one margin each")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "latency_sweep")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    designs = [ms / 1000.0 for ms in args.design]
    cases = [(c, ms / 1000.0, None) for c in SCENARIOS for ms in args.latencies_ms]
    cases += [("adaptive", ms / 1000.0, d) for d in designs for ms in args.latencies_ms]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(trial, *zip(*cases)))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    margins = {c: margin(rows, c) for c in SCENARIOS}
    by_design = {f"{1000 * d:g} ms": margin(rows, "adaptive", d) for d in designs}
    args.out.with_suffix(".json").write_text(json.dumps(
        {"rows": rows, "delay_margin_s": margins, "adaptive_delay_margin_by_design_s": by_design}, indent=1))
    plot(rows, designs, args.out.with_suffix(".png"))
    print(f"{'controller':10s} {'design':>7s} {'latency':>8s} {'heave':>9s} {'pitch':>8s} {'RMS':>8s} "
          f"{'worst':>8s} {'sat':>7s}")
    for r in rows:
        f = lambda v, k: f"{k * v:.2f}" if isinstance(v, float) else "-"
        design = "-" if r["design_s"] is None else f"{1000 * r['design_s']:.0f}ms"
        print(f"{r['controller']:10s} {design:>7s} {1000 * r['latency_s']:6.0f}ms {f(r['max_heave_error_m'], 100):>7s}cm "
              f"{f(r['max_pitch_error_deg'], 1):>7s}° {f(r['rms_position_error_moving_m'], 100):>6s}cm "
              f"{f(r['worst_pitch_error_deg'], 1):>7s}° {f(r['time_any_saturated_s'], 1):>6s}s"
              f"{'' if r['bounded'] else '  unbounded'}")
    for c, m in margins.items():
        print(f"delay margin of {c}: {'none' if m is None else f'{1000 * m:.0f} ms'}")
    for d, m in by_design.items():
        print(f"delay margin of the adaptive controller designed for {d}: {'none' if m is None else f'{1000 * m:.0f} ms'}")
    print(f"wrote {args.out.with_suffix('.json')} and {args.out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
