"""The analyses built on the master, found as `uvms_cosim.analysis` entry points (pyproject.toml; the
mission's is mission/analysis.py), so that the master imports none of them, as libcosim knows nothing of
the tools built on it. An analysis adds to a run what the master cannot know: observers (callables
taking the run's recorder, as `run_system(analyses=...)` takes them), warnings before the run, lines of
the summary after it, and figures from its results.
"""
from functools import cache
from importlib.metadata import entry_points

GROUP = "uvms_cosim.analysis"


class Analysis:
    """What an analysis may add; each hook's default adds nothing."""

    def observers(self, system):
        """[callable(recorder) -> Observer] for the run of `system`."""
        return []

    def warnings(self, system):
        """What it finds odd in `system` before the run."""
        return []

    def describe(self, result):
        """Lines of the run's summary from its RunResult."""
        return []

    def plot(self, results, out_dir=None):
        """The figures of a results CSV (their paths; none if its columns do not allow any)."""
        return []


@cache
def installed():
    """The registered analyses (each entry point names an Analysis), in their names' order."""
    return tuple(point.load() for point in sorted(entry_points(group=GROUP), key=lambda p: p.name))


def observers(system):
    return [make for analysis in installed() for make in analysis.observers(system)]


def warnings(system):
    return [text for analysis in installed() for text in analysis.warnings(system)]


def describe(result):
    return [line for analysis in installed() for line in analysis.describe(result)]


def plot(results, out_dir=None):
    return [path for analysis in installed() for path in analysis.plot(results, out_dir)]
