"""Recognising a pick-up: the manipulator grasps an object when a scenario event sets the vehicle's
`payload_mass` input (docs/interfaces.md), at the event's time with the event's mass."""

PAYLOAD_MASS = "payload_mass"


def pickup_times(events, ticks_per_second):
    """The times (s) at which the system's events change a payload mass."""
    return [event.tick / ticks_per_second for event in events if event.var.name == PAYLOAD_MASS]


def pickups_from_meta(meta):
    """(time s, mass kg or None) of every payload event listed in a run's sidecar."""
    return [(e["time"], e.get("value")) for e in meta.get("events", []) if e.get("variable") == PAYLOAD_MASS]
