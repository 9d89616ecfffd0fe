"""The DCP slave description (DCPX): written for any Unit, read for the master.

The schema is the standard's dcpSlaveDescription (DCP 1.0 section 6; DCPLib include/xml/dcp/xml/XSD.hpp,
core/dcp/xml/DcpSlaveDescriptionElements.hpp): the root's children in the order OpMode,
UnitDefinitions, TypeDefinitions, VendorAnnotations, TimeRes, TransportProtocols, CapabilityFlags,
Variables; each Variable an Input, Output or Parameter holding one typed element (Float64 ...).

Mapping of FMI 2.0 to DCP: Real -> Float64, Integer and Enumeration -> Int32, Boolean -> Uint8 of the
declared type "Boolean", String -> String; causality input/output/parameter -> Input/Output/Parameter
(locals and calculated parameters are not served); variability constant -> fixed (DCP has no
constant); an output's direct dependencies -> Dependencies/Run; physical units -> UnitDefinitions
with their SI BaseUnit. The uuid is a name-based UUID (RFC 4122 version 5) of the unit's identity
(its source and its variables), so that the same unit always gets the same uuid and a changed unit a
new one.

The DCPX carries no vendor annotation: our slave keeps DCP 1.0's order (NRT outputs only after
STC_send_outputs), so any master reads it as it reads DCPLib's.
"""
import numbers
import uuid as uuidlib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import CosimError
from ..units.base import Variable
from .pdu import DataType, OpMode

TOOL = "uvms-cosim"
FMI_TO_DCP = {"Real": DataType.float64, "Integer": DataType.int32, "Enumeration": DataType.int32,
              "Boolean": DataType.uint8, "String": DataType.string}
ELEMENT = {DataType.uint8: "Uint8", DataType.uint16: "Uint16", DataType.uint32: "Uint32",
           DataType.uint64: "Uint64", DataType.int8: "Int8", DataType.int16: "Int16", DataType.int32: "Int32",
           DataType.int64: "Int64", DataType.float32: "Float32", DataType.float64: "Float64",
           DataType.string: "String", DataType.binary: "Binary"}
DATA_TYPE = {name: data_type for data_type, name in ELEMENT.items()}
CAUSALITY = {"input": "Input", "output": "Output", "parameter": "Parameter"}
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
MAX_STEPS = 2**32 - 1


@dataclass
class DcpVariable:
    name: str
    vr: int
    causality: str              # input, output, parameter
    data_type: DataType
    fmi_type: str               # Real, Integer, Boolean, String
    start: object = None
    unit: str | None = None
    min: object = None
    max: object = None
    variability: str = "continuous"
    description: str = ""
    depends_on: tuple | None = None   # outputs: vrs of the inputs they depend on directly; None: all


@dataclass
class Description:
    """What the master needs of a DCPX."""
    name: str
    uuid: str
    variables: list
    op_modes: set = field(default_factory=lambda: {OpMode.NRT, OpMode.SRT})
    resolutions: list = field(default_factory=list)        # (numerator, denominator, fixed, recommended)
    resolution_ranges: list = field(default_factory=list)  # (numerator from, numerator to, denominator)
    nrt_steps: tuple = (1, False, 1, MAX_STEPS)            # default, fixed, min, max
    output_steps: tuple = (1, False, 1, MAX_STEPS)
    host: str | None = None
    port: int | None = None
    max_pdu: int = 1020
    units: dict = field(default_factory=dict)              # physical unit -> base (as Variable.base)
    description: str = ""
    path: Path | None = None

    def by_name(self):
        return {v.name: v for v in self.variables}

    def unit_variables(self):
        """{name: base.Variable} as the master's exchange and checks see them."""
        result = {}
        for v in self.variables:
            depends = None
            if v.depends_on is not None:
                names = {w.vr: w.name for w in self.variables}
                depends = tuple(names[vr] for vr in v.depends_on if vr in names)
            result[v.name] = Variable(
                name=v.name, vr=v.vr, type=v.fmi_type, causality=v.causality,
                variability=v.variability if v.causality != "output" else "continuous",
                initial=None, start=v.start, physical_unit=v.unit, description=v.description,
                base=self.units.get(v.unit), min=v.min, max=v.max, depends_on=depends)
        return result

    def supports_resolution(self, numerator, denominator):
        """Whether CFG_time_res(numerator, denominator) is one of the description's resolutions."""
        if any(n * denominator == numerator * d for n, d, _, _ in self.resolutions):
            return True
        return any(d == denominator and lo <= numerator <= hi for lo, hi, d in self.resolution_ranges)


def unit_uuid(unit):
    """A stable uuid of the unit's identity: its source and its variables' names, types and vrs."""
    signature = ";".join(f"{v.name}:{v.type}:{v.vr}:{v.causality}" for v in unit.variables.values())
    return str(uuidlib.uuid5(uuidlib.NAMESPACE_URL, f"{TOOL}:{unit.source}:{signature}"))


def describe_unit(unit, host="127.0.0.1", port=None, step=0.01):
    """The Description of `unit` served at host:port; its recommended time resolution is 1 ms and its
    default steps make `step` seconds."""
    variables = []
    units = {}
    served = [v for v in unit.variables.values() if v.causality in CAUSALITY]
    vr_of = {v.name: v.vr for v in served}
    for v in served:
        if v.type not in FMI_TO_DCP:
            raise CosimError(f"variable {v.name!r} of unit {unit.name!r} has FMI type {v.type!r}, which DCP "
                             "cannot carry")
        depends = None if v.depends_on is None or v.causality != "output" else \
            tuple(vr_of[n] for n in v.depends_on if n in vr_of)
        variability = "fixed" if v.variability == "constant" else v.variability
        if v.causality == "parameter" and variability not in ("fixed", "tunable"):
            variability = "fixed"
        variables.append(DcpVariable(v.name, v.vr, v.causality, FMI_TO_DCP[v.type],
                                     "Integer" if v.type == "Enumeration" else v.type, v.start,
                                     v.physical_unit if v.type == "Real" else None, v.min, v.max,
                                     variability if v.causality != "output" else "continuous",
                                     v.description or "", depends))
        if v.physical_unit and v.type == "Real":
            units[v.physical_unit] = v.base
    default = max(1, round(step * 1000))
    return Description(name=unit.name, uuid=unit_uuid(unit), variables=variables,
                       resolutions=[(1, 1000, False, True)], resolution_ranges=[(1, MAX_STEPS, 1_000_000)],
                       nrt_steps=(default, False, 1, MAX_STEPS), output_steps=(default, False, 1, MAX_STEPS),
                       host=host, port=port, units=units,
                       description=f"{unit.name} ({unit.source}) served by uvms-cosim")


# -- writing ------------------------------------------------------------------------------------------

def _text(value):
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))          # shortest text that reads back as the same double
    return str(value)


def _steps_attributes(element, steps):
    default, fixed, low, high = steps
    element.set("defaultSteps", str(default))
    element.set("fixedSteps", "true" if fixed else "false")
    if not fixed:
        element.set("minSteps", str(low))
        element.set("maxSteps", str(max(high, 2)))


def to_xml(desc):
    """The DCPX document of `desc` as text."""
    root = ET.Element("dcpSlaveDescription", dcpMajorVersion="1", dcpMinorVersion="0", dcpSlaveName=desc.name,
                      uuid=desc.uuid, description=desc.description, generationTool=TOOL,
                      variableNamingConvention="flat")
    op = ET.SubElement(root, "OpMode")
    if OpMode.HRT in desc.op_modes:
        ET.SubElement(op, "HardRealTime")
    if OpMode.SRT in desc.op_modes:
        ET.SubElement(op, "SoftRealTime")
    if OpMode.NRT in desc.op_modes:
        _steps_attributes(ET.SubElement(op, "NonRealTime"), desc.nrt_steps)
    if desc.units:
        definitions = ET.SubElement(root, "UnitDefinitions")
        for name, base in desc.units.items():
            unit = ET.SubElement(definitions, "Unit", name=name)
            if base is not None:
                exponents, factor, offset = base
                element = ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in exponents})
                if factor != 1.0:
                    element.set("factor", repr(float(factor)))
                if offset != 0.0:
                    element.set("offset", repr(float(offset)))
    if any(v.fmi_type == "Boolean" for v in desc.variables):
        types = ET.SubElement(root, "TypeDefinitions")
        ET.SubElement(ET.SubElement(types, "SimpleType", name="Boolean"), "Uint8", min="0", max="1")
    time_res = ET.SubElement(root, "TimeRes")
    for numerator, denominator, fixed, recommended in desc.resolutions:
        element = ET.SubElement(time_res, "Resolution", numerator=str(numerator), denominator=str(denominator),
                                fixed="true" if fixed else "false")
        if recommended:
            element.set("recommended", "true")
    for low, high, denominator in desc.resolution_ranges:
        ET.SubElement(time_res, "ResolutionRange", numeratorFrom=str(low), numeratorTo=str(high),
                      denominator=str(denominator))
    udp = ET.SubElement(ET.SubElement(root, "TransportProtocols"), "UDP_IPv4", maxPduSize=str(desc.max_pdu))
    control = ET.SubElement(udp, "Control", host=desc.host or "127.0.0.1")
    if desc.port is not None:
        control.set("port", str(desc.port))
    data = ET.SubElement(udp, "DAT_input_output", host="")
    ET.SubElement(data, "AvailablePortRange", {"from": "1024", "to": "65535"})
    ET.SubElement(root, "CapabilityFlags", canAcceptConfigPdus="true", canHandleReset="true",
                  canHandleVariableSteps="true", canMonitorHeartbeat="false",
                  canProvideLogOnRequest="false", canProvideLogOnNotification="false")
    variables = ET.SubElement(root, "Variables")
    for v in desc.variables:
        element = ET.SubElement(variables, "Variable", name=v.name, valueReference=str(v.vr))
        if v.description:
            element.set("description", v.description)
        if v.causality != "output":
            element.set("variability", v.variability)
        if v.fmi_type == "Boolean":
            element.set("declaredType", "Boolean")
        role = ET.SubElement(element, CAUSALITY[v.causality])
        typed = ET.SubElement(role, ELEMENT[v.data_type])
        if v.start is not None:
            typed.set("start", _text(int(v.start) if v.fmi_type == "Boolean" else v.start))
        elif v.causality != "output":
            typed.set("start", "" if v.data_type == DataType.string else "0")
        for key in ("min", "max"):
            if getattr(v, key) is not None:
                typed.set(key, _text(getattr(v, key)))
        if v.unit:
            typed.set("unit", v.unit)
        if v.causality == "output":
            _steps_attributes(role, desc.output_steps)
            if v.depends_on is not None:
                run = ET.SubElement(ET.SubElement(role, "Dependencies"), "Run")
                for vr in v.depends_on:
                    ET.SubElement(run, "Dependency", vr=str(vr), dependencyKind="dependent")
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write(desc, path):
    Path(path).write_text(to_xml(desc))
    return Path(path)


# -- reading ------------------------------------------------------------------------------------------

def _fail(path, message, hint="give the DCP slave description (DCPX) the device maker ships, or the one "
                              "`python -m cosim serve` writes (--dcpx-out)"):
    return CosimError(message, where=str(path), hint=hint)


def _number(text, path, what, kind=float):
    try:
        return kind(text)
    except (TypeError, ValueError):
        raise _fail(path, f"{what}: {text!r} is not a number") from None


def _value(text, data_type, path, what):
    if text is None:
        return None
    if data_type == DataType.string:
        return text
    if data_type == DataType.binary:
        return bytes.fromhex(text)
    first = text.split()[0] if text.split() else "0"     # DCPX start values are lists; a scalar takes one
    return _number(first, path, what, float if data_type in (DataType.float32, DataType.float64) else int)


def _steps(element, path):
    if element is None:
        return (1, True, 1, 1)
    default = _number(element.get("defaultSteps", "1"), path, "defaultSteps", int)
    fixed = element.get("fixedSteps", "true") == "true"
    low = _number(element.get("minSteps", str(default)), path, "minSteps", int)
    high = _number(element.get("maxSteps", str(default if fixed else MAX_STEPS)), path, "maxSteps", int)
    return default, fixed, low, high


def read(path):
    """The Description of the DCPX file at `path`; CosimError naming the file for anything wrong."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except OSError as exc:
        raise _fail(path, f"cannot read the DCP slave description: {exc.strerror}") from None
    except ET.ParseError as exc:
        line, column = exc.position
        raise CosimError(f"the DCP slave description is not well-formed XML: {exc}", where=f"{path}:{line}",
                         hint="fix the XML or write the description again") from None
    if root.tag != "dcpSlaveDescription":
        raise _fail(path, f"the root element is <{root.tag}>, not <dcpSlaveDescription>")
    for key in ("dcpMajorVersion", "uuid", "dcpSlaveName"):
        if root.get(key) is None:
            raise _fail(path, f"<dcpSlaveDescription> has no {key} attribute")
    if root.get("dcpMajorVersion") != "1":
        raise _fail(path, f"DCP version {root.get('dcpMajorVersion')}.{root.get('dcpMinorVersion')}; this "
                          "master speaks DCP 1.0")
    try:
        uuid = str(uuidlib.UUID(root.get("uuid")))
    except ValueError:
        raise _fail(path, f"uuid {root.get('uuid')!r} is not a UUID") from None
    op = root.find("OpMode")
    modes = set()
    if op is not None:
        modes = {mode for tag, mode in (("HardRealTime", OpMode.HRT), ("SoftRealTime", OpMode.SRT),
                                        ("NonRealTime", OpMode.NRT)) if op.find(tag) is not None}
    if not modes:
        raise _fail(path, "<OpMode> names no operating mode")
    units = {}
    for unit in root.iterfind("UnitDefinitions/Unit"):
        base = unit.find("BaseUnit")
        units[unit.get("name")] = None if base is None else (
            tuple((k, int(base.get(k))) for k in BASE_UNITS if int(base.get(k, "0"))),
            float(base.get("factor", "1")), float(base.get("offset", "0")))
    resolutions = [(_number(r.get("numerator", "1"), path, "numerator", int),
                    _number(r.get("denominator", "1000"), path, "denominator", int),
                    r.get("fixed", "true") == "true", r.get("recommended") == "true")
                   for r in root.iterfind("TimeRes/Resolution")]
    ranges = [(_number(r.get("numeratorFrom"), path, "numeratorFrom", int),
               _number(r.get("numeratorTo"), path, "numeratorTo", int),
               _number(r.get("denominator"), path, "denominator", int))
              for r in root.iterfind("TimeRes/ResolutionRange")]
    if not resolutions and not ranges:
        resolutions = [(1, 1000, True, None)]                    # the schema's default Resolution
    udp = root.find("TransportProtocols/UDP_IPv4")
    if udp is None:
        raise _fail(path, "the slave offers no UDP_IPv4 transport (the only one this master speaks)")
    control = udp.find("Control")
    host = control.get("host") if control is not None else None
    port = control.get("port") if control is not None else None
    variables = []
    for element in root.iterfind("Variables/Variable"):
        name, vr = element.get("name"), element.get("valueReference")
        if name is None or vr is None:
            raise _fail(path, "a <Variable> lacks its name or valueReference")
        role = next((child for child in element if child.tag in ("Input", "Output", "Parameter")), None)
        if role is None:
            continue                                              # structural parameters are not exchanged
        typed = next((child for child in role if child.tag in DATA_TYPE), None)
        if typed is None:
            raise _fail(path, f"variable {name!r} has no data type element (Float64, Int32, ...)")
        data_type = DATA_TYPE[typed.tag]
        boolean = element.get("declaredType") == "Boolean"
        fmi_type = ("Boolean" if boolean else "Real" if data_type in (DataType.float32, DataType.float64) else
                    "String" if data_type == DataType.string else "Integer")
        if data_type == DataType.binary:
            raise _fail(path, f"variable {name!r} is Binary, which the master cannot exchange")
        start = _value(typed.get("start"), data_type, path, f"start of {name!r}")
        depends = None
        run = role.find("Dependencies/Run")
        if run is not None:
            depends = tuple(_number(d.get("vr"), path, "Dependency vr", int) for d in run.iterfind("Dependency"))
        variables.append(DcpVariable(
            name=name, vr=_number(vr, path, f"valueReference of {name!r}", int), causality=role.tag.lower(),
            data_type=data_type, fmi_type=fmi_type, start=bool(start) if boolean and start is not None else start,
            unit=typed.get("unit"), min=_value(typed.get("min"), data_type, path, "min"),
            max=_value(typed.get("max"), data_type, path, "max"),
            variability=element.get("variability", "continuous"), description=element.get("description", ""),
            depends_on=depends))
    if not variables:
        raise _fail(path, "the description declares no input, output or parameter")
    outputs = [r for r in root.iterfind("Variables/Variable/Output")]
    return Description(
        name=root.get("dcpSlaveName"), uuid=uuid, variables=variables, op_modes=modes, resolutions=resolutions,
        resolution_ranges=ranges, nrt_steps=_steps(op.find("NonRealTime"), path),
        output_steps=_steps(outputs[0], path) if outputs else (1, False, 1, MAX_STEPS),
        host=host, port=None if port is None else _number(port, path, "Control port", int),
        max_pdu=_number(udp.get("maxPduSize", "65507"), path, "maxPduSize", int), units=units,
        description=root.get("description", ""), path=path)
