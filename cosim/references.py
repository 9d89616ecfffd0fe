"""Variables of units by reference, `UNIT.VARIABLE` (a scenario's connections, events, parameters and
record): their lookup and, for a name that is not there, the did-you-mean and the listing of what is."""
import difflib
import re

def suggest(name, choices):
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


def listing(unit_name, variables):
    names = list(variables)
    more = f" and {len(names) - 12} more" if len(names) > 12 else ""
    return (f"{unit_name}'s variables are {', '.join(names[:12])}{more} (`python -m cosim info BUILTIN-OR-FMU` "
            "lists them with units)")


def lookup(scenario, keys, units, ref):
    """(unit name, Variable) of 'unit.variable', or a CosimError at `keys`."""
    unit_name, dot, var_name = ref.partition(".")
    if not dot or not var_name:
        raise scenario.error(keys, f"{ref!r} is not of the form UNIT.VARIABLE")
    if unit_name not in units:
        raise scenario.error(keys, f"unknown unit {unit_name!r} in {ref!r}",
                             hint=suggest(unit_name, units) or f"the units are: {', '.join(units)}")
    variables = units[unit_name].variables
    if var_name not in variables:
        raise scenario.error(keys, f"unit {unit_name!r} has no variable {var_name!r}",
                             hint=suggest(var_name, variables) or listing(unit_name, variables))
    return unit_name, variables[var_name]
