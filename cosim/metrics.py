"""Run metrics printed in the summary and stored in the sidecar, computed from the recorded columns.

Each reporter looks for the columns it understands (by the interface names of docs/interfaces.md)
and returns nothing when they were not recorded, so the master stays ignorant of what a unit is.
"""
import re

import numpy as np


def saturation(columns, data):
    """Time each thruster spent saturated: the final value of every recorded `UNIT.t_sat_i`."""
    found = {}
    for index, name in enumerate(columns):
        match = re.fullmatch(r"(\w+)\.t_sat_(\d+)", name)
        if match and len(data):
            found.setdefault(match.group(1), {})[int(match.group(2))] = float(data[-1, index])
    metrics = {}
    for unit, times in found.items():
        metrics[f"{unit}.time_saturated_s"] = {str(i): t for i, t in sorted(times.items())}
        metrics[f"{unit}.time_any_saturated_s"] = _any_saturated(unit, columns, data)
    return metrics


def _any_saturated(unit, columns, data):
    flags = [i for i, name in enumerate(columns) if re.fullmatch(rf"{unit}\.sat_\d+", name)]
    if not flags or len(data) < 2:
        return None
    dt = np.diff(data[:, 0])
    return float(np.sum(dt * (data[1:, flags].max(axis=1) > 0.5)))


REPORTERS = [saturation]


def compute(columns, rows):
    data = np.asarray(rows, dtype=float).reshape(len(rows), len(columns))
    metrics = {}
    for reporter in REPORTERS:
        metrics.update(reporter(columns, data))
    return metrics


def describe(metrics):
    """Lines for the run summary."""
    lines = []
    for key, value in metrics.items():
        if key.endswith(".time_saturated_s"):
            unit = key.split(".")[0]
            worst = max(value.values()) if value else 0.0
            busy = ", ".join(f"#{i} {t:.2f} s" for i, t in value.items() if t > 0) or "none"
            total = metrics.get(f"{unit}.time_any_saturated_s")
            lines.append(f"saturation of {unit}: worst thruster {worst:.2f} s; per thruster: {busy}"
                         + (f"; any thruster {total:.2f} s" if total is not None else ""))
    return lines
