"""The system of a scenario: its units, connections (cosim/connections.py), start values, events and
recorded variables, each checked against the units' own variable declarations (their modelDescription.xml).

Everything that does not fit is reported with the scenario line, the unit and the variable, and what
to do about it, including a value outside the range (min, max) a unit declares for the variable;
unconnected inputs that the scenario gives no value are reported as warnings with the start value
they will keep.
"""
import fnmatch
import importlib
from dataclasses import dataclass, field
from pathlib import Path

from . import dependencies
from .algorithm import ALGORITHMS
from .build import DEFAULT_OUT, build_unit
from .catalog import CATALOG
from .sensors import apply as apply_sensors
from .errors import CosimError
from .connections import connect, given_units
from .keypaths import matching
from .references import listing, lookup, suggest
from .units import FmuUnit, InProcessUnit

TICKS_PER_SECOND = 10**9   # integer time in nanoseconds, as libcosim does


@dataclass
class System:
    scenario: object
    units: dict
    connections: list
    events: list
    record: list                       # [(unit, Variable)]
    start_ticks: int
    stop_ticks: int
    step_ticks: int
    record_every: int
    order: list
    scheme: str
    start_values: dict = field(default_factory=dict)   # unit -> [(Variable, value)]
    warnings: list = field(default_factory=list)
    notes: list = field(default_factory=list)           # lines the run and `check` print (cosim/sensors.py)


def to_ticks(seconds):
    return round(seconds * TICKS_PER_SECOND)


def make_unit(scenario, name, spec, mode, fmu_dir):
    """The Unit object of one scenario unit: a built-in (as FMU or in-process), an FMU file or a DCP slave."""
    keys = ("units", name)
    if spec.builtin is not None:
        entry = CATALOG.get(spec.builtin)
        if entry is None:
            raise scenario.error(keys + ("builtin",), f"unknown built-in unit {spec.builtin!r}",
                                 hint=suggest(spec.builtin, CATALOG) or
                                 f"the built-in units are: {', '.join(CATALOG)}")
        if mode == "in-process":
            module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
            return InProcessUnit(name, getattr(module, entry.cls))
        return FmuUnit(name, build_unit(entry.name, fmu_dir).path)
    if spec.dcp is not None:
        return _dcp_unit(scenario, name, spec)
    if spec.replay is not None:
        from .replay import make_replay_unit
        return make_replay_unit(scenario, name, spec, mode, fmu_dir)
    path = Path(spec.fmu)
    if not path.is_absolute():
        path = scenario.folder / path
    try:
        return FmuUnit(name, path)
    except CosimError as exc:
        raise scenario.error(keys + ("fmu",), exc.message, hint=exc.hint) from None


def _dcp_unit(scenario, name, spec):
    """A DcpUnit of a scenario's `dcp:` unit (cosim/dcp/master.py), errors at the scenario's keys."""
    from .dcp.auth import load_key
    from .dcp.master import DcpUnit

    keys = ("units", name)
    folder = scenario.folder
    try:
        key_file = None if spec.key_file is None else folder / spec.key_file
        key = load_key(spec.key, key_file)
    except CosimError as exc:
        raise scenario.error(keys + ("key_file" if spec.key_file else "key",), exc.message, hint=exc.hint) from None
    try:
        return DcpUnit(name, folder / spec.dcp, scenario.spec.step, host=spec.host, port=spec.port,
                       mode=spec.mode or "nrt", key=key, hold_steps=spec.hold_steps or 0,
                       deadline_steps=spec.deadline_steps or 100, max_age_steps=spec.max_age_steps,
                       resolution=spec.resolution, timing=spec.timing or "continue",
                       reply_to=None if spec.reply_to is None else spec.reply_to.rsplit(":", 1))
    except CosimError as exc:
        detail = f"{exc.where}: {exc.message}" if exc.where else exc.message
        raise scenario.error(keys + ("dcp",), detail, hint=exc.hint) from None


def _coerce(scenario, keys, var, value):
    kinds = {"Real": (int, float), "Integer": (int,), "Boolean": (bool,), "String": (str,)}
    allowed = kinds.get(var.type, (int, float))
    if isinstance(value, bool) and var.type != "Boolean" or not isinstance(value, allowed):
        raise scenario.error(keys, f"{var.name} is a {var.type} variable; {value!r} does not fit",
                             hint=f"give a {var.type.lower()} value" +
                             (f" in {var.physical_unit}" if var.physical_unit else ""))
    return float(value) if var.type == "Real" else value


def _number(value):
    """A number as short as it prints exactly: '-1', '0.5', all digits where '%g' would round."""
    return f"{value:g}" if float(f"{value:g}") == value else repr(value)


def _check_range(scenario, keys, unit_name, var, value):
    """Refuse a number outside the range [min, max] the unit declares for `var` (inclusive, FMI 2.0;
    from its modelDescription.xml or our slave's declarations; a DCP slave refuses bad values itself)."""
    low, high = var.min, var.max
    below, above = low is not None and value < low, high is not None and value > high
    if not (below or above):
        return
    unit = f" {var.physical_unit}" if var.physical_unit else ""
    side = f"below its minimum {_number(low)}" if below else f"above its maximum {_number(high)}"
    span = (f"from {_number(low)} to {_number(high)}" if low is not None and high is not None else
            f">= {_number(low)}" if low is not None else f"<= {_number(high)}")
    raise scenario.error(keys, f"{unit_name}.{var.name} = {_number(value)}{unit} is {side}{unit}",
                         hint=f"give a value {span}{unit} (the range unit {unit_name!r} declares for "
                              f"{var.name})")


def _entries(scenario, section_keys, given, unit, causality):
    """(keys, variable name, value) of a unit's `parameters:` or `inputs:` (`given`).

    A name with '*' (the only special character) stands for every variable of `causality` it matches; a
    name given in full overrides it.
    """
    entries = {}
    for var_name, value in given.items():
        keys = section_keys + (var_name,)
        if "*" not in var_name:
            entries[var_name] = (keys, value)
            continue
        candidates = {n: var for n, var in unit.variables.items() if var.causality == causality}
        matches = matching(var_name, candidates)
        if not matches:
            raise scenario.error(keys, f"no {causality} of unit {unit.name!r} matches {var_name!r}",
                                 hint=listing(unit.name, candidates))
        entries.update((match, (keys, value)) for match in matches if match not in given)
    return [(keys, var_name, value) for var_name, (keys, value) in entries.items()]


def _place_overrides(scenario, units):
    """A `--set UNIT.NAME=VALUE` that went under `parameters:` but names an input of the unit moves under
    its `inputs:` (where it also overrides a pattern such as `F_c_*`)."""
    for keys in [k for k in scenario.overrides if len(k) == 4 and k[0] == "units" and k[2] == "parameters"]:
        name, var_name = keys[1], keys[3]
        var = units[name].variables.get(var_name) if name in units else None
        if var is not None and var.causality == "input":
            spec = scenario.spec.units[name]
            spec.inputs[var_name] = spec.parameters.pop(var_name)
            scenario.overrides[("units", name, "inputs", var_name)] = scenario.overrides.pop(keys)


def _start_values(scenario, units):
    values = {}
    for name, spec in scenario.spec.units.items():
        unit = units[name]
        rows = []
        for section, causalities in (("parameters", ("parameter",)), ("inputs", ("input",))):
            for keys, var_name, value in _entries(scenario, ("units", name, section), getattr(spec, section),
                                                  unit, causalities[0]):
                var = unit.variables.get(var_name)
                if var is None:
                    raise scenario.error(keys, f"unit {name!r} has no variable {var_name!r}",
                                         hint=suggest(var_name, unit.variables) or
                                         listing(name, unit.variables))
                if var.causality not in causalities:
                    raise scenario.error(keys, f"{name}.{var_name} is an {var.causality}, "
                                         f"not a{'n' if section == 'inputs' else ''} {section[:-1]}",
                                         hint=f"move it under `{'inputs' if var.causality == 'input' else 'parameters'}:`"
                                         if var.causality in ("input", "parameter") else
                                         "only parameters and inputs take values from the scenario")
                rows.append((var, _coerce(scenario, keys, var, value)))
                _check_range(scenario, keys, name, var, rows[-1][1])
        if spec.data is not None:         # the data file's values, under those the scenario gives itself
            given = {var.name for var, _ in rows}
            rows = [row for row in _data_values(scenario, name, spec, unit) if row[0].name not in given] + rows
        values[name] = rows
    return values


def data_file(scenario, name):
    """The path of unit `name`'s `data:` file (relative to the scenario's folder), or None."""
    spec = scenario.spec.units[name]
    if spec.data is None:
        return None
    path = Path(spec.data)
    return path if path.is_absolute() else scenario.folder / path


def _data_values(scenario, name, spec, unit):
    """[(Variable, value)] of the parameters a unit's `data: FILE` gives, read by the data loader the catalogue
    registers for its built-in (cosim/catalog.py); errors at the scenario's `data` key or the file's line."""
    keys = ("units", name, "data")
    if spec.builtin is None:
        raise scenario.error(keys, "`data:` is read by a built-in unit's data loader; this unit is not a built-in",
                             hint="give its values under `parameters:`")
    path = data_file(scenario, name)
    if not path.is_file():
        raise scenario.error(keys, f"no data file {spec.data!r} (looked for {path})",
                             hint="the path is relative to the scenario's folder")
    try:
        values = CATALOG[spec.builtin].load_data(path)
    except LookupError as exc:
        raise scenario.error(keys, str(exc).strip("'\""), hint="give the values under `parameters:`") from None
    except (ValueError, OSError) as exc:
        where = getattr(exc, "where", None)
        message = getattr(exc, "message", None) or str(exc)
        raise CosimError(f"{message} (the data file of unit {name!r}, {scenario.where(*keys)})",
                         where=where or str(path), hint="fix the data file") from None
    rows = []
    for var_name, value in values.items():
        var = unit.variables.get(var_name)
        if var is None or var.causality != "parameter":
            raise scenario.error(keys, f"the data file {spec.data} gives {var_name!r}, which is not a parameter of "
                                 f"unit {name!r}", hint=suggest(var_name, unit.variables) or
                                 listing(name, unit.variables))
        rows.append((var, _coerce(scenario, keys, var, value)))
        _check_range(scenario, keys, name, var, rows[-1][1])
    return rows


def _events(scenario, units, connected, step_ticks, start_ticks, stop_ticks, skipped):
    """The scenario's events, checked; an event after a stop time given on the command line is left out
    with a line in `skipped` (a shortened run), one after the file's own stop is an error."""
    events = []
    for index, spec in enumerate(scenario.spec.events):
        keys = ("events", index)
        if to_ticks(spec.at) > stop_ticks and scenario.overridden(("stop",)):
            skipped.append(f"{scenario.where(*keys)}: the event at t = {spec.at:g} s on {spec.target} is after "
                           f"the stop ({scenario.spec.stop:g} s, {scenario.overrides[('stop',)]}): left out")
            continue
        unit_name, var = lookup(scenario, keys + (spec.keyword,), units, spec.target)
        if var.causality != "input" and var.variability != "tunable":
            raise scenario.error(keys, f"{spec.target} is an {var.causality} ({var.variability}); "
                                 "events change inputs and tunable parameters only")
        if (unit_name, var.name) in connected:
            raise scenario.error(keys, f"{spec.target} is driven by a connection; an event cannot set it",
                                 hint="remove the connection or choose an unconnected input")
        tick = to_ticks(spec.at)
        if not start_ticks <= tick <= stop_ticks:
            raise scenario.error(keys + ("at",), f"event time {spec.at} s is outside the run "
                                 f"[{scenario.spec.start}, {scenario.spec.stop}] s",
                                 hint="choose a time between start and stop, or extend the run")
        if (tick - start_ticks) % step_ticks:
            raise scenario.error(keys + ("at",), f"event time {spec.at} s is not on the step grid "
                                 f"(step {scenario.spec.step} s)", hint="use a multiple of the step")
        try:
            event = spec.resolve(tick, unit_name, var, lambda key, value: _coerce(scenario, keys, var, value),
                                 to_ticks)
        except ValueError as exc:
            key, message = exc.args
            raise scenario.error(keys + ((key,) if key else ()), message) from None
        for key in spec.written:
            _check_range(scenario, keys + (key,), unit_name, var, event.values[key])
        events.append(event)
    return sorted(events, key=lambda e: e.tick)


def _record(scenario, units, warnings):
    """The (unit, Variable) pairs `output.record` chooses. A pattern that matches nothing is an error, but
    for a unit that is not one of the project's (a vendor's FMU swapped in, a device, a replay): there it is
    a warning in `warnings`, so that a scenario's record list survives the swap."""
    chosen, seen = [], set()
    for index, pattern in enumerate(scenario.spec.output.record):
        unit_pattern, dot, var_pattern = pattern.partition(".")
        if not dot:
            raise scenario.error(("output", "record", index), f"{pattern!r} is not UNIT.VARIABLE")
        matched = False
        named = [name for name in units if fnmatch.fnmatchcase(name, unit_pattern)]
        for unit_name in named:
            unit = units[unit_name]
            for var in unit.variables.values():
                everything = var_pattern == "*"
                if var.type != "Real" or (everything and var.causality != "output"):
                    continue
                if fnmatch.fnmatchcase(var.name, var_pattern):
                    matched = True
                    if (unit_name, var.name) not in seen:
                        seen.add((unit_name, var.name))
                        chosen.append((unit_name, var))
        swapped = [name for name in named if scenario.spec.units[name].builtin is None]
        if not matched and named and len(swapped) == len(named):
            warnings.append(f"{scenario.where('output', 'record', index)}: no Real variable of unit "
                            f"{', '.join(repr(n) for n in swapped)} (not one of the project's) matches "
                            f"{pattern!r}: left out of the record")
        elif not matched:
            raise scenario.error(("output", "record", index), f"no Real variable matches {pattern!r}",
                                 hint="record patterns look like vehicle.* or vehicle.theta")
    return chosen


def _feedthrough_order(scenario, units, connections):
    """The Gauss-Seidel order that the units' direct feed-through gives (cosim/dependencies.py), or an
    error at `algorithm` naming the algebraic loop. The dependencies come from each FMU's
    modelDescription.xml or our slave's declarations (also through a DCP slave); an output that declares
    none depends on every input."""
    links = dependencies.links(connections)
    try:
        return dependencies.gauss_seidel_order(list(units), dependencies.declared(units), links)
    except dependencies.OrderError as exc:
        raise scenario.error(("algorithm",), str(exc), hint=(
            "give `algorithm.order` (a unit placed before its source reads the source's output of the "
            "previous step) or use `type: jacobi`; an FMU output without `dependencies` in its "
            "ModelStructure depends on every input (FMI 2.0, section 2.2.8)")) from None


def build_system(scenario, mode=None, fmu_dir=DEFAULT_OUT):
    """Resolve a loaded scenario into a checked System (units are created, not yet initialised)."""
    spec = scenario.spec
    mode = mode or spec.mode
    units = {}
    try:
        for name, unit_spec in spec.units.items():
            if "." in name:
                raise scenario.error(("units", name), f"unit name {name!r} must not contain '.'")
            units[name] = make_unit(scenario, name, unit_spec, mode, fmu_dir)
            if unit_spec.units:
                given_units(scenario, name, unit_spec.units, units[name])
        connections = connect(scenario, units)
        _place_overrides(scenario, units)
        start_values = _start_values(scenario, units)
        if spec.initial == "trim" or any(u.initial == "trim" for u in spec.units.values()):
            from .trim import apply as apply_trim      # phi_0, theta_0 of the vehicle from its trim
            apply_trim(scenario, units, start_values, connections)
        step_ticks, start_ticks, stop_ticks = to_ticks(spec.step), to_ticks(spec.start), to_ticks(spec.stop)
        if abs(step_ticks - spec.step * TICKS_PER_SECOND) > 1e-3:
            raise scenario.error(("step",), f"step {spec.step} s is not a whole number of nanoseconds")
        if (stop_ticks - start_ticks) % step_ticks:
            raise scenario.error(("stop",), f"the run from {spec.start} s to {spec.stop} s is not a whole "
                                 f"number of steps of {spec.step} s", hint="make stop - start a multiple of step")
        connected = {(c.dst, c.dst_var.name) for c in connections}
        skipped = []
        events = _events(scenario, units, connected, step_ticks, start_ticks, stop_ticks, skipped)
        record_warnings = []
        record = _record(scenario, units, record_warnings)
        interval = spec.output.interval
        record_every = 1 if interval is None else to_ticks(interval) // step_ticks
        if interval is not None and (to_ticks(interval) % step_ticks or record_every < 1):
            raise scenario.error(("output", "interval"), f"recording interval {interval} s is not a "
                                 f"multiple of the step {spec.step} s")
        order = list(spec.algorithm.order or (_feedthrough_order(scenario, units, connections)
                                              if ALGORITHMS[spec.algorithm.type].sequential else units))
        if spec.algorithm.order is not None and sorted(order) != sorted(units):
            missing = sorted(set(units) - set(order))
            extra = sorted(set(order) - set(units))
            raise scenario.error(("algorithm", "order"), "the order must list every unit exactly once"
                                 + (f"; missing {missing}" if missing else "")
                                 + (f"; unknown {extra}" if extra else ""))
    except BaseException:
        for unit in units.values():
            unit.terminate()
        raise
    warnings = list(scenario.warnings) + list(skipped) + record_warnings
    for name, unit in units.items():
        if spec.units[name].replay is not None:
            from .replay import range_warnings
            warnings += range_warnings(scenario, name, unit, spec.start, spec.stop)
        driven = {var.name for var, _ in start_values[name]} | {e.var.name for e in events if e.unit == name}
        loose = [f"{var.name} = {var.start:g}" + (f" {var.physical_unit}" if var.physical_unit else "")
                 if isinstance(var.start, float) else f"{var.name} = {var.start}"
                 for var in unit.variables.values()
                 if var.causality == "input" and (name, var.name) not in connected and var.name not in driven]
        if loose:
            warnings.append(f"unit {name!r}: {len(loose)} unconnected input(s) keep their start values: "
                            + ", ".join(loose))
    system = System(scenario, units, connections, events, record, start_ticks, stop_ticks, step_ticks,
                    record_every, order, spec.algorithm.type, start_values, warnings)
    try:
        apply_sensors(system)
    except BaseException:
        for unit in units.values():
            unit.terminate()
        raise
    return system
