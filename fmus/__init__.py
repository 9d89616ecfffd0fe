"""The co-simulation units: one sub-package per unit, each a plain numpy model plus a thin FMI slave.

Every import inside this package is relative: the build copies it under a name unique to each unit
and to its source hash, so that FMUs sharing one Python interpreter never share modules.
"""
