"""SSP 1.0 (System Structure and Parameterization): a scenario as an .ssp archive, and an .ssp as a scenario.

`export` writes a scenario's system as an SSP 1.0 archive: `SystemStructure.ssd` (one component per
unit, every expanded connection, unit conversions as `ssc:LinearTransformation`, the scenario's
parameters and input start values as inline parameter bindings, the default experiment, the
fixed-step annotations of OMSimulator and libcosim, and an annotation of our own with the exchange
scheme and the recorded variables) and the FMUs under `resources/`. SSP 1.0 has no time events: the
scenario's events are reported and written as an OSP scenario file (libcosim's JSON format of
timed `override` actions) beside the archive and inside it.

`load` reads an SSP (an .ssp archive, its extracted folder or a .ssd file), from this project or
another tool, into an object that `build_system` and `Execution` take as they take a scenario:
components become `fmu:` units (extracted safely), parameter bindings become parameters and input
start values, connections are checked against the conversion our master derives from the FMUs'
units, the default experiment gives start and stop, and the step comes from the caller, the
OMSimulator annotation or the libcosim annotation. Events come from an OSP scenario file.

`run_libcosim` runs an archive in libcosim (libcosimpy) and returns the trajectories, for the
comparison of docs/ssp.md. Everything is described in docs/ssp.md.
"""
import dataclasses
import hashlib
import json
import math
import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from urllib.parse import unquote, urlparse
from xml.etree import ElementTree as ET

from .build import DEFAULT_OUT
from .errors import CosimError
from .system import TICKS_PER_SECOND, build_system as _build_system, conversion, to_ticks

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
COSIM = "urn:uvms-cosim:ssp:1"
PREFIXES = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "oms": OMS, "osp": OSP, "cosim": COSIM}

FMU_TYPE = "application/x-fmu-sharedlibrary"
OMS_TYPE = "org.openmodelica"              # OMSimulator's annotations
OSP_TYPE = "com.opensimulationplatform"    # libcosim's annotations
COSIM_TYPE = "uvms-cosim"                  # ours: exchange scheme, order, recorded variables, events
SSD_NAME = "SystemStructure.ssd"
DEFAULT_EXTRACT = Path("build") / "ssp"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)          # fixed member dates: the same scenario gives the same archive
_KINDS = ("input", "output", "parameter", "calculatedParameter")
_TYPES = ("Real", "Integer", "Boolean", "String")


def _q(prefix, local):
    return f"{{{PREFIXES[prefix]}}}{local}"


def _num(value):
    """A number as SSP text: floats in their shortest exact form (repr), so they read back bit-exact."""
    return repr(float(value))


def _text(var_type, value):
    if var_type == "Real":
        return _num(value)
    if var_type == "Boolean":
        return "true" if value else "false"
    return str(int(value)) if var_type == "Integer" else str(value)


# == export ==========================================================================================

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
        parent = self

        class _Unit:
            def get_real(self, vrs):          # what a ramp reads at its start
                return [float(parent.values[name, "Real", vr]) for vr in vrs]

            def set_values(self, vrs, values, kind="Real"):
                for vr, value in zip(vrs, values):
                    parent.values[name, kind, vr] = value
                    parent.writes[name, kind, vr] = value
        return _Unit()


def event_overrides(system):
    """The master's own writes of the scenario events, as (tick, unit, Variable, value), in time order.

    The event schedule of the master is run against a stand-in for the units: a `set` is one write,
    a ramp one write per communication point (the staircase the master itself produces, with the
    start value it would read: the scenario's value, the FMU's start value or an earlier event's).
    Only writes that change the value last written to the variable become overrides.
    """
    from .events import EventSchedule
    state = _Values(system.units, system.start_values)
    units = {name: state.unit(name) for name in system.units}
    variables = {(e.unit, e.var.type, e.var.vr): e.var for e in system.events}
    schedule = EventSchedule(system.events, system.step_ticks)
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
        if event.set is not None:
            line = f"events[{index}]: at {event.at:g} s set {event.set} = {event.value!r}"
        else:
            line = f"events[{index}]: at {event.at:g} s ramp {event.ramp} to {event.to:g} over {event.duration:g} s"
        if to_ticks(event.at) >= system.stop_ticks:
            line += " (at the stop time: no effect, not written)"
        elif event.ramp is not None:
            line += " (one override per step)"
        lines.append(line)
    if count:
        lines.append("overrides per variable: " + ", ".join(f"{k} {v}" for k, v in count.items()))
    return lines


def _scenario_json(scenario, system, overrides):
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


def _resource_names(system):
    """A resource name in the archive for every distinct FMU file of the system."""
    names, by_path = {}, {}
    for name, unit in system.units.items():
        path = Path(unit.path).resolve()
        if path in by_path:
            continue
        candidate = f"{path.stem}.fmu"
        if candidate in names.values():
            candidate = f"{path.stem}_{name}.fmu"
        by_path[path] = candidate
        names[path] = candidate
    return {name: by_path[Path(unit.path).resolve()] for name, unit in system.units.items()}, by_path


def _sub(parent, tag, **attrs):
    return ET.SubElement(parent, tag, {k.rstrip("_"): v for k, v in attrs.items() if v is not None})


def _ssd(scenario, system, resources, events_resource):
    spec = scenario.spec
    root = ET.Element("ssd:SystemStructureDescription",
                      {**{f"xmlns:{p}": uri for p, uri in PREFIXES.items()},
                       "name": scenario.name, "version": "1.0", "generationTool": "uvms-cosim"})
    if spec.description:
        root.set("description", spec.description.strip())
    sys_el = _sub(root, "ssd:System", name="root")
    elements = _sub(sys_el, "ssd:Elements")
    units_used = {}
    n_values = 0
    for name, unit in system.units.items():
        comp = _sub(elements, "ssd:Component", name=name, type=FMU_TYPE, source=f"resources/{resources[name]}")
        connectors = _sub(comp, "ssd:Connectors")
        for var in unit.variables.values():
            if var.causality not in _KINDS or var.type not in _TYPES:
                continue
            conn = _sub(connectors, "ssd:Connector", name=var.name, kind=var.causality)
            unit_name = var.unit if var.type == "Real" and var.unit and var.base else None
            _sub(conn, f"ssc:{var.type}", unit=unit_name)
            if unit_name:
                units_used[unit_name] = var.base
        values = system.start_values.get(name) or []
        if values:
            bindings = _sub(comp, "ssd:ParameterBindings")
            binding = _sub(bindings, "ssd:ParameterBinding")
            pvalues = _sub(binding, "ssd:ParameterValues")
            pset = _sub(pvalues, "ssv:ParameterSet", version="1.0", name=name)
            params = _sub(pset, "ssv:Parameters")
            for var, value in values:
                param = _sub(params, "ssv:Parameter", name=var.name)
                _sub(param, f"ssv:{var.type}", value=_text(var.type, value))
                n_values += 1
    connections = _sub(sys_el, "ssd:Connections")
    n_transformed = 0
    for c in system.connections:
        transformed = c.factor != 1.0 or c.offset != 0.0
        conn = _sub(connections, "ssd:Connection", startElement=c.src, startConnector=c.src_var.name,
                    endElement=c.dst, endConnector=c.dst_var.name,
                    suppressUnitConversion="true" if transformed else None)
        if transformed:
            # the conversion itself: no tool may convert by the connectors' units on top of it
            _sub(conn, "ssc:LinearTransformation", factor=_num(c.factor), offset=_num(c.offset))
            n_transformed += 1
    step = _num(spec.step)
    annotations = _sub(sys_el, "ssd:Annotations")
    oms = _sub(_sub(_sub(annotations, "ssc:Annotation", type=OMS_TYPE), "oms:Annotations"),
               "oms:SimulationInformation")
    _sub(oms, "oms:FixedStepMaster", description="oms-ma", stepSize=step,
         absoluteTolerance="0.0001", relativeTolerance="0.0001")
    ours = _sub(_sub(annotations, "ssc:Annotation", type=COSIM_TYPE), "cosim:Scenario",
                name=scenario.name, algorithm=system.scheme, order=" ".join(system.order),
                recordInterval=_num(system.record_every * system.step_ticks / TICKS_PER_SECOND),
                events=events_resource)
    for pattern in spec.output.record:
        _sub(ours, "cosim:Record", pattern=pattern)
    if units_used:
        units_el = _sub(root, "ssd:Units")
        for unit_name, (exponents, factor, offset) in sorted(units_used.items()):
            unit_el = _sub(units_el, "ssc:Unit", name=unit_name)
            attrs = {base: str(exp) for base, exp in exponents}
            if factor != 1.0:
                attrs["factor"] = _num(factor)
            if offset != 0.0:
                attrs["offset"] = _num(offset)
            _sub(unit_el, "ssc:BaseUnit", **attrs)
    experiment = _sub(root, "ssd:DefaultExperiment", startTime=_num(spec.start), stopTime=_num(spec.stop))
    exp_ann = _sub(experiment, "ssd:Annotations")
    osp = _sub(_sub(exp_ann, "ssc:Annotation", type=OSP_TYPE), "osp:Algorithm")
    _sub(osp, "osp:FixedStepAlgorithm", baseStepSize=step)
    _sub(_sub(_sub(exp_ann, "ssc:Annotation", type=OMS_TYPE), "oms:Annotations"), "oms:SimulationInformation",
         resultFile=f"{scenario.name}_res.csv", loggingInterval="0", bufferSize="1")
    ET.indent(root, "  ")
    body = ET.tostring(root, encoding="unicode")
    return ('<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n").encode(), n_values, n_transformed


def _zip_write(archive, name, data, compress=True):
    info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    info.external_attr = 0o644 << 16
    archive.writestr(info, data)


def export(scenario, out, fmu_dir=DEFAULT_OUT, scenario_json=None):
    """Write `scenario` (a path or a loaded Scenario) as the SSP 1.0 archive `out`; see the module doc."""
    from .scenario import load
    out = Path(out)
    if out.suffix.lower() != ".ssp":
        raise CosimError(f"the archive {str(out)!r} must end in .ssp", hint="name the output e.g. out.ssp")
    if not hasattr(scenario, "spec"):
        scenario = load(scenario)
    scenario_json = Path(scenario_json) if scenario_json else out.with_name(f"{out.stem}.scenario.json")
    system = _build_system(scenario, mode="fmu", fmu_dir=fmu_dir)
    for unit in system.units.values():
        unit.terminate()
    resources, files = _resource_names(system)
    events_resource = f"resources/{scenario_json.name}"
    ssd, n_values, n_transformed = _ssd(scenario, system, resources, events_resource)
    overrides = event_overrides(system)
    document = json.dumps(_scenario_json(scenario, system, overrides), indent=2) + "\n"
    per_event = _describe_events(scenario, system, overrides) if scenario.spec.events else []
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    try:
        with zipfile.ZipFile(tmp, "w") as archive:
            _zip_write(archive, SSD_NAME, ssd)
            for path, resource in sorted(files.items(), key=lambda item: item[1]):
                _zip_write(archive, f"resources/{resource}", path.read_bytes(), compress=False)
            _zip_write(archive, events_resource, document.encode())
        os.replace(tmp, out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise CosimError(f"cannot write the archive: {exc.strerror or exc}", where=str(out),
                         hint="check that the output folder is writable") from None
    scenario_json.parent.mkdir(parents=True, exist_ok=True)
    scenario_json.write_text(document)
    return ExportReport(out, scenario_json, list(system.units), {r: str(p) for p, r in files.items()},
                        len(system.connections), n_transformed, n_values, per_event, len(overrides),
                        scenario.spec.step, scenario.spec.start, scenario.spec.stop, system.scheme,
                        list(system.order))


# == import ==========================================================================================

def _local(tag):
    return tag.rsplit("}", 1)[-1]


def _parse_xml(data, label):
    """(root Element, {Element: line}) of an XML document; DOCTYPEs (entities) are refused."""
    import xml.parsers.expat as expat
    builder = ET.TreeBuilder()
    lines = {}
    parser = expat.ParserCreate(namespace_separator="}")

    def clark(name):
        return "{" + name if "}" in name else name

    def start(name, attrs):
        lines[builder.start(clark(name), {clark(k): v for k, v in attrs.items()})] = parser.CurrentLineNumber

    def doctype(*_):
        raise CosimError("the document has a DOCTYPE declaration, which SSP files never need",
                         where=f"{label}:{parser.CurrentLineNumber}",
                         hint="remove the DOCTYPE (entities are not expanded, for safety)")

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda name: builder.end(clark(name))
    parser.CharacterDataHandler = builder.data
    parser.StartDoctypeDeclHandler = doctype
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise CosimError(f"not well-formed XML: {expat.ErrorString(exc.code)}", where=f"{label}:{exc.lineno}",
                         hint="fix the XML of the system structure description") from None
    return builder.close(), lines


def _archive_sha(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _extract(path, sha, extract_to):
    """The folder an .ssp archive is extracted to (safely; reused while the archive is the same)."""
    from .units import safe_extract
    if not zipfile.is_zipfile(path):
        raise CosimError("not an SSP archive (not a ZIP file)", where=str(path),
                         hint="give an .ssp archive, its extracted folder or its SystemStructure.ssd")
    target = Path(extract_to) if extract_to else DEFAULT_EXTRACT / f"{Path(path).stem}-{sha[:12]}"
    marker = target / ".extracted-sha256"
    if marker.is_file() and marker.read_text().strip() == sha:
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}-", dir=target.parent))
    try:
        try:
            safe_extract(path, tmp)
        except CosimError as exc:
            raise CosimError(exc.message.replace("FMU archive", "SSP archive"), where=str(path),
                             hint="this archive is unsafe to extract; export it again") from None
        except (zipfile.BadZipFile, OSError) as exc:
            raise CosimError(f"cannot extract the SSP archive: {exc}", where=str(path),
                             hint="the archive is damaged; export it again") from None
        (tmp / marker.name).write_text(sha + "\n")
        if target.exists():
            shutil.rmtree(target)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target


class SspScenario:
    """A system read from an SSP, with the interface of `cosim.scenario.Scenario`.

    `where(*keys)` names the .ssd file and line (or the scenario JSON file) of a scenario key path,
    so that every problem `build_system` finds is reported at its place in the SSP.
    """

    def __init__(self, path, spec, sha256, folder, ssd_label, locations, transformations, notes,
                 events_source):
        self.path = Path(path)
        self.spec = spec
        self.sha256 = sha256
        self._folder = Path(folder)
        self.ssd_label = ssd_label
        self._locations = locations
        self.transformations = transformations   # (unit, input) -> (factor, offset) not from the units
        self.notes = notes                       # what was taken from where (step, events)
        self.events_source = events_source

    @property
    def name(self):
        return self.spec.name or self.path.stem

    @property
    def folder(self):
        return self._folder

    def where(self, *keys):
        for n in range(len(keys), -1, -1):
            location = self._locations.get(tuple(keys[:n]))
            if location is not None:
                break
        dotted = ".".join(str(k) for k in keys)
        return f"{location}: {dotted}" if dotted else location

    def error(self, keys, message, hint=None):
        return CosimError(message, where=self.where(*keys), hint=hint)


def _float_attr(el, name, label, lines, default=None):
    text = el.get(name)
    if text is None:
        if default is None:
            raise CosimError(f"<{_local(el.tag)}> has no {name} attribute", where=f"{label}:{lines.get(el)}")
        return default
    try:
        value = float(text)
    except ValueError:
        raise CosimError(f"{name}={text!r} of <{_local(el.tag)}> is not a number",
                         where=f"{label}:{lines.get(el)}", hint="write a decimal number") from None
    if not math.isfinite(value):
        raise CosimError(f"{name}={text!r} of <{_local(el.tag)}> is not finite", where=f"{label}:{lines.get(el)}")
    return value


def _annotations(parent, kind):
    """The ssc:Annotation elements of `parent`'s ssd:Annotations whose type is `kind`."""
    box = parent.find(_q("ssd", "Annotations"))
    if box is None:
        return []
    return [a for a in box if _local(a.tag) == "Annotation" and a.get("type") == kind]


def _first(annotations, local):
    for annotation in annotations:
        for el in annotation.iter():
            if _local(el.tag) == local:
                return el
    return None


def _resolve_source(source, base, label, line):
    """The file a component's `source` URI names: relative (inside the SSP) or a file: URI."""
    parsed = urlparse(source)
    if parsed.scheme == "file":
        path = Path(unquote(parsed.path))
    elif parsed.scheme and len(parsed.scheme) > 1:
        raise CosimError(f"component source {source!r}: only relative paths and file: URIs are supported",
                         where=f"{label}:{line}", hint="put the FMU into the archive under resources/")
    else:
        pure = PurePosixPath(unquote(source))
        if pure.is_absolute() or ".." in pure.parts:
            raise CosimError(f"component source {source!r} points outside the SSP", where=f"{label}:{line}",
                             hint="sources are paths inside the archive, e.g. resources/unit.fmu")
        path = Path(base) / pure
        if not path.resolve().is_relative_to(Path(base).resolve()):
            raise CosimError(f"component source {source!r} points outside the SSP", where=f"{label}:{line}",
                             hint="sources are paths inside the archive, e.g. resources/unit.fmu")
    if not path.is_file():
        raise CosimError(f"component source {source!r}: no such file in the SSP ({path})",
                         where=f"{label}:{line}", hint="add the FMU to the archive or fix the source path")
    return path


def _parameter_value(param, label, lines):
    for el in param:
        kind = _local(el.tag)
        if kind in ("Real", "Integer", "Boolean", "String"):
            text = el.get("value")
            if text is None:
                raise CosimError(f"parameter {param.get('name')!r} has no value", where=f"{label}:{lines.get(el)}")
            try:
                if kind == "Real":
                    return kind, float(text), el
                if kind == "Integer":
                    return kind, int(text), el
                if kind == "Boolean":
                    if text.strip().lower() not in ("true", "false", "1", "0"):
                        raise ValueError(text)
                    return kind, text.strip().lower() in ("true", "1"), el
                return kind, text, el
            except ValueError:
                raise CosimError(f"parameter {param.get('name')!r}: {text!r} is not a valid {kind}",
                                 where=f"{label}:{lines.get(el)}") from None
        if kind in ("Enumeration", "Binary"):
            raise CosimError(f"parameter {param.get('name')!r} is an {kind}, which this master does not take",
                             where=f"{label}:{lines.get(el)}", hint="give it as an Integer or remove it")
    raise CosimError(f"parameter {param.get('name')!r} has no value element (ssv:Real, ...)",
                     where=f"{label}:{lines.get(param)}")


def _parameter_sets(owner, base, label, lines, locate):
    """[(ParameterSet element, prefix, its label, its lines)] of an element's ssd:ParameterBindings."""
    found = []
    box = owner.find(_q("ssd", "ParameterBindings"))
    for binding in [] if box is None else box:
        if _local(binding.tag) != "ParameterBinding":
            continue
        if binding.find(_q("ssd", "ParameterMapping")) is not None:
            raise CosimError("parameter mappings (ssm) are not supported", where=f"{label}:{lines.get(binding)}",
                             hint="give the values directly in an ssv:ParameterSet")
        prefix = binding.get("prefix", "")
        source = binding.get("source")
        if source:
            path = _resolve_source(source, base, label, lines.get(binding))
            sub_label = locate(path)
            sub_root, sub_lines = _parse_xml(path.read_bytes(), sub_label)
            if _local(sub_root.tag) != "ParameterSet":
                raise CosimError(f"{source!r} is not an ssv:ParameterSet", where=sub_label)
            found.append((sub_root, prefix, sub_label, sub_lines))
        else:
            values = binding.find(_q("ssd", "ParameterValues"))
            pset = None if values is None else values.find(_q("ssv", "ParameterSet"))
            if pset is None:
                raise CosimError("a parameter binding without `source` must hold ssd:ParameterValues/"
                                 "ssv:ParameterSet", where=f"{label}:{lines.get(binding)}")
            found.append((pset, prefix, label, lines))
    return found


def _events_from_json(path, start_ticks, units):
    """Our EventSpec dicts from an OSP scenario file (override actions)."""
    label = str(path)
    try:
        document = json.loads(Path(path).read_text())
    except OSError as exc:
        raise CosimError(f"cannot read the scenario file: {exc.strerror}", where=label) from None
    except UnicodeDecodeError:
        raise CosimError("the scenario file is not UTF-8 text", where=label,
                         hint="an OSP scenario file is JSON text") from None
    except json.JSONDecodeError as exc:
        raise CosimError(f"not valid JSON: {exc.msg}", where=f"{label}:{exc.lineno}",
                         hint="an OSP scenario file is JSON: {\"events\": [{\"time\": ..., ...}]}") from None
    if not isinstance(document, dict) or not isinstance(document.get("events", []), list):
        raise CosimError("an OSP scenario is an object with a list `events`", where=label)
    defaults = document.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise CosimError("`defaults` must be an object {model, variable, action}", where=label)
    events = []
    for index, event in enumerate(document.get("events", [])):
        where = f"{label}: events[{index}]"
        if not isinstance(event, dict):
            raise CosimError("an event is an object {time, model, variable, action, value}", where=where)
        model = event.get("model", defaults.get("model"))
        variable = event.get("variable", defaults.get("variable"))
        action = event.get("action", defaults.get("action"))
        time = event.get("time")
        if model is None or variable is None or action is None or not isinstance(time, (int, float)) \
                or isinstance(time, bool) or not math.isfinite(time):
            raise CosimError("an event needs time, model, variable and action (or their defaults)", where=where)
        if action != "override":
            raise CosimError(f"action {action!r} is not supported: this master takes `override` events",
                             where=where, hint="write the value itself as an override")
        if "value" not in event:
            raise CosimError("an override event needs a value", where=where)
        if model not in units:
            raise CosimError(f"no component named {model!r} in the SSP", where=where,
                             hint=f"the components are: {', '.join(units)}")
        tick = start_ticks + round(time * TICKS_PER_SECOND)
        events.append({"at": tick / TICKS_PER_SECOND, "set": f"{model}.{variable}", "value": event["value"]})
    return events


def load(path, step=None, *, events="auto", algorithm=None, order=None, extract_to=None,
         transformations="check", stop=None):
    """Read an SSP into an object `build_system` and `Execution` take like a loaded scenario.

    path: an .ssp archive, an extracted SSP folder or a .ssd file. step: the communication step, s
    (default: the OMSimulator annotation, else the libcosim annotation). events: "auto" (the OSP
    scenario file beside the archive, `<stem>.scenario.json`, else the one our annotation names inside
    it), a path, or None for no events. algorithm/order: the exchange scheme (default: our
    annotation's, else jacobi as libcosim's). transformations: "check" refuses a LinearTransformation
    the FMUs' units do not give; "apply" keeps it for `build_system` of this module to apply.
    """
    from pydantic import ValidationError
    from .scenario import ScenarioSpec
    from .units import read_fmu_variables

    path = Path(path)
    if not path.exists():
        raise CosimError("no such file or folder", where=str(path),
                         hint="give an .ssp archive, its extracted folder or its SystemStructure.ssd")
    if path.is_dir():
        ssd_path, folder = path / SSD_NAME, path
        if not ssd_path.is_file():
            raise CosimError(f"the folder has no {SSD_NAME}", where=str(path),
                             hint="give the folder an SSP was extracted to, or the .ssd file itself")
    elif path.suffix.lower() == ".ssd":
        ssd_path, folder = path, path.parent
    in_archive = path.is_file() and path.suffix.lower() != ".ssd"
    sha256 = None
    if in_archive:
        sha256 = _archive_sha(path)
        folder = _extract(path, sha256, extract_to)
        ssd_path = folder / SSD_NAME
        if not ssd_path.is_file():
            raise CosimError(f"the archive has no {SSD_NAME} at its root", where=str(path),
                             hint="an SSP archive holds SystemStructure.ssd and resources/")
    data = ssd_path.read_bytes()
    sha256 = sha256 or hashlib.sha256(data).hexdigest()

    def locate(file):
        """How a file of the SSP is named in messages: `archive.ssp:member` for archive members."""
        inside = Path(file).resolve()
        if in_archive and inside.is_relative_to(folder.resolve()):
            return f"{path}:{inside.relative_to(folder.resolve()).as_posix()}"
        return str(file)

    label = locate(ssd_path)
    root, lines = _parse_xml(data, label)
    loc = {(): label}

    def at(el):
        return f"{label}:{lines.get(el)}"

    if root.tag != _q("ssd", "SystemStructureDescription"):
        raise CosimError(f"the root element is <{_local(root.tag)}>, not ssd:SystemStructureDescription "
                         f"({SSD})", where=at(root), hint="give the SystemStructure.ssd of an SSP 1.0 archive")
    system = root.find(_q("ssd", "System"))
    if system is None:
        raise CosimError("the description has no ssd:System", where=at(root))
    if system.find(_q("ssd", "Connectors")) is not None and len(system.find(_q("ssd", "Connectors"))):
        raise CosimError("the system has connectors of its own; this master runs closed systems of FMUs",
                         where=at(system.find(_q("ssd", "Connectors"))),
                         hint="connect the components directly, or drive the inputs by parameter values")
    notes = []

    # -- components ---------------------------------------------------------------------------------
    elements = system.find(_q("ssd", "Elements"))
    units, variables = {}, {}
    for el in [] if elements is None else elements:
        kind = _local(el.tag)
        if kind != "Component":
            raise CosimError(f"<ssd:{kind}> elements are not supported: this master runs a flat system "
                             "of FMU components", where=at(el), hint="flatten the nested systems")
        name = el.get("name")
        if not name or "." in name:
            raise CosimError(f"component name {name!r} is empty or contains '.'", where=at(el),
                             hint="rename the component")
        if name in units:
            raise CosimError(f"a second component named {name!r}", where=at(el))
        ctype = el.get("type", FMU_TYPE)
        if ctype != FMU_TYPE:
            raise CosimError(f"component {name!r} is of type {ctype!r}; only FMUs ({FMU_TYPE}) run here",
                             where=at(el))
        if el.get("implementation", "any") not in ("any", "CoSimulation"):
            raise CosimError(f"component {name!r} asks for implementation {el.get('implementation')!r}; "
                             "this master runs FMI 2.0 co-simulation", where=at(el))
        if not el.get("source"):
            raise CosimError(f"component {name!r} has no source", where=at(el))
        fmu = _resolve_source(el.get("source"), folder, label, lines.get(el))
        try:
            _, variables[name] = read_fmu_variables(fmu)
        except CosimError as exc:
            raise CosimError(exc.message, where=at(el), hint=exc.hint) from None
        units[name] = {"fmu": str(fmu.resolve()), "parameters": {}, "inputs": {}}
        loc[("units", name)] = at(el)
    if not units:
        raise CosimError("the system has no components", where=at(system))

    # -- parameter bindings: the components' own, and the system's with component-prefixed names ---
    def bind(unit, var_name, kind, value, where_):
        var = variables[unit].get(var_name)
        section = "inputs" if var is not None and var.causality == "input" else "parameters"
        if var is not None and var.type == "Real" and kind in ("Real", "Integer"):
            value = float(value)
        units[unit][section].pop(var_name, None)       # a later binding overrides an earlier one
        units[unit][section][var_name] = value
        loc[("units", unit, section, var_name)] = where_

    for el in [] if elements is None else elements:
        name = el.get("name")
        for pset, prefix, set_label, set_lines in _parameter_sets(el, ssd_path.parent, label, lines, locate):
            for param in pset.iter(_q("ssv", "Parameter")):
                pname = param.get("name", "")
                if prefix and pname.startswith(prefix):
                    pname = pname[len(prefix):]
                kind, value, _ = _parameter_value(param, set_label, set_lines)
                bind(name, pname, kind, value, f"{set_label}:{set_lines.get(param)}")
    for pset, prefix, set_label, set_lines in _parameter_sets(system, ssd_path.parent, label, lines, locate):
        for param in pset.iter(_q("ssv", "Parameter")):
            pname = param.get("name", "")
            if prefix and pname.startswith(prefix):
                pname = pname[len(prefix):]
            unit, dot, var_name = pname.partition(".")
            if not dot or unit not in units:
                raise CosimError(f"system parameter {pname!r} does not name a component's variable "
                                 "(COMPONENT.VARIABLE)", where=f"{set_label}:{set_lines.get(param)}",
                                 hint=f"the components are: {', '.join(units)}")
            kind, value, _ = _parameter_value(param, set_label, set_lines)
            bind(unit, var_name, kind, value, f"{set_label}:{set_lines.get(param)}")

    # -- connections --------------------------------------------------------------------------------
    connections, transforms = [], {}
    box = system.find(_q("ssd", "Connections"))
    for el in [] if box is None else box:
        if _local(el.tag) != "Connection":
            continue
        src, src_c, dst, dst_c = (el.get(k) for k in ("startElement", "startConnector", "endElement",
                                                        "endConnector"))
        if not src or not dst:
            raise CosimError("a connection to the system's own connectors is not supported", where=at(el),
                             hint="connect component to component")
        if not src_c or not dst_c:
            raise CosimError("a connection needs startConnector and endConnector", where=at(el))
        for comp in (src, dst):
            if comp not in units:
                raise CosimError(f"connection names component {comp!r}, which is not in the system",
                                 where=at(el), hint=f"the components are: {', '.join(units)}")
        index = len(connections)
        connections.append(f"{src}.{src_c} -> {dst}.{dst_c}")
        loc[("connections", index)] = at(el)
        given = None
        for child in el:
            kind = _local(child.tag)
            if kind == "LinearTransformation":
                given = (_float_attr(child, "factor", label, lines, 1.0),
                         _float_attr(child, "offset", label, lines, 0.0))
            elif kind.endswith("Transformation"):
                raise CosimError(f"ssc:{kind} is not supported (only ssc:LinearTransformation)", where=at(child),
                                 hint="map the values inside a component instead")
        suppress = el.get("suppressUnitConversion", "false").strip().lower() in ("true", "1")
        src_var, dst_var = variables[src].get(src_c), variables[dst].get(dst_c)
        if src_var is None or dst_var is None:
            continue                        # build_system reports the unknown connector at this line
        ours = conversion(src_var, dst_var)
        wanted = given if given is not None else ((1.0, 0.0) if suppress else ours)
        if ours is None or wanted is None or _close(wanted, ours):
            continue
        if transformations == "apply":
            transforms[dst, dst_c] = wanted
            continue
        what = (f"an ssc:LinearTransformation factor={given[0]!r} offset={given[1]!r}" if given is not None
                else "suppressUnitConversion=\"true\"")
        raise CosimError(f"connection {connections[-1]} carries {what}, but this master converts by the "
                         f"connectors' units ({src_var.unit!r} -> {dst_var.unit!r}: factor {ours[0]!r}, "
                         f"offset {ours[1]!r})", where=at(el),
                         hint="run it with `python -m cosim import-ssp FILE`, which applies the SSP's "
                              "transformation explicitly, or remove the transformation from the .ssd")

    # -- experiment, step, scheme -------------------------------------------------------------------
    experiment = root.find(_q("ssd", "DefaultExperiment"))
    start = 0.0 if experiment is None else _float_attr(experiment, "startTime", label, lines, 0.0)
    if stop is None:
        if experiment is None or experiment.get("stopTime") is None:
            raise CosimError("the SSP has no DefaultExperiment stopTime", where=label,
                             hint="give the stop time: `python -m cosim import-ssp FILE --stop 10`")
        stop = _float_attr(experiment, "stopTime", label, lines)
        loc[("stop",)] = loc[("start",)] = at(experiment)
    oms = _first(_annotations(system, OMS_TYPE), "FixedStepMaster")
    osp = None if experiment is None else _first(_annotations(experiment, OSP_TYPE), "FixedStepAlgorithm")
    steps = {}
    if oms is not None and oms.get("stepSize") is not None:
        steps["the OMSimulator FixedStepMaster annotation"] = (_float_attr(oms, "stepSize", label, lines), oms)
    if osp is not None and osp.get("baseStepSize") is not None:
        steps["the libcosim FixedStepAlgorithm annotation"] = (_float_attr(osp, "baseStepSize", label, lines), osp)
    if step is not None:
        notes.append(f"step {step:g} s given by the caller")
    elif steps:
        source, (step, el) = next(iter(steps.items()))
        loc[("step",)] = at(el)
        notes.append(f"step {step:g} s from {source}")
        others = [f"{s} says {v:g} s" for s, (v, _) in steps.items() if v != step]
        if others:
            notes.append(f"warning: {'; '.join(others)}; {step:g} s is used")
    else:
        raise CosimError("the SSP gives no communication step: neither an OMSimulator FixedStepMaster "
                         "(ssd:System annotation) nor a libcosim FixedStepAlgorithm (DefaultExperiment "
                         "annotation)", where=label, hint="give the step: `python -m cosim import-ssp FILE --step 0.01`")

    ours_el = _first(_annotations(system, COSIM_TYPE), "Scenario")
    spec = {"start": start, "stop": stop, "step": step, "units": units, "connections": connections,
            "algorithm": {"type": "jacobi"}, "output": {"file": f"results/{path.stem}.ssp.csv"}}
    name = root.get("name") or path.stem
    if ours_el is not None:
        name = ours_el.get("name") or name
        spec["algorithm"] = {"type": ours_el.get("algorithm", "jacobi")}
        if ours_el.get("order"):
            spec["algorithm"]["order"] = ours_el.get("order").split()
        records = [r.get("pattern") for r in ours_el if _local(r.tag) == "Record" and r.get("pattern")]
        if records:
            spec["output"]["record"] = records
        if ours_el.get("recordInterval"):
            spec["output"]["interval"] = _float_attr(ours_el, "recordInterval", label, lines)
        loc[("algorithm",)] = loc[("output",)] = at(ours_el)
    if algorithm is not None:
        spec["algorithm"]["type"] = algorithm
    if order:
        spec["algorithm"]["order"] = list(order)
    spec["name"] = name
    if root.get("description"):
        spec["description"] = root.get("description")

    # -- events: an OSP scenario file ---------------------------------------------------------------
    events_source = None
    if events == "auto":
        sibling = (path.parent / f"{path.name}.scenario.json" if path.is_dir()
                   else path.with_name(f"{path.stem}.scenario.json"))
        inside = ours_el.get("events") if ours_el is not None else None
        if sibling.is_file():
            events_source = sibling
        elif inside:
            events_source = _resolve_source(inside, folder, label, lines.get(ours_el))
    elif events:
        events_source = Path(events)
    if events_source is not None:
        spec["events"] = _events_from_json(events_source, to_ticks(start), units)
        loc[("events",)] = str(events_source)
        for i in range(len(spec["events"])):
            loc[("events", i)] = f"{events_source}: events[{i}]"
        notes.append(f"{len(spec['events'])} events from {events_source}")
    else:
        notes.append("no events (no OSP scenario file)")
    try:
        parsed = ScenarioSpec.model_validate(spec)
    except ValidationError as exc:
        first = exc.errors()[0]
        keys = tuple(k for k in first["loc"] if isinstance(k, (str, int)))
        raise CosimError(first["msg"].removeprefix("Value error, "), where=f"{label}: {'.'.join(map(str, keys))}",
                         hint="fix the SSP (or give --step / --algorithm)") from None
    return SspScenario(path, parsed, sha256, folder, label, loc, transforms, notes, events_source)


def _close(a, b):
    return all(abs(x - y) <= 1e-12 * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))


def build_system(loaded, mode=None, fmu_dir=DEFAULT_OUT):
    """`cosim.system.build_system` of a loaded SSP, with the SSP's own linear transformations applied."""
    system = _build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    extra = getattr(loaded, "transformations", {})
    if extra:
        system.connections = [
            dataclasses.replace(c, factor=extra[c.dst, c.dst_var.name][0], offset=extra[c.dst, c.dst_var.name][1])
            if (c.dst, c.dst_var.name) in extra else c for c in system.connections]
    return system


# == libcosim ========================================================================================

@dataclass
class LibcosimRun:
    time: list                                   # s, after each step (the first row is t = start + step)
    columns: dict = field(default_factory=dict)  # "unit.variable" -> list of values at `time`
    process: object = None                       # LibcosimProcess of an isolated run


def _run_isolated(ssp, variables, scenario_json, stop, step):
    import subprocess
    import sys
    request = {"ssp": str(ssp), "variables": list(variables), "stop": stop, "step": step,
               "scenario_json": None if scenario_json is None else str(scenario_json)}
    with tempfile.TemporaryDirectory(prefix="cosim_libcosim_") as tmp:
        result = Path(tmp) / "run.json"
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parent.parent)
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        proc = subprocess.run([sys.executable, "-m", "cosim.ssp", json.dumps(request), str(result)],
                              capture_output=True, text=True, env=env)
        if not result.is_file():
            message = proc.stderr.strip().splitlines()[-12:]
            raise CosimError("libcosim did not complete the run (exit status "
                             f"{proc.returncode}):\n" + "\n".join(message), where=str(ssp))
        outcome = json.loads(result.read_text())
    if "error" in outcome:
        raise CosimError(outcome["error"]["message"], where=outcome["error"]["where"],
                         hint=outcome["error"]["hint"])
    return LibcosimRun(outcome["time"], outcome["columns"], LibcosimProcess(proc.returncode, proc.stderr))


@dataclass
class LibcosimProcess:
    returncode: int
    stderr: str


def run_libcosim(ssp, variables, scenario_json=None, stop=None, step=None, isolated=True):
    """Run an SSP archive in libcosim (libcosimpy) and read `variables` ("unit.var") after every step.

    The step is the archive's (the libcosim annotation, else the OMSimulator one) unless given; the
    OSP scenario file, if given, is loaded before the first step (its times are relative to the start).
    isolated: run libcosim in a child process (the default), so that the FMUs' Python modules are not
    shared with fmpy instances of this process and nothing native of libcosim's can end this one;
    the child's exit status is kept in `run.process`.
    """
    if isolated:
        return _run_isolated(ssp, variables, scenario_json, stop, step)
    try:
        from libcosimpy import CosimLogging
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimManipulator import CosimManipulator
        from libcosimpy.CosimObserver import CosimObserver
    except ImportError:
        raise CosimError("libcosimpy is not installed", hint="pip install libcosimpy") from None
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.WARNING)   # its default prints every FMI call
    ssp = Path(ssp)
    with zipfile.ZipFile(ssp) as archive:
        root, lines = _parse_xml(archive.read(SSD_NAME), f"{ssp}:{SSD_NAME}")
    experiment = root.find(_q("ssd", "DefaultExperiment"))
    start = float(experiment.get("startTime", "0"))
    stop = float(experiment.get("stopTime")) if stop is None else stop
    if step is None:
        el = _first(_annotations(experiment, OSP_TYPE), "FixedStepAlgorithm")
        el = el if el is not None else _first(_annotations(root.find(_q("ssd", "System")), OMS_TYPE),
                                              "FixedStepMaster")
        step = float(el.get("baseStepSize") or el.get("stepSize"))
    step_ns = to_ticks(step)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manager = None
    if scenario_json is not None:
        manager = CosimManipulator.create_scenario_manager()
        execution.add_manipulator(manager)
        if not execution.load_scenario(manager, str(scenario_json)):
            raise CosimError("libcosim refused the scenario file", where=str(scenario_json))
    wanted = {}
    for ref in variables:
        unit, _, var = ref.partition(".")
        index = execution.slave_index_from_instance_name(unit)
        if index is None:
            raise CosimError(f"libcosim has no slave {unit!r}", where=str(ssp))
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        if var not in refs:
            raise CosimError(f"libcosim's slave {unit!r} has no variable {var!r}", where=str(ssp))
        wanted.setdefault(index, []).append((ref, refs[var]))
    run = LibcosimRun([], {ref: [] for ref in variables})
    steps = round((to_ticks(stop) - to_ticks(start)) / step_ns)
    for n in range(1, steps + 1):
        if not execution.step(1):
            raise CosimError(f"libcosim failed in the step to t = {(to_ticks(start) + n * step_ns) / 1e9:g} s",
                             where=str(ssp))
        run.time.append((to_ticks(start) + n * step_ns) / TICKS_PER_SECOND)
        for index, pairs in wanted.items():
            values = observer.last_real_values(index, [vr for _, vr in pairs])
            for (ref, _), value in zip(pairs, values):
                run.columns[ref].append(value)
    # free the execution (and with it the FMU instances) now, before the observer and the manager
    del execution, observer, manager
    return run


def libcosim_step_convention(system):
    """Make the units of `system` receive the communication step size libcosim passes to fmi2DoStep.

    libcosim keeps time in integer nanoseconds, as this master does, but hands an FMU the step as
    `to_double_duration(h, t) = (t + h)/1e9 - t/1e9`, which differs from `h` by an ulp at many
    communication points (0.03 - 0.02 = 0.009999999999999998); this master passes `h` itself. With
    this adapter our Jacobi runs give libcosim's results to the last bit (docs/ssp.md).
    """
    step_ticks = system.step_ticks
    for unit in system.units.values():
        do_step = unit.do_step

        def stepped(time, step, do_step=do_step):
            tick = round(time * TICKS_PER_SECOND)
            return do_step(time, (tick + step_ticks) / TICKS_PER_SECOND - tick / TICKS_PER_SECOND)
        unit.do_step = stepped
    return system


def _child(request, result):
    """`python -m cosim.ssp REQUEST RESULT`: one isolated libcosim run (see run_libcosim)."""
    spec = json.loads(request)
    try:
        run = run_libcosim(spec["ssp"], spec["variables"], spec["scenario_json"], spec["stop"],
                           spec["step"], isolated=False)
        outcome = {"time": run.time, "columns": run.columns}
    except CosimError as exc:
        outcome = {"error": {"message": exc.message, "where": exc.where, "hint": exc.hint}}
    tmp = Path(result).with_suffix(".part")
    tmp.write_text(json.dumps(outcome))          # floats in their shortest exact form: read back bit-exact
    os.replace(tmp, result)


if __name__ == "__main__":
    import sys
    _child(sys.argv[1], sys.argv[2])
