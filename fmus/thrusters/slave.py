"""FMI 2.0 slave of the bank of 8 thrusters (eqs 13-16): a thin wrapper around model.ThrusterBank.

Inputs n_ref_1 .. n_ref_8 (rpm references to the drivers); outputs the true rpm n_i, the thrust f_i,
the generalised thrust tau_X .. tau_N = B f that drives the vehicle, and saturation flags and times.
"""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import DOF, FORCE_UNITS
from ..common.thruster_bank import load_thruster_data
from ..common.thruster_params import declare_driver, declare_geometry, declare_limits, \
    thruster_data
from .model import ThrusterBank

DATA = load_thruster_data()   # read once at import (see fmus/vehicle/slave.py)


class Thrusters(UnitSlave):
    """Eight T200 thrusters: saturation, linear drivers (exact discretisation), C(n), B f."""

    description = ("Bank of 8 thrusters: rpm saturation, linear driver dynamics G(s) integrated exactly, "
                   "static propeller characteristic C(n) and thrust configuration B (eqs 13-16)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.data = DATA
        count = len(self.data.positions)
        declare_geometry(self, self.data)
        declare_limits(self, self.data)
        declare_driver(self, self.data)
        self.bank = ThrusterBank(self.data)
        self.n_ref = np.zeros(count)
        ids = range(1, count + 1)
        self.inputs([f"n_ref_{i}" for i in ids], self.n_ref, "rpm reference to the driver of thruster {i}",
                    "rpm")
        # every output follows from the drivers' state, which only doStep advances: an n_ref set at a
        # communication point reaches them at the next step. All are entries of the bank's one array
        # [n, f, sat, tau, time_saturated], read by one callable: the master gathers them at once.
        read = self._outputs
        self.outputs([f"n_{i}" for i in ids], read, "true speed of thruster {i}", "rpm", depends_on=())
        self.outputs([f"f_{i}" for i in ids], read, "thrust of thruster {i}, f = C(n) (eq 16)",
                     "N", depends_on=(), offset=count)
        self.outputs([f"tau_{d}" for d in DOF], read,
                     "generalised thrust tau = B f, body frame at O' (eq 13)", FORCE_UNITS, depends_on=(),
                     offset=3 * count)
        self.outputs([f"sat_{i}" for i in ids], read,
                     "1 while the reference of thruster {i} is at or beyond its rpm limit, else 0", "1",
                     depends_on=(), offset=2 * count)
        self.outputs([f"t_sat_{i}" for i in ids], read,
                     "time thruster {i} has spent saturated since the start", "s", depends_on=(),
                     offset=3 * count + 6)

    def _outputs(self):
        """The bank's output array [n, f, sat, tau, time_saturated] (the current bank's: initialisation
        makes a new one)."""
        return self.bank.y

    def exit_initialization_mode(self):
        self.bank = ThrusterBank(thruster_data(self, self.data))

    def step(self, current_time, step_size):
        self.bank.step(step_size, self.n_ref)
