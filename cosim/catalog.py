"""The project's own units: catalogue name -> where its slave class lives inside the `fmus` package.

The master reaches our models only through this table, and only to run them in-process or to build
them into FMUs; a scenario may name any FMU file instead.
"""
import functools
import importlib
from dataclasses import dataclass
from pathlib import Path

FMUS_ROOT = Path(__file__).resolve().parent.parent / "fmus"


@dataclass(frozen=True)
class CatalogEntry:
    name: str       # the name a scenario uses (`builtin: vehicle`)
    package: str    # sub-package of fmus/ bundled into the FMU, with fmus/common
    module: str     # module of that sub-package defining the slave
    cls: str        # the Fmi2Slave subclass, also the FMU's modelIdentifier
    data_loader: str | None = None   # "module:function" reading a unit's `data: FILE` into {parameter: value}
    data_file: str | None = None     # its default data file, in fmus/<package>/ (`cosim info`)

    @property
    def source_dirs(self):
        return [FMUS_ROOT / "common", FMUS_ROOT / self.package]

    @property
    def default_data(self):
        return None if self.data_file is None else FMUS_ROOT / self.package / self.data_file

    def load_data(self, path):
        """{parameter name: value} of the data file `path` through the unit's data loader. LookupError: the
        unit has no loader, or its loader does not exist (yet); the loader's own errors (ValueError) pass."""
        if self.data_loader is None:
            raise LookupError(f"the built-in unit {self.name!r} has no data loader (units with one: "
                              f"{', '.join(n for n, e in CATALOG.items() if e.data_loader)})")
        module_name, _, function = self.data_loader.partition(":")
        try:
            loader = getattr(importlib.import_module(module_name), function)
        except (ImportError, AttributeError):
            raise LookupError(f"the data loader {self.data_loader} of the built-in unit {self.name!r} does not "
                              "exist (yet)") from None
        return dict(_loaded(loader, *_stamp(path)))


def _stamp(path):
    """The file's identity for the cache: its resolved path, size and modification time."""
    path = Path(path).resolve()
    try:
        stat = path.stat()
    except OSError:
        return path, None, None
    return path, stat.st_size, stat.st_mtime_ns


@functools.lru_cache(maxsize=64)
def _loaded(loader, path, size, mtime_ns):
    """A data file read once per process while it is unchanged (a sweep or a validation reads the same
    vehicle and arm files for every case); the caller gets a copy."""
    return tuple(loader(path).items())


VEHICLE_DATA = "fmus.vehicle.parts:load_parameters"


CATALOG = {entry.name: entry for entry in [
    CatalogEntry("vehicle", "vehicle", "slave", "Vehicle", VEHICLE_DATA, "bluerov2_heavy.yaml"),
    CatalogEntry("vehicle_no_arm", "vehicle", "slave", "VehicleNoArm", VEHICLE_DATA, "bluerov2_heavy_no_arm.yaml"),
    CatalogEntry("thrusters", "thrusters", "slave", "Thrusters"),
    CatalogEntry("observer", "observer", "slave", "Observer"),
    CatalogEntry("allocator", "allocator", "slave", "Allocator"),
    CatalogEntry("controller", "controller", "slave", "Controller"),
    CatalogEntry("pid", "controller", "slave", "PidController"),
    CatalogEntry("reference", "reference", "slave", "Reference"),
    CatalogEntry("navigation", "navigation", "slave", "Navigation"),
    CatalogEntry("manipulator", "manipulator", "slave", "Manipulator", "fmus.manipulator.data:load_parameters",
                 "alpha5.yaml"),
    CatalogEntry("arm_reference", "manipulator", "schedule_slave", "ArmReference"),
]}

# A scenario's `replay: FILE` unit (cosim/replay.py): built per data file, so not a catalogue unit of its own.
REPLAY = CatalogEntry("replay", "replay", "slave", "Replay")
