"""The values that cross a system's connections, keyed by (unit, FMI type, value reference).

Each source unit's connected outputs are read with one call per FMI type (fmi2GetReal for the Reals,
fmi2GetInteger for the Integers, ...), each destination's connected inputs written with one call per
type, as FMI 2.0 and FMPy's recorder keep the types apart. Only Real values take a connection's unit
conversion (dst = factor * src + offset); the other types cross unchanged.

The Reals, which are nearly all the traffic, move as float64 arrays through each unit's fixed-list
`real_reader`/`real_writer` (units/base.py): a destination's inputs are gathered from its sources'
arrays and converted with one numpy expression per source, with no Python work per variable.
"""
from collections import defaultdict

import numpy as np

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
        """Fetch every unit's get and set calls once (after the units are instantiated)."""
        self._getters = {name: [(t, self._reader(name, t, vrs), vs) for t, vrs, vs in reads]
                         for name, reads in self._reads.items()}
        self._setters = {name: [self._writer(name, t, vrs, sources) for t, vrs, sources in writes]
                         for name, writes in self._writes.items()}

    def _reader(self, name, fmi_type, vrs):
        unit = self.units[name]
        if fmi_type == "Real":
            return unit.real_reader(vrs)
        get = unit.getter(fmi_type)
        return lambda: get(vrs)

    def _writer(self, name, fmi_type, vrs, sources):
        """A call setting one destination's inputs of one type from the values last read."""
        unit, values = self.units[name], self.values
        if fmi_type != "Real":
            put = unit.setter(fmi_type)
            return lambda: put(vrs, [values[src][i] for src, i, _, _ in sources])
        by_source = defaultdict(lambda: ([], [], [], []))
        for pos, (src, i, factor, offset) in enumerate(sources):
            for column, value in zip(by_source[src], (pos, i, factor, offset)):
                column.append(value)
        gathers = [(src, np.array(pos), np.array(index), np.array(factor, dtype=float), np.array(offset, dtype=float))
                   for src, (pos, index, factor, offset) in by_source.items()]
        put, n = unit.real_writer(vrs), len(vrs)

        def write():
            out = np.empty(n)
            for src, pos, index, factor, offset in gathers:
                out[pos] = values[src][index] * factor + offset
            put(out)
        return write

    def read(self, name, time):
        """Read the connected outputs of one unit, stopping on non-finite Real values."""
        for fmi_type, get, variables in self._getters.get(name, ()):
            values = get()
            if fmi_type == "Real":
                check_finite(name, "get outputs", time, variables, values, what="output ")
            self.values[name, fmi_type] = values

    def write(self, name):
        """Set the connected inputs of one unit from the values last read."""
        for put in self._setters.get(name, ()):
            put()

    @property
    def has_values(self):
        return bool(self.values)
