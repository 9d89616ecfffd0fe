"""docs/interfaces.md generated from the units' own declarations, so the contract cannot drift.

`python -m cosim interfaces` rewrites the file; a test fails when it is out of date. Structured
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
    return "\n".join(parts) + "\n"
