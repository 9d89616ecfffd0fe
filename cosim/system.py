"""The system of a scenario: its units, connections, start values, events and recorded variables,
each checked against the units' own variable declarations (their modelDescription.xml).

Everything that does not fit is reported with the scenario line, the unit and the variable, and what
to do about it, including a value outside the range (min, max) a unit declares for the variable;
unconnected inputs that the scenario gives no value are reported as warnings with the start value
they will keep.
"""
import difflib
import fnmatch
import importlib
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import dependencies
from .algorithm import ALGORITHMS
from .build import DEFAULT_OUT, build_unit
from .catalog import CATALOG
from .errors import CosimError
from .units import FmuUnit, InProcessUnit

TICKS_PER_SECOND = 10**9   # integer time in nanoseconds, as libcosim does


@dataclass(frozen=True)
class Connection:
    src: str
    src_var: object
    dst: str
    dst_var: object
    factor: float = 1.0    # dst = factor * src + offset (unit conversion)
    offset: float = 0.0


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


def to_ticks(seconds):
    return round(seconds * TICKS_PER_SECOND)


def _suggest(name, choices):
    same = [c for c in choices if c.lower() == name.lower()]
    close = same or difflib.get_close_matches(name, list(choices), n=3)
    return f"did you mean {', '.join(repr(c) for c in close)}?" if close else None


def make_unit(scenario, name, spec, mode, fmu_dir):
    """The Unit object of one scenario unit: a built-in (as FMU or in-process), an FMU file or a DCP slave."""
    keys = ("units", name)
    if spec.builtin is not None:
        entry = CATALOG.get(spec.builtin)
        if entry is None:
            raise scenario.error(keys + ("builtin",), f"unknown built-in unit {spec.builtin!r}",
                                 hint=_suggest(spec.builtin, CATALOG) or
                                 f"the built-in units are: {', '.join(CATALOG)}")
        if mode == "in-process":
            module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
            return InProcessUnit(name, getattr(module, entry.cls))
        return FmuUnit(name, build_unit(entry.name, fmu_dir).path)
    if spec.dcp is not None:
        return _dcp_unit(scenario, name, spec)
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
                       resolution=spec.resolution, timing=spec.timing or "continue")
    except CosimError as exc:
        detail = f"{exc.where}: {exc.message}" if exc.where else exc.message
        raise scenario.error(keys + ("dcp",), detail, hint=exc.hint) from None


def _listing(unit_name, variables):
    names = list(variables)
    more = f" and {len(names) - 12} more" if len(names) > 12 else ""
    return (f"{unit_name}'s variables are {', '.join(names[:12])}{more} (`python -m cosim info BUILTIN-OR-FMU` "
            "lists them with units)")


def _variable(scenario, keys, units, ref):
    """(unit name, Variable) of 'unit.variable', or a CosimError at `keys`."""
    unit_name, dot, var_name = ref.partition(".")
    if not dot or not var_name:
        raise scenario.error(keys, f"{ref!r} is not of the form UNIT.VARIABLE")
    if unit_name not in units:
        raise scenario.error(keys, f"unknown unit {unit_name!r} in {ref!r}",
                             hint=_suggest(unit_name, units) or f"the units are: {', '.join(units)}")
    variables = units[unit_name].variables
    if var_name not in variables:
        raise scenario.error(keys, f"unit {unit_name!r} has no variable {var_name!r}",
                             hint=_suggest(var_name, variables) or _listing(unit_name, variables))
    return unit_name, variables[var_name]


def _expand(scenario, keys, units, text):
    """The (src, dst) reference pairs of one connection line, wildcards expanded."""
    src, arrow, dst = (part.strip() for part in text.partition("->"))
    if not arrow or not src or not dst:
        raise scenario.error(keys, f"connection {text!r} is not of the form 'UNIT.OUTPUT -> UNIT.INPUT'")
    if src.count("*") != dst.count("*") or src.count("*") > 1:
        raise scenario.error(keys, f"connection {text!r}: use one '*' on both sides or none")
    if "*" not in src:
        return [(src, dst)]
    unit_name = src.partition(".")[0]
    if unit_name not in units:
        _variable(scenario, keys, units, src)
    prefix, suffix = src.partition(".")[2].split("*")
    pairs = []
    for name, var in units[unit_name].variables.items():
        if var.causality == "output" and fnmatch.fnmatchcase(name, prefix + "*" + suffix):
            middle = name[len(prefix):len(name) - len(suffix)]
            pairs.append((f"{unit_name}.{name}", dst.replace("*", middle)))
    if not pairs:
        raise scenario.error(keys, f"connection {text!r}: no output of {unit_name!r} matches {src!r}")
    dst_unit = dst.partition(".")[0]
    if dst_unit in units:            # a wildcard connects the outputs that have an input of that name
        fitting = [(a, b) for a, b in pairs if b.partition(".")[2] in units[dst_unit].variables]
        if not fitting:
            raise scenario.error(keys, f"connection {text!r}: no output of {unit_name!r} matching {src!r} has "
                                 f"an input of that name in {dst_unit!r}",
                                 hint=f"{dst_unit} would need an input such as {pairs[0][1]!r}")
        pairs = fitting
    return pairs


def conversion(src_var, dst_var):
    """(factor, offset) taking a value in the source's unit to the destination's, or None."""
    if src_var.physical_unit == dst_var.physical_unit or src_var.physical_unit is None or dst_var.physical_unit is None:
        return 1.0, 0.0
    if src_var.base is None or dst_var.base is None or src_var.base[0] != dst_var.base[0]:
        return None
    (_, f_src, o_src), (_, f_dst, o_dst) = src_var.base, dst_var.base
    return f_src / f_dst, (o_src - o_dst) / f_dst


def _connections(scenario, units):
    connections, seen = [], {}
    for index, text in enumerate(scenario.spec.connections):
        keys = ("connections", index)
        for src, dst in _expand(scenario, keys, units, text):
            src_unit, src_var = _variable(scenario, keys, units, src)
            dst_unit, dst_var = _variable(scenario, keys, units, dst)
            if src_var.causality != "output":
                raise scenario.error(keys, f"{src} is an {src_var.causality}, not an output",
                                     hint="a connection goes from an output to an input")
            if dst_var.causality != "input":
                raise scenario.error(keys, f"{dst} is an {dst_var.causality}, not an input",
                                     hint="a connection goes from an output to an input")
            if src_var.type != dst_var.type:
                raise scenario.error(keys, f"{src} is {src_var.type} but {dst} is {dst_var.type}")
            if (dst_unit, dst_var.name) in seen:
                raise scenario.error(keys, f"input {dst} is connected twice (first at "
                                     f"{scenario.where('connections', seen[dst_unit, dst_var.name])})",
                                     hint="an input takes exactly one connection")
            seen[dst_unit, dst_var.name] = index
            conv = conversion(src_var, dst_var)
            if conv is None:
                raise scenario.error(keys, f"{src} is in {src_var.physical_unit!r} but {dst} is in "
                                     f"{dst_var.physical_unit!r}: the units are not compatible")
            connections.append(Connection(src_unit, src_var, dst_unit, dst_var, *conv))
    return connections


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
        regex = ".*".join(re.escape(part) for part in var_name.split("*"))
        candidates = {n: var for n, var in unit.variables.items() if var.causality == causality}
        matches = [n for n in candidates if re.fullmatch(regex, n)]
        if not matches:
            raise scenario.error(keys, f"no {causality} of unit {unit.name!r} matches {var_name!r}",
                                 hint=_listing(unit.name, candidates))
        entries.update((match, (keys, value)) for match in matches if match not in given)
    return [(keys, var_name, value) for var_name, (keys, value) in entries.items()]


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
                                         hint=_suggest(var_name, unit.variables) or
                                         _listing(name, unit.variables))
                if var.causality not in causalities:
                    raise scenario.error(keys, f"{name}.{var_name} is an {var.causality}, "
                                         f"not a{'n' if section == 'inputs' else ''} {section[:-1]}",
                                         hint=f"move it under `{'inputs' if var.causality == 'input' else 'parameters'}:`"
                                         if var.causality in ("input", "parameter") else
                                         "only parameters and inputs take values from the scenario")
                rows.append((var, _coerce(scenario, keys, var, value)))
                _check_range(scenario, keys, name, var, rows[-1][1])
        values[name] = rows
    return values


def _events(scenario, units, connected, step_ticks, start_ticks, stop_ticks):
    events = []
    for index, spec in enumerate(scenario.spec.events):
        keys = ("events", index)
        unit_name, var = _variable(scenario, keys + (spec.keyword,), units, spec.target)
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


def _record(scenario, units):
    chosen, seen = [], set()
    for index, pattern in enumerate(scenario.spec.output.record):
        unit_pattern, dot, var_pattern = pattern.partition(".")
        if not dot:
            raise scenario.error(("output", "record", index), f"{pattern!r} is not UNIT.VARIABLE")
        matched = False
        for unit_name, unit in units.items():
            if not fnmatch.fnmatchcase(unit_name, unit_pattern):
                continue
            for var in unit.variables.values():
                everything = var_pattern == "*"
                if var.type != "Real" or (everything and var.causality != "output"):
                    continue
                if fnmatch.fnmatchcase(var.name, var_pattern):
                    matched = True
                    if (unit_name, var.name) not in seen:
                        seen.add((unit_name, var.name))
                        chosen.append((unit_name, var))
        if not matched:
            raise scenario.error(("output", "record", index), f"no Real variable matches {pattern!r}",
                                 hint="record patterns look like vehicle.* or vehicle.theta")
    return chosen


def _feedthrough_order(scenario, units, connections):
    """The Gauss-Seidel order that the units' direct feed-through gives (cosim/dependencies.py), or an
    error at `algorithm` naming the algebraic loop. The dependencies come from each FMU's
    modelDescription.xml or our slave's declarations (also through a DCP slave); an output that declares
    none depends on every input."""
    declared = {}
    for name, unit in units.items():
        inputs = tuple(v.name for v in unit.variables.values() if v.causality == "input")
        declared[name] = {v.name: inputs if v.depends_on is None else v.depends_on
                          for v in unit.variables.values() if v.causality == "output"}
    links = [(c.src, c.src_var.name, c.dst, c.dst_var.name) for c in connections]
    try:
        return dependencies.gauss_seidel_order(list(units), declared, links)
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
        connections = _connections(scenario, units)
        start_values = _start_values(scenario, units)
        step_ticks, start_ticks, stop_ticks = to_ticks(spec.step), to_ticks(spec.start), to_ticks(spec.stop)
        if abs(step_ticks - spec.step * TICKS_PER_SECOND) > 1e-3:
            raise scenario.error(("step",), f"step {spec.step} s is not a whole number of nanoseconds")
        if (stop_ticks - start_ticks) % step_ticks:
            raise scenario.error(("stop",), f"the run from {spec.start} s to {spec.stop} s is not a whole "
                                 f"number of steps of {spec.step} s", hint="make stop - start a multiple of step")
        connected = {(c.dst, c.dst_var.name) for c in connections}
        events = _events(scenario, units, connected, step_ticks, start_ticks, stop_ticks)
        record = _record(scenario, units)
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
    warnings = []
    for name, unit in units.items():
        driven = {var.name for var, _ in start_values[name]} | {e.var.name for e in events if e.unit == name}
        loose = [f"{var.name} = {var.start:g}" + (f" {var.physical_unit}" if var.physical_unit else "")
                 if isinstance(var.start, float) else f"{var.name} = {var.start}"
                 for var in unit.variables.values()
                 if var.causality == "input" and (name, var.name) not in connected and var.name not in driven]
        if loose:
            warnings.append(f"unit {name!r}: {len(loose)} unconnected input(s) keep their start values: "
                            + ", ".join(loose))
    return System(scenario, units, connections, events, record, start_ticks, stop_ticks, step_ticks,
                  record_every, order, spec.algorithm.type, start_values, warnings)
