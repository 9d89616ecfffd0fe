"""The values that cross a system's connections, keyed by (unit, FMI type, value reference).

Each source unit's connected outputs are read with one call per FMI type (fmi2GetReal for the Reals,
fmi2GetInteger for the Integers, ...), each destination's connected inputs written with one call per
type, as FMI 2.0 and FMPy's recorder keep the types apart. Only Real values take a connection's unit
conversion (dst = factor * src + offset); the other types cross unchanged.

The Reals, which are nearly all the traffic, move as float64 arrays through each unit's fixed-list
`real_reader`/`real_writer` (units/base.py): a destination's inputs are gathered from its sources'
arrays and converted with one numpy expression per source, with no Python work per variable.

Observers may ask for more Reals of a unit (`samples`: the recorder's variables); they are read in the
same call as the unit's connected outputs. `fresh` names the units whose latest read came after their
doStep of the current step, with nothing set on them since (Gauss-Seidel's reads): for those the
samples are what a read at the end of the step would give, and the recorder takes them as they are.
"""
import math
from collections import defaultdict

import numpy as np

from fmus.common.indexing import index_of

from .units import check_finite


def _conversion(factors, offsets):
    """(factor array, offset array) of a source's connections, or None when every one is the identity."""
    factors, offsets = np.array(factors, dtype=float), np.array(offsets, dtype=float)
    return None if np.all(factors == 1.0) and not np.any(offsets) else (factors, offsets)


class Exchange:
    def __init__(self, units, connections, samples=None):
        self.units = units
        outputs = defaultdict(dict)          # source unit -> {(FMI type, vr): Variable}, in connection order
        for c in connections:
            outputs[c.src].setdefault((c.src_var.type, c.src_var.vr), c.src_var)
        samples = samples or {}
        self._reads = {}                     # unit -> [(FMI type, vrs, connected variables, samples slice)]
        slot = {}                            # (source unit, FMI type, vr) -> index into that read's values
        for name in dict.fromkeys(list(outputs) + list(samples)):
            groups = defaultdict(list)
            for (fmi_type, _), var in outputs[name].items():
                slot[name, fmi_type, var.vr] = len(groups[fmi_type])
                groups[fmi_type].append(var)
            reals = groups.pop("Real", [])
            extra = list(samples.get(name, ()))
            reads = [(t, [v.vr for v in vs], vs, None) for t, vs in groups.items()]
            if reals or extra:
                reads.insert(0, ("Real", [v.vr for v in reals + extra], reals + extra,
                                 slice(len(reals), len(reals) + len(extra)) if extra else None))
            self._reads[name] = reads
        writes = defaultdict(lambda: defaultdict(lambda: ([], [])))
        for c in connections:
            fmi_type = c.dst_var.type
            vrs, sources = writes[c.dst][fmi_type]
            vrs.append(c.dst_var.vr)
            sources.append(((c.src, fmi_type), slot[c.src, fmi_type, c.src_var.vr], c.factor, c.offset))
        self._writes = {name: [(t, vrs, sources) for t, (vrs, sources) in by_type.items()]
                        for name, by_type in writes.items()}
        self.values = {}                     # (source unit, FMI type) -> the values last read
        self.samples = {}                    # unit -> the sampled values of its latest read
        self.fresh = set()                   # units whose samples are current (see the module's doc)
        self._getters = self._setters = None

    def bind(self):
        """Fetch every unit's get and set calls once (after the units are instantiated)."""
        self._getters = {name: [(t, self._reader(name, t, vrs), vs, sampled) for t, vrs, vs, sampled in reads]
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
        put, n = unit.real_writer(vrs), len(vrs)
        gathers = [(src, index_of(pos), index_of(index), _conversion(factor, offset))
                   for src, (pos, index, factor, offset) in by_source.items()]
        whole = len(gathers) == 1 and isinstance(gathers[0][1], slice) and gathers[0][1] == slice(0, n)
        if whole and gathers[0][3] is None:
            src, _, index, _ = gathers[0]     # one source, in order, unconverted: no buffer

            def write_one():
                put(values[src][index])
            return write_one

        def write():
            out = np.empty(n)
            for src, pos, index, conversion in gathers:
                if conversion is None:
                    out[pos] = values[src][index]
                else:
                    out[pos] = values[src][index] * conversion[0] + conversion[1]
            put(out)
        return write

    def read(self, name, time, fresh=False):
        """Read the connected outputs (and samples) of one unit, stopping on a non-finite Real (the
        samples are checked here too, so an observer takes them as they are); `fresh`: the unit has
        stepped and nothing will be set on it before the step ends."""
        for fmi_type, get, variables, sampled in self._getters.get(name, ()):
            values = get()
            if fmi_type == "Real":
                if not math.isfinite(sum(values.tolist())):      # one sum on the hot path (units.is_finite)
                    check_finite(name, "get outputs", time, variables, values, what="output ")
                if sampled is not None:
                    self.samples[name] = values[sampled]
            self.values[name, fmi_type] = values
        if fresh:
            self.fresh.add(name)
        else:
            self.fresh.discard(name)

    def write(self, name):
        """Set the connected inputs of one unit from the values last read."""
        self.fresh.discard(name)
        for put in self._setters.get(name, ()):
            put()

    @property
    def has_values(self):
        return bool(self.values)
