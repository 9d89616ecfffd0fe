"""Tune the PID baseline's integral gain honestly on the 1 kg mission, K_p and K_v held at the
adaptive controller's values: sweep K_i = factor x (10, 10, 10, 1, 1, 1) and the anti-windup clamp,
run scenarios/sampling_1kg_pid.yaml in-process for each, and print the metrics the comparison uses.

Usage: python scripts/tune_pid.py [FACTOR ...] [--limits L ...] [--angular A ...]
"""
import argparse
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission import run_mission  # noqa: E402
from fmus.controller.gains import DEFAULT_K_I  # noqa: E402


def trial(factor, limit, angular):
    scenario = load(ROOT / "scenarios" / "sampling_1kg_pid.yaml")
    params = scenario.spec.units["controller"].parameters
    for i, k in enumerate(DEFAULT_K_I, start=1):
        params[f"K_i[{i}]"] = (factor if i <= 3 or angular is None else angular) * k
    params["integral_limit"] = limit
    with tempfile.TemporaryDirectory() as tmp:
        result = run_mission(build_system(scenario, mode="in-process"), Path(tmp) / "pid.csv")
    if not result.complete:
        return factor, limit, angular, None
    return factor, limit, angular, result.metrics


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("factors", nargs="*", type=float, default=[0.3, 1, 3, 10, 30])
    parser.add_argument("--limits", nargs="*", type=float, default=[2.0, 20.0])
    parser.add_argument("--angular", nargs="*", type=float, default=[None],
                        help="separate factors for the angular rows 4-6 (default: the same factor)")
    args = parser.parse_args()
    jobs = [(f, lim, a) for f in args.factors for lim in args.limits for a in args.angular]
    with ProcessPoolExecutor(max_workers=2) as pool:
        for factor, limit, angular, m in pool.map(trial, *zip(*jobs)):
            label = f"K_i x {factor:5g} (angular x {angular if angular is not None else factor:g}), clamp {limit:5g}"
            if m is None:
                print(f"{label}: the run failed")
                continue
            pick = m["pickups"][0]
            print(f"{label}: RMS moving {100 * m['rms_position_error_moving_m']:.2f} cm, "
                  f"worst pitch after 20 s {m['max_pitch_error_after_commissioning_deg']:.2f} deg, "
                  f"max heave {100 * m['max_heave_error_m']:.2f} cm, pick-up peak "
                  f"{100 * pick['peak_heave_deviation_m']:.2f} cm, saturated "
                  f"{m['thrusters.time_any_saturated_s']:.2f} s")


if __name__ == "__main__":
    main()
