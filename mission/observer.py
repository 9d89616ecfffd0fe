"""The mission's analysis as an observer of a run: at the end it computes the metrics of the recorded
columns (metrics.py), with the pick-ups recognised from the system's events, into the result and the
sidecar's summary; `run_mission` runs a system with it."""
from cosim.observer import Observer
from cosim.runner import run_system
from cosim.system import TICKS_PER_SECOND

from . import metrics
from .pickup import pickup_times


class MissionMetrics(Observer):
    """Reads the rows of `recorder` (a CsvRecorder of the same run) when the run ends."""

    def __init__(self, recorder):
        self.recorder = recorder

    def simulation_ended(self, execution, result):
        pickups = pickup_times(execution.system.events, TICKS_PER_SECOND)
        result.metrics = metrics.compute(self.recorder.columns, self.recorder.rows, pickups)
        result.summary["metrics"] = result.metrics


def run_mission(system, output, progress=False, real_time=False):
    """run_system with the mission's metrics (result.metrics, the summary the CLI prints)."""
    return run_system(system, output, analyses=[MissionMetrics], progress=progress, real_time=real_time)
