"""`load`: an SSP (an .ssp archive, its extracted folder or a .ssd) from any tool, as a scenario of
this master; `build_system` of it, with the SSP's own linear transformations applied. This module
reads the system, its components, the default experiment and the annotations; the parameter
bindings are read by `parameters`, the connections by `connections`, the events by `osp_scenario`."""
import dataclasses
from pathlib import Path

from ..build import DEFAULT_OUT
from ..errors import CosimError
from ..paths import results_dir
from ..system import build_system as _build_system, to_ticks
from .connections import read_connections
from .document import SsdDocument, children, float_attr, resolve_source
from .osp_scenario import read_events
from .parameters import bind_parameters
from .xml import COSIM_TYPE, FMU_TYPE, OMS_TYPE, OSP_TYPE, SSD, annotations, first_element, local_name, qname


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
    ssd = SsdDocument(Path(path), extract_to)
    system = _system(ssd)
    units, variables = _components(ssd, system)
    bind_parameters(ssd, system, units, variables)
    connections, transforms = read_connections(ssd, system, units, variables, transformations)
    experiment = ssd.root.find(qname("ssd", "DefaultExperiment"))
    start, stop = _start_and_stop(ssd, experiment, stop)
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

    warnings = []                                # what Scenario.warnings says of a file's `name:`

    @property
    def name(self):
        """The run's name: the archive's stem, as a scenario's is its file's (the SSD's name is in spec)."""
        return self.path.stem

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

    overrides = {}                               # an SSP takes no --set

    def overridden(self, keys):
        return False

    def default_output(self):
        """results/<archive stem>.ssp.csv in the archive's workspace (cosim/paths.py)."""
        return results_dir(self.path) / f"{self.path.stem}.ssp.csv"


# -- the parts of the SSP, in the order load reads them -------------------------------------------------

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
    for el in children(system, "Elements"):
        name = _component_name(ssd, el, units)
        fmu = resolve_source(ssd, el.get("source"), el)
        try:
            _, variables[name] = read_fmu_variables(fmu)
        except CosimError as exc:
            raise CosimError(exc.message, where=ssd.at(el), hint=exc.hint) from None
        units[name] = {"fmu": str(fmu.resolve()), "parameters": {}, "inputs": {},
                       "units": _connector_units(ssd, el, name, variables[name])}
        ssd.loc[("units", name)] = ssd.at(el)
    if not units:
        raise CosimError("the system has no components", where=ssd.at(system))
    return units, variables


def _connector_units(ssd, el, name, variables):
    """{connector: unit} of the component's Real connectors that name a unit their FMU variable does not
    declare (the component's `units:`); `variables` take them. A unit outside the project's unit table
    is left out, with a note."""
    from ..units import unit_table
    table, given = unit_table(), {}
    for conn in children(el, "Connectors"):
        var, real = variables.get(conn.get("name")), conn.find(qname("ssc", "Real"))
        unit = None if real is None else real.get("unit")
        if unit is None or var is None or var.type != "Real" or var.physical_unit is not None:
            continue
        if unit not in table:
            ssd.notes.append(f"warning: connector {name}.{var.name} names the unit {unit!r}, which is not in "
                             "the project's unit table; its FMU declares none, so it stays without a unit")
            continue
        given[var.name] = unit
        variables[var.name] = dataclasses.replace(var, physical_unit=unit, base=table[unit])
    return given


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


def _start_and_stop(ssd, experiment, stop):
    """(start, stop) of the ssd:DefaultExperiment; the caller's `stop` over its stopTime."""
    start = 0.0 if experiment is None else float_attr(ssd, experiment, "startTime", 0.0)
    if stop is None:
        if experiment is None or experiment.get("stopTime") is None:
            raise CosimError("the SSP has no DefaultExperiment stopTime", where=ssd.label,
                             hint="give the stop time: `python -m cosim import-ssp FILE --stop 10`")
        stop = float_attr(ssd, experiment, "stopTime")
        ssd.loc[("stop",)] = ssd.loc[("start",)] = ssd.at(experiment)
    return start, stop


def _step(ssd, system, experiment, step):
    """The communication step: the caller's, else the OMSimulator FixedStepMaster annotation's, else
    the libcosim FixedStepAlgorithm annotation's (a warning if the two differ)."""
    oms = first_element(annotations(system, OMS_TYPE), "FixedStepMaster")
    osp = None if experiment is None else first_element(annotations(experiment, OSP_TYPE), "FixedStepAlgorithm")
    steps = {}
    if oms is not None and oms.get("stepSize") is not None:
        steps["the OMSimulator FixedStepMaster annotation"] = (float_attr(ssd, oms, "stepSize"), oms)
    if osp is not None and osp.get("baseStepSize") is not None:
        steps["the libcosim FixedStepAlgorithm annotation"] = (float_attr(ssd, osp, "baseStepSize"), osp)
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
    spec = {"algorithm": {"type": "jacobi"}, "output": {}}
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
            spec["output"]["interval"] = float_attr(ssd, ours, "recordInterval")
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
            source = resolve_source(ssd, inside, ours)
    elif events:
        source = Path(events)
    if source is None:
        ssd.notes.append("no events (no OSP scenario file)")
        return None
    spec["events"] = read_events(source, to_ticks(spec["start"]), spec["units"])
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
