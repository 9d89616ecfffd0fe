"""The SSP 1.0 namespaces and annotation types, qualified names, values as SSP text, and XML read
with the line of every element."""
from xml.etree import ElementTree as ET

from ..errors import CosimError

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


def qname(prefix, local):
    """`{namespace}local` of a prefixed name, as ElementTree spells it."""
    return f"{{{PREFIXES[prefix]}}}{local}"


def local_name(tag):
    return tag.rsplit("}", 1)[-1]


def number(value):
    """A number as SSP text: floats in their shortest exact form (repr), so they read back bit-exact."""
    return repr(float(value))


def value_text(var_type, value):
    """A value of an FMI type (Real, Integer, Boolean, String) as SSP text."""
    if var_type == "Real":
        return number(value)
    if var_type == "Boolean":
        return "true" if value else "false"
    return str(int(value)) if var_type == "Integer" else str(value)


def parse(data, label):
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


def annotations(parent, kind):
    """The ssc:Annotation elements of `parent`'s ssd:Annotations whose type is `kind`."""
    box = parent.find(qname("ssd", "Annotations"))
    if box is None:
        return []
    return [a for a in box if local_name(a.tag) == "Annotation" and a.get("type") == kind]


def first_element(found, local):
    """The first element named `local` inside the annotations `found` (None if there is none)."""
    for annotation in found:
        for el in annotation.iter():
            if local_name(el.tag) == local:
                return el
    return None
