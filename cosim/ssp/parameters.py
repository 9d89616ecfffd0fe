"""The parameter bindings of an SSP (SSP 1.0: ssd:ParameterBindings in "System Structure
Description"; the ssv:ParameterSet they hold inline or name in an .ssv file, "System Structure
Parameter Values") as the units' parameters and input start values."""
from ..errors import CosimError
from .document import children, resolve_source
from .xml import local_name, parse, qname


def bind_parameters(ssd, system, units, variables):
    """The parameter bindings into the units' parameters (and inputs, for input variables): the
    components' own, then the system's, named COMPONENT.VARIABLE; a later binding overrides."""
    def bind(unit, var_name, param, label, lines):
        fmi_type, value = _parameter_value(param, label, lines)
        var = variables[unit].get(var_name)
        section = "inputs" if var is not None and var.causality == "input" else "parameters"
        if var is not None and var.type == "Real" and fmi_type in ("Real", "Integer"):
            value = float(value)
        units[unit][section].pop(var_name, None)       # a later binding overrides an earlier one
        units[unit][section][var_name] = value
        ssd.loc[("units", unit, section, var_name)] = f"{label}:{lines.get(param)}"

    for el in children(system, "Elements"):
        for param, name, label, lines in _parameters(ssd, el):
            bind(el.get("name"), name, param, label, lines)
    for param, name, label, lines in _parameters(ssd, system):
        unit, dot, var_name = name.partition(".")
        if not dot or unit not in units:
            raise CosimError(f"system parameter {name!r} does not name a component's variable "
                             "(COMPONENT.VARIABLE)", where=f"{label}:{lines.get(param)}",
                             hint=f"the components are: {', '.join(units)}")
        bind(unit, var_name, param, label, lines)


def _parameters(ssd, owner):
    """(ssv:Parameter, its name without the binding's prefix, its file's label and lines) of the
    parameter bindings of an element (a component or the system)."""
    for pset, prefix, label, lines in _parameter_sets(ssd, owner):
        for param in pset.iter(qname("ssv", "Parameter")):
            name = param.get("name", "")
            if prefix and name.startswith(prefix):
                name = name[len(prefix):]
            yield param, name, label, lines


def _parameter_sets(ssd, owner):
    """[(ssv:ParameterSet element, prefix, its file's label, its lines)] of an element's bindings:
    inline, or in the .ssv file a binding's `source` names."""
    found = []
    for binding in children(owner, "ParameterBindings"):
        if local_name(binding.tag) != "ParameterBinding":
            continue
        if binding.find(qname("ssd", "ParameterMapping")) is not None:
            raise CosimError("parameter mappings (ssm) are not supported", where=ssd.at(binding),
                             hint="give the values directly in an ssv:ParameterSet")
        prefix = binding.get("prefix", "")
        source = binding.get("source")
        if source:
            path = resolve_source(ssd, source, binding)
            label = ssd.locate(path)
            root, lines = parse(path.read_bytes(), label)
            if local_name(root.tag) != "ParameterSet":
                raise CosimError(f"{source!r} is not an ssv:ParameterSet", where=label)
            found.append((root, prefix, label, lines))
        else:
            values = binding.find(qname("ssd", "ParameterValues"))
            pset = None if values is None else values.find(qname("ssv", "ParameterSet"))
            if pset is None:
                raise CosimError("a parameter binding without `source` must hold ssd:ParameterValues/"
                                 "ssv:ParameterSet", where=ssd.at(binding))
            found.append((pset, prefix, ssd.label, ssd.lines))
    return found


def _parameter_value(param, label, lines):
    """(FMI type, value) of an ssv:Parameter (of the file `label` with `lines`)."""
    for el in param:
        fmi_type = local_name(el.tag)
        if fmi_type in ("Real", "Integer", "Boolean", "String"):
            return fmi_type, _typed_value(param, el, fmi_type, label, lines)
        if fmi_type in ("Enumeration", "Binary"):
            raise CosimError(f"parameter {param.get('name')!r} is an {fmi_type}, which this master does not take",
                             where=f"{label}:{lines.get(el)}", hint="give it as an Integer or remove it")
    raise CosimError(f"parameter {param.get('name')!r} has no value element (ssv:Real, ...)",
                     where=f"{label}:{lines.get(param)}")


def _typed_value(param, el, fmi_type, label, lines):
    """The `value` of an ssv:Real, Integer, Boolean or String element, as that type."""
    text = el.get("value")
    if text is None:
        raise CosimError(f"parameter {param.get('name')!r} has no value", where=f"{label}:{lines.get(el)}")
    try:
        if fmi_type == "Real":
            return float(text)
        if fmi_type == "Integer":
            return int(text)
        if fmi_type == "Boolean":
            if text.strip().lower() not in ("true", "false", "1", "0"):
                raise ValueError(text)
            return text.strip().lower() in ("true", "1")
        return text
    except ValueError:
        raise CosimError(f"parameter {param.get('name')!r}: {text!r} is not a valid {fmi_type}",
                         where=f"{label}:{lines.get(el)}") from None
