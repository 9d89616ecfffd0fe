"""What a results CSV and its sidecar (*.meta.json) say about the run, for the figures' titles and legends:
the controller (adaptive or PID), the scenario, the navigation condition, the pick-ups.

The controller and the navigation come from the sidecar's units (their `builtin` name and `parameters`,
else the `source` of the unit: its class or FMU name); without a sidecar the controller is adaptive when a
`*.U16_11` column is recorded (only the adaptive law has it), else unknown, and the navigation is what the
columns show.
"""
from pathlib import Path

import numpy as np

from cosim.errors import CosimError
from cosim.observers.recorder import read_results

from .pickup import grasps, pickups_from_meta

PREFER = ("vehicle", "reference", "thrusters", "controller")     # whose column `find` reads first
CONTROLLERS = {"controller": "adaptive", "pid": "PID"}           # built-in name -> what the titles call it
SOURCES = {"Controller": "adaptive", "PidController": "PID"}      # class or FMU name -> the same


def pickup_label(time, mass):
    """The legend entry of a pick-up marker: "pick-up 1 kg at 71 s"."""
    return f"pick-up {mass:g} kg at {time:g} s" if mass else f"pick-up at {time:g} s"


def _source_name(source):
    """The class or FMU name at the end of a unit's source ("fmus.controller.slave.PidController",
    "build/fmus/PidController.fmu")."""
    name = Path(str(source)).name
    return (name[:-4] if name.lower().endswith(".fmu") else name).rsplit(".", 1)[-1]


class RunInfo:
    """A results table: header, data (time first), sidecar `meta` and `name` (the CSV's stem)."""

    def __init__(self, header, data, meta=None, name="run"):
        self.header, self.data, self.meta, self.name = list(header), np.asarray(data), meta or {}, name
        self.t = self.data[:, 0]
        self.pickups = sorted(pickups_from_meta(self.meta) + grasps(self.header, self.data))

    @classmethod
    def load(cls, path):
        header, data, meta = read_results(path)
        return cls(header, data, meta, Path(path).stem)

    def find(self, suffix, prefer=PREFER):
        """The column `<unit>.<suffix>`, of the first of the `prefer` units that has it, else of any; or None."""
        unit = self.unit_of(suffix, prefer)
        return None if unit is None else self.data[:, self.header.index(f"{unit}.{suffix}")]

    def unit_of(self, suffix, prefer=PREFER):
        """The unit whose column `<unit>.<suffix>` `find` reads, or None."""
        names = [f"{unit}.{suffix}" for unit in prefer] + [n for n in self.header if n.endswith("." + suffix)]
        return next((n.rpartition(".")[0] for n in names if n in self.header), None)

    def unit(self, name):
        """The sidecar's entry of unit `name` (its builtin, source, parameters), or None."""
        return self.meta.get("units", {}).get(name)

    def require(self, suffixes, hint):
        """The columns `<unit>.<suffix>` of every suffix, or a CosimError naming those missing."""
        found = {s: self.find(s) for s in suffixes}
        missing = [s for s, column in found.items() if column is None]
        if missing:
            raise CosimError(f"{self.name!r} lacks the column(s) {', '.join('*.' + s for s in missing)}", hint=hint)
        return found

    def _units(self, kinds):
        """The sidecar's units whose builtin name or source name is in `kinds`."""
        units = self.meta.get("units", {})
        return [u for u in units.values() if u.get("builtin") in kinds or _source_name(u.get("source")) in kinds]

    @property
    def scenario(self):
        """The scenario's name: its file's stem from the sidecar, else the CSV's stem."""
        return Path(self.meta["scenario"]).stem if self.meta.get("scenario") else self.name

    @property
    def controller(self):
        """"adaptive", "PID" or "controller unknown"."""
        for unit in self._units(set(CONTROLLERS) | set(SOURCES)):
            return CONTROLLERS.get(unit.get("builtin")) or SOURCES[_source_name(unit.get("source"))]
        if not self.meta and self.find("U16_11") is not None:
            return "adaptive"
        return "controller unknown"

    @property
    def navigation(self):
        """The navigation condition: "ideal navigation", or the navigation unit's preset and latency."""
        units = self._units({"navigation", "Navigation"})
        if not units:
            if self.meta or not any(n.startswith("navigation.") for n in self.header):
                return "ideal navigation"
            return "navigation unit (preset unknown)"
        parameters = units[0].get("parameters")
        if parameters is None:
            return "navigation unit (preset unknown)"
        preset, latency = parameters.get("preset", "ideal"), parameters.get("latency")
        if preset == "ideal" and not latency:
            return "ideal navigation"
        delay = f", {1000 * latency:g} ms latency" if latency else ""
        return f"{preset} navigation{delay}"

    @property
    def pickup_text(self):
        return ", ".join(pickup_label(t, m) for t, m in self.pickups) or "no pick-up"

    def subtitle(self):
        """"adaptive controller, sampling_1kg, ideal navigation"."""
        controller = self.controller if self.controller == "controller unknown" else f"{self.controller} controller"
        return f"{controller}, {self.scenario}, {self.navigation}"

    def title(self, what):
        """A figure's title: `what`, then the controller, scenario and navigation on a second line."""
        return f"{what}\n{self.subtitle()}"
