"""The ssd:Connections of an SSP (SSP 1.0, "System Structure Description") as connections of this
master, each ssc:LinearTransformation (SSP 1.0, "Common Content") checked against the
conversion the units give."""
from ..errors import CosimError
from ..connections import conversion
from .document import children, float_attr
from .xml import local_name


def read_connections(ssd, system, units, variables, transformations):
    """(["a.y -> b.u"], {(unit, input): (factor, offset)} of the transformations to apply)."""
    connections, transforms = [], {}
    for el in children(system, "Connections"):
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
            given = (float_attr(ssd, child, "factor", 1.0), float_attr(ssd, child, "offset", 0.0))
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
                     f"connectors' units ({src_var.physical_unit!r} -> {dst_var.physical_unit!r}: factor {ours[0]!r}, "
                     f"offset {ours[1]!r})", where=ssd.at(el),
                     hint="run it with `python -m cosim import-ssp FILE`, which applies the SSP's "
                          "transformation explicitly, or remove the transformation from the .ssd")


def _close(a, b):
    return all(abs(x - y) <= 1e-12 * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))
