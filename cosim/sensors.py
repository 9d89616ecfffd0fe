"""The sensor suite of a scenario (its `sensors:` key) and the settings it gives the units designed for
it (docs/scenario.md, "Sensors"; docs/robustness.md, "Settings that follow the sensors").

The suite is, per sensor group of the navigation unit (position x y, depth z, attitude phi theta psi,
velocity u v w, rates p q r), a sample rate (Hz, 0: every communication step) and a latency (s, the
group's own plus the link's `latency`). `sensors: UNIT` reads it from the unit that measures the state:
the parameters `latency`, `rate_<group>` and `latency_<group>` it declares (the navigation unit's, with
its preset resolved; any unit that declares them); `sensors: {latency: ..., rate: ..., rate_<group>: ...}`
gives it for a unit that does not (a vendor's navigation FMU, a device in the loop).

A unit whose builtin derives settings from the suite (DERIVATIONS) gets them as start values of its
parameters, where the scenario does not set them itself; the master adds what its own exchange puts on
the measurement's path and around the loop (algorithm.steps_along). Each value set is a note of the run.
"""
import math
from dataclasses import dataclass

from fmus.controller.sensor_design import controller_settings
from fmus.navigation.model import GROUPS, NavigationConfig
from fmus.observer.sensor_design import observer_settings

from .algorithm import ALGORITHMS
from .loop_delay import loops
from .scenario import SensorsSpec

SUITE_PARAMETERS = ("latency",) + tuple(f"{kind}_{g}" for g in GROUPS for kind in ("rate", "latency"))
POSE_GROUPS = ("position", "position", "depth", "attitude", "attitude", "attitude")   # of x y z phi theta psi
DERIVATIONS = {"controller": controller_settings, "observer": observer_settings}     # builtin -> settings


@dataclass(frozen=True)
class SensorSuite:
    rate: dict          # group -> Hz (0: a sample at every communication step)
    latency: dict       # group -> s: the group's latency plus the link's
    source: str         # what gave it, for the notes

    @classmethod
    def of_values(cls, values, source):
        """From {parameter name of SUITE_PARAMETERS: value}."""
        return cls({g: float(values[f"rate_{g}"]) for g in GROUPS},
                   {g: float(values["latency"]) + float(values[f"latency_{g}"]) for g in GROUPS}, source)

    def describe(self):
        def rate(hz):
            return "every step" if hz == 0 else f"{hz:g} Hz"
        return ", ".join(f"{g} {rate(self.rate[g])} {1000 * self.latency[g]:g} ms" for g in GROUPS)


@dataclass(frozen=True)
class Exchange:
    """What the master's exchange adds for a unit fed by the sensor unit: `measurement` steps on the
    path from the state's source through the sensors to it, `loop` steps around its feedback loop,
    each beyond the one step of a sampled controller (Gauss-Seidel in the mission's order: 0 and 0)."""
    step: float         # s
    measurement: int
    loop: int


def suite_of(scenario, units, start_values):
    """The scenario's SensorSuite, or None without a `sensors:` key."""
    given = scenario.spec.sensors
    if given is None:
        return None
    if not isinstance(given, str):
        values = {"latency": given.latency}
        for group in GROUPS:
            rate = getattr(given, f"rate_{group}")
            rate = given.rate if rate is None else rate
            if rate is None:
                raise scenario.error(("sensors",), f"sensors: no rate for the {group} group",
                                     hint=f"give `rate_{group}: HZ` (0: every step), or `rate:` for every group")
            values[f"rate_{group}"] = rate
            values[f"latency_{group}"] = getattr(given, f"latency_{group}")
        return SensorSuite.of_values(values, "the scenario's sensors:")
    if given not in units:
        raise scenario.error(("sensors",), f"sensors: no unit {given!r} in the scenario",
                             hint="name the unit that measures the state (e.g. navigation), or give the "
                                  "suite: sensors: {latency: S, rate: HZ}")
    return SensorSuite.of_values(_declared(scenario, given, units[given], start_values[given]), f"unit {given!r}")


def written_suite(scenario):
    """The suite of a scenario whose `sensors:` names the builtin navigation unit, written out as a
    `sensors:` mapping (SensorsSpec): the design it gives stays put while the unit's own parameters change
    (a delay-margin sweep raises the latency the controller was not designed for)."""
    name = scenario.spec.sensors
    spec = scenario.spec.units.get(name) if isinstance(name, str) else None
    if spec is None or spec.builtin != "navigation":
        raise scenario.error(("sensors",), "written_suite needs `sensors:` naming a builtin navigation unit")
    values = _navigation_suite(spec.parameters.get("preset", "ideal"), spec.parameters)
    return SensorsSpec(**values)


def _navigation_suite(preset, parameters):
    """The suite's parameters of the builtin navigation unit with `preset` and `parameters` (any of its
    parameters: the suite's are taken), resolved as the unit resolves them (ValueError as it refuses)."""
    explicit = {k: v for k, v in parameters.items() if k in SUITE_PARAMETERS}
    values = NavigationConfig.from_preset(preset, **explicit).values
    return {p: values[p] for p in SUITE_PARAMETERS}


def _declared(scenario, name, unit, rows):
    """The suite's parameters of unit `name` as it will run: its start values with the scenario's on top,
    and for the builtin navigation unit its preset resolved as the unit resolves it."""
    missing = [p for p in SUITE_PARAMETERS if p not in unit.variables or unit.variables[p].causality != "parameter"]
    if missing:
        raise scenario.error(("sensors",), f"sensors: unit {name!r} declares no parameter "
                             + ", ".join(missing[:3]) + (" ..." if len(missing) > 3 else ""),
                             hint="give the suite instead: sensors: {latency: S, rate: HZ, rate_position: HZ, ...} "
                                  "(docs/scenario.md, \"Sensors\")")
    given = {var.name: value for var, value in rows}
    if scenario.spec.units[name].builtin == "navigation":
        try:
            return _navigation_suite(given.get("preset", unit.variables["preset"].start), given)
        except ValueError as exc:        # as the unit itself will refuse it (diagnose.locate's words)
            key = next((k for k in SUITE_PARAMETERS if str(exc).startswith(f"{k} =")), "preset")
            raise scenario.error(("units", name, "parameters", key), f"unit {name!r} refused it: {exc}",
                                 hint="give a value the unit accepts (its message says which)") from None
    return {p: given.get(p, unit.variables[p].start) for p in SUITE_PARAMETERS}


def exchange_for(system, sensor):
    """Exchange of the units fed by the unit `sensor` (the state's source -> sensor -> them) under the
    system's scheme and order; the longest of their paths and loops (none without a sensor unit)."""
    if sensor is None:
        return Exchange(system.step_ticks / 1e9, 0, 0)
    algorithm = ALGORITHMS[system.scheme]
    feeding = sorted({c.src for c in system.connections if c.dst == sensor and c.src != sensor})
    fed = sorted({c.dst for c in system.connections if c.src == sensor and c.dst != sensor})
    measurement = max((algorithm.steps_along(feeding[:1] + [sensor, unit], system.order) for unit in fed), default=1)
    around = [algorithm.steps_around(loop, system.order) for loop in loops(system) if sensor in loop]
    return Exchange(system.step_ticks / 1e9, max(0, measurement - 1), max(0, max(around, default=1) - 1))


def apply(system):
    """Give every unit with a derivation its settings from the scenario's sensor suite (start values for
    the parameters the scenario leaves unset) and note them in system.notes."""
    scenario = system.scenario
    suite = suite_of(scenario, system.units, system.start_values)
    if suite is None:
        return
    named = scenario.spec.sensors
    sensor = named if isinstance(named, str) else _sensor_unit(system)
    exchange = exchange_for(system, sensor)
    system.notes.append(f"sensors ({suite.source}): {suite.describe()}"
                        + (f"; the {system.scheme} exchange adds {exchange.measurement} step(s) to the measurement "
                           f"and {exchange.loop} around the loop" if exchange.measurement or exchange.loop else ""))
    for name, spec in scenario.spec.units.items():
        derive = DERIVATIONS.get(spec.builtin)
        if derive is None:
            continue
        unit, rows = system.units[name], system.start_values[name]
        given = {var.name for var, _ in rows}
        settings = derive(suite.rate, suite.latency, POSE_GROUPS, exchange.step, exchange.measurement,
                          exchange.loop)
        derived = {n: v for n, v in settings.items() if n not in given}
        for var_name, value in derived.items():
            rows.append((unit.variables[var_name], value))
        if derived:
            system.notes.append(f"  {name}: {_listed(derived)}")
        kept = sorted(set(settings) & given)
        if kept:
            system.notes.append(f"  {name}: as the scenario sets them: {', '.join(kept)}")


def _sensor_unit(system):
    """The unit that feeds the controllers' measured pose (the source of their `x` input), or None: the
    sensors of a suite the scenario writes out."""
    sources = {c.src for c in system.connections if c.dst_var.name == "x"
               and system.scenario.spec.units[c.dst].builtin in DERIVATIONS}
    return sources.pop() if len(sources) == 1 else None


def _listed(settings):
    """'name = v' items, a run of consecutive entries [k] of one name and value written once:
    design_latency[1..3] = 0.1."""
    items = []
    for name, value in settings.items():
        base, bracket, index = name.partition("[")
        previous = items[-1] if items else None
        if (bracket and previous and previous[0] == base and previous[3] == value
                and int(index[:-1]) == previous[2] + 1):
            previous[2] = int(index[:-1])
        else:
            items.append([base, int(index[:-1]) if bracket else None, int(index[:-1]) if bracket else None, value])
    return ", ".join(f"{base} = {_text(v)}" if first is None else
                     f"{base}[{first}] = {_text(v)}" if first == last else f"{base}[{first}..{last}] = {_text(v)}"
                     for base, first, last, v in items)


def _text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if math.isfinite(value) else str(value)

