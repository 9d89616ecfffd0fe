"""`FmuUnit`: any FMI 2.0 co-simulation FMU (ours or a third party's) run through fmpy's FMU2Slave with
plain FMI calls; a failing call becomes a `UnitError` with the messages the FMU logged during it."""
import atexit
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

import numpy as np

from ..dependencies import from_model_description
from ..errors import CosimError
from .base import Unit, UnitError, Variable, check_fmi_type


def safe_extract(path, target):
    """Extract an FMU archive, refusing members that would land outside `target`."""
    target = Path(target).resolve()
    with zipfile.ZipFile(path) as archive:
        for member in archive.namelist():
            pure = PurePosixPath(member)
            if pure.is_absolute() or ".." in pure.parts or (len(member) > 1 and member[1] == ":"):
                raise CosimError(f"FMU archive member {member!r} points outside the archive",
                                 where=str(path), hint="this file is unsafe to extract; rebuild the FMU")
            if not (target / member).resolve().is_relative_to(target):
                raise CosimError(f"FMU archive member {member!r} points outside the archive",
                                 where=str(path), hint="this file is unsafe to extract; rebuild the FMU")
        archive.extractall(target)
    return target


def read_fmu_variables(path):
    """(model description, {name: Variable}) of an FMI 2.0 co-simulation FMU, with clear errors."""
    from fmpy import read_model_description
    path = Path(path)
    if not path.is_file():
        raise CosimError(f"FMU file {str(path)!r} does not exist",
                         hint="check the path (relative paths are read from the scenario's folder) "
                              "or build the project's FMUs with `python -m cosim build`")
    if not zipfile.is_zipfile(path):
        raise CosimError(f"{str(path)!r} is not an FMU (not a ZIP archive)",
                         hint="give the path of a .fmu file exported for FMI 2.0 co-simulation")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exceptions for a broken modelDescription.xml
        raise CosimError(f"cannot read the modelDescription.xml of {str(path)!r}: {exc}",
                         hint="give an FMU exported for FMI 2.0 co-simulation") from exc
    if md.fmiVersion != "2.0":
        raise CosimError(f"{str(path)!r} is an FMI {md.fmiVersion} FMU; this master runs FMI 2.0",
                         hint="export the unit as an FMI 2.0 co-simulation FMU")
    if md.coSimulation is None:
        raise CosimError(f"{str(path)!r} has no co-simulation interface (model exchange only)",
                         hint="export the unit as an FMI 2.0 co-simulation FMU")
    bases = {u.name: _base_of(u.baseUnit) for u in md.unitDefinitions if u.baseUnit is not None}
    depends_on = from_model_description(md)
    variables = {}
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        low, high = (_bound(v, side) for side in ("min", "max"))
        variables[v.name] = Variable(
            name=v.name, vr=v.valueReference, type=v.type, causality=v.causality,
            variability=v.variability, initial=v.initial, start=_parse_start(v.type, v.start),
            physical_unit=unit, description=v.description or "", base=bases.get(unit), min=low, max=high,
            depends_on=depends_on.get(v.name))
    return md, variables


def _bound(v, side):
    """A variable's declared min or max (its own, else its declared type's), as a number, or None."""
    value = getattr(v, side)
    if value is None and v.declaredType is not None:
        value = getattr(v.declaredType, side, None)
    if value is None or v.type not in ("Real", "Integer", "Enumeration"):
        return None
    return float(value) if v.type == "Real" else int(value)


def _base_of(base_unit):
    exponents = tuple(sorted((k, getattr(base_unit, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd",
                                                                  "rad") if getattr(base_unit, k, 0)))
    return exponents, float(base_unit.factor), float(base_unit.offset)


def _parse_start(fmi_type, start):
    if start is None:
        return None
    if fmi_type == "Real":
        return float(start)
    if fmi_type in ("Integer", "Enumeration"):
        return int(start)
    if fmi_type == "Boolean":
        return start in (True, "true", "1", 1)
    return start


_EXTRACTED = {}


def _extracted(path):
    """The folder an FMU is extracted to, once per process and archive content.

    pythonfmu FMUs import their Python modules into the host's one `sys.modules`: a second instance
    of the same FMU reuses the modules of the first, which must therefore stay on disk until the
    process ends (they are removed at exit).
    """
    key = (str(Path(path).resolve()), Path(path).stat().st_mtime_ns, Path(path).stat().st_size)
    if key not in _EXTRACTED:
        folder = tempfile.mkdtemp(prefix=f"cosim_{Path(path).stem}_")
        safe_extract(path, folder)
        _EXTRACTED[key] = folder
    return _EXTRACTED[key]


@atexit.register
def _remove_extracted():
    for folder in _EXTRACTED.values():
        shutil.rmtree(folder, ignore_errors=True)


_PYTHONFMU_PINS = []
_PYTHONFMU_LIBRARIES = set()  # paths of the pythonfmu export libraries loaded in this process
_LOG_TARGETS = {}          # FMU instance name -> FmuUnit receiving its log messages
_CALLBACKS = []


def _dispatch_log(component, instance, status, category, message):
    unit = _LOG_TARGETS.get(instance.decode("utf-8", "replace") if instance else "")
    if unit is not None:
        unit.log(status, message.decode("utf-8", "replace") if message else "")


def _callbacks():
    """One fmi2CallbackFunctions for every FMU of the process.

    fmpy's native logger proxy (which formats printf arguments) keeps a single target, so the
    messages of all FMUs go through one logger that dispatches them by instance name.
    """
    if not _CALLBACKS:
        from ctypes import byref
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(_dispatch_log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(byref(callbacks))
        except (ImportError, OSError, AttributeError):  # without the proxy, messages arrive unformatted
            pass
        _CALLBACKS.append(callbacks)
    return _CALLBACKS[0]


def _balance_pythonfmu_reference(unzip_dir):
    """Hold one reference to a pythonfmu slave module's globals per instance created.

    pythonfmu 0.7's export library releases a borrowed reference to the slave module's globals at
    every fmi2Instantiate; without this, the third or so instance of a third-party pythonfmu FMU in
    one process finds its module emptied or crashes the process.
    """
    name_file = Path(unzip_dir) / "resources" / "slavemodule.txt"
    if name_file.is_file():
        module = sys.modules.get(name_file.read_text().strip())
        if module is not None:
            _PYTHONFMU_PINS.append(module.__dict__)


def _release_pythonfmu_states():
    """Drop each loaded pythonfmu library's global interpreter state before the process exits.

    pythonfmu 0.7's export library (PySlaveInstance.cpp) keeps a namespace-scope
    `std::shared_ptr<PyState> pyState` and resets it in `finalizePythonInterpreter`, which its
    `__attribute__((destructor))` calls. The library stays loaded after fmi2FreeInstance and
    dlclose (measured: dlopen with RTLD_NOLOAD still finds it), so its destructor runs at exit, in
    `_dl_fini`, after the C++ exit handlers have already destroyed that shared_ptr and freed its
    128-byte control block: the reset reads and decrements a use count inside freed heap memory
    (valgrind: "Invalid read of size 4 ... in finalizePythonInterpreter ... inside a block of size
    128 free'd ... by __run_exit_handlers ... alloc'd ... by pythonfmu::createInstance"). When that
    chunk sits in glibc's unsorted bin, the decrement lands in its list pointers, and the next free
    aborts with "corrupted double-linked list" (issue 17; docs/fmu-build.md).
    Calling `finalizePythonInterpreter` here, from Python's atexit while everything is alive, releases
    the state in order; the two later resets then find a null pointer and touch no heap memory.
    Instances still alive hold their own reference to the state, so this is safe at any time.
    Our own FMUs do this themselves in any host: their library is our shim (fmus/native/fmi2_shim.c),
    which exports no `finalizePythonInterpreter`, so they are skipped here and the shim's C exit handler
    releases the state, after this process's Python has finalised; a second release would find null."""
    import ctypes
    import os

    for path in sorted(_PYTHONFMU_LIBRARIES):
        try:
            library = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_NOW)
        except OSError:                  # really unloaded: its destructors ran while it was whole
            continue
        release = getattr(library, "finalizePythonInterpreter", None)
        if release is not None:
            release.restype = None
            release()


atexit.register(_release_pythonfmu_states)    # after _remove_extracted in registration, so run before it


class FmuUnit(Unit):
    """An FMU file run through fmpy's FMU2Slave with plain FMI 2.0 calls."""

    def __init__(self, name, path):
        self.name = name
        self.path = Path(path)
        self.md, self.variables = read_fmu_variables(self.path)
        self._dir = None
        self._fmu = None
        self._log = []
        self._time = None
        self._failed = 0          # worst FMI status of a failed call (3 error, 4 fatal)

    @property
    def source(self):
        return str(self.path)

    def setup(self, start_time, stop_time):
        from fmpy.fmi2 import FMU2Slave
        self._dir = _extracted(self.path)
        self._fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._dir,
                              modelIdentifier=self.md.coSimulation.modelIdentifier,
                              instanceName=self.name)
        _LOG_TARGETS[self.name] = self
        self._call("fmi2Instantiate", lambda: self._fmu.instantiate(callbacks=_callbacks(), loggingOn=True))
        if (self.md.generationTool or "").startswith("PythonFMU"):
            _balance_pythonfmu_reference(self._dir)
            _PYTHONFMU_LIBRARIES.add(self._fmu.dll._name)
        self._call("fmi2SetupExperiment",
                   lambda: self._fmu.setupExperiment(startTime=start_time, stopTime=stop_time))

    def log(self, status, text):
        self._log.append((status, text))

    def _call(self, call, fn):
        """Run one FMI call; on failure raise UnitError with the messages the FMU logged during it."""
        if self._log:
            self._log.clear()
        try:
            return fn()
        except Exception as exc:
            self._raise(call, exc, getattr(exc, "status", 4))   # fmpy's FMICallException has the status

    def _raise(self, call, exc, status):
        self._failed = max(self._failed, status)
        messages = [text for _, text in self._log[-5:]]
        detail = messages if messages and status >= 3 else messages + [str(exc)]
        raise UnitError(self.name, call, self._time, "\n".join(detail)) from exc

    def enter_initialization(self):
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def exit_initialization(self):
        self._call("fmi2ExitInitializationMode", self._fmu.exitInitializationMode)

    def _alive(self, call):
        """Refuse an FMI call once the instance is freed: the calls made before hold its C functions and
        component, which point into freed memory then (a call would corrupt the heap, not raise)."""
        if self._fmu is None:
            raise UnitError(self.name, call, self._time, "the FMU instance is already freed (the run ended); "
                                                         "no FMI call is made")

    def getter(self, fmi_type):
        call, read = f"fmi2Get{check_fmi_type(fmi_type)}", getattr(self._fmu, f"get{fmi_type}")

        def get(vrs):
            self._alive(call)
            return self._call(call, lambda: read(vrs))
        return get

    def setter(self, fmi_type):
        call, write = f"fmi2Set{check_fmi_type(fmi_type)}", getattr(self._fmu, f"set{fmi_type}")
        text = fmi_type == "String"                     # fmpy encodes them (UTF-8)

        def put(vrs, values):
            self._alive(call)
            return self._call(call, lambda: write(list(vrs), [str(v) for v in values] if text else list(values)))
        return put

    def real_reader(self, vrs):
        """fmi2GetReal of the fixed list `vrs` into a preallocated buffer (the C function itself, as
        fmpy 0.3.32 loads it: no ctypes arrays built per call); a copy of the buffer is returned."""
        return self._real_call("fmi2GetReal", vrs, lambda values: values.copy())

    def real_writer(self, vrs):
        """fmi2SetReal of the fixed list `vrs` from a float64 array, through a preallocated buffer."""
        return self._real_call("fmi2SetReal", vrs, None)

    def _real_call(self, call, vrs, finish):
        from ctypes import POINTER, c_double
        from fmpy.fmi2 import fmi2ValueReference, fmi2Warning
        function, component = self._fmu._functions[call], self._fmu.component
        n = len(vrs)
        refs = (fmi2ValueReference * n)(*vrs)
        buffer = np.zeros(n)
        pointer = buffer.ctypes.data_as(POINTER(c_double))

        def failed(status):
            from fmpy.fmi1 import FMICallException
            self._raise(call, FMICallException(function=call, status=status), status)

        if finish is None:                   # a write: values in, nothing out
            def write(values):
                if self._fmu is None:
                    self._alive(call)
                buffer[:] = values
                if self._log:
                    self._log.clear()
                status = function(component, refs, n, pointer)
                if status > fmi2Warning:
                    failed(status)
            return write

        def read():
            if self._fmu is None:
                self._alive(call)
            if self._log:
                self._log.clear()
            status = function(component, refs, n, pointer)
            if status > fmi2Warning:
                failed(status)
            return finish(buffer)
        return read

    def do_step(self, time, step):
        self._time = time
        self._alive("fmi2DoStep")
        self._call("fmi2DoStep", lambda: self._fmu.doStep(currentCommunicationPoint=time,
                                                          communicationStepSize=step))

    def terminate(self):
        """fmi2Terminate and fmi2FreeInstance as FMI 2.0 allows them after what happened.

        After fmi2Error only fmi2FreeInstance is called; after fmi2Fatal nothing is (the standard
        forbids any further call, and pythonfmu's instances crash the process if called then).
        """
        if self._fmu is not None and self._failed < 4:
            try:
                if self._failed < 3:
                    self._fmu.terminate()
                self._fmu.freeInstance()
            except Exception:  # freeing is best effort at the end of a run
                pass
        self._fmu = None
