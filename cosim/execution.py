"""Execution of a system: FMI 2.0 initialisation, the time loop on integer ticks, events, recording.

The roles are kept apart as libcosim keeps them: the stepping algorithm (algorithm.py) moves values
across connections, the event schedule (events.py) changes inputs, the recorder (recorder.py) writes
results; this module owns time and the order of the calls, and guarantees that whatever happens the
units are terminated and the results recorded so far are written.
"""
import time as wallclock
from dataclasses import dataclass, field

from . import metrics
from .algorithm import FixedStepAlgorithm
from .events import EventSchedule
from .recorder import CsvRecorder
from .system import TICKS_PER_SECOND
from .units import UnitError, is_finite


@dataclass
class RunResult:
    complete: bool
    simulated: float           # s of simulated time reached
    wall: float                # s of wall time for the time loop
    output: object             # path of the CSV written
    columns: list
    rows: list
    unit_time: dict = field(default_factory=dict)   # s of wall time spent in each unit's doStep
    error: object = None
    metrics: dict = field(default_factory=dict)     # cosim.metrics of the recorded columns

    @property
    def real_time_factor(self):
        return self.simulated / self.wall if self.wall > 0 else float("inf")


class Execution:
    def __init__(self, system, output, progress=False, real_time=False):
        self.system = system
        self.output = output
        self.progress = progress
        self.real_time = real_time        # pace the loop to the wall clock (hardware in the loop)
        self.algorithm = FixedStepAlgorithm(system.units, system.connections, system.scheme, system.order)
        self.schedule = EventSchedule(system.events)
        self._record_vrs = {}
        for unit, var in system.record:
            self._record_vrs.setdefault(unit, []).append(var)
        self.columns = [f"{unit}.{var.name}" for unit, vars_ in self._record_vrs.items() for var in vars_]

    def seconds(self, tick):
        return tick / TICKS_PER_SECOND

    def initialize(self):
        """FMI 2.0 sequence: instantiate + setup, start values, enter init, exchange, exit init."""
        system = self.system
        start, stop = self.seconds(system.start_ticks), self.seconds(system.stop_ticks)
        for name in system.order:
            unit = system.units[name]
            unit.setup(start, stop)
            for var, value in system.start_values[name]:
                unit.set_values([var.vr], [value], var.type)
        for name in system.order:
            system.units[name].enter_initialization()
        for _ in range(len(system.units)):      # let values settle through chains of connections
            self.algorithm.exchange_all(start)
        for name in system.order:
            system.units[name].exit_initialization()
        self.algorithm.exchange_all(start)

    def _sample(self, tick):
        values = []
        for name, variables in self._record_vrs.items():
            got = self.system.units[name].get_real([v.vr for v in variables])
            if not is_finite(got):
                bad = [f"{v.name} = {x}" for v, x in zip(variables, got) if not is_finite([x])]
                raise UnitError(name, "recording", self.seconds(tick),
                                f"{', '.join(bad)} is not finite: the simulation diverged; "
                                "reduce the step or check the unit's parameters and inputs")
            values += got
        return values

    def run(self):
        system = self.system
        meta = {"scenario": str(system.scenario.path), "scenario_sha256": system.scenario.sha256,
                "step": system.scenario.spec.step, "algorithm": system.scheme, "order": system.order,
                "units": {n: {"kind": u.kind, "source": u.source} for n, u in system.units.items()},
                "events": [{"time": self.seconds(e.tick), "unit": e.unit, "variable": e.var.name,
                            "value": e.value, "to": e.to, "duration": e.duration_ticks / TICKS_PER_SECOND}
                           for e in system.events]}
        recorder = CsvRecorder(self.output, self.columns, meta)
        tick = system.start_ticks
        wall_start = wallclock.perf_counter()
        error = None
        bar = _progress(self.progress, system)
        try:
            self.initialize()
            recorder.record(self.seconds(tick), self._sample(tick))
            step = self.seconds(system.step_ticks)
            units = system.units
            record_stride = system.record_every * system.step_ticks
            while tick < system.stop_ticks:
                self.schedule.apply(tick, units)
                self.algorithm.step(self.seconds(tick), step)
                tick += system.step_ticks
                if self.real_time:
                    lag = self.seconds(tick - system.start_ticks) - (wallclock.perf_counter() - wall_start)
                    if lag > 0:
                        wallclock.sleep(lag)
                if (tick - system.start_ticks) % record_stride == 0 or tick == system.stop_ticks:
                    recorder.record(self.seconds(tick), self._sample(tick))
                if bar is not None:
                    bar.update(1)
        except (Exception, KeyboardInterrupt) as exc:
            error = exc
        finally:
            if bar is not None:
                bar.close()
            for unit in system.units.values():
                unit.terminate()
        wall = wallclock.perf_counter() - wall_start
        simulated = self.seconds(tick - system.start_ticks)
        pickups = [self.seconds(e.tick) for e in system.events if e.var.name == "payload_mass"]
        result_metrics = metrics.compute(recorder.columns, recorder.rows, pickups)
        summary = {"simulated_s": simulated, "wall_s": round(wall, 3),
                   "unit_wall_s": {k: round(v, 3) for k, v in self.algorithm.unit_time.items()},
                   "metrics": result_metrics}
        path = recorder.close(error is None, error=None if error is None else str(error), summary=summary)
        result = RunResult(error is None, simulated, wall, path, recorder.columns, recorder.rows,
                           dict(self.algorithm.unit_time), error, result_metrics)
        return result


def _progress(enabled, system):
    if not enabled:
        return None
    from tqdm import tqdm
    steps = (system.stop_ticks - system.start_ticks) // system.step_ticks
    return tqdm(total=steps, unit="step", desc=system.scenario.name, leave=False, mininterval=0.5)
