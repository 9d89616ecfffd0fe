"""Scheduled changes of inputs and tunable parameters (the scenario's `events`).

A `set` event writes its value at its tick; a `ramp` event moves the variable linearly from the value
it has at its tick to `to` over `duration`, written at every macro step in between (inputs are held
over a step, so the ramp is the staircase a sampled actuator command would be).
"""


class EventSchedule:
    def __init__(self, events):
        self._pending = list(events)          # sorted by tick
        self._ramps = []                      # [event, start value]

    def apply(self, tick, units):
        """Apply every event due at `tick` and advance running ramps."""
        while self._pending and self._pending[0].tick <= tick:
            event = self._pending.pop(0)
            unit = units[event.unit]
            if event.duration_ticks:
                start = unit.get_real([event.var.vr])[0]
                self._ramps.append((event, start))
            else:
                unit.set_values([event.var.vr], [event.value], event.var.type)
        still_running = []
        for event, start in self._ramps:
            fraction = min(1.0, (tick - event.tick) / event.duration_ticks)
            units[event.unit].set_values([event.var.vr], [start + (event.to - start) * fraction])
            if fraction < 1.0:
                still_running.append((event, start))
        self._ramps = still_running
