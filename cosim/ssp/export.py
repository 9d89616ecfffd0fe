"""`export`: a scenario's system as an SSP 1.0 archive, its events as an OSP scenario file."""
import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

from ..build import DEFAULT_OUT
from ..errors import CosimError
from ..loop_delay import jacobi_mismatches
from ..system import TICKS_PER_SECOND, build_system, to_ticks
from .strings import expand_strings
from .xml import COSIM_TYPE, FMU_TYPE, OMS_TYPE, OSP_TYPE, PREFIXES, SSD_NAME, number, value_text

_ZIP_DATE = (1980, 1, 1, 0, 0, 0)          # fixed member dates: the same scenario gives the same archive
_KINDS = ("input", "output", "parameter", "calculatedParameter")
_TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass
class ExportReport:
    """What an export wrote, and what of the scenario SSP 1.0 could not hold."""
    ssp: Path
    scenario_json: Path
    components: list
    fmus: dict                       # resource name in the archive -> FMU file copied
    connections: int
    transformations: int             # connections with an ssc:LinearTransformation
    parameter_values: int
    events: list                     # one line per scenario event: what became of it
    overrides: int                   # override actions written to the scenario JSON
    step: float
    start: float
    stop: float

    scheme: str = "jacobi"
    order: list = field(default_factory=list)
    warnings: list = field(default_factory=list)     # loop_delay mismatches, dropped Strings, as messages
    expansions: dict = field(default_factory=dict)   # unit -> strings.Expansion (String values written out)

    def lines(self):
        yield (f"wrote {self.ssp}: {len(self.components)} components ({len(self.fmus)} FMUs under "
               f"resources/), {self.connections} connections ({self.transformations} with an "
               f"ssc:LinearTransformation), {self.parameter_values} parameter "
               f"value{'s' if self.parameter_values != 1 else ''}, "
               f"DefaultExperiment {self.start:g} .. {self.stop:g} s, step {self.step:g} s "
               "(OMSimulator FixedStepMaster and libcosim FixedStepAlgorithm annotations)")
        if self.events:
            yield "events: SSP 1.0 cannot express time events; these are NOT in SystemStructure.ssd:"
            for line in self.events:
                yield f"  {line}"
            yield (f"  written as an OSP scenario (libcosim's format: {self.overrides} override "
                   f"action{'s' if self.overrides != 1 else ''}) "
                   f"to {self.scenario_json} and resources/{self.scenario_json.name} in the archive")
        else:
            yield f"events: none (an empty OSP scenario is written to {self.scenario_json})"
        if self.scheme != "jacobi":
            yield (f"note: the scenario exchanges {self.scheme} ({' -> '.join(self.order)}); SSP 1.0 has no "
                   "exchange scheme, so other tools run the system with their own master (libcosim's "
                   "fixed-step algorithm is Jacobi); the order is kept in the uvms-cosim annotation for "
                   "this master")
        for expansion in self.expansions.values():
            for line in expansion.lines():
                yield f"note: {line}"
        for warning in self.warnings:
            yield f"warning: {warning}"


def export(scenario, out, fmu_dir=DEFAULT_OUT, scenario_json=None):
    """Write `scenario` (a path or a loaded Scenario) as the SSP 1.0 archive `out`; see docs/ssp.md."""
    from ..scenario import load
    out = Path(out)
    if out.suffix.lower() != ".ssp":
        raise CosimError(f"the archive {str(out)!r} must end in .ssp", hint="name the output e.g. out.ssp")
    if not hasattr(scenario, "spec"):
        scenario = load(scenario)
    scenario_json = Path(scenario_json) if scenario_json else out.with_name(f"{out.stem}.scenario.json")
    system = build_system(scenario, mode="fmu", fmu_dir=fmu_dir)
    for unit in system.units.values():
        unit.terminate()
    resources, files = _resource_names(system)
    events_resource = f"resources/{scenario_json.name}"
    expansions = expand_strings(system)
    ssd, n_values, n_transformed = _ssd(scenario, system, resources, events_resource, expansions)
    overrides = event_overrides(system)
    document = json.dumps(_scenario_json(scenario, system, overrides), indent=2) + "\n"
    per_event = _describe_events(scenario, system, overrides) if scenario.spec.events else []
    _write_archive(out, ssd, files, events_resource, document.encode())
    scenario_json.parent.mkdir(parents=True, exist_ok=True)
    scenario_json.write_text(document)
    warnings = [m.message(scenario.path) for m in jacobi_mismatches(system)]
    warnings += [w for expansion in expansions.values() for w in expansion.warnings]
    return ExportReport(out, scenario_json, list(system.units), {r: str(p) for p, r in files.items()},
                        len(system.connections), n_transformed, n_values, per_event, len(overrides),
                        scenario.spec.step, scenario.spec.start, scenario.spec.stop, system.scheme,
                        list(system.order), warnings, expansions)


# -- the events: the master's own writes, as an OSP scenario -----------------------------------------

class _Values:
    """A stand-in for the units that records what the event schedule writes, tick by tick."""

    def __init__(self, units, start_values):
        # FMI 2.0 value references are unique per type: every key carries the type
        self.values = {}
        for name, unit in units.items():
            for var in unit.variables.values():
                self.values[name, var.type, var.vr] = var.start if var.start is not None else 0.0
            for var, value in start_values[name]:
                self.values[name, var.type, var.vr] = value
        self.writes = {}

    def unit(self, name):
        return _UnitValues(self, name)


class _UnitValues:
    """One unit of `_Values`: what the event schedule calls on a unit."""

    def __init__(self, values, name):
        self._values, self._name = values, name

    def get_real(self, vrs):          # what a ramp reads at its start
        return [float(self._values.values[self._name, "Real", vr]) for vr in vrs]

    def set_values(self, vrs, values, fmi_type="Real"):
        for vr, value in zip(vrs, values):
            self._values.values[self._name, fmi_type, vr] = value
            self._values.writes[self._name, fmi_type, vr] = value


def event_overrides(system):
    """The master's own writes of the scenario events, as (tick, unit, Variable, value), in time order.

    The event schedule of the master is run against a stand-in for the units: a `set` is one write,
    a ramp one write per communication point (the staircase the master itself produces, with the
    start value it would read: the scenario's value, the FMU's start value or an earlier event's).
    Only writes that change the value last written to the variable become overrides.
    """
    from ..events import EventSchedule
    state = _Values(system.units, system.start_values)
    units = {name: state.unit(name) for name in system.units}
    variables = {(e.unit, e.var.type, e.var.vr): e.var for e in system.events}
    schedule = EventSchedule(system.events)
    last, overrides = {}, []
    tick = system.start_ticks
    while tick < system.stop_ticks:         # the master applies events before the steps from start to stop
        state.writes = {}
        schedule.apply(tick, units)
        for key, value in state.writes.items():
            if key not in last or last[key] != value:
                overrides.append((tick, key[0], variables[key], value))
                last[key] = value
        tick += system.step_ticks
    return overrides


def _describe_events(scenario, system, overrides):
    """One line per scenario event (in the file's order): what it is and what the export made of it."""
    count = {}
    for _, unit, var, _ in overrides:
        count[f"{unit}.{var.name}"] = count.get(f"{unit}.{var.name}", 0) + 1
    lines = []
    for index, event in enumerate(scenario.spec.events):
        line = f"events[{index}]: at {event.at:g} s {event.summary()}"
        if to_ticks(event.at) >= system.stop_ticks:
            line += " (at the stop time: no effect, not written)"
        elif event.every_step:
            line += " (one override per step)"
        lines.append(line)
    if count:
        lines.append("overrides per variable: " + ", ".join(f"{k} {v}" for k, v in count.items()))
    return lines


def _scenario_json(scenario, system, overrides):
    """The OSP scenario (libcosim's JSON) of the overrides: times relative to the start of the run."""
    start = system.start_ticks
    events = []
    for tick, unit, var, value in overrides:
        value = float(value) if var.type == "Real" else value
        events.append({"time": (tick - start) / TICKS_PER_SECOND, "model": unit,
                       "variable": var.name, "action": "override", "value": value})
    return {
        "description": f"Events of scenario {scenario.name!r} exported by uvms-cosim: one override per value "
                       "the master writes (a ramp: one per communication point). Times are relative to "
                       "the time the scenario is loaded, i.e. the start of the run.",
        "events": events,
        # libcosim resets every overridden variable once no event is left and `end` has passed:
        # `end` at the stop time keeps the last values held until the run is over.
        "end": (system.stop_ticks - start) / TICKS_PER_SECOND,
    }


# -- the archive ---------------------------------------------------------------------------------------

def _resource_names(system):
    """({unit: resource name}, {FMU file: resource name}): one name in the archive per distinct FMU file."""
    by_path = {}
    for name, unit in system.units.items():
        path = Path(unit.path).resolve()
        if path in by_path:
            continue
        candidate = f"{path.stem}.fmu"
        if candidate in by_path.values():
            candidate = f"{path.stem}_{name}.fmu"
        by_path[path] = candidate
    return {name: by_path[Path(unit.path).resolve()] for name, unit in system.units.items()}, by_path


def _write_archive(out, ssd, files, events_resource, document):
    """The ZIP archive `out` (written whole, then moved into place): the .ssd, the FMUs, the events."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    try:
        with zipfile.ZipFile(tmp, "w") as archive:
            _zip_write(archive, SSD_NAME, ssd)
            for path, resource in sorted(files.items(), key=lambda item: item[1]):
                _zip_write(archive, f"resources/{resource}", path.read_bytes(), compress=False)
            _zip_write(archive, events_resource, document)
        os.replace(tmp, out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise CosimError(f"cannot write the archive: {exc.strerror or exc}", where=str(out),
                         hint="check that the output folder is writable") from None


def _zip_write(archive, name, data, compress=True):
    info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    info.external_attr = 0o644 << 16
    archive.writestr(info, data)


# -- SystemStructure.ssd -------------------------------------------------------------------------------

def _sub(parent, tag, **attrs):
    return ET.SubElement(parent, tag, {k.rstrip("_"): v for k, v in attrs.items() if v is not None})


def _ssd(scenario, system, resources, events_resource, expansions):
    """(the .ssd as bytes, parameter values written, connections with a LinearTransformation)."""
    root = ET.Element("ssd:SystemStructureDescription",
                      {**{f"xmlns:{p}": uri for p, uri in PREFIXES.items()},
                       "name": scenario.name, "version": "1.0", "generationTool": "uvms-cosim"})
    if scenario.spec.description:
        root.set("description", scenario.spec.description.strip())
    sys_el = _sub(root, "ssd:System", name="root")
    units_used, n_values = _components(_sub(sys_el, "ssd:Elements"), system, resources, expansions)
    n_transformed = _connections(_sub(sys_el, "ssd:Connections"), system)
    _system_annotations(_sub(sys_el, "ssd:Annotations"), scenario, system, events_resource)
    if units_used:
        _units(_sub(root, "ssd:Units"), units_used)
    _experiment(root, scenario)
    ET.indent(root, "  ")
    body = ET.tostring(root, encoding="unicode")
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n").encode(), n_values, n_transformed


def _components(elements, system, resources, expansions):
    """One ssd:Component per unit; ({unit name: its base unit} of the connectors, parameter values)."""
    units_used, n_values = {}, 0
    for name, unit in system.units.items():
        comp = _sub(elements, "ssd:Component", name=name, type=FMU_TYPE, source=f"resources/{resources[name]}")
        connectors = _sub(comp, "ssd:Connectors")
        for var in unit.variables.values():
            if var.causality not in _KINDS or var.type not in _TYPES:
                continue
            conn = _sub(connectors, "ssd:Connector", name=var.name, kind=var.causality)
            unit_name = var.physical_unit if var.type == "Real" and var.physical_unit and var.base else None
            _sub(conn, f"ssc:{var.type}", unit=unit_name)
            if unit_name:
                units_used[unit_name] = var.base
        values = system.start_values.get(name) or []
        expansion = expansions.get(name)
        explicit = expansion.explicit if expansion else []
        if values:
            _parameter_set(comp, name, values, expansion)
            n_values += len(values) + len(explicit)
    return units_used, n_values


def _parameter_set(comp, name, values, expansion=None):
    """The unit's parameters and input start values, inline, named relative to the component; after
    them, the explicit parameters its String values stand for (strings.py), behind a comment."""
    binding = _sub(_sub(comp, "ssd:ParameterBindings"), "ssd:ParameterBinding")
    pset = _sub(_sub(binding, "ssd:ParameterValues"), "ssv:ParameterSet", version="1.0", name=name)
    params = _sub(pset, "ssv:Parameters")
    for var, value in values:
        param = _sub(params, "ssv:Parameter", name=var.name)
        _sub(param, f"ssv:{var.type}", value=value_text(var.type, value))
    if expansion and expansion.explicit:
        given = ", ".join(f"{var.name} = \"{value}\"" for var, value in expansion.strings)
        given = given.replace("--", "- -")       # no "--" inside an XML comment
        params.append(ET.Comment(f" {given}, written out: OMSimulator drops ssv:String values; the unit "
                                 "reads the same parameters with either "))
        for var, value in expansion.explicit:
            param = _sub(params, "ssv:Parameter", name=var.name)
            _sub(param, f"ssv:{var.type}", value=value_text(var.type, value))


def _connections(connections, system):
    """One ssd:Connection per driven input; the number with an ssc:LinearTransformation."""
    n_transformed = 0
    for c in system.connections:
        transformed = c.factor != 1.0 or c.offset != 0.0
        conn = _sub(connections, "ssd:Connection", startElement=c.src, startConnector=c.src_var.name,
                    endElement=c.dst, endConnector=c.dst_var.name,
                    suppressUnitConversion="true" if transformed else None)
        if transformed:
            # the conversion itself: no tool may convert by the connectors' units on top of it
            _sub(conn, "ssc:LinearTransformation", factor=number(c.factor), offset=number(c.offset))
            n_transformed += 1
    return n_transformed


def _system_annotations(annotations, scenario, system, events_resource):
    """OMSimulator's fixed-step master, and ours: scheme, order, recording and where the events are."""
    oms = _sub(_sub(_sub(annotations, "ssc:Annotation", type=OMS_TYPE), "oms:Annotations"),
               "oms:SimulationInformation")
    _sub(oms, "oms:FixedStepMaster", description="oms-ma", stepSize=number(scenario.spec.step),
         absoluteTolerance="0.0001", relativeTolerance="0.0001")
    ours = _sub(_sub(annotations, "ssc:Annotation", type=COSIM_TYPE), "cosim:Scenario",
                name=scenario.name, algorithm=system.scheme, order=" ".join(system.order),
                recordInterval=number(system.record_every * system.step_ticks / TICKS_PER_SECOND),
                events=events_resource)
    for pattern in scenario.spec.output.record:
        _sub(ours, "cosim:Record", pattern=pattern)


def _units(units_el, units_used):
    """The ssc:Unit definitions (SI exponents, factor, offset) the connectors name."""
    for unit_name, (exponents, factor, offset) in sorted(units_used.items()):
        unit_el = _sub(units_el, "ssc:Unit", name=unit_name)
        attrs = {base: str(exp) for base, exp in exponents}
        if factor != 1.0:
            attrs["factor"] = number(factor)
        if offset != 0.0:
            attrs["offset"] = number(offset)
        _sub(unit_el, "ssc:BaseUnit", **attrs)


def _experiment(root, scenario):
    """The ssd:DefaultExperiment, with OMSimulator's result file and libcosim's fixed-step algorithm.

    OMSimulator reads only the first ssc:Annotation of the experiment, so its own comes first, with a
    `signalFilter` (".*": every signal; an absent one names a resource "" it fails to find); libcosim
    reads every annotation for its type.
    """
    spec = scenario.spec
    experiment = _sub(root, "ssd:DefaultExperiment", startTime=number(spec.start), stopTime=number(spec.stop))
    annotations = _sub(experiment, "ssd:Annotations")
    _sub(_sub(_sub(annotations, "ssc:Annotation", type=OMS_TYPE), "oms:Annotations"), "oms:SimulationInformation",
         resultFile=f"{scenario.name}_res.csv", loggingInterval="0", bufferSize="1", signalFilter=".*")
    osp = _sub(_sub(annotations, "ssc:Annotation", type=OSP_TYPE), "osp:Algorithm")
    _sub(osp, "osp:FixedStepAlgorithm", baseStepSize=number(spec.step))
