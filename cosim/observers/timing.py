"""The wall time of each unit's doStep."""
from .observer import Observer


class StepTimer(Observer):
    """Wall time spent in each unit's doStep: `result.unit_time` and the sidecar's `unit_wall_s`."""

    def __init__(self):
        self.unit_time = {}

    def simulation_initialized(self, execution, time):
        self.unit_time = {name: 0.0 for name in execution.system.units}

    def unit_stepped(self, name, seconds):
        self.unit_time[name] += seconds

    def simulation_ended(self, execution, result):
        result.unit_time = dict(self.unit_time)
        result.summary["unit_wall_s"] = {k: round(v, 3) for k, v in self.unit_time.items()}
