"""Tracking error against measurement latency for both controllers: the delay-margin figure.

Runs scenarios/sampling_1kg_realistic.yaml (adaptive) and its PID twin in-process with the navigation
unit's pure latency set to each value, in parallel, and writes a table (JSON) and a figure of the max
heave error after t = 20 s and the RMS position error while moving against the latency. A run is bounded
when its heave error after 20 s (outside the pick-up window) stays <= 3 cm and every thruster below 98 % of
its thrust limit (issue 30); the largest latency
up to which every run is bounded is the delay margin. With --seeds N every case runs with the navigation
noise seeds 1..N: a margin per seed, reported as the median and the worst over the seeds (issue 18). With --design, the adaptive controller is also
redesigned for each given transport latency T (design_latency T + 50 ms on x y z, the mean age of the
10 Hz fixes, and T on phi theta psi) and its delay margin plotted against T. The adaptive scenario ships with
its supervisor on (docs/controller.md, section 10): each run records whether it left its first stage (marked
in the figure), and a run is held (issue 30) when its heave error after 20 s stays <= 5 cm with no
pitch-over and every thruster below 90 % of its limit. The controller "bare" is the adaptive one with its supervisor
off (its delay margin, and the cliff past it).

Usage: python scripts/sweep_latency.py [LATENCY_MS ...] [--design T_MS ...] [--seeds N] [--jacobi]
       [--controllers adaptive PID bare] [--out results/latency_sweep] [--replot JSON]
(writes OUT.json, OUT.png and OUT.md, the table of docs/robustness.md)
"""
import argparse
import json
import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.scenario import load  # noqa: E402
from cosim.sensors import written_suite  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402

SCENARIOS = {"adaptive": "sampling_1kg_realistic.yaml", "PID": "sampling_1kg_realistic_pid.yaml",
             "bare": "sampling_1kg_realistic.yaml"}
JACOBI = {"adaptive": "sampling_1kg_realistic_jacobi.yaml", "PID": "sampling_1kg_realistic_jacobi_pid.yaml",
          "bare": "sampling_1kg_realistic_jacobi.yaml"}
LABELS = {"adaptive": "adaptive + supervisor", "PID": "PID", "bare": "adaptive, supervisor off"}
BOUNDED_HEAVE_M = 0.03
BOUNDED_THRUST = 0.98     # issue 30: bounded = heave <= 3 cm after 20 s, every thruster below 98 % of its limit
HELD_HEAVE_M = 0.05       # issue 30: held = heave <= 5 cm after 20 s, every thruster below 90 % of its limit
HELD_THRUST = 0.90
PITCH_OVER_DEG = 45.0     # a worst pitch error past this is a pitch-over
CEILING_CM = 1000.0       # the figure's top: runs that stopped or erred more are drawn there, marked


HOLD_S = 0.05      # mean age of a 10 Hz fix (the bluerov2 preset's position, depth and DVL rates)


def trial(controller, latency, design, seed=None, jacobi=False):
    """One mission of `controller` (a key of SCENARIOS); jacobi: the Jacobi twins of the scenarios."""
    scenario = load(ROOT / "scenarios" / (JACOBI if jacobi else SCENARIOS)[controller])
    scenario.spec.sensors = written_suite(scenario)     # designed for the shipped suite, whatever the latency
    params = scenario.spec.units["controller"].parameters
    if controller == "bare":
        params["supervisor"] = False
    scenario.spec.units["navigation"].parameters["latency"] = latency
    if seed is not None:
        scenario.spec.units["navigation"].parameters["seed"] = seed
    if design is not None:
        for k in range(1, 7):
            params[f"design_latency[{k}]"] = design + (HOLD_S if k <= 3 else 0.0)
    with tempfile.TemporaryDirectory() as tmp:
        result = run_mission(build_system(scenario, mode="in-process"), Path(tmp) / "run.csv")
    m = result.metrics
    heave = m.get("max_heave_error_m") if result.complete else None
    saturated = m.get("thrusters.time_any_saturated_s")
    worst = m.get("max_pitch_error_after_commissioning_deg")
    thrust = (m.get("thrusters.peak_thrust_fraction") or {}).get("max")
    changes = (m.get("supervisor") or {}).get("changes", [])
    return {"controller": controller, "latency_s": latency, "design_s": design, "seed": seed,
            "supervisor": bool(params.get("supervisor", False)),
            "supervisor_changes": changes,
            "left_first_stage": bool(changes),
            "complete": result.complete, "max_heave_error_m": heave,
            "max_pitch_error_deg": m.get("max_pitch_error_deg"),
            "rms_position_error_moving_m": m.get("rms_position_error_moving_m"),
            "worst_pitch_error_deg": worst,
            "pickup_peak_m": (m.get("pickups") or [{}])[0].get("peak_heave_deviation_m"),
            "time_any_saturated_s": saturated, "peak_thrust_fraction": thrust,
            "bounded": bool(result.complete and heave is not None and heave <= BOUNDED_HEAVE_M
                            and thrust is not None and thrust < BOUNDED_THRUST),
            "held": bool(result.complete and heave is not None and heave <= HELD_HEAVE_M
                         and worst is not None and worst < PITCH_OVER_DEG and thrust is not None
                         and thrust < HELD_THRUST)}


def _first(row):
    """(time s, cause) of a run's first supervisor stage change."""
    change = row["supervisor_changes"][0]
    return change["time_s"], change["cause"]


def margin(rows, controller, design=None, seed=None):
    """The largest latency up to which every run of `controller` (with that design, and that noise seed
    if given, else of every seed) is bounded."""
    best = None
    chosen = [r for r in rows if r["controller"] == controller and r["design_s"] == design
              and (seed is None or r["seed"] == seed)]
    for latency in sorted({r["latency_s"] for r in chosen}):
        if not all(r["bounded"] for r in chosen if r["latency_s"] == latency):
            break
        best = latency
    return best


def margins_over_seeds(rows, controller, seeds):
    """{"per_seed": {seed: margin}, "median", "worst"} of `controller` (s; None: not bounded at the first)."""
    per_seed = {seed: margin(rows, controller, seed=seed) for seed in seeds}
    values = [m or 0.0 for m in per_seed.values()]
    return {"per_seed": per_seed, "median": statistics.median(values), "worst": min(values)}


def _cell(runs):
    """One cell of the markdown table: heave / pitch after 20 s, median (worst); the largest peak thrust;
    the moving RMS (median); the supervisor's trips; held."""
    done = [r for r in runs if r["complete"] and r["max_heave_error_m"] is not None]
    if len(done) < len(runs) or max(100 * r["max_heave_error_m"] for r in done) >= CEILING_CM:
        return f"{len(runs) - len([r for r in done if 100 * r['max_heave_error_m'] < CEILING_CM])} of {len(runs)} " \
               f"diverge (> {CEILING_CM / 100:g} m or stopped); held {sum(r['held'] for r in runs)}/{len(runs)}"
    heave = [100 * r["max_heave_error_m"] for r in done]
    pitch = [r["max_pitch_error_deg"] for r in done]
    text = (f"{statistics.median(heave):.2f} ({max(heave):.2f}) cm / {statistics.median(pitch):.2f} ({max(pitch):.2f}) deg, "
            f"thrust {100 * max(r['peak_thrust_fraction'] for r in done):.0f} %, "
            f"RMS {100 * statistics.median(r['rms_position_error_moving_m'] for r in done):.2f} cm")
    if any(r["supervisor"] for r in runs):
        trips = sum(r["left_first_stage"] for r in runs)
        text += f"; trips {trips}/{len(runs)}" if trips else "; no trip"
    return text + f"; held {sum(r['held'] for r in runs)}/{len(runs)}"


def markdown(rows, controllers):
    """The table of docs/robustness.md, section 5: a row per latency, a column per controller."""
    lines = ["| latency | " + " | ".join(LABELS[c] for c in controllers) + " |",
             "|---|" + "---|" * len(controllers)]
    for latency in sorted({r["latency_s"] for r in rows if r["design_s"] is None}):
        cells = [_cell([r for r in rows if r["controller"] == c and r["design_s"] is None and r["latency_s"] == latency])
                 for c in controllers]
        lines.append(f"| {1000 * latency:.0f} ms | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot(rows, designs, path, jacobi=False):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 4 if designs else 3, figsize=(20 if designs else 15, 5))
    seeds = len({r["seed"] for r in rows})
    diverged_shown = set()
    for controller in [c for c in SCENARIOS if any(r["controller"] == c for r in rows)]:
        pts = [r for r in rows if r["controller"] == controller and r["design_s"] is None]
        name = LABELS[controller]
        lat = sorted({r["latency_s"] for r in pts})
        ms = [1000 * t for t in lat]
        # the bare controller dashed and lighter: up to its margin it is the supervised one to the bit
        style = dict(ls="--", marker=".", lw=1.2) if controller == "bare" else dict(ls="-", marker="o")
        for ax, key in ((axes[0], "max_heave_error_m"), (axes[1], "rms_position_error_moving_m")):
            # cm, a run that stopped or passed the ceiling drawn at the ceiling and marked
            values = [[min(100 * r[key], CEILING_CM) if r["complete"] and r[key] is not None else CEILING_CM
                       for r in pts if r["latency_s"] == t] for t in lat]
            line, = ax.semilogy(ms, [statistics.median(v) for v in values], **style,
                                label=f"{name} (median of {seeds} seeds)" if seeds > 1 else name)
            if seeds > 1:
                ax.fill_between(ms, [min(v) for v in values], [max(v) for v in values], color=line.get_color(),
                                alpha=0.2)
            tripped = [(t, statistics.median(v)) for t, v, x in zip(ms, values, lat)
                       if any(r["left_first_stage"] for r in pts if r["latency_s"] == x)]
            if tripped:
                ax.semilogy(*zip(*tripped), "s", mfc="none", color=line.get_color(), ms=11, mew=1.5,
                            label=f"{name}: supervisor left adapting (any seed)")
            off = [t for t, v in zip(ms, values) if max(v) >= CEILING_CM]
            if off:
                ax.semilogy(off, [CEILING_CM] * len(off), "x", color=line.get_color(), ms=10, mew=2,
                            label=None if ax in diverged_shown else f"diverged or > {CEILING_CM / 100:g} m "
                                                                     "(any seed; at the top)")
                diverged_shown.add(ax)
        # the peak thrust, the worst of the seeds (a diverged run's included: 100 %), in the lines' colour
        thrust = [max(100 * r["peak_thrust_fraction"] for r in pts if r["latency_s"] == t) for t in lat]
        axes[2].plot(ms, thrust, **style, color=line.get_color(),
                     label=f"{name} (worst of {seeds} seeds)" if seeds > 1 else name)
    axes[0].axhline(100 * BOUNDED_HEAVE_M, color="k", ls="--", lw=0.8, label="bounded (3 cm, delay margin)")
    axes[0].axhline(100 * HELD_HEAVE_M, color="k", ls=":", lw=0.8, label="held (5 cm)")
    axes[0].set_ylabel("max heave error after 20 s [cm]")
    axes[1].set_ylabel("RMS position error while moving [cm]")
    axes[2].axhline(100 * HELD_THRUST, color="k", ls=":", lw=0.8, label=f"held ({100 * HELD_THRUST:g} %)")
    axes[2].axhline(100 * BOUNDED_THRUST, color="k", ls="--", lw=0.8, label=f"bounded ({100 * BOUNDED_THRUST:g} %)")
    axes[2].set_ylim(0, 105)
    axes[2].set_xlabel("measurement latency [ms]")
    axes[2].set_ylabel("peak thrust of any thruster [% of its limit]")
    axes[2].grid(True, alpha=0.3)
    axes[2].legend(fontsize="small", loc="lower right")
    for ax in axes[:2]:
        ax.set_ylim(0.5, 3 * CEILING_CM)
        ax.set_xlabel("measurement latency [ms]")
        ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize="small", frameon=False)
    if designs:
        margins = [margin(rows, "bare", d) for d in designs]
        axes[3].plot([1000 * d for d in designs], [1000 * (m or 0.0) for m in margins], "o-",
                     label=LABELS["bare"])
        axes[3].plot([0, 1000 * max(designs)], [0, 1000 * max(designs)], "k--", lw=0.8, label="margin = design")
        axes[3].set_xlabel("transport latency designed for [ms]")
        axes[3].set_ylabel("delay margin [ms]")
        axes[3].grid(True, alpha=0.3)
        axes[3].legend()
    fig.suptitle(f"Realistic 1 kg mission ({'Jacobi' if jacobi else 'Gauss-Seidel'}, bluerov2 sensors, 0.1 m/s beam "
                 "current): tracking against the "
                 "navigation latency" + (f"\nline: median, band: range over {seeds} noise seeds" if seeds > 1 else ""))
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    fig.savefig(path, dpi=200)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("latencies_ms", nargs="*", type=float, default=[0, 20, 40, 50, 60, 70, 80, 100, 120])
    parser.add_argument("--design", nargs="*", type=float, default=[],
                        help="transport latencies (ms) to redesign the adaptive controller for, one margin each")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "latency_sweep")
    parser.add_argument("--seeds", type=int, default=0, help="run every case with navigation seeds 1..N")
    parser.add_argument("--jacobi", action="store_true", help="the Jacobi twins of both scenarios")
    parser.add_argument("--controllers", nargs="*", choices=list(SCENARIOS), default=["adaptive", "PID"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--replot", type=Path, help="draw the figure of an earlier run's JSON, run nothing")
    args = parser.parse_args()
    if args.replot:
        rows = json.loads(args.replot.read_text())["rows"]
        plot(rows, sorted({r["design_s"] for r in rows if r["design_s"] is not None}),
             args.replot.with_suffix(".png"), args.jacobi)
        args.replot.with_suffix(".md").write_text(markdown(rows, [c for c in SCENARIOS
                                                                  if any(r["controller"] == c for r in rows)]))
        print(f"wrote {args.replot.with_suffix('.png')} and {args.replot.with_suffix('.md')}")
        return
    designs = [ms / 1000.0 for ms in args.design]
    seeds = list(range(1, args.seeds + 1)) or [None]
    cases = [(c, ms / 1000.0, None, k, args.jacobi) for c in args.controllers for ms in args.latencies_ms
             for k in seeds]
    cases += [("bare", ms / 1000.0, d, None, args.jacobi) for d in designs for ms in args.latencies_ms]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(trial, *zip(*cases)))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    margins = {c: margin(rows, c) for c in args.controllers}
    by_design = {f"{1000 * d:g} ms": margin(rows, "bare", d) for d in designs}
    over_seeds = {c: margins_over_seeds(rows, c, seeds) for c in args.controllers} if args.seeds else {}
    args.out.with_suffix(".json").write_text(json.dumps(
        {"rows": rows, "delay_margin_s": margins, "delay_margin_over_seeds_s": over_seeds,
         "adaptive_delay_margin_by_design_s": by_design}, indent=1))
    plot(rows, designs, args.out.with_suffix(".png"), args.jacobi)
    args.out.with_suffix(".md").write_text(markdown(rows, args.controllers))
    print(f"{'controller':10s} {'design':>7s} {'latency':>8s} {'seed':>4s} {'heave':>9s} {'pitch':>8s} {'RMS':>8s} "
          f"{'worst':>8s} {'thrust':>7s}  supervisor")
    for r in rows:
        f = lambda v, k: f"{k * v:.2f}" if isinstance(v, float) else "-"
        design = "-" if r["design_s"] is None else f"{1000 * r['design_s']:.0f}ms"
        print(f"{r['controller']:10s} {design:>7s} {1000 * r['latency_s']:6.0f}ms {r['seed'] or '-'!s:>4s} {f(r['max_heave_error_m'], 100):>7s}cm "
              f"{f(r['max_pitch_error_deg'], 1):>7s}° {f(r['rms_position_error_moving_m'], 100):>6s}cm "
              f"{f(r['worst_pitch_error_deg'], 1):>7s}° {f(r['peak_thrust_fraction'], 100):>6s}%"
              f"  {'first trip ' + '{:.2f} s ({})'.format(*_first(r)) if r['left_first_stage'] else '-'}"
              f"{'' if r['held'] else '  NOT HELD'}")
    for c in args.controllers:
        held = [r["held"] for r in rows if r["controller"] == c and r["design_s"] is None]
        print(f"{c}: held (heave <= {100 * HELD_HEAVE_M:g} cm after 20 s, no pitch-over, every thruster below "
              f"{100 * HELD_THRUST:g} % of its limit) in {sum(held)} of {len(held)}")
    if {"adaptive", "PID"} <= set(args.controllers):
        for t in args.latencies_ms:
            med = {c: statistics.median(100 * r["max_heave_error_m"] if r["max_heave_error_m"] is not None
                                        else CEILING_CM for r in rows if r["controller"] == c
                                        and r["design_s"] is None and r["latency_s"] == t / 1000.0)
                   for c in ("adaptive", "PID")}
            pid_held = all(r["held"] for r in rows if r["controller"] == "PID" and r["latency_s"] == t / 1000.0)
            print(f"{t:5.0f} ms: median heave adaptive {med['adaptive']:.2f} cm, PID {med['PID']:.2f} cm, ratio "
                  f"{med['adaptive'] / med['PID']:.2f}" + ("" if pid_held else " (PID not held)"))
    for c, m in margins.items():
        print(f"delay margin of {c}: {'none' if m is None else f'{1000 * m:.0f} ms'}"
              + (" (every seed)" if args.seeds else ""))
    for c, m in over_seeds.items():
        seeds_text = ", ".join(f"{k}: {1000 * (v or 0):.0f}" for k, v in m["per_seed"].items())
        print(f"delay margin of {c} over {args.seeds} seeds: median {1000 * m['median']:.0f} ms, worst "
              f"{1000 * m['worst']:.0f} ms (per seed, ms: {seeds_text})")
    for d, m in by_design.items():
        print(f"delay margin of the adaptive controller designed for {d}: {'none' if m is None else f'{1000 * m:.0f} ms'}")
    print(f"wrote {args.out.with_suffix('.json')}, {args.out.with_suffix('.png')} and {args.out.with_suffix('.md')}")


if __name__ == "__main__":
    main()
