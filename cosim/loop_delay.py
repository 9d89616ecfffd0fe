"""Delays around the feedback loops of a system, per exchange scheme, against the latency its units
are designed for.

A unit may declare parameters `design_latency[k]` (s): the measurement latency it is designed to live
with (the adaptive controller does, docs/robustness.md). Around a loop of n units, Jacobi exchange holds
every link for one step (n steps), Gauss-Seidel only the links that run against its order. A scenario
designed for Gauss-Seidel and run by a Jacobi master (libcosim, OMSimulator) therefore puts
(n - backward links) steps more around the loop than its units were designed for; `jacobi_mismatches`
names them, and a sibling scenario designed for Jacobi if there is one.
"""
import re
from dataclasses import dataclass
from pathlib import Path

from .algorithm import ALGORITHMS
from .errors import CosimError

_DESIGN = re.compile(r"design_latency\[\d+\]")


@dataclass(frozen=True)
class Mismatch:
    unit: str
    loop: tuple          # the unit names around the loop, starting at `unit`
    designed: float      # s, the largest design_latency[k] of the unit
    added: float         # s, the delay Jacobi exchange adds around the loop
    instead: object      # path of a sibling scenario designed for it, or None

    def message(self, scenario_path):
        loop = " -> ".join(self.loop + (self.loop[0],))
        text = (f"{scenario_path}: unit {self.unit!r} is designed for {1000 * self.designed:g} ms of latency "
                f"(design_latency), but Jacobi exchange (libcosim, OMSimulator) adds {1000 * self.added:g} ms "
                f"around its loop {loop}: it would run with {1000 * (self.designed + self.added):g} ms")
        if self.instead is not None:
            return text + f"; export {self.instead} instead (designed for Jacobi exchange)"
        return (text + f"; no scenario beside it is designed for that: copy it with `algorithm: jacobi` and "
                f"design_latency >= {self.designed + self.added:g} s, and check it in this master first")


def links(system):
    """unit -> the set of units its outputs feed."""
    out = {name: set() for name in system.units}
    for c in system.connections:
        if c.src != c.dst:
            out[c.src].add(c.dst)
    return out


def loops(system):
    """The elementary cycles of the unit graph, each once, starting at its first unit in `system.order`."""
    graph, order = links(system), list(system.order)
    found = []

    def walk(path, start):
        for nxt in sorted(graph[path[-1]], key=order.index):
            if nxt == start:
                found.append(tuple(path))
            elif nxt not in path and order.index(nxt) > order.index(start):
                walk(path + [nxt], start)

    for start in order:
        walk([start], start)
    return found


def steps_around(loop, scheme, order):
    """Steps of exchange delay around `loop` under the algorithm registered as `scheme`."""
    return ALGORITHMS[scheme].steps_around(loop, order)


def design_latency(system, unit):
    """The largest design_latency[k] of `unit` (its scenario value, else its start value), or None."""
    variables = system.units[unit].variables
    names = [n for n in variables if _DESIGN.fullmatch(n)]
    if not names:
        return None
    values = {n: variables[n].start for n in names}
    values.update({v.name: value for v, value in system.start_values.get(unit, []) if v.name in values})
    return max(float(v or 0.0) for v in values.values())


def jacobi_mismatches(system):
    """A Mismatch for every unit with a design latency on a loop that Jacobi exchange would lengthen."""
    if system.scheme == "jacobi":
        return []
    step = system.step_ticks / 1e9
    found = []
    for loop in loops(system):
        added = (steps_around(loop, "jacobi", system.order) - steps_around(loop, system.scheme, system.order)) * step
        if added <= 0.0:
            continue
        for unit in loop:
            designed = design_latency(system, unit)
            if designed is not None:
                turned = loop[loop.index(unit):] + loop[:loop.index(unit)]
                found.append(Mismatch(unit, turned, designed, round(added, 9),
                                      _designed_sibling(system, unit, designed)))
    return found


def _designed_sibling(system, unit, designed):
    """A scenario beside this one with the same units and step, Jacobi exchange, and `unit` designed for
    more latency than `designed` s (redesigned for the exchange), or for its sensors (`sensors:`, which
    adds what its exchange adds)."""
    from .scenario import load
    here = Path(system.scenario.path).resolve()
    mine = {name: (spec.builtin, spec.fmu, spec.dcp) for name, spec in system.scenario.spec.units.items()}
    for path in sorted(here.parent.glob("*.yaml")):
        if path.resolve() == here:
            continue
        try:
            other = load(path)
        except CosimError:
            continue
        spec = other.spec
        units = {name: (s.builtin, s.fmu, s.dcp) for name, s in spec.units.items()}
        if spec.algorithm.type != "jacobi" or units != mine or spec.step != system.scenario.spec.step:
            continue
        if spec.sensors is not None:          # its design follows its sensors and its own exchange (sensors.py)
            return path
        params = spec.units[unit].parameters
        values = [float(v) for k, v in params.items() if _DESIGN.fullmatch(k)]
        if values and max(values) > designed:
            return path
    return None
