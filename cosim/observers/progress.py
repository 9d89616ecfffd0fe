"""A progress bar over the steps of a run."""
import sys

from .observer import Observer


class ProgressBar(Observer):
    """A tqdm bar over the steps of the run, on standard error."""

    def __init__(self):
        self._bar = None

    def simulation_initialized(self, execution, time):
        from tqdm import tqdm
        system = execution.system
        steps = (system.stop_ticks - system.start_ticks) // system.step_ticks
        self._bar = tqdm(total=steps, unit="step", desc=system.scenario.name, leave=False,
                         mininterval=0.5, file=sys.stderr)

    def step_complete(self, execution, time):
        self._bar.update(1)

    def simulation_ended(self, execution, result):
        if self._bar is not None:
            self._bar.close()
