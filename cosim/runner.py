"""The usual assembly of a run: the scenario's algorithm and events, per-unit timing, an optional progress
bar, the counters of links to DCP slaves, the real-time statistics of a paced run, any analyses, and the CSV recorder, added last so that it
writes what the others found."""
from .algorithm import make_algorithm
from .execution import Execution
from .events import EventSchedule
from .observers.links import LinkCounters
from .observers.progress import ProgressBar
from .observers.real_time import RealTimeStats
from .observers.recorder import CsvRecorder
from .observers.timing import StepTimer


def run_system(system, output, analyses=(), progress=False, real_time=False, timing=True):
    """Run `system`, recording into `output` (None: the rows are kept in memory, no file is written);
    return the RunResult.

    analyses: callables taking the CsvRecorder and returning an Observer (e.g. the mission's metrics,
    which read the recorded rows at the end of the run).
    real_time: False, True or a pacing.RealTime (its overrun policy): pace the run to the wall clock,
    with its statistics in the summary (`summary["real_time"]`).
    timing: time each unit's doStep (`result.unit_time`); a sweep's task, which reports no such line,
    does without.
    """
    recorder = CsvRecorder(output, system)
    observers = ([StepTimer()] if timing else []) + [LinkCounters()] + ([ProgressBar()] if progress else [])
    observers += [RealTimeStats()] if real_time else []
    observers += [make(recorder) for make in analyses] + [recorder]
    execution = Execution(system, make_algorithm(system.scheme), observers=observers,
                          manipulators=[EventSchedule(system.events)], real_time=real_time)
    return execution.run()
