"""Command line: `python -m cosim build | run | check | info | sweep ...` (click: subcommands, help, typed options)."""
import logging
import os
import sys
import traceback
from pathlib import Path

import click

from .algorithm import algorithm_names
from .build import DEFAULT_OUT, build_all
from .catalog import CATALOG
from .dcp.commands import serve as dcp_serve
from .errors import CosimError, Interrupted
from .pacing import OVERRUN_POLICIES
from .paths import PROJECT

DOCS = PROJECT and PROJECT / "docs"


class _Group(click.Group):
    """Turns every error into one clear message and a non-zero exit; --debug shows the traceback."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
            raise
        except (KeyboardInterrupt, Interrupted) as exc:    # Ctrl-C: one line, no traceback
            click.echo(f"interrupted{' ' + exc.message if isinstance(exc, Interrupted) else ''}", err=True)
            ctx.exit(130)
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
@click.version_option(package_name="uvms-cosim", prog_name="uvms-cosim")
@click.pass_context
def main(ctx, debug):
    """Co-simulation of an adaptive-controlled underwater vehicle with manipulator (FMI 2.0)."""
    ctx.obj = {"debug": debug}
    _show_progress_lines()


class _EchoHandler(logging.Handler):
    """Log lines to whatever stderr is when they come (click's, under a test's CliRunner too)."""

    def emit(self, record):
        click.echo(self.format(record), err=True)


def _show_progress_lines():
    """The FMU builds' and the first compile's lines (loggers cosim.build, uvms.compile) on stderr."""
    for name in ("cosim.build", "uvms.compile"):
        logger = logging.getLogger(name)
        if not any(isinstance(h, _EchoHandler) for h in logger.handlers):
            logger.addHandler(_EchoHandler())
            logger.setLevel(logging.INFO)
            logger.propagate = False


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
              help="CSV file to write (default: the scenario's output.file, else results/<file "
                   "name>[__<overrides>].csv in the project, or beside a scenario outside it).")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Set a value as if the scenario file held it, e.g. controller.K_p[1]=1.5, "
                   "vehicle.V_c_E=0.2, events[vehicle.payload_mass].value=2.25 (repeatable).")
@click.option("--stop", type=float, help="Stop time, s (the same as --set stop=T).")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Where the project's FMUs are built and found.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: on a terminal).")
@click.option("--plot", "make_plots", is_flag=True, help="Also write the paper's figures (see `plot`).")
@click.option("--real-time", is_flag=True, help="Pace the run to the wall clock (hardware in the loop).")
@click.option("--overrun", type=click.Choice(OVERRUN_POLICIES),
              help="With --real-time: a step that misses its deadline is counted (continue, the default) "
                   "or ends the run (stop).")
def run(scenario, mode, output, overrides, stop, fmu_dir, progress, make_plots, real_time, overrun):
    """Run a scenario and write its results as CSV."""
    from . import analysis
    from .pacing import RealTime
    from .runner import run_system
    from .system import build_system

    loaded = _load_any(scenario, overrides, stop)
    paced = real_time or loaded.spec.real_time.paced
    if overrun and not paced:
        raise CosimError("--overrun applies to a --real-time run", hint="add --real-time, or drop --overrun")
    system = build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    for warning in system.warnings + analysis.warnings(system):
        click.echo(f"warning: {warning}", err=True)
    output = output or loaded.default_output()
    for warning in _overwriting(output, loaded):
        click.echo(f"warning: {warning}", err=True)
    show = sys.stderr.isatty() if progress is None else progress
    pacing = paced and RealTime(overrun or loaded.spec.real_time.overrun)
    result = run_system(system, output, analyses=analysis.observers(system), progress=show, real_time=pacing)
    _summary(loaded, system, result)
    if make_plots and result.complete:
        for path in analysis.plot(result.output):
            click.echo(f"  figure: {path}")
    if not result.complete:
        _stopped(loaded, result)


def _stopped(scenario, result):
    """The error of a run that did not complete: Ctrl-C in one line, else at the scenario key the failing
    unit names, if any."""
    from .diagnose import locate, unit_message
    from .units import UnitError

    error = result.error
    earlier = result.summary.get("earlier_complete_result")
    earlier = f"; {earlier}, the complete result of an earlier run, is kept as it was" if earlier else ""
    if isinstance(error, KeyboardInterrupt):
        raise Interrupted(f"at t = {result.simulated:g} s; results so far in {result.output} (marked incomplete)"
                          + earlier)
    kept = f"the results recorded so far are in {result.output} (marked incomplete){earlier}"
    located = locate(scenario, error)
    if located is not None:
        raise CosimError(f"the run stopped at t = {result.simulated:g} s: {located.message}", where=located.where,
                         hint=f"{located.hint}; {kept}")
    message = unit_message(error) if isinstance(error, UnitError) else getattr(error, "message", None)
    detail = (f"{error.where}: {message}" if isinstance(error, CosimError) and error.where else
              message if isinstance(error, CosimError) else f"{type(error).__name__}: {error}")
    raise CosimError(f"the run stopped at t = {result.simulated:g} s: {detail}", hint=kept)


def _summary(scenario, system, result):
    mode = ", ".join(sorted({u.adapter for u in system.units.values()}))
    click.echo(f"{scenario.name}: {result.simulated:g} s simulated in {result.wall:.2f} s wall time "
               f"(real-time factor {result.real_time_factor:.1f}; {system.scheme}, "
               f"step {scenario.spec.step:g} s; {mode})")
    click.echo(f"  results: {result.output} ({len(result.rows)} rows x {len(result.columns)} columns)")
    busy = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in result.unit_time.items())
    if busy:
        click.echo(f"  time in doStep: {busy}")
    from .analysis import describe
    from .observers.links import describe_links
    from .observers.real_time import describe as describe_pacing
    from .connections import unit_notes
    for line in (system.notes + unit_notes(system.connections) + describe_pacing(result.summary)
                 + describe_links(result.summary) + describe(result)):
        click.echo(f"  {line}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--in-process", "mode", flag_value="in-process")
@click.option("--fmu", "mode", flag_value="fmu")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="As `run --set`.")
@click.option("--stop", type=float, help="As `run --stop`.")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT)
def check(scenario, mode, overrides, stop, fmu_dir):
    """Check a scenario against its units without running it."""
    from .analysis import warnings
    from .diagnose import initialise
    from .connections import unit_notes
    from .system import build_system

    loaded = _load_any(scenario, overrides, stop)
    system = build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    for warning in system.warnings + warnings(system):
        click.echo(f"warning: {warning}", err=True)
    devices = [name for name, unit in system.units.items() if unit.adapter == "DcpUnit"]
    if devices:                  # a device is not started for a check: its initialisation is the run's
        for unit in system.units.values():
            unit.terminate()
    else:
        initialise(system)
    click.echo(f"{scenario}: {len(system.units)} units, {len(system.connections)} connections, "
               f"{len(system.events)} events, {len(system.record)} recorded variables: OK"
               + (f" (not initialised: the DCP slave(s) {', '.join(devices)} are not contacted)" if devices
                  else " (initialised)"))
    for line in system.notes + unit_notes(system.connections):
        click.echo(f"  {line}")


@main.command()
@click.argument("scenario", type=click.Path(path_type=Path))
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="As `run --set`.")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT)
def trim(scenario, overrides, fmu_dir):
    """The static equilibrium (roll, pitch, net heave force) of a scenario's vehicle and arm in the start pose."""
    from .system import build_system
    from .trim import solve

    loaded = _load_any(scenario, overrides, None)
    system = build_system(loaded, mode="in-process", fmu_dir=fmu_dir)
    try:
        result = solve(loaded, system.units, system.start_values, system.connections)
    finally:
        for unit in system.units.values():
            unit.terminate()
    for line in result.lines():
        click.echo(line)


@main.command()
@click.argument("unit")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT)
@click.option("--parameters", "list_parameters", is_flag=True, help="List every parameter (default: their names).")
@click.option("--data", "data", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="A data file of the unit (as a scenario's `data:`): its values as the parameters' starts; "
                   "for a vehicle, its parts lumped.")
def info(unit, fmu_dir, list_parameters, data):
    """List the variables of a built-in unit or of an FMU file: inputs and outputs, then parameters; for a
    vehicle (or a vehicle data file, FILE.yaml) also its parts and their lumped mass, centres and inertia."""
    import difflib

    from .build import build_unit
    from .interfaces import name_patterns
    from .units import read_fmu_variables

    if Path(unit).suffix.lower() in (".yaml", ".yml") and Path(unit).is_file():     # a vehicle data file
        unit, data = "vehicle_no_arm", Path(unit)
    starts = {}
    if data is not None:
        if unit not in CATALOG:
            raise CosimError("--data takes a built-in unit", hint=f"the units are: {', '.join(CATALOG)}")
        try:
            starts = CATALOG[unit].load_data(data)
        except LookupError as exc:
            raise CosimError(str(exc).strip("'\"")) from None
        except ValueError as exc:
            raise CosimError(getattr(exc, "message", str(exc)), where=getattr(exc, "where", str(data))) from None
    if unit not in CATALOG and not Path(unit).exists() and Path(unit).suffix.lower() != ".fmu":
        close = difflib.get_close_matches(unit, CATALOG, n=3)
        raise CosimError(f"unknown unit {unit!r}", hint=(f"did you mean {' or '.join(close)}? " if close else "")
                         + f"the units are: {', '.join(CATALOG)}; or give an .fmu file")
    path = build_unit(unit, fmu_dir).path if unit in CATALOG else Path(unit)
    md, variables = read_fmu_variables(path)
    click.echo(f"{md.modelName} ({path}): {md.description or ''}")
    parameters = [var for var in variables.values() if var.causality == "parameter"]
    shown = [var for var in variables.values() if var.causality != "parameter"] + (
        parameters if list_parameters else [])
    for var in sorted(shown, key=lambda v: ("input", "output", "parameter").index(v.causality)
                      if v.causality in ("input", "output", "parameter") else 3):
        start = "" if var.start is None else f" = {starts.get(var.name, var.start)}"
        span = ("" if (var.min, var.max) == (None, None) else f" >= {var.min:g}" if var.max is None else
                f" <= {var.max:g}" if var.min is None else f" in [{var.min:g}, {var.max:g}]")
        click.echo(f"  {var.causality:10s} {var.name:14s} [{var.physical_unit or '-'}]{start}{span}  {var.description}")
    if parameters and not list_parameters:
        click.echo(f"  {len(parameters)} parameters (--parameters lists them): "
                   + ", ".join(name_patterns(var.name for var in parameters)))
    if unit in CATALOG and CATALOG[unit].data_loader == "fmus.vehicle.parts:load_parameters":
        from fmus.vehicle.parts import describe
        for line in describe(data or CATALOG[unit].default_data):
            click.echo(line)


@main.command()
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=DOCS and DOCS / "interfaces.md",
              show_default=True, help="The interfaces document (default: the project's).")
@click.option("--controller-doc", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              default=DOCS and DOCS / "controller.md", show_default=True,
              help="The file whose generated section (the controllers' parameters) is rewritten.")
def interfaces(out, controller_doc):
    """Regenerate docs/interfaces.md and the controllers' parameter table of docs/controller.md from the
    units' declarations."""
    from .interfaces import render, with_parameters

    if out is None or controller_doc is None:
        raise CosimError("this copy of the package has no docs folder (it is installed, not a source tree)",
                         hint="give --out FILE and --controller-doc FILE")
    out.write_text(render())
    click.echo(f"wrote {out}")
    controller_doc.write_text(with_parameters(controller_doc.read_text()))
    click.echo(f"wrote the parameter table of {controller_doc}")


@main.command("host-env")
def host_env():
    """Print the shell lines a non-Python FMI host needs for pythonfmu FMUs without our shim (ours need none)."""
    from .host_env import export_lines

    for line in export_lines():
        click.echo(line)


main.add_command(dcp_serve, "serve")         # cosim/dcp/commands.py: a unit as a DCP 1.0 slave


# -- SSP 1.0 archives (cosim/ssp/, docs/ssp.md) ----------------------------------------------------

def _load_ssp(path):
    """`run` and `check` take an .ssp archive in place of a scenario file."""
    from .ssp import load as load_ssp
    return load_ssp(path)


def _load_any(path, overrides, stop):
    """The scenario file or SSP archive at `path` with the command line's --set and --stop."""
    from .scenario import load

    overrides = list(overrides) + ([] if stop is None else [f"stop={stop:.15g}"])
    if path.suffix.lower() != ".ssp":
        return load(path, overrides)
    if overrides:
        raise CosimError("--set and --stop apply to a scenario file, not to an SSP archive",
                         where=str(path), hint="use import-ssp --stop, or export the SSP as a scenario")
    return _load_ssp(path)


def _overwriting(output, scenario):
    """A warning when `output` holds the results of another scenario file (its sidecar says which)."""
    import json

    sidecar = Path(output).with_suffix(".meta.json")
    try:
        other = json.loads(sidecar.read_text()).get("scenario")
    except (OSError, ValueError, AttributeError):
        return []
    if other and Path(other).resolve() != Path(scenario.path).resolve():
        return [f"{output} holds the results of {other}; this run of {scenario.path} overwrites them "
                "(give -o FILE to keep both)"]
    return []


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
    from . import analysis
    from . import ssp as ssp_io
    from .runner import run_system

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
    output = output or loaded.default_output()
    show = sys.stderr.isatty() if progress is None else progress
    result = run_system(system, output, analyses=analysis.observers(system), progress=show)
    _summary(loaded, system, result)
    if not result.complete:
        _stopped(loaded, result)


# -- sweeps (cosim/sweep/, docs/sweeps.md) ----------------------------------------------------------

@main.command()
@click.argument("sweep_file", type=click.Path(path_type=Path))
@click.option("--scheduler", metavar="ADDRESS",
              help="A running Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local cluster).")
@click.option("--workers", type=click.IntRange(min=1), help="Local worker processes (default: one per core).")
@click.option("--dashboard", metavar="ADDRESS", help="Serve the local cluster's Dask dashboard here, e.g. :8787 "
              "(default: none; it costs about 0.7 s of start).")
@click.option("--series", is_flag=True, default=None, help="Also save every case's time series (CSV).")
@click.option("--retry-failed", is_flag=True, help="Run the failed cases of an earlier run again.")
@click.option("--check", "check_only", is_flag=True, help="Check every case and list them; run nothing.")
@click.option("--cold", is_flag=True, help="Run the project's units as FMUs loaded afresh for every case "
              "(the default keeps them in each worker's process, from case to case, unless the base scenario "
              "says `mode: fmu`).")
@click.option("--fmu-dir", type=click.Path(file_okay=False, path_type=Path), default=DEFAULT_OUT,
              show_default=True, help="Where the project's FMUs are built and found.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: on a terminal).")
def sweep(sweep_file, scheduler, workers, dashboard, series, retry_failed, check_only, cold, fmu_dir, progress):
    """Run a sweep or Monte Carlo file: every case on Dask, one table row each (resumes where it stopped)."""
    from .sweep import check_sweep, run_sweep

    show = sys.stderr.isatty() if progress is None else progress
    if check_only:
        cases, warnings = check_sweep(sweep_file, fmu_dir, progress=show, cold=cold)
        for warning in warnings:
            click.echo(f"warning: {warning}", err=True)
        for case in cases:
            click.echo(f"  case {case.index:4d}  {case.path.name[:12]}  "
                       + ", ".join(f"{k} = {v}" for k, v in case.params.items()))
        click.echo(f"{sweep_file}: {len(cases)} cases, every one checked: OK")
        return
    run_sweep(sweep_file, scheduler=scheduler, workers=workers, fmu_dir=fmu_dir, series=series,
              retry_failed=retry_failed, progress=show, echo=click.echo, dashboard=dashboard, cold=cold)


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


def _registered_commands():
    """Commands of the packages built on the master, registered as `uvms_cosim.commands` entry points
    (pyproject.toml: the mission's `plot`, the validation's `validate` and `identify`): the master imports
    none of them."""
    from importlib.metadata import entry_points

    for point in entry_points(group="uvms_cosim.commands"):
        if point.name not in main.commands:
            try:
                command = point.load()
            except ImportError as exc:            # the CLI still works; the command says what is wrong
                command = _unloadable(point, exc)
            main.add_command(command, point.name)


def _unloadable(point, exc):
    """A command whose package cannot be imported: running it says so, the other commands work."""
    def fail(args):
        raise CosimError(f"the command {point.name!r} ({point.value}) cannot be loaded: {exc}",
                         hint="install the project with its dependencies (README, Set-up)")
    return click.Command(point.name, callback=fail, params=[click.Argument(["args"], nargs=-1)],
                         help=f"(cannot be loaded: {exc})", context_settings={"ignore_unknown_options": True})


_registered_commands()
