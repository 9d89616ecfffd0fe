"""The co-simulation units the master drives: one interface (base.Unit), three adapters.

`FmuUnit` runs any FMI 2.0 co-simulation FMU through fmpy, `InProcessUnit` one of our slaves directly
in this interpreter, `cosim.dcp.master.DcpUnit` a DCP slave over UDP. Each turns a failing call into a
`UnitError` that names the unit, the call, the time and the unit's own message.
"""
from .base import FMI_TYPES, Unit, UnitError, Variable, check_finite, is_finite, unit_table
from .fmu import FmuUnit, read_fmu_variables, safe_extract
from .in_process import InProcessUnit, logged_errors

__all__ = ["FMI_TYPES", "FmuUnit", "InProcessUnit", "Unit", "UnitError", "Variable", "check_finite", "is_finite",
           "logged_errors", "read_fmu_variables", "safe_extract", "unit_table"]
