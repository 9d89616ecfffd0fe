"""Observers of a run: told when it is initialised, after every step, and when it ends (libcosim's
observer: simulation_initialized, step_complete). They read the units but never change them.

An observer overrides only the hooks it needs; the execution calls, on every step, only the observers
that override `step_complete`, and times each unit's doStep only if one overrides `unit_stepped`.
At the end every observer's `simulation_ended` is called in the order they were added, with the
`RunResult`, to which an observer may add what it found (the recorder, added last, writes it all down).
"""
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
