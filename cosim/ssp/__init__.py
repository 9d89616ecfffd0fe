"""SSP 1.0 (System Structure and Parameterization): a scenario as an .ssp archive (`export`), an
.ssp from any tool as a scenario (`load`, `build_system`), and an archive run in libcosim
(`run_libcosim`). Everything is described in docs/ssp.md."""
from .export import ExportReport, event_overrides, export
from .libcosim import LibcosimRun, libcosim_step_convention, run_libcosim
from .load import SspScenario, build_system, load
from .xml import COSIM, OMS, OSP, SSC, SSD, SSV

__all__ = ["export", "ExportReport", "event_overrides", "load", "SspScenario", "build_system",
           "run_libcosim", "LibcosimRun", "libcosim_step_convention", "SSD", "SSC", "SSV", "OMS", "OSP", "COSIM"]
