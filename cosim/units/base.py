"""What the master needs of a co-simulation unit, whatever runs behind it (FMI 2.0 semantics).

A `Unit` is one instance in a system: an FMU run through fmpy, one of our slaves run in this
interpreter, or a DCP slave (cosim/dcp/). Values are read and written per FMI type, each type with its own call
(fmi2GetReal, fmi2GetInteger, ...), as FMI 2.0 keeps them apart; `getter(fmi_type)` and
`setter(fmi_type)` return the call for one type, fetched once by the exchange and reused every step.
The Reals, which cross every step, also have a fixed-list form, `real_reader(vrs)` and
`real_writer(vrs)`, that moves float64 arrays; an adapter overrides it where it can do better than a
list per call (our slaves in process, an FMU's C calls on preallocated buffers).
"""
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..errors import CosimError

FMI_TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    type: str            # FMI type: Real, Integer, Boolean, String
    causality: str       # parameter, calculatedParameter, input, output, local, independent
    variability: str     # constant, fixed, tunable, discrete, continuous
    initial: str | None
    start: object
    physical_unit: str | None   # unit of measure (FMI 2.0 `unit` attribute), e.g. "m/s"
    description: str
    base: tuple | None = None   # (((SI base unit, exponent), ...), factor, offset) of the physical unit
    min: float | int | None = None    # declared range (FMI 2.0 min/max, inclusive); None: open
    max: float | int | None = None
    depends_on: tuple | None = None   # an output's direct dependencies on inputs (names); None: every input

    @classmethod
    def from_description(cls, row):
        """A Variable from one row of our slaves' `describe()` (FMI attribute names, JSON-safe values)."""
        base = row.get("base")
        if base is not None:                      # JSON turns the tuples of the definition into lists
            exponents, factor, offset = base
            base = tuple(tuple(pair) for pair in exponents), factor, offset
        depends_on = row.get("depends_on")
        return cls(row["name"], row["vr"], row["type"], row["causality"], row["variability"], row["initial"],
                   row["start"], row["unit"], row["description"], base, row.get("min"), row.get("max"),
                   None if depends_on is None else tuple(depends_on))


class UnitError(CosimError):
    """A unit failed during a call: which unit, which call, at what time, and its message."""

    def __init__(self, unit, call, time, message):
        where = f"unit {unit!r}, {call} at t = {time:.6g} s" if time is not None else f"unit {unit!r}, {call}"
        super().__init__(message, where=where,
                         hint="the results up to this time are kept; see the unit's message above")
        self.unit = unit
        self.call = call
        self.time = time


class Unit(ABC):
    """One co-simulation unit of a system. `variables` maps name -> Variable."""

    name: str
    variables: dict
    outputs_follow_inputs = True    # an output read after a set, without a doStep, shows the new inputs
                                    # (FMI 2.0 getReal after setReal); not so for a DCP slave

    @abstractmethod
    def setup(self, start_time, stop_time):
        """Instantiate and set up the experiment (fmi2Instantiate, fmi2SetupExperiment)."""

    @abstractmethod
    def enter_initialization(self):
        """fmi2EnterInitializationMode."""

    @abstractmethod
    def exit_initialization(self):
        """fmi2ExitInitializationMode."""

    @abstractmethod
    def getter(self, fmi_type):
        """The call reading values of one FMI type: f(vrs) -> list of values (fmi2Get<type>)."""

    @abstractmethod
    def setter(self, fmi_type):
        """The call writing values of one FMI type: f(vrs, values) (fmi2Set<type>)."""

    @abstractmethod
    def do_step(self, time, step):
        """fmi2DoStep from `time` over `step` seconds."""

    @abstractmethod
    def terminate(self):
        """fmi2Terminate and fmi2FreeInstance, as far as the unit's state allows; never raises."""

    @property
    @abstractmethod
    def source(self):
        """Where the unit comes from: an FMU path, a module, an address."""

    @property
    def adapter(self):
        """The name of the adapter class running the unit (FmuUnit, InProcessUnit, DcpUnit)."""
        return type(self).__name__

    def real_reader(self, vrs):
        """A call returning the Real values of the fixed list `vrs` as a new float64 array."""
        get, vrs = self.getter("Real"), list(vrs)
        return lambda: np.array(get(vrs), dtype=float)

    def real_writer(self, vrs):
        """A call setting the Real variables of the fixed list `vrs` from a float64 array."""
        put, vrs = self.setter("Real"), list(vrs)
        return lambda values: put(vrs, values.tolist())

    def get_real(self, vrs):
        """Real values by value reference (fmi2GetReal)."""
        return self.getter("Real")(vrs)

    def set_values(self, vrs, values, fmi_type="Real"):
        """Write values of one FMI type by value reference."""
        self.setter(fmi_type)(vrs, values)


def check_fmi_type(fmi_type):
    """`fmi_type` itself, or a ValueError naming the FMI 2.0 types."""
    if fmi_type not in FMI_TYPES:
        raise ValueError(f"unknown FMI type {fmi_type!r}; the FMI 2.0 types are {', '.join(FMI_TYPES)}")
    return fmi_type


def is_finite(values):
    """True if every value (a list or an array) is finite (one sum on the hot path; element-wise only
    when it overflows)."""
    if isinstance(values, np.ndarray):
        values = values.tolist()
    return math.isfinite(sum(values)) or all(math.isfinite(v) for v in values)


def check_finite(unit, call, time, variables, values, what=""):
    """Raise a UnitError naming every non-finite value of `variables` (the simulation diverged)."""
    if is_finite(values):
        return
    bad = [f"{v.name} = {x}" for v, x in zip(variables, values) if not math.isfinite(x)]
    raise UnitError(unit, call, time, f"{what}{', '.join(bad)} is not finite: the simulation diverged; "
                                      "reduce the step or check the unit's parameters and inputs")


def unit_table():
    """{unit: base (as Variable.base)} of the project's unit table (UNIT_DEFINITIONS in fmus/common/fmi.py),
    the units a scenario may give a variable that declares none."""
    from fmus.common.fmi import UNIT_DEFINITIONS
    return {name: (tuple(sorted(exponents.items())), factor, 0.0)
            for name, (exponents, factor) in UNIT_DEFINITIONS.items()}
