"""The values that cross a system's connections, keyed by (unit, FMI type, value reference).

Each source unit's connected outputs are read with one call per FMI type (fmi2GetReal for the Reals,
fmi2GetInteger for the Integers, ...), each destination's connected inputs written with one call per
type, as FMI 2.0 and FMPy's recorder keep the types apart. Only Real values take a connection's unit
conversion (dst = factor * src + offset); the other types cross unchanged.

The Reals, which are nearly all the traffic, move as float64 arrays through each unit's fixed-list
`real_reader`/`real_writer` (units/base.py): a destination's inputs are gathered from its sources'
arrays and converted with one numpy expression per source, with no Python work per variable.

Observers may ask for more Reals of a unit (`samples`: the recorder's variables); they are read in the
same call as the unit's connected outputs and copied into their places of one array, `stage`, where
each observer's values lie side by side. `fresh` names the units whose latest read came after their
doStep of the current step, with nothing set on them since (Gauss-Seidel's reads): for those the
samples are what a read at the end of the step would give, and the recorder takes them as they are.
"""
import math
from collections import defaultdict

import numpy as np

from fmus.common.indexing import index_of, is_whole

from .units import check_finite


def _conversion(factors, offsets):
    """(factor array, offset array) of a source's connections, or None when every one is the identity."""
    factors, offsets = np.array(factors, dtype=float), np.array(offsets, dtype=float)
    return None if np.all(factors == 1.0) and not np.any(offsets) else (factors, offsets)


def _nothing(*args):
    """The read or write of a unit that has no connected outputs or inputs."""


def _each(calls):
    """One call making each of `calls` in turn with its arguments (a unit's values of several FMI types)."""
    def all_of(*args):
        for call in calls:
            call(*args)
    return all_of


class Exchange:
    def __init__(self, units, connections, samples=None):
        """`samples`: {unit: [(Variable, its position in `stage`)]}."""
        self.units = units
        outputs = defaultdict(dict)          # source unit -> {(FMI type, vr): Variable}, in connection order
        for c in connections:
            outputs[c.src].setdefault((c.src_var.type, c.src_var.vr), c.src_var)
        samples = samples or {}
        self._reads = {}                     # unit -> [(FMI type, vrs, variables, (samples slice, stage index))]
        slot = {}                            # (source unit, FMI type, vr) -> index into that read's values
        for name in dict.fromkeys(list(outputs) + list(samples)):
            groups = defaultdict(list)
            for (fmi_type, _), var in outputs[name].items():
                slot[name, fmi_type, var.vr] = len(groups[fmi_type])
                groups[fmi_type].append(var)
            reals = groups.pop("Real", [])
            extra = [var for var, _ in samples.get(name, ())]
            reads = [(t, [v.vr for v in vs], vs, None) for t, vs in groups.items()]
            if reals or extra:
                staged = (slice(len(reals), len(reals) + len(extra)),
                          index_of([pos for _, pos in samples[name]])) if extra else None
                reads.insert(0, ("Real", [v.vr for v in reals + extra], reals + extra, staged))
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
        size = max((pos + 1 for staged in samples.values() for _, pos in staged), default=0)
        self.stage = np.zeros(size)          # the observers' samples of the latest reads
        self.fresh = set()                   # units whose samples are current (see the module's doc)
        self._read_ops = self._write_ops = None

    def bind(self):
        """Fetch every unit's get and set calls once (after the units are instantiated) and make one read
        call and one write call per unit of them."""
        getters = {name: [(t, self._reader(name, t, vrs), vs, staged) for t, vrs, vs, staged in reads]
                   for name, reads in self._reads.items()}
        setters = {name: [self._writer(name, t, vrs, sources) for t, vrs, sources in writes]
                   for name, writes in self._writes.items()}
        self._read_ops = {name: self._read_op(name, gets) for name, gets in getters.items()}
        self._write_ops = {name: puts[0] if len(puts) == 1 else _each(puts) for name, puts in setters.items()}

    def _read_op(self, name, gets):
        """A call `read(time)` taking one unit's connected outputs into `values`, its samples into `stage`
        (one call per FMI type; nearly always the Reals' alone)."""
        takes = [self._take(name, *get) for get in gets]
        return takes[0] if len(takes) == 1 else _each(takes)

    def _take(self, name, fmi_type, get, variables, staged):
        """A call `take(time)` reading one unit's values of one FMI type; the Reals are checked for
        finiteness (one sum on the hot path, as units.is_finite) and their samples staged."""
        values, stage, key = self.values, self.stage, (name, fmi_type)
        if fmi_type != "Real":
            def take(time):
                values[key] = get()
            return take

        def take_reals(time):
            got = get()
            if not math.isfinite(sum(got.tolist())):
                check_finite(name, "get outputs", time, variables, got, what="output ")
            values[key] = got
            if staged is not None:
                stage[staged[1]] = got[staged[0]]
        return take_reals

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
        if len(gathers) == 1 and is_whole(gathers[0][1], n) and gathers[0][3] is None:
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
        self.read_op(name)(time)
        if fresh:
            self.fresh.add(name)
        else:
            self.fresh.discard(name)

    def write(self, name):
        """Set the connected inputs of one unit from the values last read."""
        self.fresh.discard(name)
        self.write_op(name)()

    def read_op(self, name):
        """The call `read(time)` of one unit's outputs (nothing for a unit nobody reads), with no
        bookkeeping of `fresh`: for an algorithm that keeps it itself."""
        return self._read_ops.get(name, _nothing)

    def write_op(self, name):
        """The call `write()` of one unit's connected inputs (nothing for a unit without any)."""
        return self._write_ops.get(name, _nothing)

    @property
    def has_values(self):
        return bool(self.values)
