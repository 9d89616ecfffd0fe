"""The kinds of scheduled change a scenario's `events` hold, one class each (docs/scenario.md, "Events").

An event kind is a pydantic model of its scenario entry: the key named by `keyword` holds the target
UNIT.VARIABLE, `at` the time (s). `resolve` checks the entry against the target variable and returns
the resolved `Event`; `begin` applies it at its tick and returns a state if it keeps running, which
`advance` then moves on at every later macro step until it returns None. `EVENT_KINDS` lists the kinds;
`EventSpec` is the discriminated union the scenario schema reads (the kind is the keyword present).
A new kind is one subclass added to `EVENT_KINDS` plus its row in docs/scenario.md.
"""
from dataclasses import dataclass, field
from typing import Annotated, ClassVar, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, StrictStr, Tag

from .schema_types import Number, Value


@dataclass(frozen=True)
class Event:
    """An event resolved against its system: when (integer tick), where, and its kind's checked values."""

    tick: int
    unit: str
    var: object                     # the target's Variable
    kind: "EventKind"
    values: dict = field(default_factory=dict)

    def describe(self, ticks_per_second):
        """The event as the sidecar lists it (time, unit, variable, value, to, duration)."""
        return {"time": self.tick / ticks_per_second, "unit": self.unit, "variable": self.var.name,
                **self.kind.describe(self, ticks_per_second)}


class EventKind(BaseModel):
    model_config = ConfigDict(extra="forbid")
    keyword: ClassVar[str]          # the key that names the target and the kind
    written: ClassVar[tuple] = ()   # the keys whose values are written to the target (range-checked)
    every_step: ClassVar[bool] = False   # writes at every step while it runs (an SSP export's overrides)

    at: Number = Field(description="time of the event, s")

    @property
    def target(self):
        return getattr(self, self.keyword)

    def resolve(self, tick, unit, var, coerce, to_ticks):
        """The Event at `tick` on `unit`.`var`; `coerce(key, value)` fits a value to the variable's type
        (raising the scenario's error at that key); raise ValueError(key, message) for a misfit."""
        raise NotImplementedError

    def begin(self, unit, event):
        """Apply the event at its tick; return a state to be advanced at later steps, or None."""
        raise NotImplementedError

    def advance(self, unit, event, state, tick):
        """Move a running event on at `tick`; return its new state, or None when it is finished."""
        return None

    def describe(self, event, ticks_per_second):
        """The kind's part of the sidecar's event entry: value, to, duration."""
        raise NotImplementedError

    def summary(self):
        """The entry in words, e.g. 'set vehicle.payload_mass = 1.0'."""
        raise NotImplementedError


class SetEvent(EventKind):
    """`{at: T, set: UNIT.VARIABLE, value: V}`: the value is written at T."""

    keyword: ClassVar[str] = "set"
    written: ClassVar[tuple] = ("value",)
    set: StrictStr = Field(description="UNIT.VARIABLE set to `value` at `at`")
    value: Value

    def resolve(self, tick, unit, var, coerce, to_ticks):
        return Event(tick, unit, var, self, {"value": coerce("value", self.value)})

    def begin(self, unit, event):
        unit.set_values([event.var.vr], [event.values["value"]], event.var.type)
        return None

    def describe(self, event, ticks_per_second):
        return {"value": event.values["value"], "to": None, "duration": 0.0}

    def summary(self):
        return f"set {self.set} = {self.value!r}"


class RampEvent(EventKind):
    """`{at: T, ramp: UNIT.VARIABLE, to: V, duration: D}`: from the value the variable has at T to V over
    D, written at every macro step in between (inputs are held over a step, so the ramp is the staircase
    a sampled actuator command would be). Real variables only."""

    keyword: ClassVar[str] = "ramp"
    written: ClassVar[tuple] = ("to",)
    every_step: ClassVar[bool] = True
    ramp: StrictStr = Field(description="UNIT.VARIABLE ramped linearly to `to`")
    to: Number
    duration: Number = Field(gt=0)

    def resolve(self, tick, unit, var, coerce, to_ticks):
        if var.type != "Real":
            raise ValueError(None, f"{self.ramp} is {var.type}; only Real variables can be ramped")
        return Event(tick, unit, var, self, {"to": self.to, "duration_ticks": to_ticks(self.duration)})

    def begin(self, unit, event):
        return unit.get_real([event.var.vr])[0]             # the value it starts from

    def advance(self, unit, event, start, tick):
        fraction = min(1.0, (tick - event.tick) / event.values["duration_ticks"])
        unit.set_values([event.var.vr], [start + (event.values["to"] - start) * fraction])
        return start if fraction < 1.0 else None

    def describe(self, event, ticks_per_second):
        return {"value": None, "to": event.values["to"],
                "duration": event.values["duration_ticks"] / ticks_per_second}

    def summary(self):
        return f"ramp {self.ramp} to {self.to:g} over {self.duration:g} s"


EVENT_KINDS = (SetEvent, RampEvent)


def _kind_of(entry):
    """The keyword of the one event kind whose key the entry holds (None: not exactly one)."""
    keys = entry if isinstance(entry, dict) else {k.keyword for k in EVENT_KINDS if hasattr(entry, k.keyword)}
    found = [kind.keyword for kind in EVENT_KINDS if kind.keyword in keys]
    return found[0] if len(found) == 1 else None


EventSpec = Annotated[
    Union[tuple(Annotated[kind, Tag(kind.keyword)] for kind in EVENT_KINDS)],
    Discriminator(_kind_of, custom_error_type="event_kind",
                  custom_error_message="an event is either " + ", or ".join(
                      f"`{kind.keyword}: UNIT.VARIABLE` with "
                      + " and ".join(f"`{f}`" for f in kind.model_fields if f not in ("at", kind.keyword))
                      for kind in EVENT_KINDS)),
]


# -- manipulators of a run: told before every step (libcosim's manipulator: step_commencing) -----------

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
