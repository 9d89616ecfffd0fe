"""docs/interfaces.md generated from the units' own declarations, so the contract cannot drift.

`python -m cosim interfaces` rewrites the file; a test fails when it is out of date. Structured
names of one matrix (M_a[1,1] .. M_a[6,6]) are listed as one row.
"""
import importlib
import re

from .catalog import CATALOG

HEADER = """# Unit interfaces

The FMI 2.0 variables of every unit of the project: name, causality, unit, start value, description.
This file is generated from the units' declarations by `python -m cosim interfaces` (a test checks
that it is current); the same names, units, causalities and start values are declared in each built
FMU's modelDescription.xml. Frames and sign conventions: eta = [x y z phi theta psi] earth-fixed NED
(z down), nu = [u v w p q r] body-fixed FRD at O'; forces and moments X Y Z K M N in the body frame at
O' (SNAME). Parameters are `fixed` (set before initialisation) unless marked tunable.
"""


def _rows(variables):
    grouped = []
    for var in variables:
        match = re.fullmatch(r"(\w+)\[([\d,]+)\]", var["name"])
        if match and grouped and grouped[-1]["base"] == match.group(1):
            grouped[-1]["last"] = match.group(2)
            grouped[-1]["units"].add(var["unit"])
            if var["start"]:
                grouped[-1]["nonzero"].append(f"[{match.group(2)}] = {var['start']:.6g}")
            continue
        grouped.append(dict(var, base=match.group(1) if match else None,
                            first=match.group(2) if match else None, last=None, units={var["unit"]},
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
        yield f"| `{name}` | {causality} | {units} | {start} | {description} |"


def render():
    parts = [HEADER]
    for entry in CATALOG.values():
        module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
        slave_class = getattr(module, entry.cls)
        slave = slave_class(instance_name="doc", resources=None)
        parts.append(f"\n## `{entry.name}` (FMU model identifier `{entry.cls}`)\n\n{slave_class.description}\n")
        parts.append("| variable | causality | unit | start | description |\n|---|---|---|---|---|")
        order = {"input": 0, "output": 1, "parameter": 2}
        variables = sorted(slave.describe(), key=lambda v: (order.get(v["causality"], 3), v["vr"]))
        parts.extend(_rows(variables))
    return "\n".join(parts) + "\n"
