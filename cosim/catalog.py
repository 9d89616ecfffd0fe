"""The project's own units: catalogue name -> where its slave class lives inside the `fmus` package.

The master reaches our models only through this table, and only to run them in-process or to build
them into FMUs; a scenario may name any FMU file instead.
"""
from dataclasses import dataclass
from pathlib import Path

FMUS_ROOT = Path(__file__).resolve().parent.parent / "fmus"


@dataclass(frozen=True)
class CatalogEntry:
    name: str       # the name a scenario uses (`builtin: vehicle`)
    package: str    # sub-package of fmus/ bundled into the FMU, with fmus/common
    module: str     # module of that sub-package defining the slave
    cls: str        # the Fmi2Slave subclass, also the FMU's modelIdentifier

    @property
    def source_dirs(self):
        return [FMUS_ROOT / "common", FMUS_ROOT / self.package]


CATALOG = {entry.name: entry for entry in [
    CatalogEntry("vehicle", "vehicle", "slave", "Vehicle"),
    CatalogEntry("vehicle_no_arm", "vehicle", "slave", "VehicleNoArm"),
    CatalogEntry("thrusters", "thrusters", "slave", "Thrusters"),
    CatalogEntry("observer", "observer", "slave", "Observer"),
    CatalogEntry("allocator", "allocator", "slave", "Allocator"),
    CatalogEntry("controller", "controller", "slave", "Controller"),
    CatalogEntry("pid", "controller", "slave", "PidController"),
    CatalogEntry("reference", "reference", "slave", "Reference"),
    CatalogEntry("navigation", "navigation", "slave", "Navigation"),
    CatalogEntry("manipulator", "manipulator", "slave", "Manipulator"),
    CatalogEntry("arm_reference", "manipulator", "schedule_slave", "ArmReference"),
]}

# A scenario's `replay: FILE` unit (cosim/replay.py): built per data file, so not a catalogue unit of its own.
REPLAY = CatalogEntry("replay", "replay", "slave", "Replay")
