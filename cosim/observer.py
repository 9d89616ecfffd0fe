"""Observers of a run: told when it is initialised, after every step, and when it ends (libcosim's
observer: simulation_initialized, step_complete). They read the units but never change them.

An observer overrides only the hooks it needs; the execution calls, on every step, only the observers
that override `step_complete`, and times each unit's doStep only if one overrides `unit_stepped`.
At the end every observer's `simulation_ended` is called in the order they were added, with the
`RunResult`, to which an observer may add what it found (the recorder, added last, writes it all down).
"""
import sys


class Observer:
    def simulation_initialized(self, execution, time):
        """After FMI initialisation, before the first step; `time` is the start time (s)."""

    def step_complete(self, execution, time):
        """After every macro step; `time` is the time reached (s)."""

    def sampled(self):
        """{unit: [Variable]}: Reals this observer reads after every step. The algorithm may read them
        in the same call as the unit's connected outputs; `execution.samples(self)` then has them."""
        return {}

    def unit_stepped(self, name, seconds):
        """After each unit's doStep: the wall time it took (s)."""

    def simulation_ended(self, execution, result):
        """Once, after the units are terminated, whether the run completed or failed (see `result`)."""


def overrides(observer, hook):
    """True if `observer`'s class implements `hook` itself rather than inheriting the empty one."""
    return getattr(type(observer), hook) is not getattr(Observer, hook)


class LinkCounters(Observer):
    """The counters of every unit that keeps them (a DCP slave's link: PDUs sent, received, lost,
    duplicated, out of order, late, silent steps...) in `summary["links"]`, at the end of the run."""

    def simulation_ended(self, execution, result):
        links = {name: unit.counters() for name, unit in execution.system.units.items()
                 if callable(getattr(unit, "counters", None))}
        if links:
            result.summary["links"] = links


def describe_links(summary):
    """Lines for the run summary: each link's counts that are not zero."""
    lines = []
    for name, counts in summary.get("links", {}).items():
        shown = ", ".join(f"{key} {value}" for key, value in counts.items() if isinstance(value, int) and value)
        trip = counts.get("round_trip_s")
        if trip:
            shown += f"; round trip median {1e3 * trip['median']:.3f} ms, p99 {1e3 * trip['p99']:.3f} ms"
        arrival, age = counts.get("arrival_interval_s"), counts.get("sample_age_steps")
        if arrival:
            shown += (f"; outputs every {1e3 * arrival['median']:.2f} ms (p99 {1e3 * arrival['p99']:.2f}, max "
                      f"{1e3 * arrival['max']:.2f}), sample age median {age['median']:.2f} steps (p99 "
                      f"{age['p99']:.2f}, max {age['max']:.2f})")
        auth = counts.get("auth")
        if auth:
            shown += (f"; authenticated: {auth['accepted']} accepted ({auth['late']} late, reordered), refused "
                      f"{auth['duplicate']} duplicates, {auth['stale']} below the window, {auth['bad']} wrong tags, "
                      f"{auth['missing']} without a tag")
        if counts.get("bursts") or counts.get("aged"):
            shown += (f"; FLAGGED: {counts.get('bursts', 0)} steps found a burst of outputs (up to "
                      f"{counts.get('max_burst', 0)} arrived within a quarter period of each other), "
                      f"{counts.get('aged', 0)} used a sample older than max_age_steps")
        lines.append(f"link {name}: {shown or 'no traffic'}")
    return lines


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
