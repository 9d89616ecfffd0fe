"""Names and units of a sweep table's columns as people read them: `pickups.0.peak_heave_deviation_m` is
"peak heave deviation, pick-up 1 [cm]"; lengths in cm, as every figure of the mission draws them."""
import re

# a column's last word -> (unit shown, factor from the table's SI value)
UNITS = {"m": ("cm", 100.0), "deg": ("deg", 1.0), "s": ("s", 1.0), "kg": ("kg", 1.0), "hz": ("Hz", 1.0),
         "rel": ("%", 100.0), "n": ("N", 1.0), "nm": ("N m", 1.0)}


def quantity(name):
    """(label, factor) of a column name: its words, the pick-up or item number, the unit in brackets."""
    parts = name.split(".")
    item = next((int(p) for p in parts if p.isdigit()), None)
    words = [p for p in parts if not p.isdigit()][-1].split("_")
    unit, factor = None, 1.0
    if len(words) > 1 and words[-1].lower() in UNITS:
        unit, factor = UNITS[words.pop().lower()]
    text = " ".join(words)
    if item is not None:
        text += f", {'pick-up' if parts[0] == 'pickups' else parts[0]} {item + 1}"
    text = re.sub(r"\bU16 11\b", "U16(1,1)", re.sub(r"\brms\b", "RMS", text))
    return (f"{text} [{unit}]" if unit else text), factor


def scaled(value, factor):
    """A table value in the unit `quantity` shows (non-numbers as they are)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * factor


def table_lines(table, params, metrics):
    """The console table of a finished sweep: a row per case with its parameters, status and `metrics`
    (names of the table's columns; absent ones left out), aligned, in the units `quantity` gives."""
    metrics = [m for m in dict.fromkeys(metrics) if m in table.column_names]
    columns = ["case", *params, "status", *metrics]
    heads = ["case", *params, "status"] + [quantity(m)[0] for m in metrics]
    body = []
    for row in table.select(columns).to_pylist():
        cells = []
        for name in columns:
            value = scaled(row[name], quantity(name)[1]) if name in metrics else row[name]
            cells.append("-" if value is None else str(value) if not isinstance(value, float) else
                         f"{value:.3g}" if name in metrics else f"{value:g}")
        body.append(cells)
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(heads)]
    line = lambda cells: "  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths)))  # noqa: E731
    return [line(heads), line(["-" * w for w in widths])] + [line(r) for r in body]
