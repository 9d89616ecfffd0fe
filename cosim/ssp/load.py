"""`load`: an SSP (an .ssp archive, its extracted folder or a .ssd) from any tool, as a scenario of
this master; `build_system` of it, with the SSP's own linear transformations applied."""
import dataclasses
import hashlib
import json
import math
from pathlib import Path, PurePosixPath
from urllib.parse import unquote, urlparse

from ..build import DEFAULT_OUT
from ..errors import CosimError
from ..system import TICKS_PER_SECOND, build_system as _build_system, conversion, to_ticks
from .extract import archive_sha256, extract
from .xml import COSIM_TYPE, FMU_TYPE, OMS_TYPE, OSP_TYPE, SSD, SSD_NAME, annotations, first_element, \
    local_name, parse, qname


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
    ssd = _Ssd(Path(path), extract_to)
    system = _system(ssd)
    units, variables = _components(ssd, system)
    _bind_parameters(ssd, system, units, variables)
    connections, transforms = _connections(ssd, system, units, variables, transformations)
    experiment = ssd.root.find(qname("ssd", "DefaultExperiment"))
    start, stop = _times(ssd, experiment, stop)
    spec = {"start": start, "stop": stop, "step": _step(ssd, system, experiment, step), "units": units,
            "connections": connections}
    ours = first_element(annotations(system, COSIM_TYPE), "Scenario")
    spec.update(_scheme_and_recording(ssd, ours, algorithm, order))
    events_source = _events(ssd, ours, events, spec)
    return SspScenario(ssd.path, _validated(spec, ssd.label), ssd.sha256, ssd.folder, ssd.label, ssd.loc,
                       transforms, ssd.notes, events_source)


def build_system(loaded, mode=None, fmu_dir=DEFAULT_OUT):
    """`cosim.system.build_system` of a loaded SSP, with the SSP's own linear transformations applied."""
    system = _build_system(loaded, mode=mode, fmu_dir=fmu_dir)
    extra = getattr(loaded, "transformations", {})
    if extra:
        system.connections = [
            dataclasses.replace(c, factor=extra[c.dst, c.dst_var.name][0], offset=extra[c.dst, c.dst_var.name][1])
            if (c.dst, c.dst_var.name) in extra else c for c in system.connections]
    return system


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


class _Ssd:
    """The SystemStructure.ssd being read: its elements and their lines, how the SSP's files are named
    in messages, where each scenario key was found, and notes on what was taken from where."""

    def __init__(self, path, extract_to):
        self.path = path
        self.folder, file, archive_sha = _source(path, extract_to)
        self.in_archive = archive_sha is not None
        data = file.read_bytes()
        self.sha256 = archive_sha or hashlib.sha256(data).hexdigest()
        self.label = self.locate(file)
        self.root, self.lines = parse(data, self.label)
        self.loc = {(): self.label}
        self.notes = []

    def locate(self, file):
        """How a file of the SSP is named in messages: `archive.ssp:member` for archive members."""
        inside = Path(file).resolve()
        if self.in_archive and inside.is_relative_to(self.folder.resolve()):
            return f"{self.path}:{inside.relative_to(self.folder.resolve()).as_posix()}"
        return str(file)

    def at(self, el):
        return f"{self.label}:{self.lines.get(el)}"


# -- the parts of the SSP, in the order load reads them -------------------------------------------------

def _source(path, extract_to):
    """(the SSP's folder, its .ssd, the archive's sha256 or None) of an archive (extracted), folder or .ssd."""
    if not path.exists():
        raise CosimError("no such file or folder", where=str(path),
                         hint="give an .ssp archive, its extracted folder or its SystemStructure.ssd")
    if path.is_dir():
        if not (path / SSD_NAME).is_file():
            raise CosimError(f"the folder has no {SSD_NAME}", where=str(path),
                             hint="give the folder an SSP was extracted to, or the .ssd file itself")
        return path, path / SSD_NAME, None
    if path.suffix.lower() == ".ssd":
        return path.parent, path, None
    sha256 = archive_sha256(path)
    folder = extract(path, sha256, extract_to)
    if not (folder / SSD_NAME).is_file():
        raise CosimError(f"the archive has no {SSD_NAME} at its root", where=str(path),
                         hint="an SSP archive holds SystemStructure.ssd and resources/")
    return folder, folder / SSD_NAME, sha256


def _system(ssd):
    """The ssd:System of an SSP 1.0 description, checked to be closed (no connectors of its own)."""
    root = ssd.root
    if root.tag != qname("ssd", "SystemStructureDescription"):
        raise CosimError(f"the root element is <{local_name(root.tag)}>, not ssd:SystemStructureDescription "
                         f"({SSD})", where=ssd.at(root), hint="give the SystemStructure.ssd of an SSP 1.0 archive")
    system = root.find(qname("ssd", "System"))
    if system is None:
        raise CosimError("the description has no ssd:System", where=ssd.at(root))
    connectors = system.find(qname("ssd", "Connectors"))
    if connectors is not None and len(connectors):
        raise CosimError("the system has connectors of its own; this master runs closed systems of FMUs",
                         where=ssd.at(connectors),
                         hint="connect the components directly, or drive the inputs by parameter values")
    return system


def _components(ssd, system):
    """({name: `fmu:` unit spec}, {name: the FMU's variables}) of the system's FMU components."""
    from ..units import read_fmu_variables
    units, variables = {}, {}
    for el in _children(system, "Elements"):
        name = _component_name(ssd, el, units)
        fmu = _resolve_source(ssd, el.get("source"), el)
        try:
            _, variables[name] = read_fmu_variables(fmu)
        except CosimError as exc:
            raise CosimError(exc.message, where=ssd.at(el), hint=exc.hint) from None
        units[name] = {"fmu": str(fmu.resolve()), "parameters": {}, "inputs": {}}
        ssd.loc[("units", name)] = ssd.at(el)
    if not units:
        raise CosimError("the system has no components", where=ssd.at(system))
    return units, variables


def _component_name(ssd, el, units):
    """The name of a new FMU co-simulation component with a source; anything else is refused."""
    kind = local_name(el.tag)
    if kind != "Component":
        raise CosimError(f"<ssd:{kind}> elements are not supported: this master runs a flat system "
                         "of FMU components", where=ssd.at(el), hint="flatten the nested systems")
    name = el.get("name")
    if not name or "." in name:
        raise CosimError(f"component name {name!r} is empty or contains '.'", where=ssd.at(el),
                         hint="rename the component")
    if name in units:
        raise CosimError(f"a second component named {name!r}", where=ssd.at(el))
    ctype = el.get("type", FMU_TYPE)
    if ctype != FMU_TYPE:
        raise CosimError(f"component {name!r} is of type {ctype!r}; only FMUs ({FMU_TYPE}) run here",
                         where=ssd.at(el))
    if el.get("implementation", "any") not in ("any", "CoSimulation"):
        raise CosimError(f"component {name!r} asks for implementation {el.get('implementation')!r}; "
                         "this master runs FMI 2.0 co-simulation", where=ssd.at(el))
    if not el.get("source"):
        raise CosimError(f"component {name!r} has no source", where=ssd.at(el))
    return name


def _bind_parameters(ssd, system, units, variables):
    """The parameter bindings into the units' parameters (and inputs, for input variables): the
    components' own, then the system's, named COMPONENT.VARIABLE; a later binding overrides."""
    def bind(unit, var_name, param, label, lines):
        kind, value = _parameter_value(param, label, lines)
        var = variables[unit].get(var_name)
        section = "inputs" if var is not None and var.causality == "input" else "parameters"
        if var is not None and var.type == "Real" and kind in ("Real", "Integer"):
            value = float(value)
        units[unit][section].pop(var_name, None)       # a later binding overrides an earlier one
        units[unit][section][var_name] = value
        ssd.loc[("units", unit, section, var_name)] = f"{label}:{lines.get(param)}"

    for el in _children(system, "Elements"):
        for param, name, label, lines in _parameters(ssd, el):
            bind(el.get("name"), name, param, label, lines)
    for param, name, label, lines in _parameters(ssd, system):
        unit, dot, var_name = name.partition(".")
        if not dot or unit not in units:
            raise CosimError(f"system parameter {name!r} does not name a component's variable "
                             "(COMPONENT.VARIABLE)", where=f"{label}:{lines.get(param)}",
                             hint=f"the components are: {', '.join(units)}")
        bind(unit, var_name, param, label, lines)


def _connections(ssd, system, units, variables, transformations):
    """(["a.y -> b.u"], {(unit, input): (factor, offset)} of the transformations to apply)."""
    connections, transforms = [], {}
    for el in _children(system, "Connections"):
        if local_name(el.tag) != "Connection":
            continue
        src, src_c, dst, dst_c = _endpoints(ssd, el, units)
        ssd.loc[("connections", len(connections))] = ssd.at(el)
        connections.append(f"{src}.{src_c} -> {dst}.{dst_c}")
        given = _linear_transformation(ssd, el)
        src_var, dst_var = variables[src].get(src_c), variables[dst].get(dst_c)
        if src_var is None or dst_var is None:
            continue                        # build_system reports the unknown connector at this line
        wanted = _transformation(ssd, el, connections[-1], given, src_var, dst_var, transformations)
        if wanted is not None:
            transforms[dst, dst_c] = wanted
    return connections, transforms


def _times(ssd, experiment, stop):
    """(start, stop) of the ssd:DefaultExperiment; the caller's `stop` over its stopTime."""
    start = 0.0 if experiment is None else _float_attr(ssd, experiment, "startTime", 0.0)
    if stop is None:
        if experiment is None or experiment.get("stopTime") is None:
            raise CosimError("the SSP has no DefaultExperiment stopTime", where=ssd.label,
                             hint="give the stop time: `python -m cosim import-ssp FILE --stop 10`")
        stop = _float_attr(ssd, experiment, "stopTime")
        ssd.loc[("stop",)] = ssd.loc[("start",)] = ssd.at(experiment)
    return start, stop


def _step(ssd, system, experiment, step):
    """The communication step: the caller's, else the OMSimulator FixedStepMaster annotation's, else
    the libcosim FixedStepAlgorithm annotation's (a warning if the two differ)."""
    oms = first_element(annotations(system, OMS_TYPE), "FixedStepMaster")
    osp = None if experiment is None else first_element(annotations(experiment, OSP_TYPE), "FixedStepAlgorithm")
    steps = {}
    if oms is not None and oms.get("stepSize") is not None:
        steps["the OMSimulator FixedStepMaster annotation"] = (_float_attr(ssd, oms, "stepSize"), oms)
    if osp is not None and osp.get("baseStepSize") is not None:
        steps["the libcosim FixedStepAlgorithm annotation"] = (_float_attr(ssd, osp, "baseStepSize"), osp)
    if step is not None:
        ssd.notes.append(f"step {step:g} s given by the caller")
        return step
    if not steps:
        raise CosimError("the SSP gives no communication step: neither an OMSimulator FixedStepMaster "
                         "(ssd:System annotation) nor a libcosim FixedStepAlgorithm (DefaultExperiment "
                         "annotation)", where=ssd.label,
                         hint="give the step: `python -m cosim import-ssp FILE --step 0.01`")
    source, (step, el) = next(iter(steps.items()))
    ssd.loc[("step",)] = ssd.at(el)
    ssd.notes.append(f"step {step:g} s from {source}")
    others = [f"{s} says {v:g} s" for s, (v, _) in steps.items() if v != step]
    if others:
        ssd.notes.append(f"warning: {'; '.join(others)}; {step:g} s is used")
    return step


def _scheme_and_recording(ssd, ours, algorithm, order):
    """The scenario's name, description, exchange scheme and recording: our annotation's (else jacobi
    and every output), with the caller's algorithm and order over them."""
    path = ssd.path
    spec = {"algorithm": {"type": "jacobi"}, "output": {"file": f"results/{path.stem}.ssp.csv"}}
    name = ssd.root.get("name") or path.stem
    if ours is not None:
        name = ours.get("name") or name
        spec["algorithm"] = {"type": ours.get("algorithm", "jacobi")}
        if ours.get("order"):
            spec["algorithm"]["order"] = ours.get("order").split()
        records = [r.get("pattern") for r in ours if local_name(r.tag) == "Record" and r.get("pattern")]
        if records:
            spec["output"]["record"] = records
        if ours.get("recordInterval"):
            spec["output"]["interval"] = _float_attr(ssd, ours, "recordInterval")
        ssd.loc[("algorithm",)] = ssd.loc[("output",)] = ssd.at(ours)
    if algorithm is not None:
        spec["algorithm"]["type"] = algorithm
    if order:
        spec["algorithm"]["order"] = list(order)
    spec["name"] = name
    if ssd.root.get("description"):
        spec["description"] = ssd.root.get("description")
    return spec


def _events(ssd, ours, events, spec):
    """The events of the OSP scenario file (see load) into `spec`; the file, or None if there is none."""
    source = None
    if events == "auto":
        path = ssd.path
        sibling = (path.parent / f"{path.name}.scenario.json" if path.is_dir()
                   else path.with_name(f"{path.stem}.scenario.json"))
        inside = ours.get("events") if ours is not None else None
        if sibling.is_file():
            source = sibling
        elif inside:
            source = _resolve_source(ssd, inside, ours)
    elif events:
        source = Path(events)
    if source is None:
        ssd.notes.append("no events (no OSP scenario file)")
        return None
    spec["events"] = _events_from_json(source, to_ticks(spec["start"]), spec["units"])
    ssd.loc[("events",)] = str(source)
    for i in range(len(spec["events"])):
        ssd.loc[("events", i)] = f"{source}: events[{i}]"
    ssd.notes.append(f"{len(spec['events'])} events from {source}")
    return source


def _validated(spec, label):
    """The ScenarioSpec of `spec`; its first problem as a CosimError at the .ssd."""
    from pydantic import ValidationError
    from ..scenario import ScenarioSpec
    try:
        return ScenarioSpec.model_validate(spec)
    except ValidationError as exc:
        first = exc.errors()[0]
        keys = tuple(k for k in first["loc"] if isinstance(k, (str, int)))
        raise CosimError(first["msg"].removeprefix("Value error, "), where=f"{label}: {'.'.join(map(str, keys))}",
                         hint="fix the SSP (or give --step / --algorithm)") from None


# -- what the parts read ----------------------------------------------------------------------------------

def _children(parent, local):
    """The children of `parent`'s ssd:`local` element (none if it has none)."""
    box = parent.find(qname("ssd", local))
    return [] if box is None else list(box)


def _float_attr(ssd, el, name, default=None):
    """A finite number attribute of an .ssd element; `default` if it is absent (required if None)."""
    text = el.get(name)
    if text is None:
        if default is None:
            raise CosimError(f"<{local_name(el.tag)}> has no {name} attribute", where=ssd.at(el))
        return default
    try:
        value = float(text)
    except ValueError:
        raise CosimError(f"{name}={text!r} of <{local_name(el.tag)}> is not a number",
                         where=ssd.at(el), hint="write a decimal number") from None
    if not math.isfinite(value):
        raise CosimError(f"{name}={text!r} of <{local_name(el.tag)}> is not finite", where=ssd.at(el))
    return value


def _resolve_source(ssd, source, el):
    """The file a `source` URI of an .ssd element names: relative (inside the SSP) or a file: URI."""
    where = ssd.at(el)
    parsed = urlparse(source)
    if parsed.scheme == "file":
        path = Path(unquote(parsed.path))
    elif parsed.scheme and len(parsed.scheme) > 1:
        raise CosimError(f"component source {source!r}: only relative paths and file: URIs are supported",
                         where=where, hint="put the FMU into the archive under resources/")
    else:
        pure = PurePosixPath(unquote(source))
        path = ssd.folder / pure
        if pure.is_absolute() or ".." in pure.parts or not path.resolve().is_relative_to(ssd.folder.resolve()):
            raise CosimError(f"component source {source!r} points outside the SSP", where=where,
                             hint="sources are paths inside the archive, e.g. resources/unit.fmu")
    if not path.is_file():
        raise CosimError(f"component source {source!r}: no such file in the SSP ({path})",
                         where=where, hint="add the FMU to the archive or fix the source path")
    return path


def _endpoints(ssd, el, units):
    """(startElement, startConnector, endElement, endConnector) of a connection between components."""
    src, src_c, dst, dst_c = (el.get(k) for k in ("startElement", "startConnector", "endElement",
                                                    "endConnector"))
    if not src or not dst:
        raise CosimError("a connection to the system's own connectors is not supported", where=ssd.at(el),
                         hint="connect component to component")
    if not src_c or not dst_c:
        raise CosimError("a connection needs startConnector and endConnector", where=ssd.at(el))
    for comp in (src, dst):
        if comp not in units:
            raise CosimError(f"connection names component {comp!r}, which is not in the system",
                             where=ssd.at(el), hint=f"the components are: {', '.join(units)}")
    return src, src_c, dst, dst_c


def _linear_transformation(ssd, el):
    """(factor, offset) of a connection's ssc:LinearTransformation, None without; other types are refused."""
    given = None
    for child in el:
        kind = local_name(child.tag)
        if kind == "LinearTransformation":
            given = (_float_attr(ssd, child, "factor", 1.0), _float_attr(ssd, child, "offset", 0.0))
        elif kind.endswith("Transformation"):
            raise CosimError(f"ssc:{kind} is not supported (only ssc:LinearTransformation)", where=ssd.at(child),
                             hint="map the values inside a component instead")
    return given


def _transformation(ssd, el, connection, given, src_var, dst_var, transformations):
    """The (factor, offset) a connection asks for where it is not the conversion this master derives
    from the connectors' units (None where it is): refused, or kept if transformations="apply"."""
    suppress = el.get("suppressUnitConversion", "false").strip().lower() in ("true", "1")
    ours = conversion(src_var, dst_var)
    wanted = given if given is not None else ((1.0, 0.0) if suppress else ours)
    if ours is None or wanted is None or _close(wanted, ours):
        return None
    if transformations == "apply":
        return wanted
    what = (f"an ssc:LinearTransformation factor={given[0]!r} offset={given[1]!r}" if given is not None
            else "suppressUnitConversion=\"true\"")
    raise CosimError(f"connection {connection} carries {what}, but this master converts by the "
                     f"connectors' units ({src_var.unit!r} -> {dst_var.unit!r}: factor {ours[0]!r}, "
                     f"offset {ours[1]!r})", where=ssd.at(el),
                     hint="run it with `python -m cosim import-ssp FILE`, which applies the SSP's "
                          "transformation explicitly, or remove the transformation from the .ssd")


def _close(a, b):
    return all(abs(x - y) <= 1e-12 * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))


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
    for binding in _children(owner, "ParameterBindings"):
        if local_name(binding.tag) != "ParameterBinding":
            continue
        if binding.find(qname("ssd", "ParameterMapping")) is not None:
            raise CosimError("parameter mappings (ssm) are not supported", where=ssd.at(binding),
                             hint="give the values directly in an ssv:ParameterSet")
        prefix = binding.get("prefix", "")
        source = binding.get("source")
        if source:
            path = _resolve_source(ssd, source, binding)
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
        kind = local_name(el.tag)
        if kind in ("Real", "Integer", "Boolean", "String"):
            return kind, _typed_value(param, el, kind, label, lines)
        if kind in ("Enumeration", "Binary"):
            raise CosimError(f"parameter {param.get('name')!r} is an {kind}, which this master does not take",
                             where=f"{label}:{lines.get(el)}", hint="give it as an Integer or remove it")
    raise CosimError(f"parameter {param.get('name')!r} has no value element (ssv:Real, ...)",
                     where=f"{label}:{lines.get(param)}")


def _typed_value(param, el, kind, label, lines):
    """The `value` of an ssv:Real, Integer, Boolean or String element, as that type."""
    text = el.get("value")
    if text is None:
        raise CosimError(f"parameter {param.get('name')!r} has no value", where=f"{label}:{lines.get(el)}")
    try:
        if kind == "Real":
            return float(text)
        if kind == "Integer":
            return int(text)
        if kind == "Boolean":
            if text.strip().lower() not in ("true", "false", "1", "0"):
                raise ValueError(text)
            return text.strip().lower() in ("true", "1")
        return text
    except ValueError:
        raise CosimError(f"parameter {param.get('name')!r}: {text!r} is not a valid {kind}",
                         where=f"{label}:{lines.get(el)}") from None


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
    return [_override(event, f"{label}: events[{index}]", defaults, start_ticks, units)
            for index, event in enumerate(document.get("events", []))]


def _override(event, where, defaults, start_ticks, units):
    """The `set` EventSpec dict of one override action of an OSP scenario, at start + time."""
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
    return {"at": tick / TICKS_PER_SECOND, "set": f"{model}.{variable}", "value": event["value"]}
