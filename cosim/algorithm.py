"""Fixed-step co-simulation algorithms: how values cross the connections around one macro step.

Jacobi: every unit's inputs are set from the outputs at t, then all units step from t to t + h.
Gauss-Seidel: units step one after another in the stated order; each one's inputs are set from the
latest outputs, so a unit placed after its source sees the source's output at t + h.
Values are exchanged per unit in one get and one set call (FMPy style: lists of value references).
"""
import math
import time as wallclock
from collections import defaultdict

from .units import UnitError, is_finite


class FixedStepAlgorithm:
    def __init__(self, units, connections, scheme="jacobi", order=None):
        self.units = units
        self.scheme = scheme
        self.order = list(order or units)
        # per source unit: the connected outputs, read in one call each step
        self._out_vars = defaultdict(list)
        self._out_index = {}
        for c in connections:
            key = (c.src, c.src_var.vr)
            if key not in self._out_index:
                self._out_index[key] = len(self._out_vars[c.src])
                self._out_vars[c.src].append(c.src_var)
        self._out_vrs = {name: [v.vr for v in variables] for name, variables in self._out_vars.items()}
        # per destination unit: (input vrs, [(source unit, index in its outputs, factor, offset)])
        self._inputs = defaultdict(lambda: ([], []))
        for c in connections:
            vrs, sources = self._inputs[c.dst]
            vrs.append(c.dst_var.vr)
            sources.append((c.src, self._out_index[c.src, c.src_var.vr], c.factor, c.offset))
        self.outputs = {}
        self.unit_time = {name: 0.0 for name in units}   # wall time spent in each unit's doStep

    def _do_step(self, name, time, step):
        start = wallclock.perf_counter()
        self.units[name].do_step(time, step)
        self.unit_time[name] += wallclock.perf_counter() - start

    def read_outputs(self, name, time):
        """Read the connected outputs of one unit, stopping on non-finite values."""
        vrs = self._out_vrs.get(name)
        if not vrs:
            return
        values = self.units[name].get_real(vrs)
        if not is_finite(values):
            bad = [f"{v.name} = {x}" for v, x in zip(self._out_vars[name], values) if not math.isfinite(x)]
            raise UnitError(name, "get outputs", time,
                            f"output {', '.join(bad)} is not finite: the simulation diverged; "
                            "reduce the step or check the unit's parameters and inputs")
        self.outputs[name] = values

    def set_inputs(self, name):
        if name not in self._inputs:
            return
        vrs, sources = self._inputs[name]
        values = [self.outputs[src][i] * factor + offset for src, i, factor, offset in sources]
        self.units[name].set_values(vrs, values)

    def exchange_all(self, time):
        for name in self.order:
            self.read_outputs(name, time)
        for name in self.order:
            self.set_inputs(name)

    def step(self, time, step):
        """Advance every unit from `time` to `time + step` (seconds)."""
        if self.scheme == "jacobi":
            self.exchange_all(time)
            for name in self.order:
                self._do_step(name, time, step)
        else:
            if not self.outputs:
                for name in self.order:
                    self.read_outputs(name, time)
            for name in self.order:
                self.set_inputs(name)
                self._do_step(name, time, step)
                self.read_outputs(name, time + step)
