"""The values that cross a system's connections, keyed by (unit, FMI type, value reference).

Each source unit's connected outputs are read with one call per FMI type (fmi2GetReal for the Reals,
fmi2GetInteger for the Integers, ...), each destination's connected inputs written with one call per
type, as FMI 2.0 and FMPy's recorder keep the types apart. Only Real values take a connection's unit
conversion (dst = factor * src + offset); the other types cross unchanged.
"""
from collections import defaultdict

from .units import check_finite


class Exchange:
    def __init__(self, units, connections):
        self.units = units
        outputs = defaultdict(dict)          # source unit -> {(FMI type, vr): Variable}, in connection order
        for c in connections:
            outputs[c.src].setdefault((c.src_var.type, c.src_var.vr), c.src_var)
        self._reads = {}                     # source unit -> [(FMI type, vrs, variables)]
        slot = {}                            # (source unit, FMI type, vr) -> index into that read's values
        for name, variables in outputs.items():
            groups = defaultdict(list)
            for (fmi_type, _), var in variables.items():
                slot[name, fmi_type, var.vr] = len(groups[fmi_type])
                groups[fmi_type].append(var)
            self._reads[name] = [(t, [v.vr for v in vs], vs) for t, vs in groups.items()]
        writes = defaultdict(lambda: defaultdict(lambda: ([], [])))
        for c in connections:
            fmi_type = c.dst_var.type
            vrs, sources = writes[c.dst][fmi_type]
            vrs.append(c.dst_var.vr)
            sources.append(((c.src, fmi_type), slot[c.src, fmi_type, c.src_var.vr], c.factor, c.offset))
        self._writes = {name: [(t, vrs, sources) for t, (vrs, sources) in by_type.items()]
                        for name, by_type in writes.items()}
        self.values = {}                     # (source unit, FMI type) -> the values last read
        self._getters = self._setters = None

    def bind(self):
        """Fetch every unit's get and set call once (after the units are instantiated)."""
        self._getters = {name: [(t, self.units[name].getter(t), vrs, vs) for t, vrs, vs in reads]
                         for name, reads in self._reads.items()}
        self._setters = {name: [(self.units[name].setter(t), vrs, sources, t == "Real")
                                for t, vrs, sources in writes]
                         for name, writes in self._writes.items()}

    def read(self, name, time):
        """Read the connected outputs of one unit, stopping on non-finite Real values."""
        for fmi_type, get, vrs, variables in self._getters.get(name, ()):
            values = get(vrs)
            if fmi_type == "Real":
                check_finite(name, "get outputs", time, variables, values, what="output ")
            self.values[name, fmi_type] = values

    def write(self, name):
        """Set the connected inputs of one unit from the values last read."""
        values = self.values
        for put, vrs, sources, real in self._setters.get(name, ()):
            if real:
                put(vrs, [values[src][i] * factor + offset for src, i, factor, offset in sources])
            else:
                put(vrs, [values[src][i] for src, i, _, _ in sources])

    @property
    def has_values(self):
        return bool(self.values)
