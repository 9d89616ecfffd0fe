"""The mission's analysis as the master's plug-in (cosim/analysis.py; the `mission` entry point of
`uvms_cosim.analysis` in pyproject.toml): its metrics (run.py), the warning of a pick-up while the path
moves (pickup.py), the summary's lines (metrics.py) and the paper's figures (figures.py)."""
from cosim.analysis import Analysis
from cosim.system import TICKS_PER_SECOND

from . import metrics
from .pickup import moving_pickups
from .run import MissionMetrics


class MissionAnalysis(Analysis):
    def observers(self, system):
        return [MissionMetrics]

    def warnings(self, system):
        return moving_pickups(system, TICKS_PER_SECOND)

    def describe(self, result):
        return metrics.describe(result.metrics)

    def plot(self, results, out_dir=None):
        from .figures import plot
        return plot(results, out_dir)


ANALYSIS = MissionAnalysis()
