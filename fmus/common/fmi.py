"""The thin FMI layer shared by every unit: declarative variables with SI units on top of pythonfmu.

pythonfmu 0.7 writes neither units, bounds, InitialUnknowns nor the outputs' dependencies. `UnitSlave`
records a unit for every Real variable, the physical bounds (min, max) where the physics sets them and
the inputs each output depends on directly, and completes the modelDescription.xml it generates
(UnitDefinitions, unit, min and max attributes, the `dependencies` of ModelStructure/Outputs and of
InitialUnknowns, DefaultExperiment), so that a built FMU passes `fmpy validate` and tells other FMI
tools what each number means, which values it takes and where a value passes through without a step. The same
description is offered to the master's in-process adapter (`describe`, `bounds`,
`output_dependencies`), so the FMU and the in-process unit expose one and the same interface.

Parameters are held in `self.par` (name -> value) and read by the unit when it leaves initialisation
mode; inputs and outputs are bound to numpy arrays of the unit's model by getter and setter closures.
"""
import math
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from .clock import StepClock
from .indexing import index_of, is_whole
from .jit import backend

# SI base-unit exponents (kg, m, s, rad) and factor of every unit the project uses (FMI 2.0 sec 2.2.2).
UNIT_DEFINITIONS = {
    "1": ({}, 1.0),
    "s": ({"s": 1}, 1.0),
    "m": ({"m": 1}, 1.0),
    "kg": ({"kg": 1}, 1.0),
    "rad": ({"rad": 1}, 1.0),
    "deg": ({"rad": 1}, math.pi / 180.0),
    "m/s": ({"m": 1, "s": -1}, 1.0),
    "rad/s": ({"rad": 1, "s": -1}, 1.0),
    "rpm": ({"rad": 1, "s": -1}, 2.0 * math.pi / 60.0),
    "m/s2": ({"m": 1, "s": -2}, 1.0),
    "rad/s2": ({"rad": 1, "s": -2}, 1.0),
    "1/s": ({"s": -1}, 1.0),
    "Hz": ({"s": -1}, 1.0),
    "1/s2": ({"s": -2}, 1.0),
    "N": ({"kg": 1, "m": 1, "s": -2}, 1.0),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, 1.0),
    "kg.m": ({"kg": 1, "m": 1}, 1.0),
    "kg.m2": ({"kg": 1, "m": 2}, 1.0),
    "m3": ({"m": 3}, 1.0),
    "kg/m3": ({"kg": 1, "m": -3}, 1.0),
    "N.s/m": ({"kg": 1, "s": -1}, 1.0),
    "N.s": ({"kg": 1, "m": 1, "s": -1}, 1.0),
    "N.m.s": ({"kg": 1, "m": 2, "s": -1}, 1.0),
    "N.s2/m2": ({"kg": 1, "m": -1}, 1.0),
    "N.s2/m": ({"kg": 1}, 1.0),
    "N.s2": ({"kg": 1, "m": 1}, 1.0),
    "N.m.s2": ({"kg": 1, "m": 2}, 1.0),
    "N/(m.s)": ({"kg": 1, "s": -3}, 1.0),
    "N.m/s": ({"kg": 1, "m": 2, "s": -3}, 1.0),
    "N/rpm2": ({"kg": 1, "m": 1, "rad": -2}, (60.0 / (2.0 * math.pi)) ** 2),
}

_CAUSALITY = {c.name: c for c in Fmi2Causality}
_VARIABILITY = {v.name: v for v in Fmi2Variability}
_INITIAL = {i.name: i for i in Fmi2Initial}
_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}


_BACKEND_SAID = []          # the instance whose log said what runs the kernels (jit.backend)


class UnitSlave(Fmi2Slave):
    """Base of every unit's slave: variables declared with unit and description, parameters in `par`."""

    author = "uvms-cosim"
    license = "MIT"
    default_step = 0.01
    default_stop = 10.0

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if not _BACKEND_SAID:           # once per FMU (each bundles its own copy of this module)
            _BACKEND_SAID.append(self.instance_name)
            self.log(backend())
        self.par = {}
        self._units = {}
        self._bounds = {}
        self._depends_on = {}
        self._initial_depends_on = {}
        self._real_getters = {}
        self._real_setters = {}
        self._output_sources = {}       # Real output vr -> (read, index): outputs() binds them to arrays
        self._input_targets = {}        # Real input vr -> (array, index): inputs() binds them to arrays
        self._read_plans = {}           # tuple of vrs -> real_reader(vrs), serving get_real
        self._write_plans = {}          # tuple of vrs -> real_writer(vrs), serving set_real
        self.clock = StepClock()        # the grid point reached (clock.py): the unit's time

    # -- declaration ------------------------------------------------------------------------------

    def declare(self, name, causality, description, unit=None, get=None, set=None, start=None,
                variability=None, initial=None, kind=float, min=None, max=None):
        """Register one scalar variable of kind float, int, bool or str (Real, Integer, Boolean, String).

        Real variables must name a unit of UNIT_DEFINITIONS; the other kinds take none (FMI 2.0 gives
        units to Real variables only). `min` and `max` are the physical bounds, inclusive as in FMI 2.0
        (a quantity that must be positive declares min=0 and its unit refuses 0 itself).
        """
        if kind is float and unit not in UNIT_DEFINITIONS:
            raise ValueError(f"variable {name!r}: unit {unit!r} is not in UNIT_DEFINITIONS")
        if kind is not float and unit is not None:
            raise ValueError(f"variable {name!r}: a {_TYPES[kind].__name__} variable has no unit")
        if (min is not None or max is not None) and kind not in (float, int):
            raise ValueError(f"variable {name!r}: only Real and Integer variables take min and max")
        var = _TYPES[kind](
            name,
            causality=_CAUSALITY[causality],
            description=description,
            variability=_VARIABILITY[variability] if variability else None,
            initial=_INITIAL[initial] if initial else None,
            getter=get,
            setter=set,
            start=start,
        )
        self.register_variable(var, nested=False)
        if min is not None or max is not None:
            min, max = (None if b is None else kind(b) for b in (min, max))
            value = var.getter() if _has_start(var) else None
            if value is not None and not ((min is None or value >= min) and (max is None or value <= max)):
                raise ValueError(f"variable {name!r}: start value {value} is outside [{min}, {max}]")
            self._bounds[name] = (min, max)
        if kind is float:
            self._units[name] = unit
            self._real_getters[var.value_reference] = var.getter
            if var.setter is not None:
                self._real_setters[var.value_reference] = var.setter
        return var

    def parameter(self, name, default, description, unit=None, kind=float, tunable=False, min=None,
                  max=None):
        """A parameter with a start value, kept in self.par; fixed unless tunable (FMI 2.0 sec 2.2.7)."""
        self.par[name] = kind(default)
        self.declare(
            name, "parameter", description, unit,
            get=lambda: self.par[name],
            set=lambda value: self.par.__setitem__(name, kind(value)),
            variability="tunable" if tunable else "fixed",
            kind=kind, min=min, max=max,
        )

    def inputs(self, names, array, description, units, starts=None, min=None, max=None):
        """Bind a numpy array element-wise to input variables; the array holds the start values. Inputs
        bound to views of one array (e.g. eta = u[:6], nu = u[6:12]) are set by one scatter into it."""
        for i, name in enumerate(names):
            if starts is not None:
                array[i] = starts[i]
            var = self.declare(
                name, "input", description.format(name=name, i=i + 1),
                units[i] if isinstance(units, (list, tuple)) else units,
                get=lambda i=i: array[i],
                set=lambda value, i=i: array.__setitem__(i, value),
                start=float(array[i]), min=min, max=max,
            )
            self._input_targets[var.value_reference] = _root_element(array, i)

    def outputs(self, names, read, description, units, kind=float, *, depends_on, offset=0,
                initial_depends_on=None):
        """Bind outputs to `read()`, a callable returning the current output array (read lazily): name i
        is entry offset + i (outputs of several calls sharing one `read` are gathered at once).

        `depends_on` names the inputs these outputs depend on directly at a communication point: an
        input whose new value changes them without a doStep (FMI 2.0, section 2.2.8, the
        `dependencies` of ModelStructure/Outputs); () when only doStep changes them.
        `initial_depends_on(name)` gives output `name`'s direct inputs in Initialization Mode (the
        `dependencies` of ModelStructure/InitialUnknowns) where they differ; None: `depends_on`.
        """
        for i, name in enumerate(names):
            var = self.declare(
                name, "output", description.format(name=name, i=i + 1),
                units[i] if isinstance(units, (list, tuple)) else units,
                get=lambda i=offset + i: read()[i],
                kind=kind,
            )
            self._depends_on[name] = tuple(depends_on)
            if initial_depends_on is not None:
                self._initial_depends_on[name] = tuple(initial_depends_on(name))
            if kind is float:
                self._output_sources[var.value_reference] = (read, offset + i)

    # -- value access (pythonfmu's get_real/set_real, without a type check per value) ---------------

    def get_real(self, vrs):
        return _plan(self._read_plans, vrs, self.real_reader)().tolist()

    def set_real(self, vrs, values):
        _plan(self._write_plans, vrs, self.real_writer)(np.asarray(values, dtype=float))

    def real_reader(self, vrs):
        """A function returning the Real values of `vrs` as a new float64 array: each outputs() array
        is read once and gathered by numpy indexing (the in-process master calls it directly)."""
        groups, single = {}, []
        for pos, vr in enumerate(vrs):
            if vr in self._output_sources:
                read, index = self._output_sources[vr]
                groups.setdefault(id(read), (read, [], []))
                groups[id(read)][1].append(pos)
                groups[id(read)][2].append(index)
            elif vr in self._real_getters:
                single.append((pos, self._real_getters[vr]))
            else:
                raise TypeError(f"variable with valueReference={vr} is not of type Real")
        gathers = [(read, index_of(pos), index_of(index)) for read, pos, index in groups.values()]
        n = len(vrs)
        if len(gathers) == 1 and not single and is_whole(gathers[0][1], n):
            read, _, index = gathers[0]       # all from one array, in order: one gather (a copy), no buffer
            if isinstance(index, slice):
                return lambda: np.array(read()[index], dtype=float)
            return lambda: np.asarray(read(), dtype=float)[index]
        sliced = [(read, pos, index) for read, pos, index in gathers if isinstance(index, slice)]
        indexed = [(read, pos, index) for read, pos, index in gathers if not isinstance(index, slice)]

        def read_values():
            out = np.empty(n)
            for read, pos, index in sliced:   # a slice of an array, tuple or list: converted by the assignment
                out[pos] = read()[index]
            for read, pos, index in indexed:
                out[pos] = np.asarray(read(), dtype=float)[index]
            for pos, get in single:
                out[pos] = get()
            return out
        return read_values

    def real_writer(self, vrs):
        """A function setting the Real variables `vrs` from a float64 array: each inputs() array is
        written once by numpy indexing, any other variable through its setter."""
        groups, single = {}, []
        for pos, vr in enumerate(vrs):
            if vr in self._input_targets:
                array, index = self._input_targets[vr]
                groups.setdefault(id(array), (array, [], []))
                groups[id(array)][1].append(index)
                groups[id(array)][2].append(pos)
            elif vr in self._real_setters:
                single.append((pos, self._real_setters[vr]))
            else:
                raise TypeError(f"variable with valueReference={vr} is not a settable Real")
        scatters = [(array, index_of(index), index_of(pos)) for array, index, pos in groups.values()]
        if len(scatters) == 1 and not single and is_whole(scatters[0][2], len(vrs)):
            array, index, _ = scatters[0]     # all into one array, in order: one scatter

            def write_all(values):
                array[index] = values
            return write_all

        def write_values(values):
            for array, index, pos in scatters:
                array[index] = values[pos]
            for pos, put in single:
                put(float(values[pos]))
        return write_values

    # -- stepping ---------------------------------------------------------------------------------

    def do_step(self, current_time, step_size):
        """fmi2DoStep: `step` of the unit over the grid's step; an exception becomes fmi2Error with its
        message logged.

        The host's step is taken on the unit's grid (clock.py): `step` gets the grid's step h, not the
        host's rounding of it (OMSimulator passes differences of summed times), so that every unit
        computes the same numbers in every master; a step onto the point already reached does nothing,
        a last step cut short at a stop time off the grid is made with the host's size.
        pythonfmu turns an exception escaping do_step into fmi2Fatal, after which FMI 2.0 allows no
        further call on any instance; a logged error keeps the process and the other units usable.
        """
        try:
            step = self.clock.advance(current_time, step_size)
            if step:
                self.step(current_time, step)
        except Exception as exc:
            self.log(f"{type(exc).__name__}: {exc}", Fmi2Status.error)
            return False
        return True

    def step(self, current_time, step_size):
        """Advance the unit over one step of the grid: current_time is the host's communication point
        as given (for continuous functions of time only), step_size the grid's step (or a last step cut
        short, self.clock.cut); the grid point reached at the end is self.clock.k."""
        raise NotImplementedError

    # -- description ------------------------------------------------------------------------------

    def describe(self):
        """The variables as the master sees them: one dict per variable, in value-reference order, with
        the FMI attributes (unit: the physical unit; min, max: the declared range; depends_on: the
        inputs an output depends on directly)."""
        dependencies = self.output_dependencies()
        rows = []
        for vr, var in self.vars.items():
            rows.append({
                "name": var.name,
                "vr": vr,
                "type": type(var).__name__,
                "causality": var.causality.name,
                "variability": (var.variability or Fmi2Variability.continuous).name,
                "initial": var.initial.name if var.initial else None,
                "start": var.getter() if _has_start(var) else None,
                "unit": self._units.get(var.name),
                "description": var.description or "",
                "base": _base(self._units.get(var.name)),
                "min": self._bounds.get(var.name, (None, None))[0],
                "max": self._bounds.get(var.name, (None, None))[1],
                "depends_on": dependencies.get(var.name),
            })
        return rows

    def bounds(self):
        """{name: (min, max)} of the variables with a declared bound (None for an open side)."""
        return dict(self._bounds)

    def output_dependencies(self):
        """{output: the inputs it depends on directly}, as declared with `outputs` (FMI 2.0, 2.2.8).

        An output declared otherwise depends on every input, as an Unknown without `dependencies`.
        """
        inputs = [var.name for var in self.vars.values() if var.causality == Fmi2Causality.input]
        result = {}
        for var in self.vars.values():
            if var.causality == Fmi2Causality.output:
                result[var.name] = self._depends_on.get(var.name, tuple(inputs))
                unknown = set(result[var.name]) - set(inputs)
                if unknown:
                    raise ValueError(f"output {var.name!r} depends on {sorted(unknown)}, which are not inputs")
        return result

    def to_xml(self, model_options=dict()):
        """pythonfmu's modelDescription completed with units, bounds, InitialUnknowns, the outputs'
        dependencies and DefaultExperiment."""
        root = super().to_xml(model_options)
        used = sorted(set(self._units.values()))
        unit_defs = Element("UnitDefinitions")
        for unit in used:
            exponents, factor = UNIT_DEFINITIONS[unit]
            node = SubElement(unit_defs, "Unit", name=unit)
            base = {k: str(v) for k, v in exponents.items()}
            if factor != 1.0:
                base["factor"] = repr(factor)
            SubElement(node, "BaseUnit", base)
        children = list(root)
        position = children.index(root.find("CoSimulation")) + 1
        root.insert(position, unit_defs)
        if root.find("DefaultExperiment") is None:
            experiment = Element("DefaultExperiment", startTime="0.0", stopTime=repr(self.default_stop),
                                 stepSize=repr(self.default_step))
            root.insert(list(root).index(root.find("ModelVariables")), experiment)

        initial_unknowns = []
        for index, node in enumerate(root.find("ModelVariables"), start=1):
            real = node.find("Real")
            if real is not None and node.get("name") in self._units:
                real.set("unit", self._units[node.get("name")])
            for side, bound in zip(("min", "max"), self._bounds.get(node.get("name"), ())):
                if bound is not None:
                    node[0].set(side, repr(bound))
            if node.get("causality") == "output" and node.get("initial") not in ("exact",):
                initial_unknowns.append(index)
        structure = root.find("ModelStructure")
        variables = root.find("ModelVariables")
        _write_dependencies(structure.iterfind("Outputs/Unknown"), variables, self.output_dependencies())
        if initial_unknowns:
            node = SubElement(structure, "InitialUnknowns")
            for index in initial_unknowns:
                SubElement(node, "Unknown", index=str(index))
            _write_dependencies(node.iterfind("Unknown"), variables, self.initial_dependencies())
        return root

    def initial_dependencies(self):
        """{output: the inputs its value in Initialization Mode depends on directly}, for the `dependencies`
        of ModelStructure/InitialUnknowns (FMI 2.0, 2.2.8): what `outputs` declared as `initial_depends_on`
        (an output may show an input before the unit has stepped: the navigation unit passes the truth
        through until exitInitializationMode), else its `depends_on`. Our units read their parameters when
        they leave Initialization Mode, so the parameters are no dependency."""
        declared = self.output_dependencies()
        return {name: self._initial_depends_on.get(name, deps) for name, deps in declared.items()}


def _root_element(array, i):
    """(the array owning the memory of `array`, the position of array[i] in it) for a 1-D float64 array
    that is a contiguous view of another 1-D array, else (array, i)."""
    root = array.base
    if (isinstance(root, np.ndarray) and root.ndim == 1 and root.dtype == array.dtype and array.ndim == 1
            and root.flags.c_contiguous and array.flags.c_contiguous):
        offset, rest = divmod(array.ctypes.data - root.ctypes.data, array.itemsize)
        if rest == 0 and 0 <= offset and offset + array.size <= root.size:
            return root, offset + i
    return array, i


def _plan(plans, vrs, make):
    """The plan for this list of value references, made at its first use (bounded: a host asking for
    ever new lists does not grow it without end)."""
    key = tuple(vrs)
    plan = plans.get(key)
    if plan is None:
        if len(plans) >= 64:
            plans.clear()
        plan = plans[key] = make(key)
    return plan


def _write_dependencies(unknowns, variables, dependencies):
    """`dependencies` and `dependenciesKind` on the Unknowns of ModelStructure/Outputs or
    ModelStructure/InitialUnknowns (FMI 2.0, 2.2.8).

    Indices are 1-based positions in ModelVariables, in increasing order; every dependency is of
    kind "dependent" (no particular structure). An empty list declares no direct feed-through.
    """
    index = {node.get("name"): position for position, node in enumerate(variables, start=1)}
    name = {position: node_name for node_name, position in index.items()}
    for unknown in unknowns:
        known = sorted(index[input_name] for input_name in dependencies[name[int(unknown.get("index"))]])
        unknown.set("dependencies", " ".join(map(str, known)))
        unknown.set("dependenciesKind", " ".join(["dependent"] * len(known)))


def _base(unit):
    if unit is None:
        return None
    exponents, factor = UNIT_DEFINITIONS[unit]
    return tuple(sorted(exponents.items())), factor, 0.0


def _has_start(var):
    return (var.causality in (Fmi2Causality.input, Fmi2Causality.parameter)
            or var.initial in (Fmi2Initial.exact, Fmi2Initial.approx)
            or var.variability == Fmi2Variability.constant)
