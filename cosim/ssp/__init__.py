"""SSP 1.0 (System Structure and Parameterization): a scenario as an .ssp archive (`export`), and an
.ssp from any tool as a scenario of this master (`load`, then `build_system`); the SSP 1.0 and tool
namespaces, to read an exported SystemStructure.ssd. Everything is described in docs/ssp.md."""
from .export import export
from .load import build_system, load
from .xml import OMS, OSP, SSC, SSD, SSV

__all__ = ["export", "load", "build_system", "SSD", "SSC", "SSV", "OMS", "OSP"]
