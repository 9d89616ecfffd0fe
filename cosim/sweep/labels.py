"""Names and units of a sweep table's columns as people read them: `pickups.0.peak_heave_deviation_m` is
"peak heave deviation, pick-up 1 [cm]"; lengths in cm, as every figure of the mission draws them."""
import re

# a column's last word -> (unit shown, factor from the table's SI value)
UNITS = {"m": ("cm", 100.0), "deg": ("deg", 1.0), "s": ("s", 1.0), "kg": ("kg", 1.0), "hz": ("Hz", 1.0),
         "rel": ("%", 100.0), "fraction": ("%", 100.0), "n": ("N", 1.0), "nm": ("N m", 1.0)}


def _words(name):
    """The words of a column's name and the key of a mapping it ends in: `thrusters.peak_thrust_fraction.max`
    is (['peak', 'thrust', 'fraction'], 'max'), `payload_kg` (['payload', 'kg'], None)."""
    parts = [p for p in name.split(".") if not p.isdigit()]
    if len(parts) > 1 and "_" not in parts[-1]:
        return parts[-2].split("_"), parts[-1]
    return parts[-1].split("_"), None


def unit_of(name):
    """(the unit a column is shown in or None, the factor from the table's SI value)."""
    words = _words(name)[0]
    return UNITS[words[-1].lower()] if len(words) > 1 and words[-1].lower() in UNITS else (None, 1.0)


def quantity(name):
    """(label, factor) of a column name: its words, the pick-up or item number, the unit in brackets."""
    words, key = _words(name)
    unit, factor = unit_of(name)
    text = " ".join(words[:-1] if unit else words) + (f" ({key})" if key else "")
    parts = name.split(".")
    item = next((p for p in parts if p.isdigit()), None)
    if item is not None:
        text += f", pick-up {int(item) + 1}" if parts[0] == "pickups" else f", {parts[0]} {item}"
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
    shown = {m: quantity(m) for m in metrics}
    heads = ["case", *params, "status"] + [label for label, _ in shown.values()]
    body = []
    for row in table.select(columns).to_pylist():
        cells = []
        for name in columns:
            value = scaled(row[name], shown[name][1]) if name in shown else row[name]
            cells.append("-" if value is None else str(value) if not isinstance(value, float) else
                         f"{value:.3g}" if name in shown else f"{value:g}")
        body.append(cells)
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(heads)]
    line = lambda cells: "  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths)))  # noqa: E731
    return [line(heads), line(["-" * w for w in widths])] + [line(r) for r in body]
