"""Execution of a system: time on integer ticks and the order of the calls, nothing else.

The roles are passed in, as libcosim's execution takes them (docs/master.md): the stepping algorithm
(algorithm.py) moves values across the connections; manipulators (manipulator.py: the event schedule)
change inputs before each step; observers (observer.py, recorder.py: timing, progress, the CSV) watch.
A real-time run is paced against absolute deadlines by a Pacer (pacing.py), whose statistics an
observer (pacing.RealTimeStats) reports.
Whatever happens, the units are terminated and every observer hears how the run ended, so the results
recorded so far are written.
"""
import signal
import threading
import time as wallclock
from contextlib import contextmanager
from dataclasses import dataclass, field

from .observers.observer import overrides
from .pacing import Pacer, RealTime
from .system import TICKS_PER_SECOND


@dataclass
class RunResult:
    complete: bool
    simulated: float           # s of simulated time reached
    wall: float                # s of wall time for initialisation and the time loop
    error: object = None
    summary: dict = field(default_factory=dict)     # what observers found, for the sidecar
    output: object = None      # path of the CSV written (the recorder)
    columns: list = field(default_factory=list)     # its columns, "time" first
    rows: list = field(default_factory=list)
    unit_time: dict = field(default_factory=dict)   # s of wall time in each unit's doStep (StepTimer)
    metrics: dict = field(default_factory=dict)     # a mission analysis' metrics, if one observed the run

    @property
    def real_time_factor(self):
        return self.simulated / self.wall if self.wall > 0 else float("inf")


class _Interrupt:
    """Ctrl-C during a run: the first SIGINT is noted and ends the run at the next step boundary (never
    inside a unit's call, where an FMU would report it as its own failure); a second one interrupts at once."""

    def __init__(self):
        self.requested = False

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    @contextmanager
    def installed(self):
        if threading.current_thread() is not threading.main_thread():
            yield self                     # signals reach the main thread only
            return
        previous = signal.signal(signal.SIGINT, self._handle)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)


class Execution:
    """Runs `system` with `algorithm` (an unset-up Algorithm instance) from its start to its stop time.

    real_time: False (as fast as it goes), True (paced, overruns counted) or a pacing.RealTime (its
    overrun policy); `pacer` is the Pacer of a paced run, for its observers.
    """

    def __init__(self, system, algorithm, observers=(), manipulators=(), real_time=False):
        self.system = system
        self.algorithm = algorithm
        self.observers = list(observers)
        self.manipulators = list(manipulators)
        self.real_time = RealTime() if real_time is True else real_time or None
        self.pacer = None
        self.tick = system.start_ticks

    def add_observer(self, observer):
        self.observers.append(observer)

    def add_manipulator(self, manipulator):
        self.manipulators.append(manipulator)

    @property
    def time(self):
        """The current simulated time, s."""
        return self.tick / TICKS_PER_SECOND

    def _setup(self):
        """fmi2Instantiate and fmi2SetupExperiment of every unit, then the scenario's start values."""
        system = self.system
        start, stop = system.start_ticks / TICKS_PER_SECOND, system.stop_ticks / TICKS_PER_SECOND
        for name in system.order:
            unit = system.units[name]
            unit.setup(start, stop)
            for var, value in system.start_values[name]:
                unit.set_values([var.vr], [value], var.type)
        listeners = [o for o in self.observers if overrides(o, "unit_stepped")]
        on_unit_stepped = None
        if len(listeners) == 1:
            on_unit_stepped = listeners[0].unit_stepped
        elif listeners:
            def on_unit_stepped(name, seconds):
                for observer in listeners:
                    observer.unit_stepped(name, seconds)
        samples, self._sample_blocks, size = {}, {}, 0     # each observer's samples side by side
        for observer in self.observers if self.algorithm.final_reads else ():
            start, sampled = size, observer.sampled()
            for unit, variables in sampled.items():
                samples.setdefault(unit, []).extend(zip(variables, range(size, size + len(variables))))
                size += len(variables)
            if sampled:
                self._sample_blocks[id(observer)] = (slice(start, size), tuple(sampled))
        self.algorithm.setup(system.units, system.connections, system.order, on_unit_stepped, samples)

    def samples(self, observer):
        """The current values of every Real `observer.sampled()` asked for, unit after unit in its order,
        if the algorithm's reads of this step hold them (Gauss-Seidel), else None: the observer then
        reads them itself. A view, valid until the next step."""
        block = self._sample_blocks.get(id(observer))
        if block is None or not self.algorithm.holds(block[1]):
            return None
        return self.algorithm.exchange.stage[block[0]]

    def run(self):
        system = self.system
        self.tick = system.start_ticks
        step_ticks = system.step_ticks
        step = step_ticks / TICKS_PER_SECOND
        watchers = [o for o in self.observers if overrides(o, "step_complete")]
        steps = (system.stop_ticks - system.start_ticks + step_ticks - 1) // step_ticks
        pacer = self.pacer = Pacer(self.real_time, step, steps) if self.real_time else None
        wall_start = wallclock.perf_counter()
        error = None
        interrupt = _Interrupt()
        try:
            with interrupt.installed():
                self._loop(system, step, step_ticks, watchers, pacer, interrupt)
        except (Exception, KeyboardInterrupt) as exc:
            error = exc
        finally:
            for unit in system.units.values():
                unit.terminate()
        wall = wallclock.perf_counter() - wall_start
        simulated = (self.tick - system.start_ticks) / TICKS_PER_SECOND
        result = RunResult(error is None, simulated, wall, error,
                           summary={"simulated_s": simulated, "wall_s": round(wall, 3)})
        for observer in self.observers:
            observer.simulation_ended(self, result)
        return result

    def initialise(self):
        """fmi2Instantiate .. fmi2ExitInitializationMode of every unit, as a run starts (no observers,
        no step; the caller terminates the units)."""
        self.tick = self.system.start_ticks
        self._setup()
        self.algorithm.initialize(self.time)

    def _loop(self, system, step, step_ticks, watchers, pacer, interrupt):
        """Initialisation and the time loop; a noted Ctrl-C ends it between steps."""
        self.initialise()
        for observer in self.observers:
            observer.simulation_initialized(self, self.time)
        while self.tick < system.stop_ticks:
            if interrupt.requested:
                raise KeyboardInterrupt
            if pacer:
                pacer.begin()
            time = self.time
            for manipulator in self.manipulators:
                manipulator.step_commencing(self, time)
            self.algorithm.step(time, step)
            self.tick += step_ticks
            reached = self.time
            for observer in watchers:
                observer.step_complete(self, reached)
            if pacer:
                pacer.end(time)
        if pacer:
            pacer.finish()
