"""The mission's commands on the master's CLI (`python -m cosim plot`), registered as a
`uvms_cosim.commands` entry point (pyproject.toml), as the validation's are: the paper's figures, two
runs compared, the arm's animation (matplotlib is imported only when a command runs)."""
import sys
from pathlib import Path

import click

from cosim.errors import CosimError


@click.command()
@click.argument("results", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              help="Folder for the figures (PNG and SVG) or the animation (default: beside the CSV).")
@click.option("--animate", is_flag=True,
              help="Write an animation of the arm (approach, grasp, retreat) instead of the figures: MP4 with "
                   "ffmpeg on the PATH, else a GIF.")
@click.option("--fps", type=click.FloatRange(min=0.0, min_open=True), default=10.0, show_default=True,
              help="--animate: frames per simulated second; the video plays in real time.")
@click.option("--max-frames", type=click.IntRange(min=2), default=400, show_default=True,
              help="--animate: at most this many frames (fewer per simulated second if needed, said when so).")
@click.option("--progress/--no-progress", default=None, help="--animate: progress bar (default: on a terminal).")
@click.option("--start", type=float, help="--animate: first time [s] (default: 30 s before the first grasp).")
@click.option("--stop", type=float, help="--animate: last time [s] (default: 30 s after the first grasp).")
@click.option("--compare", "compare_with", type=click.Path(path_type=Path), metavar="A.csv",
              help="Overlay the pitch and heave (and their errors) of run A.csv and RESULTS, each labelled by its "
                   "controller (e.g. adaptive against PID): `plot --compare A.csv B.csv`.")
def plot(results, out_dir, animate, fps, max_frames, progress, start, stop, compare_with):
    """Write the paper's figures 2-6 (the path in its vertical plane and in 3D; with an arm unit's columns
    also its joints and wrench) as PNG and SVG from a results CSV; with --animate, an animation of the arm
    instead; with --compare A.csv, one figure overlaying two runs."""
    if compare_with is not None:
        if animate:
            raise CosimError("--compare and --animate are different outputs", hint="give one of them")
        from .figures import compare
        for path in compare(compare_with, results, out_dir):
            click.echo(f"  figure: {path}")
        return
    if animate:
        show = sys.stderr.isatty() if progress is None else progress
        from .arm_animation import animate as write_animation
        written = write_animation(results, out_dir, start=start, stop=stop, fps=fps, max_frames=max_frames,
                                 progress=show, plan_out=lambda plan: click.echo(f"  {plan.describe()}"))
        click.echo(f"  animation: {written}")
        return
    if start is not None or stop is not None:
        raise CosimError("--start and --stop choose the window of an animation", hint="add --animate")
    _plots(results, out_dir)


def _plots(results, out_dir):
    from .figures import plot as figures
    for path in figures(results, out_dir):
        click.echo(f"  figure: {path}")
