"""The connections of a scenario's system and the units at their ends (docs/scenario.md, "Units"): the
`UNIT.OUTPUT -> UNIT.INPUT` lines with their `*` patterns expanded, every pair checked (an output to an
input of the same type, one connection per input), the conversion between the two ends' declared
units, the units a scenario gives variables that declare none (`units:`, `assume_units:`) and the
refusal of a connection between a variable with a unit and one without; the notes that list them.
"""
import dataclasses
import fnmatch
import os
import re
from dataclasses import dataclass

from .keypaths import matching
from .references import listing, lookup, suggest
from .units import unit_table


@dataclass(frozen=True)
class Connection:
    src: str
    src_var: object
    dst: str
    dst_var: object
    factor: float = 1.0    # dst = factor * src + offset (unit conversion)
    offset: float = 0.0
    assumed: str | None = None     # "src" or "dst": the end that took the other's unit (`assume_units`)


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
        lookup(scenario, keys, units, src)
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


def given_units(scenario, name, given, unit):
    """Give the variables of `unit` the units of its `units:` (`given`: names or '*' patterns -> a unit of
    the project's table); a full name overrides the patterns, two patterns must agree. A unit not in the
    table, a name or pattern that matches no Real variable and a variable that declares another unit are
    errors at their line."""
    table, reals = unit_table(), {n: v for n, v in unit.variables.items() if v.type == "Real"}
    chosen = {}                                     # variable -> (pattern, unit)
    for pattern, physical in given.items():
        keys = ("units", name, "units", pattern)
        if physical not in table:
            close = suggest(physical, table)
            raise scenario.error(keys, f"{physical!r} ({name}.{pattern}) is not a unit of the project's unit table",
                                 hint=(f"{close} " if close else "") + f"the units are: {', '.join(table)}")
        if "*" in pattern:
            matches = matching(pattern, reals)
            if not matches:
                raise scenario.error(keys, f"no Real variable of unit {name!r} matches {pattern!r}",
                                     hint=listing(name, reals))
        elif pattern not in reals:
            raise scenario.error(keys, f"unit {name!r} has no Real variable {pattern!r}" + (
                                 f" ({pattern} is {unit.variables[pattern].type}; FMI 2.0 gives units to Real "
                                 "variables only)" if pattern in unit.variables else ""),
                                 hint=suggest(pattern, reals) or listing(name, reals))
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


def connect(scenario, units):
    links, seen, unsettled = [], {}, []
    for index, text in enumerate(scenario.spec.connections):
        keys = ("connections", index)
        for src, dst in _expand(scenario, keys, units, text):
            src_unit, src_var = lookup(scenario, keys, units, src)
            dst_unit, dst_var = lookup(scenario, keys, units, dst)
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
