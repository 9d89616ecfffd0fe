"""String values in an export: written out as the Real, Integer and Boolean parameters they stand for.

OMSimulator (2.1.3) imports no String connector and no `ssv:String` parameter value: it logs
`[NewConnector] Failed to import connector ... with type "String"` and `[importStartValuesHelper] ...
Unknown ParameterBinding-type`, and the FMU keeps its own start value (OMSimulator Connector.cpp,
Values.cpp; OpenModelica/OpenModelica#11514). Only Real, Integer, Boolean (and Enumeration) get
through. A String a scenario gives a unit (the navigation unit's `preset`) would then be lost, and
the unit would run with its default.

`expand_strings` finds out what such a String stands for from the FMU itself: it initialises the FMU
twice, with every start value of the scenario and with the same values but no String, and reads back
every Real, Integer and Boolean parameter after fmi2ExitInitializationMode. The parameters that read
differently are what the String sets; the export writes them as explicit parameters with the values
read (besides the String, for the importers that take it). Two more initialisations check that the
unit then reads the same parameters whichever of the two an importer applies: with the String and
the explicit parameters, and with the explicit parameters alone. This needs an FMU that reads back a
parameter as the value in use (our navigation unit does: docs/navigation.md); a String whose effect
shows in no parameter, or an FMU that cannot be probed, is left as it is with a warning that names
the unit, the parameter, the value and that OMSimulator drops it.
"""
from dataclasses import dataclass, field

TAKEN = ("Real", "Integer", "Boolean")       # the types every SSP importer takes


@dataclass
class Expansion:
    """What the export does with the dropped-by-some-importers values of one unit."""
    unit: str
    strings: list                             # [(Variable, value)]: the values no importer may need
    explicit: list = field(default_factory=list)   # [(Variable, value)] written out for them
    warnings: list = field(default_factory=list)

    def lines(self):
        if self.explicit:
            given = ", ".join(f"{var.name} = {value!r}" for var, value in self.strings)
            yield (f"{self.unit}: {given} written out as {len(self.explicit)} explicit "
                   f"Real/Integer/Boolean parameters (the values the unit uses with it; OMSimulator drops "
                   f"ssv:String values): {', '.join(var.name for var, _ in self.explicit)}")


def _same(a, b):
    return a == b or (a != a and b != b)     # NaN reads back as NaN


def _probe(unit, values, parameters, start, stop):
    """The values of `parameters` after initialising a fresh instance of the FMU of `unit` with `values`."""
    from ..units.fmu import FmuUnit
    probe = FmuUnit(f"{unit.name}_probe", unit.path)
    try:
        probe.setup(start, stop)
        for var, value in values:
            probe.set_values([var.vr], [value], var.type)
        probe.enter_initialization()
        probe.exit_initialization()
        read = {}
        for fmi_type in TAKEN:
            chosen = [var for var in parameters if var.type == fmi_type]
            if chosen:
                read.update(zip((var.name for var in chosen), probe.getter(fmi_type)([v.vr for v in chosen])))
        return read
    finally:
        probe.terminate()


def expand_strings(system):
    """{unit: Expansion} for every unit given a value of a type some importer drops (String)."""
    from ..system import TICKS_PER_SECOND
    from ..units.fmu import FmuUnit
    start, stop = system.start_ticks / TICKS_PER_SECOND, system.stop_ticks / TICKS_PER_SECOND
    expansions = {}
    for name, unit in system.units.items():
        values = system.start_values.get(name) or []
        strings = [(var, value) for var, value in values if var.type not in TAKEN]
        if not strings:
            continue
        expansion = expansions[name] = Expansion(name, strings)
        lost = [(var, value) for var, value in strings if not _same(value, var.start)]
        if not lost:
            continue                          # the FMU's own start values: nothing is lost
        parameters = [var for var in unit.variables.values()
                      if var.causality == "parameter" and var.type in TAKEN]
        kept = [(var, value) for var, value in values if var.type in TAKEN]
        given = {var.name for var, _ in kept}
        problem = None
        if not isinstance(unit, FmuUnit):
            problem = f"a {unit.adapter} unit cannot be probed for what it stands for"
        else:
            try:
                full = _probe(unit, values, parameters, start, stop)
                without = _probe(unit, kept, parameters, start, stop)
                explicit = [(var, full[var.name]) for var in parameters
                            if var.name not in given and not _same(full[var.name], without[var.name])]
                if not explicit:
                    problem = "no Real, Integer or Boolean parameter of the unit shows its effect"
                else:
                    checks = (_probe(unit, kept + explicit, parameters, start, stop),
                              _probe(unit, values + explicit, parameters, start, stop))
                    if any(not _same(check[n], full[n]) for check in checks for n in full):
                        problem = ("the unit reads different parameters with the explicit values than "
                                   "with the String")
                    else:
                        expansion.explicit = explicit
            except Exception as exc:          # a probe that fails must not fail the export
                problem = f"probing the FMU failed ({exc})"
        if problem:
            for var, value in lost:
                expansion.warnings.append(
                    f"{name}.{var.name} = {value!r} is a {var.type} parameter value: OMSimulator drops "
                    f"ssv:{var.type} values (the FMU then keeps its start value {var.start!r}) and it could "
                    f"not be written out as Real/Integer/Boolean parameters: {problem}")
    return expansions
