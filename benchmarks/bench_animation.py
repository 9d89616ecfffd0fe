"""Benchmark: the cost of one frame of `plot --animate` (mission/arm_scene.py, mission/arm_animation.py),
reported as ratios against baselines measured in the same run, not asserted.

Run on demand: `python benchmarks/bench_animation.py [RESULTS.csv] [--frames 60]` (default: the arm mission's
results, `python -m cosim run scenarios/sampling_1kg_arm.yaml` writes them). Over `--frames` frames of the
window around the grasp:

  render   ArmScene.render (the static parts drawn once, the 3D view and what moves drawn per frame)
           against a full redraw of the same figure per frame (what matplotlib's writers' grab_frame does)
  encode   a frame to the GIF's palette image with the one palette made from three frames, against
           Pillow's adaptive palette per frame (what PillowWriter does)
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.observers.recorder import read_results  # noqa: E402
from fmus.manipulator.data import ArmData  # noqa: E402
from mission import arm_run  # noqa: E402
from mission.arm_animation import frame_times, window  # noqa: E402
from mission.arm_scene import ArmScene  # noqa: E402


def per_frame(work, items):
    start = time.perf_counter()
    for item in items:
        work(item)
    return (time.perf_counter() - start) / len(items)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="?", type=Path, default=ROOT / "results" / "sampling_1kg_arm.csv")
    parser.add_argument("--frames", type=int, default=60)
    args = parser.parse_args()
    if not args.results.is_file():
        sys.exit(f"{args.results} not found: run `python -m cosim run scenarios/sampling_1kg_arm.yaml` first")
    from PIL import Image

    header, data, _ = read_results(args.results)
    run = arm_run.ArmRun(header, data, args.results.stem)
    lo, hi = window(run)
    plan = frame_times(lo, hi, args.frames / (hi - lo), max_frames=args.frames)
    rows = [run.row(t) for t in plan.times]
    scene = ArmScene(run, ArmData.from_yaml(), lo, hi)
    scene.render(rows[0])                                   # the background, once

    def full(k):
        scene.ax.set_visible(True)
        for artist in scene._moving:
            artist.set_animated(False)
        scene._update(k, "")
        scene.fig.canvas.draw()
        return np.asarray(scene.fig.canvas.buffer_rgba())[:, :, :3].copy()

    blitted = per_frame(scene.render, rows)
    frames = [scene.render(k) for k in rows[:10]]
    redrawn = per_frame(full, rows)
    palette = Image.fromarray(np.vstack([frames[0], frames[5], frames[-1]])).quantize(
        256, method=Image.Quantize.MEDIANCUT)
    fixed = per_frame(lambda f: Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE), frames)
    adaptive = per_frame(lambda f: Image.fromarray(f).quantize(256), frames)
    scene.close()
    print(f"{args.results.name}: {len(rows)} frames of {frames[0].shape[1]} x {frames[0].shape[0]} px")
    print(f"  render  {1e3 * blitted:7.1f} ms per frame; full redraw {1e3 * redrawn:7.1f} ms: "
          f"{redrawn / blitted:.2f} x faster")
    print(f"  encode  {1e3 * fixed:7.1f} ms per frame; adaptive palette {1e3 * adaptive:7.1f} ms: "
          f"{adaptive / fixed:.2f} x faster")
    print(f"  frame   {1e3 * (blitted + fixed):7.1f} ms against {1e3 * (redrawn + adaptive):7.1f} ms: "
          f"{(redrawn + adaptive) / (blitted + fixed):.2f} x faster")


if __name__ == "__main__":
    main()
