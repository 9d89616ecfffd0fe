"""Fixed-step co-simulation algorithms: how values cross the connections around one macro step.

Every algorithm has the same three calls (as libcosim's `algorithm`): `setup` with the units, their
connections and their order; `initialize`, the FMI 2.0 initialisation of every unit; `step` from t to
t + h. The registry `ALGORITHMS` maps each scheme's name (the scenario's `algorithm.type`) to its class;
a new scheme is one subclass with a `name`, registered with `@register` (docs/master.md).

Every scheme ends its step with `refresh`: the units with direct feed-through (an output that depends on
a connected input, e.g. the arm's jaw position on the vehicle's pose) get their inputs set from the
outputs at t + h, so that what any observer reads at t + h, and the next exchange, belongs to t + h.
Their doSteps are not repeated: the next step sets the same values again before it steps them. A unit
whose outputs change only in its step (a DCP slave: `Unit.outputs_follow_inputs`) cannot be refreshed;
the recorder's sidecar names its fed-through columns as lagging (recorder.run_meta).
"""
import time as wallclock
from abc import ABC, abstractmethod

from . import dependencies
from .exchange import Exchange

ALGORITHMS = {}


def register(cls):
    """Class decorator: make an Algorithm subclass available under its `name`."""
    ALGORITHMS[cls.name] = cls
    return cls


def algorithm_names():
    """The registered scheme names, in registration order."""
    return tuple(ALGORITHMS)


def make_algorithm(name):
    """A new instance of the algorithm registered as `name`."""
    return ALGORITHMS[name]()


class Algorithm(ABC):
    """A fixed-step exchange scheme. `on_unit_stepped(name, seconds)`, if given, hears each doStep's wall time."""

    name = None
    summary = None             # one line for docs and --help
    sequential = False         # units step one after another, so their order matters (derived if not given)
    final_reads = False        # each unit's read after its doStep is final for the step (see `sample`)

    def setup(self, units, connections, order, on_unit_stepped=None, samples=None):
        """`samples`: {unit: [(Variable, position)]}, Reals that observers read after every step, and
        their positions in the exchange's `stage` (see `holds`)."""
        self.units = units
        self.order = list(order)
        self.exchange = Exchange(units, connections, samples)
        self._on_unit_stepped = on_unit_stepped
        self._steppers = {name: self._stepper(units[name].do_step, name, on_unit_stepped) for name in self.order}
        refreshable = [name for name in self.order if units[name].outputs_follow_inputs]
        self._refreshed = dependencies.refresh_plan(refreshable, dependencies.declared(units),
                                                    dependencies.links(connections))

    def holds(self, names):
        """Whether this step's reads already hold the current samples of the units `names`."""
        return self.exchange.fresh.issuperset(names)

    def initialize(self, time):
        """FMI 2.0 initialisation: enter initialisation mode, let values settle through chains of
        connections (one exchange per unit), exit initialisation mode, exchange once more."""
        self.exchange.bind()
        for name in self.order:
            self.units[name].enter_initialization()
        for _ in range(len(self.units)):
            self.exchange_all(time)
        for name in self.order:
            self.units[name].exit_initialization()
        self.exchange_all(time)

    def exchange_all(self, time):
        """Read every unit's connected outputs, then set every connected input."""
        for name in self.order:
            self.exchange.read(name, time)
        for name in self.order:
            self.exchange.write(name)

    def refresh(self, time, sources_read):
        """Set each feed-through unit's inputs from its sources' outputs at `time` and read it again (the
        plan of dependencies.refresh_plan); `sources_read`: every unit's outputs were read after its doStep
        (Gauss-Seidel), else the sources are read here first."""
        exchange = self.exchange
        for name, sources in self._refreshed:
            if not sources_read:
                for source in sources:
                    exchange.read(source, time)
            exchange.write(name)
            exchange.read(name, time, fresh=self.final_reads)

    def do_step(self, name, time, step):
        """One unit's doStep, timed when someone listens."""
        self._steppers[name](time, step)

    @staticmethod
    def _stepper(do_step, name, heard):
        """The call `do_step(time, step)` of one unit, timed for `heard(name, seconds)` if given."""
        if heard is None:
            return do_step

        def timed(time, step):
            start = wallclock.perf_counter()
            do_step(time, step)
            heard(name, wallclock.perf_counter() - start)
        return timed

    @abstractmethod
    def step(self, time, step):
        """Advance every unit from `time` to `time + step` (seconds)."""

    @staticmethod
    @abstractmethod
    def steps_along(path, order):
        """Steps of exchange delay along a path of units (names, each feeding the next) in `order`."""

    @classmethod
    def steps_around(cls, loop, order):
        """Steps of exchange delay around a loop of units (the last feeds the first) in `order`."""
        return cls.steps_along(tuple(loop) + tuple(loop[:1]), order)


@register
class Jacobi(Algorithm):
    """Every unit's inputs are set from the outputs at t, then all units step from t to t + h."""

    name = "jacobi"
    summary = "all units step in parallel from the outputs at t: one step of delay per connection"

    def step(self, time, step):
        self.exchange_all(time)
        for name in self.order:
            self.do_step(name, time, step)
        self.refresh(time + step, sources_read=False)

    @staticmethod
    def steps_along(path, order):
        """Every link is a step late."""
        return len(path) - 1


@register
class GaussSeidel(Algorithm):
    """Units step one after another in the stated order; each one's inputs are set from the latest
    outputs, so a unit placed after its source sees the source's output at t + h."""

    name = "gauss-seidel"
    summary = "units step in order, each from the latest outputs of those before it"
    sequential = True
    final_reads = True

    def setup(self, units, connections, order, on_unit_stepped=None, samples=None):
        super().setup(units, connections, order, on_unit_stepped, samples)
        self._plan = None      # [(write, doStep, read) per unit in order], made at the first step

    def step(self, time, step):
        exchange = self.exchange
        if self._plan is None:
            if not exchange.has_values:
                for name in self.order:
                    exchange.read(name, time)
            self._plan = [(exchange.write_op(name), self._steppers[name], exchange.read_op(name))
                          for name in self.order]
        after = time + step
        for write, do_step, read in self._plan:
            write()
            do_step(time, step)
            read(after)
        exchange.fresh.update(self.order)       # each read came after its unit's doStep, nothing set since
        self.refresh(after, sources_read=True)

    @staticmethod
    def steps_along(path, order):
        """Only the links back to a unit placed no later in the order are a step late."""
        rank = {name: i for i, name in enumerate(order)}
        return sum(rank[b] <= rank[a] for a, b in zip(path, path[1:]))
