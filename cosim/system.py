"""The system of a scenario: its units, connections, start values, events and recorded variables,
each checked against the units' own variable declarations (their modelDescription.xml).

Everything that does not fit is reported with the scenario line, the unit and the variable, and what
to do about it, including a value outside the range (min, max) a unit declares for the variable;
unconnected inputs that the scenario gives no value are reported as warnings with the start value
they will keep.
"""
import dataclasses
import difflib
import fnmatch
import importlib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import dependencies
from .algorithm import ALGORITHMS
from .build import DEFAULT_OUT, build_unit
from .catalog import CATALOG
from .sensors import apply as apply_sensors
from .errors import CosimError
from .keypaths import matching
from .units import FmuUnit, InProcessUnit, unit_table

TICKS_PER_SECOND = 10**9   # integer time in nanoseconds, as libcosim does


@dataclass(frozen=True)
class Connection:
    src: str
    src_var: object
    dst: str
    dst_var: object
    factor: float = 1.0    # dst = factor * src + offset (unit conversion)
    offset: float = 0.0
    assumed: str | None = None     # "src" or "dst": the end that took the other's unit (`assume_units`)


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


def _suggest(name, choices):
    """A did-you-mean for `name` among `choices`; a name written as a paper's symbol for an indexed family
    (`K_p` for K_p[1..6], `Gamma_16` for Gamma[16,1..6]) gets the family's pattern."""
    family = _family(name, choices)
    if family:
        return family
    same = [c for c in choices if c.lower() == name.lower()]
    close = same or difflib.get_close_matches(name, list(choices), n=3)
    return f"did you mean {', '.join(repr(c) for c in close)}?" if close else None


def _family(name, choices):
    """'write ...' for an indexed family of variables that `name` stands for, or None."""
    symbol = re.fullmatch(r"(\w+?)_?(\d+)", name)
    for prefix in ([f"{name}["] + ([f"{symbol[1]}[{symbol[2]},", f"{symbol[1]}[{symbol[2]}]"] if symbol else [])):
        members = [c for c in choices if c.startswith(prefix)]
        if members:
            pattern = f"{prefix}*]" if prefix.endswith("[") or prefix.endswith(",") else prefix
            shown = ", ".join(repr(c) for c in members[:2]) + (", ..." if len(members) > 2 else "")
            return (f"{name!r} is a family of {len(members)} variables here: write one ({shown}) or all of them "
                    f"as {pattern!r} (a `*` pattern, docs/scenario.md)")
    return None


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
    if text.count("->") > 1:             # a YAML plain scalar runs on over an item indented deeper
        raise scenario.error(keys, f"connection {text!r} holds {text.count('->')} arrows: two list items read "
                             "as one line", hint="probably an indentation slip: start every item with `- ` at "
                             "the same indentation, one `UNIT.OUTPUT -> UNIT.INPUT` each")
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
    if src_var.base is None or dst_var.base is None or dict(src_var.base[0]) != dict(dst_var.base[0]):
        return None
    (_, f_src, o_src), (_, f_dst, o_dst) = src_var.base, dst_var.base
    return f_src / f_dst, (o_src - o_dst) / f_dst


def _given_units(scenario, name, given, unit):
    """Give the variables of `unit` the units of its `units:` (`given`: names or '*' patterns -> a unit of
    the project's table); a full name overrides the patterns, two patterns must agree. A unit not in the
    table, a name or pattern that matches no Real variable and a variable that declares another unit are
    errors at their line."""
    table, reals = unit_table(), {n: v for n, v in unit.variables.items() if v.type == "Real"}
    chosen = {}                                     # variable -> (pattern, unit)
    for pattern, physical in given.items():
        keys = ("units", name, "units", pattern)
        if physical not in table:
            close = _suggest(physical, table)
            raise scenario.error(keys, f"{physical!r} ({name}.{pattern}) is not a unit of the project's unit table",
                                 hint=(f"{close} " if close else "") + f"the units are: {', '.join(table)}")
        if "*" in pattern:
            matches = matching(pattern, reals)
            if not matches:
                raise scenario.error(keys, f"no Real variable of unit {name!r} matches {pattern!r}",
                                     hint=_listing(name, reals))
        elif pattern not in reals:
            raise scenario.error(keys, f"unit {name!r} has no Real variable {pattern!r}" + (
                                 f" ({pattern} is {unit.variables[pattern].type}; FMI 2.0 gives units to Real "
                                 "variables only)" if pattern in unit.variables else ""),
                                 hint=_suggest(pattern, reals) or _listing(name, reals))
        else:
            matches = [pattern]
        for var_name in matches:
            declared = reals[var_name].physical_unit
            if declared is not None and declared != physical:
                raise scenario.error(keys, f"{name}.{var_name} declares the unit {declared!r}; `units:` gives "
                                     f"{physical!r}", hint="`units:` is for variables that declare no unit: "
                                     "remove it (the master converts between declared units)" +
                                     (" or narrow the pattern" if "*" in pattern else ""))
            earlier = chosen.get(var_name)
            if earlier is None or "*" in earlier[0] and "*" not in pattern:
                chosen[var_name] = (pattern, physical)
            elif "*" in earlier[0] and "*" in pattern and earlier[1] != physical:
                raise scenario.error(keys, f"{name}.{var_name} is matched by {earlier[0]!r} ({earlier[1]}) and by "
                                     f"{pattern!r} ({physical})", hint=f"give {var_name!r} by its full name, "
                                     "which overrides the patterns")
    for var_name, (_, physical) in chosen.items():
        if reals[var_name].physical_unit is None:
            unit.variables[var_name] = dataclasses.replace(reals[var_name], physical_unit=physical,
                                                           base=table[physical])


def _assume_units(scenario, units, links):
    """Give each variable that declares no unit, of a unit with `assume_units: true`, the unit of the
    other end of its connections; the set of (unit, variable) that took one."""
    taken = {}                                      # (unit, variable) -> (other end's Variable, ref, line)
    for index, src_unit, src_var, dst_unit, dst_var in links:
        for (unit, var), (other, other_var) in (((src_unit, src_var), (dst_unit, dst_var)),
                                                ((dst_unit, dst_var), (src_unit, src_var))):
            if var.physical_unit is not None or other_var.physical_unit is None or \
                    not scenario.spec.units[unit].assume_units:
                continue
            first = taken.setdefault((unit, var.name), (other_var, f"{other}.{other_var.name}", index))
            if first[0].physical_unit != other_var.physical_unit:
                raise scenario.error(("connections", index), f"{unit}.{var.name} declares no unit and takes "
                                     f"{first[0].physical_unit!r} from {first[1]} (at "
                                     f"{scenario.where('connections', first[2])}) but {other_var.physical_unit!r} "
                                     f"from {other}.{other_var.name}",
                                     hint=f"give its unit under units.{unit}: `units: {{{var.name}: UNIT}}`")
    for (unit, var_name), (other_var, _, _) in taken.items():
        units[unit].variables[var_name] = dataclasses.replace(
            units[unit].variables[var_name], physical_unit=other_var.physical_unit, base=other_var.base)
    return set(taken)


def _bare_end(src, src_var, dst, dst_var):
    """(the end that declares no unit, the other end's unit) of a connection with one such end, else None."""
    if (src_var.physical_unit is None) == (dst_var.physical_unit is None):
        return None
    return (dst, src_var.physical_unit) if dst_var.physical_unit is None else (src, dst_var.physical_unit)


def _one_line_units(reals, wanted):
    """`{pattern or name: unit, ...}` giving each variable of `wanted` ({name: unit}) its unit: a
    pattern (the name's last `_` part as `*`) where every Real it matches is wanted in that unit, else
    the names; the widest patterns first, none that adds nothing to those before it."""
    candidates = {}
    for name, physical in wanted.items():
        pattern = re.sub(r"(?<=_)[^_]+$", "*", name)
        matches = set(matching(pattern, reals)) if pattern != name else set()
        if matches and all(wanted.get(m) == physical for m in matches):
            candidates[pattern] = (physical, matches)
    given, covered = {}, set()
    for pattern, (physical, matches) in sorted(candidates.items(), key=lambda item: -len(item[1][1])):
        if not matches <= covered:
            given[pattern] = physical
            covered |= matches
    given.update({name: physical for name, physical in wanted.items() if name not in covered})
    shown = {k: f"'{v}'" if re.fullmatch(r"[\d.]+", v) else v for k, v in given.items()}   # YAML's 1 is a number
    return "{" + ", ".join(f"{k}: {v}" for k, v in shown.items()) + "}"


def _undeclared(scenario, units, unsettled):
    """The error of the first connection in `unsettled` [(keys, src, src_var, dst, dst_var)] between a
    variable that declares a unit and one that does not: both ends, and one `units:` line that gives
    every such variable of that unit the unit of its other end (or `assume_units`, which does the same)."""
    keys, src, src_var, dst, dst_var = unsettled[0]
    unit = _bare_end(src, src_var, dst, dst_var)[0].partition(".")[0]
    wanted = {}
    for _, *ends in unsettled:
        end, physical = _bare_end(*ends)
        if end.partition(".")[0] == unit:
            wanted.setdefault(end.partition(".")[2], physical)
    if dst_var.physical_unit is None:
        message = f"{src} is in {src_var.physical_unit!r} but {dst} declares no unit"
    else:
        message = f"{src} declares no unit but {dst} is in {dst_var.physical_unit!r}"
    if len(wanted) > 1:
        message += f", nor do {len(wanted) - 1} more connected variables of {unit!r}"
    reals = {n: v for n, v in units[unit].variables.items() if v.type == "Real"}
    which = "its values are" if len(wanted) == 1 else f"the values of all {len(wanted)} are"
    return scenario.error(keys, message, hint=(
        f"say under units.{unit} what unit {which} in, in one line: `units: {_one_line_units(reals, wanted)}` "
        "if in the units of the other ends, with a variable's own unit where it differs (rad/s where this "
        f"says rpm, say), which the master converts; or `assume_units: true` there: every variable of {unit!r} "
        "without a unit takes the unit of the other end, unconverted (docs/scenario.md, Units)"))


def _connections(scenario, units):
    links, seen, unsettled = [], {}, []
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
            bare = _bare_end(src_unit, src_var, dst_unit, dst_var)
            if bare is None:
                _converted(scenario, keys, src, src_var, dst, dst_var)
            elif not scenario.spec.units[bare[0]].assume_units:              # else once the units are assumed
                unsettled.append((keys, src, src_var, dst, dst_var))
            links.append((index, src_unit, src_var, dst_unit, dst_var))
    if unsettled:
        raise _undeclared(scenario, units, unsettled)
    assumed = _assume_units(scenario, units, links)
    connections = []
    for index, src_unit, src_var, dst_unit, dst_var in links:
        src_var, dst_var = units[src_unit].variables[src_var.name], units[dst_unit].variables[dst_var.name]
        conv = _converted(scenario, ("connections", index), f"{src_unit}.{src_var.name}", src_var,
                          f"{dst_unit}.{dst_var.name}", dst_var)
        side = "src" if (src_unit, src_var.name) in assumed else "dst" if (dst_unit, dst_var.name) in assumed else None
        connections.append(Connection(src_unit, src_var, dst_unit, dst_var, *conv, assumed=side))
    return connections


def _converted(scenario, keys, src, src_var, dst, dst_var):
    """(factor, offset) of a connection by its ends' units (declared on both or neither), or the error of
    units that do not fit."""
    conv = conversion(src_var, dst_var)
    if conv is None:
        raise scenario.error(keys, f"{src} is in {src_var.physical_unit!r} but {dst} is in "
                             f"{dst_var.physical_unit!r}: the units are not compatible")
    return conv


def _span(names):
    """Names as one: 'n_ref_1..8' for a run of numbers, else 'tau_{X,Y}'."""
    if len(set(names)) == 1:
        return names[0]
    prefix = os.path.commonprefix(names).rstrip("0123456789")
    tail = os.path.commonprefix([n[len(prefix):][::-1] for n in names])[::-1].lstrip("0123456789")
    middles = [n[len(prefix):len(n) - len(tail)] for n in names]
    numbers = sorted(int(m) for m in middles if m.isdigit() and str(int(m)) == m)
    if len(numbers) == len(middles) and numbers == list(range(numbers[0], numbers[-1] + 1)):
        return f"{prefix}{numbers[0]}..{numbers[-1]}{tail}"
    return f"{prefix}{{{','.join(middles)}}}{tail}"


def _grouped(connections, wanted, ends):
    """[(variables, variables, what)] of the connections `wanted` picks (what: not None), one per pair of
    units and what, in their order; `ends` orders each connection's two ends."""
    groups = {}
    for c in connections:
        what = wanted(c)
        if what is not None:
            (a, a_var), (b, b_var) = ends(c)
            groups.setdefault((a, b, what), []).append((a_var.name, b_var.name))
    return [(f"{a}.{_span([x for x, _ in pairs])}", f"{b}.{_span([y for _, y in pairs])}", what)
            for (a, b, what), pairs in groups.items()]


def conversions(connections):
    """Every unit conversion the connections apply, once per pair of units and conversion, as the
    sidecar lists them: [{src, dst, from, to, factor, offset}] (src, dst: 'unit.n_ref_1..8')."""
    def wanted(c):
        changes = c.src_var.physical_unit != c.dst_var.physical_unit or (c.factor, c.offset) != (1.0, 0.0)
        return (c.src_var.physical_unit, c.dst_var.physical_unit, c.factor, c.offset) if changes else None
    rows = _grouped(connections, wanted, lambda c: ((c.src, c.src_var), (c.dst, c.dst_var)))
    return [{"src": src, "dst": dst, "from": unit_from, "to": unit_to, "factor": factor, "offset": offset}
            for src, dst, (unit_from, unit_to, factor, offset) in rows]


def assumed_units(connections):
    """The units taken from the other end (`assume_units`), once per pair of units and unit, as the
    sidecar lists them: [{variable, unit, from}]."""
    def ends(c):
        pair = [(c.src, c.src_var), (c.dst, c.dst_var)]
        return pair if c.assumed == "src" else pair[::-1]
    rows = _grouped(connections, lambda c: c.assumed and c.src_var.physical_unit, ends)
    return [{"variable": var, "unit": unit, "from": other} for var, other, unit in rows]


def unit_notes(connections):
    """The lines the run and `check` print on units: each conversion applied, each unit assumed."""
    lines = []
    for c in conversions(connections):
        offset = f" {'+' if c['offset'] > 0 else '-'} {abs(c['offset']):.6g}" if c["offset"] else ""
        lines.append(f"unit conversions: {c['src']} [{c['from'] or '-'}] -> {c['dst']} [{c['to'] or '-'}] "
                     f"x {c['factor']:.6g}{offset}")
    lines += [f"assumed units: {a['variable']} [{a['unit']}] taken from {a['from']} (assume_units: true, "
              "not converted)" for a in assumed_units(connections)]
    return lines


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
                                 hint=_listing(unit.name, candidates))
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
                                 f"unit {name!r}", hint=_suggest(var_name, unit.variables) or
                                 _listing(name, unit.variables))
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
                _given_units(scenario, name, unit_spec.units, units[name])
        connections = _connections(scenario, units)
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
