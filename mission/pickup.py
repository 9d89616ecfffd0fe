"""Recognising a pick-up: with the arm lumped into the vehicle, a scenario event sets the vehicle's
`payload_mass` input (docs/interfaces.md), at the event's time with the event's mass; with the arm as a
unit of its own, the recorded `UNIT.held_mass` output rises when the jaws grasp the object."""
import numpy as np

PAYLOAD_MASS = "payload_mass"


def pickup_times(events, ticks_per_second):
    """The times (s) at which the system's events change a payload mass."""
    return [event.tick / ticks_per_second for event in events if event.var.name == PAYLOAD_MASS]


def pickups_from_meta(meta):
    """(time s, mass kg or None) of every payload event listed in a run's sidecar."""
    return [(e["time"], e.get("value")) for e in meta.get("events", []) if e.get("variable") == PAYLOAD_MASS]


def grasps(columns, data):
    """(time s, mass kg) of every rise of a recorded `*.held_mass` column (a grasp by an arm unit).

    An arm closes its jaws at a communication point and shows the held mass after that step: the grasp
    is at the recorded instant before the row where held_mass rises (exact when every step is recorded).
    """
    found = []
    for index, name in enumerate(columns):
        if name.endswith(".held_mass") and len(data) > 1:
            held = np.asarray(data[:, index])
            rises = np.flatnonzero((held[1:] > 0.0) & (held[:-1] <= 0.0))
            found += [(float(data[k, 0]), float(held[k + 1])) for k in rises]
    return sorted(found)


def moving_pickups(system, ticks_per_second, still=1e-3):
    """Warnings for the payload events at which the project's reference path is moving (speed above
    `still` m/s or a rate above `still` rad/s): section 3.4 picks the object up during the path's pause."""
    from fmus.reference.slave import Reference

    spec = system.scenario.spec
    warnings = []
    for name in (n for n, unit in spec.units.items() if unit.builtin == "reference"):
        reference = Reference(instance_name=name, resources=None)
        for var, value in system.start_values.get(name, ()):
            if var.name in reference.par:
                reference.par[var.name] = value
        reference.exit_initialization_mode()
        path = reference.path
        for event in system.events:
            if event.var.name != PAYLOAD_MASS:
                continue
            t = event.tick / ticks_per_second
            rates = path.evaluate(t)[1]
            speed, turn = float(np.linalg.norm(rates[:3])), float(np.abs(rates[3:]).max())
            if speed > still or turn > still:
                start, end = path.pause_interval
                warnings.append(f"the pick-up at t = {t:g} s ({event.unit}.{PAYLOAD_MASS}) comes while the "
                                f"reference {name!r} moves ({speed:.3f} m/s, {turn:.4f} rad/s); its path pauses "
                                f"from {start:g} s to {end:g} s, where section 3.4 picks the object up")
    return warnings
