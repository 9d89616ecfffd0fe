"""Command line: `python -m cosim build | run | check | info | sweep ...` (click: subcommands, help, typed options)."""
import os
import sys
import traceback
from pathlib import Path

import click

from .algorithm import algorithm_names
from .build import DEFAULT_OUT, build_all
from .catalog import CATALOG
from .dcp.commands import serve as dcp_serve
from .errors import CosimError
from .pacing import OVERRUN_POLICIES


class _Group(click.Group):
    """Turns every error into one clear message and a non-zero exit; --debug shows the traceback."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except BrokenPipeError:         # the reader of our output left (`| head`): nothing more to say
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            ctx.exit(1)
        except CosimError as exc:
            if ctx.obj and ctx.obj.get("debug"):
                traceback.print_exc()
            click.echo(f"error: {exc}", err=True)
            ctx.exit(2)
        except Exception as exc:  # anything unforeseen still reaches the user as one message
            if ctx.obj and ctx.obj.get("debug"):
                traceback.print_exc()
            click.echo(f"internal error: {type(exc).__name__}: {exc}\n"
                       "  hint: run again with --debug for the traceback and report it", err=True)
            ctx.exit(3)


@click.group(cls=_Group)
@click.option("--debug", is_flag=True, help="Show Python tracebacks of errors.")
@click.pass_context
def main(ctx, debug):
    """Co-simulation of an adaptive-controlled underwater vehicle with manipulator (FMI 2.0)."""
    ctx.obj = {"debug": debug}


@main.command()
@click.argument("units", nargs=-1)
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Folder of the built FMUs.")
@click.option("--force", is_flag=True, help="Rebuild even if the sources did not change.")
def build(units, out_dir, force):
    """Build the project's units into FMUs (only those whose sources changed)."""
    unknown = [u for u in units if u not in CATALOG]
    if unknown:
        raise CosimError(f"unknown unit(s) {', '.join(unknown)}", hint=f"the units are: {', '.join(CATALOG)}")
    for result in build_all(out_dir, list(units) or None, force):
        state = "built" if result.rebuilt else "up to date"
        click.echo(f"{result.name:12s} {state:10s} {result.path}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--in-process", "mode", flag_value="in-process", help="Run our units in this process.")
@click.option("--fmu", "mode", flag_value="fmu", help="Run our units as FMUs (the scenario's default).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="CSV file to write (default: the scenario's output.file or results/<name>.csv).")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Where the project's FMUs are built and found.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: on a terminal).")
@click.option("--plot", "make_plots", is_flag=True, help="Also write the paper's figures (see `plot`).")
@click.option("--real-time", is_flag=True, help="Pace the run to the wall clock (hardware in the loop).")
@click.option("--overrun", type=click.Choice(OVERRUN_POLICIES),
              help="With --real-time: a step that misses its deadline is counted (continue, the default) "
                   "or ends the run (stop).")
def run(scenario, mode, output, fmu_dir, progress, make_plots, real_time, overrun):
    """Run a scenario and write its results as CSV."""
    from mission import run_mission

    from .pacing import RealTime
    from .scenario import load
    from .system import build_system

    loaded = _load_ssp(scenario) if scenario.suffix.lower() == ".ssp" else load(scenario)
    paced = real_time or loaded.spec.real_time.paced
    if overrun and not paced:
        raise CosimError("--overrun applies to a --real-time run", hint="add --real-time, or drop --overrun")
    system = build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    for warning in system.warnings:
        click.echo(f"warning: {warning}", err=True)
    output = output or Path(loaded.spec.output.file or Path("results") / f"{loaded.name}.csv")
    show = sys.stderr.isatty() if progress is None else progress
    pacing = paced and RealTime(overrun or loaded.spec.real_time.overrun)
    result = run_mission(system, output, progress=show, real_time=pacing)
    _summary(loaded, system, result)
    if make_plots and result.complete:
        _plots(result.output, None)
    if not result.complete:
        if isinstance(result.error, KeyboardInterrupt):
            raise CosimError("interrupted", hint=f"the results up to t = {result.simulated:g} s are in "
                                                 f"{result.output}")
        error = result.error
        detail = f"{error.where}: {error.message}" if isinstance(error, CosimError) and error.where else (
            error.message if isinstance(error, CosimError) else f"{type(error).__name__}: {error}")
        raise CosimError(f"the run stopped at t = {result.simulated:g} s: {detail}",
                         hint=f"the results recorded so far are in {result.output} (marked incomplete)")


def _summary(scenario, system, result):
    mode = ", ".join(sorted({u.adapter for u in system.units.values()}))
    click.echo(f"{scenario.name}: {result.simulated:g} s simulated in {result.wall:.2f} s wall time "
               f"(real-time factor {result.real_time_factor:.1f}; {system.scheme}, "
               f"step {scenario.spec.step:g} s; {mode})")
    click.echo(f"  results: {result.output} ({len(result.rows)} rows x {len(result.columns)} columns)")
    busy = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in result.unit_time.items())
    click.echo(f"  time in doStep: {busy}")
    from mission.metrics import describe
    from .observer import describe_links
    from .pacing import describe as describe_pacing
    for line in describe_pacing(result.summary) + describe_links(result.summary) + describe(result.metrics):
        click.echo(f"  {line}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--in-process", "mode", flag_value="in-process")
@click.option("--fmu", "mode", flag_value="fmu")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT)
def check(scenario, mode, fmu_dir):
    """Check a scenario against its units without running it."""
    from .scenario import load
    from .system import build_system

    loaded = _load_ssp(scenario) if scenario.suffix.lower() == ".ssp" else load(scenario)
    system = build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    for warning in system.warnings:
        click.echo(f"warning: {warning}", err=True)
    for unit in system.units.values():
        unit.terminate()
    click.echo(f"{scenario}: {len(system.units)} units, {len(system.connections)} connections, "
               f"{len(system.events)} events, {len(system.record)} recorded variables: OK")


@main.command()
@click.argument("unit")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT)
def info(unit, fmu_dir):
    """List the variables of a built-in unit or of an FMU file."""
    from .build import build_unit
    from .units import read_fmu_variables

    path = build_unit(unit, fmu_dir).path if unit in CATALOG else Path(unit)
    md, variables = read_fmu_variables(path)
    click.echo(f"{md.modelName} ({path}): {md.description or ''}")
    for var in variables.values():
        start = "" if var.start is None else f" = {var.start}"
        span = ("" if (var.min, var.max) == (None, None) else f" >= {var.min:g}" if var.max is None else
                f" <= {var.max:g}" if var.min is None else f" in [{var.min:g}, {var.max:g}]")
        click.echo(f"  {var.causality:10s} {var.name:14s} [{var.physical_unit or '-'}]{start}{span}  {var.description}")


@main.command()
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=Path("docs/interfaces.md"),
              show_default=True)
def interfaces(out):
    """Regenerate docs/interfaces.md from the units' declarations."""
    from .interfaces import render

    out.write_text(render())
    click.echo(f"wrote {out}")


@main.command("host-env")
def host_env():
    """Print the shell lines a non-Python FMI host (e.g. OMSimulator's command line) needs for our FMUs."""
    from .host_env import export_lines

    for line in export_lines():
        click.echo(line)


@main.command()
@click.argument("results", type=click.Path(path_type=Path))
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              help="Folder for the PNGs or the animation (default: beside the CSV).")
@click.option("--animate", is_flag=True,
              help="Write an animation of the arm (approach, grasp, retreat) instead of the figures: MP4 with "
                   "ffmpeg on the PATH, else a GIF.")
@click.option("--fps", type=click.FloatRange(min=0.0, min_open=True), default=10.0, show_default=True,
              help="--animate: frames per simulated second (and played per second; at most 400 frames).")
@click.option("--start", type=float, help="--animate: first time [s] (default: 30 s before the first grasp).")
@click.option("--stop", type=float, help="--animate: last time [s] (default: 30 s after the first grasp).")
def plot(results, out_dir, animate, fps, start, stop):
    """Write the paper's figures 3-6 (and, with an arm unit's columns, its joints and wrench and the flight
    path in 3D) as PNG from a results CSV; with --animate, an animation of the arm instead."""
    if animate:
        from mission.arm_animation import animate as make_animation
        click.echo(f"  animation: {make_animation(results, out_dir, start=start, stop=stop, fps=fps)}")
        return
    if start is not None or stop is not None:
        raise CosimError("--start and --stop choose the window of an animation", hint="add --animate")
    _plots(results, out_dir)


def _plots(results, out_dir):
    from mission.figures import plot as make

    for path in make(results, out_dir):
        click.echo(f"  figure: {path}")


main.add_command(dcp_serve, "serve")         # cosim/dcp/commands.py: a unit as a DCP 1.0 slave


# -- SSP 1.0 archives (cosim/ssp/, docs/ssp.md) ----------------------------------------------------

def _load_ssp(path):
    """`run` and `check` take an .ssp archive in place of a scenario file."""
    from .ssp import load as load_ssp
    return load_ssp(path)


@main.command("export-ssp")
@click.argument("scenario", type=click.Path(path_type=Path))
@click.argument("out", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Where the project's FMUs are built and found.")
@click.option("--events-json", type=click.Path(dir_okay=False, path_type=Path),
              help="OSP scenario file for the events (default: OUT's name with .scenario.json).")
def export_ssp(scenario, out, fmu_dir, events_json):
    """Write a scenario as an SSP 1.0 archive; its events as an OSP scenario file beside it."""
    from .ssp import export

    report = export(scenario, out, fmu_dir=fmu_dir, scenario_json=events_json)
    for line in report.lines():
        click.echo(line)


@main.command("import-ssp")
@click.argument("ssp", type=click.Path(path_type=Path))
@click.option("--step", type=float, help="Communication step, s (default: the SSP's annotation).")
@click.option("--stop", type=float, help="Stop time, s (default: the SSP's DefaultExperiment).")
@click.option("--events", type=click.Path(dir_okay=False, path_type=Path),
              help="OSP scenario file of events (default: SSP's name with .scenario.json, else ours inside).")
@click.option("--no-events", is_flag=True, help="Run without events.")
@click.option("--algorithm", type=click.Choice(algorithm_names()),
              help="Exchange scheme (default: the uvms-cosim annotation's, else jacobi).")
@click.option("--order", help="Gauss-Seidel order, comma-separated component names.")
@click.option("--extract-to", type=click.Path(file_okay=False, path_type=Path),
              help="Folder for the archive's contents (default: build/ssp/<name>-<hash>).")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="CSV file to write (default: results/<name>.ssp.csv).")
@click.option("--check", "check_only", is_flag=True, help="Check the system without running it.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: on a terminal).")
def import_ssp(ssp, step, stop, events, no_events, algorithm, order, extract_to, output, check_only, progress):
    """Run an SSP (an .ssp archive, its folder or a .ssd) from any tool in this master."""
    from mission import run_mission

    from . import ssp as ssp_io

    if events and no_events:
        raise CosimError("give either --events FILE or --no-events")
    loaded = ssp_io.load(ssp, step=step, stop=stop, events=None if no_events else (events or "auto"),
                         algorithm=algorithm, order=order.split(",") if order else None,
                         extract_to=extract_to, transformations="apply")
    for note in loaded.notes:
        click.echo(note if note.startswith("warning") else f"{ssp}: {note}", err=note.startswith("warning"))
    system = ssp_io.build_system(loaded)
    for key, (factor, offset) in loaded.transformations.items():
        click.echo(f"{ssp}: input {'.'.join(key)} takes the SSP's LinearTransformation factor {factor!r}, "
                   f"offset {offset!r} (not the units' conversion)")
    for warning in system.warnings:
        click.echo(f"warning: {warning}", err=True)
    if check_only:
        for unit in system.units.values():
            unit.terminate()
        click.echo(f"{ssp}: {len(system.units)} units, {len(system.connections)} connections, "
                   f"{len(system.events)} events, {len(system.record)} recorded variables: OK")
        return
    output = output or Path(loaded.spec.output.file)
    show = sys.stderr.isatty() if progress is None else progress
    result = run_mission(system, output, progress=show)
    _summary(loaded, system, result)
    if not result.complete:
        error = result.error
        detail = f"{error.where}: {error.message}" if isinstance(error, CosimError) and error.where else (
            error.message if isinstance(error, CosimError) else f"{type(error).__name__}: {error}")
        raise CosimError(f"the run stopped at t = {result.simulated:g} s: {detail}",
                         hint=f"the results recorded so far are in {result.output} (marked incomplete)")


# -- sweeps (cosim/sweep/, docs/sweeps.md) ----------------------------------------------------------

@main.command()
@click.argument("sweep_file", type=click.Path(path_type=Path))
@click.option("--scheduler", metavar="ADDRESS",
              help="A running Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster).")
@click.option("--workers", type=click.IntRange(min=1), help="Local worker processes (default: one per core).")
@click.option("--series", is_flag=True, default=None, help="Also save every case's time series (CSV).")
@click.option("--retry-failed", is_flag=True, help="Run the failed cases of an earlier run again.")
@click.option("--check", "check_only", is_flag=True, help="Check every case and list them; run nothing.")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Where the project's FMUs are built and found.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: on a terminal).")
def sweep(sweep_file, scheduler, workers, series, retry_failed, check_only, fmu_dir, progress):
    """Run a sweep or Monte Carlo file: every case on Dask, one table row each (resumes where it stopped)."""
    from .sweep import check_sweep, run_sweep

    show = sys.stderr.isatty() if progress is None else progress
    if check_only:
        cases, warnings = check_sweep(sweep_file, fmu_dir, progress=show)
        for warning in warnings:
            click.echo(f"warning: {warning}", err=True)
        for case in cases:
            click.echo(f"  case {case.index:4d}  {case.path.name[:12]}  "
                       + ", ".join(f"{k} = {v}" for k, v in case.params.items()))
        click.echo(f"{sweep_file}: {len(cases)} cases, every one checked: OK")
        return
    run_sweep(sweep_file, scheduler=scheduler, workers=workers, fmu_dir=fmu_dir, series=series,
              retry_failed=retry_failed, progress=show, echo=click.echo)


@main.command("plot-sweep")
@click.argument("table", type=click.Path(path_type=Path))
@click.option("-m", "--metric", required=True, help="The metric column, e.g. pickups.0.peak_heave_deviation_m.")
@click.option("-x", "x", required=True, help="The parameter on the x axis.")
@click.option("--by", help="One line per value of this parameter.")
@click.option("-y", "y", help="A heat map over x and this parameter instead of lines.")
@click.option("--hline", type=float, help="A horizontal reference line (a target) at this value.")
@click.option("-o", "--out", type=click.Path(dir_okay=False, path_type=Path),
              help="PNG to write (default: METRIC_vs_X.png beside the table).")
def plot_sweep(table, metric, x, by, y, hline, out):
    """Draw a metric of a sweep table against one parameter (a line per value of a second) or as a heat map."""
    from .sweep import plot_table, read_table

    if by and y:
        raise CosimError("give --by (lines) or -y (a heat map), not both")
    loaded = read_table(table)
    folder = table if table.is_dir() else table.parent
    target = plot_table(loaded, metric, x, by=by, y=y, hline=hline, out=out or folder / f"{metric}_vs_{x}.png")
    click.echo(f"plot: {target}")
