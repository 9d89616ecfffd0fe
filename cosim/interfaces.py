"""docs/interfaces.md, and the controllers' parameter table in docs/controller.md, generated from the
units' own declarations, so the contract cannot drift.

`python -m cosim interfaces` rewrites both; a test fails when either is out of date. Structured
names of one matrix (M_a[1,1] .. M_a[6,6]) are listed as one row, with the range of the entries that
declare one.
"""
import importlib
import re

from .catalog import CATALOG

HEADER = """# Unit interfaces

The FMI 2.0 variables of every unit of the project: name, causality, unit, start value, range,
description. The range is the variable's FMI `min` and `max`, inclusive: the master refuses a scenario
value outside it before the run; a quantity that must be positive (a mass, a density, a time constant)
declares min 0 and its unit refuses 0 when it initialises. This file is generated from the units'
declarations by `python -m cosim interfaces` (a test checks that it is current); the same names, units,
causalities, start values and ranges are declared in each built FMU's modelDescription.xml. Frames and
sign conventions: eta = [x y z phi theta psi] earth-fixed NED (z down), nu = [u v w p q r] body-fixed
FRD at O'; forces and moments X Y Z K M N in the body frame at O' (SNAME). Parameters are `fixed` (set
before initialisation) unless marked tunable. Under each table, the outputs' direct feed-through: the
inputs an output depends on without a doStep (the `dependencies` of ModelStructure/Outputs).
"""


def _range(bounds):
    """'>= 0', '<= 1' or '1 .. 2' for (min, max); '' when the variable declares neither."""
    low, high = bounds
    if low is not None and high is not None:
        return f"{low:.6g} .. {high:.6g}"
    return f">= {low:.6g}" if low is not None else f"<= {high:.6g}" if high is not None else ""


def _rows(variables, bounds):
    grouped = []
    for var in variables:
        match = re.fullmatch(r"(\w+)\[([\d,]+)\]", var["name"])
        span = _range(bounds.get(var["name"], (None, None)))
        if match and grouped and grouped[-1]["base"] == match.group(1):
            grouped[-1]["last"] = match.group(2)
            grouped[-1]["units"].add(var["unit"])
            grouped[-1]["ranges"].append((match.group(2), span))
            if var["start"]:
                grouped[-1]["nonzero"].append(f"[{match.group(2)}] = {var['start']:.6g}")
            continue
        grouped.append(dict(var, base=match.group(1) if match else None,
                            first=match.group(2) if match else None, last=None, units={var["unit"]},
                            ranges=[(match.group(2) if match else None, span)],
                            nonzero=[f"[{match.group(2)}] = {var['start']:.6g}"] if match and var["start"]
                            else []))
    for row in grouped:
        name = row["name"]
        if row["last"]:
            name = f"{row['base']}[{row['first']} .. {row['last']}]"
        units = ", ".join(sorted(u for u in row["units"] if u)) or "-"
        if row["last"]:
            start = "nonzero: " + ", ".join(row["nonzero"]) if row["nonzero"] else "all 0"
        elif row["start"] is None:
            start = ""
        else:
            start = f"{row['start']:.6g}" if isinstance(row["start"], float) else str(row["start"])
        causality = row["causality"] + (" (tunable)" if row["variability"] == "tunable" else "")
        description = row["description"].replace("|", "\\|")
        yield f"| `{name}` | {causality} | {units} | {start} | {_group_range(row['ranges'])} | {description} |"


def _group_range(ranges):
    """The range of a row: shared by all its entries, or listed for the entries that declare one."""
    spans = {span for _, span in ranges}
    if len(spans) == 1:
        return spans.pop()
    return "; ".join(f"{', '.join(f'[{index}]' for index, s in ranges if s == span)}: {span}"
                     for span in dict.fromkeys(span for _, span in ranges if span))


def _feedthrough(dependencies):
    """One line: which outputs depend directly on which inputs (FMI 2.0, section 2.2.8), or none."""
    direct = {output: inputs for output, inputs in dependencies.items() if inputs}
    if not direct:
        return "\nDirect feed-through: none; every output changes in doStep only."
    listed = "; ".join(f"`{output}` on {', '.join(f'`{name}`' for name in inputs)}"
                       for output, inputs in direct.items())
    return f"\nDirect feed-through: {listed}; every other output changes in doStep only."


def render():
    parts = [HEADER]
    for entry in CATALOG.values():
        module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
        slave_class = getattr(module, entry.cls)
        slave = slave_class(instance_name="doc", resources=None)
        parts.append(f"\n## `{entry.name}` (FMU model identifier `{entry.cls}`)\n\n{slave_class.description}\n")
        parts.append("| variable | causality | unit | start | range | description |\n|---|---|---|---|---|---|")
        order = {"input": 0, "output": 1, "parameter": 2}
        variables = sorted(slave.describe(), key=lambda v: (order.get(v["causality"], 3), v["vr"]))
        parts.extend(_rows(variables, slave.bounds()))
        parts.append(_feedthrough(slave.output_dependencies()))
    parts.append(_replay_section())
    return "\n".join(parts) + "\n"


def _replay_section():
    """The `replay:` unit of a scenario (cosim/replay.py): its own variables; its outputs are its file's columns."""
    from fmus.replay.slave import Replay

    slave = Replay(instance_name="doc", resources=None)
    order = {"input": 0, "output": 1, "parameter": 2}
    variables = sorted(slave.describe(), key=lambda v: (order.get(v["causality"], 3), v["vr"]))
    return "\n".join([
        f"\n## `replay: FILE` (FMU model identifier `Replay`, one FMU per data file)\n\n{Replay.description}. "
        "Beside the variables below, one Real output per data column of the file, named as the column, in the "
        "unit the scenario's `units:` gives it (else none); the start values of `time_offset` and `hold` are "
        "the scenario's keys of the same name (docs/replay.md).\n",
        "| variable | causality | unit | start | range | description |\n|---|---|---|---|---|---|",
        *_rows(variables, slave.bounds()), _feedthrough(slave.output_dependencies())])


# -- the controllers' parameters as a scenario writes them (docs/controller.md) ----------------------

PARAMETERS_BEGIN = "<!-- parameters: generated by `python -m cosim interfaces` from fmus/controller/slave.py -->"
PARAMETERS_END = "<!-- end of the generated parameters -->"
CONTROLLERS = ("controller", "pid")


def _split(name):
    """(base, index tuple) of `K_p[1]` or `Gamma[16,1]`; (name, ()) of a scalar name."""
    match = re.fullmatch(r"(\w+)\[([\d,]+)\]", name)
    return (match.group(1), tuple(int(i) for i in match.group(2).split(","))) if match else (name, ())


def _span(numbers):
    """'1..6' of consecutive numbers, '7' of one, '7, 14..15' of runs."""
    numbers, runs = sorted(set(numbers)), []
    for n in numbers:
        if runs and n == runs[-1][1] + 1:
            runs[-1][1] = n
        else:
            runs.append([n, n])
    return ", ".join(f"{a}" if a == b else f"{a}..{b}" for a, b in runs)


def name_patterns(names):
    """One pattern per structured name, as a scenario's key would spell its entries: `K_p[1..6]`,
    `Gamma[1..16,1..6]`; a scalar name as it is. In the order of first appearance."""
    groups = {}
    for name in names:
        base, index = _split(name)
        groups.setdefault(base, []).append(index)
    return [base if indices == [()] else
            f"{base}[{','.join(_span(column) for column in zip(*indices))}]" for base, indices in groups.items()]


def _value(value):
    return ("true" if value else "false") if isinstance(value, bool) else f"{value:.6g}"


def _defaults(entries):
    """The defaults of one name pattern: one value if all agree, else per index (runs of equal values)."""
    values = [start for _, start in entries]
    if len(set(values)) == 1:
        return _value(values[0])
    if all(len(index) == 1 for index, _ in entries):
        runs = {}
        for (k,), start in entries:
            runs.setdefault(start, []).append(k)
        return ", ".join(f"{_value(v)} ({_span(ks)})" for v, ks in runs.items())
    rows = {}
    for (i, *rest), start in entries:
        rows.setdefault(i, []).append((tuple(rest), start))
    laws = {}
    for i, row in rows.items():
        laws.setdefault(_defaults(row).replace("(", "(k "), []).append(i)
    return "; ".join(f"i {_span(i)}: {text}" for text, i in laws.items())


def _description(variables):
    """The shared description of a pattern's entries; words that differ per entry as `first..last`."""
    texts = [v["description"].split(" ") for v in variables]
    if len({len(words) for words in texts}) != 1:
        return variables[0]["description"]
    return " ".join(words[0] if len(set(words)) == 1 else _range_of_words(words) for words in zip(*texts))


def _range_of_words(words):
    """`x..psi,` of the words `x,` .. `psi,` (a punctuation mark they share is kept once, at the end)."""
    ends = {re.search(r"\W*$", word).group() for word in words}
    end = ends.pop() if len(ends) == 1 else ""
    return f"{words[0][:len(words[0]) - len(end)]}..{words[-1][:len(words[-1]) - len(end)]}{end}"


def _parameter_rows():
    """{pattern: row} of the parameters of every controller unit, merged over the units declaring them."""
    rows = {}
    for unit in CONTROLLERS:
        entry = CATALOG[unit]
        slave_class = getattr(importlib.import_module(f"fmus.{entry.package}.{entry.module}"), entry.cls)
        declared = [v for v in slave_class(instance_name="doc", resources=None).describe()
                    if v["causality"] == "parameter"]
        by_base = {}
        for var in declared:
            by_base.setdefault(_split(var["name"])[0], []).append(var)
        for base, variables in by_base.items():
            if base not in slave_class.symbols:
                raise ValueError(f"{entry.cls}.symbols has no entry for the parameter {base!r}")
            pattern = name_patterns(v["name"] for v in variables)[0]
            units = ", ".join(dict.fromkeys(v["unit"] for v in variables if v["unit"])) or "-"
            symbol, equation = slave_class.symbols[base]
            row = rows.setdefault(pattern, dict(declared_by=[], unit=units, symbol=symbol, equation=equation,
                                                description=_description(variables),
                                                default=_defaults([(_split(v["name"])[1], v["start"])
                                                                   for v in variables])))
            row["declared_by"].append(unit)
    return rows


def render_parameters():
    """The generated section of docs/controller.md: one row per parameter name pattern."""
    lines = [PARAMETERS_BEGIN, "",
             "| parameter (scenario key) | unit | default | meaning | symbol | equation | units |",
             "|---|---|---|---|---|---|---|"]
    for pattern, row in _parameter_rows().items():
        cells = (f"`{pattern}`", row["unit"], row["default"], row["description"], row["symbol"],
                 row["equation"], ", ".join(row["declared_by"]))
        lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
    return "\n".join(lines + ["", PARAMETERS_END])


def with_parameters(text):
    """`text` (docs/controller.md) with its generated section replaced by a fresh one."""
    start, end = text.index(PARAMETERS_BEGIN), text.index(PARAMETERS_END) + len(PARAMETERS_END)
    return text[:start] + render_parameters() + text[end:]
