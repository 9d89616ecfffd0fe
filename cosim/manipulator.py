"""Manipulators of a run: told before every step, they may change the units' inputs and tunable
parameters (libcosim's manipulator: step_commencing). The scenario's events are one."""


class Manipulator:
    def step_commencing(self, execution, time):
        """Before the macro step from `time` (s); `execution.tick` is the same instant in ticks."""


class EventSchedule(Manipulator):
    """Applies the system's events (cosim/events.py) at their ticks and advances the running ones."""

    def __init__(self, events):
        self._pending = sorted(events, key=lambda e: e.tick)
        self._running = []                  # [(event, state)]

    def step_commencing(self, execution, time):
        self.apply(execution.tick, execution.system.units)

    def apply(self, tick, units):
        """Apply every event due at `tick`, then advance every running event (the new ones too)."""
        while self._pending and self._pending[0].tick <= tick:
            event = self._pending.pop(0)
            state = event.kind.begin(units[event.unit], event)
            if state is not None:
                self._running.append((event, state))
        still_running = []
        for event, state in self._running:
            state = event.kind.advance(units[event.unit], event, state, tick)
            if state is not None:
                still_running.append((event, state))
        self._running = still_running
