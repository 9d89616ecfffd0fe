"""FMI 2.0 slave of the static allocator, eqs (13)-(14): the fallback with the observer's interface."""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import DOF, FORCE_UNITS
from ..common.thruster_bank import load_thruster_data
from ..common.thruster_params import declare_geometry, thruster_data
from .model import StaticAllocator

DATA = load_thruster_data()   # read once at import (see fmus/vehicle/slave.py)


class Allocator(UnitSlave):
    """n_ref = C^-1(B^T (B B^T)^-1 F_t): thrust allocation without driver dynamics (eqs 13-14)."""

    description = ("Static thrust allocation n_ref = C^-1(B^+ F_t) (eqs 13-14), same interface as the "
                   "observer unit, which it replaces when the driver dynamics are ignored")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.data = DATA
        declare_geometry(self, self.data)
        self.allocator = StaticAllocator(self.data)
        self.tau_d = np.zeros(6)
        self.n_ref = np.zeros(len(self.data.positions))
        self.inputs([f"tau_d_{d}" for d in DOF], self.tau_d,
                    "demanded generalised thrust F_t, body frame at O'", FORCE_UNITS)
        # n_ref is allocated from tau_d when the unit steps (or initialises), not when tau_d is set
        self.outputs([f"n_ref_{i}" for i in range(1, len(self.n_ref) + 1)], lambda: self.n_ref,
                     "rpm reference for the driver of thruster {i} (eq 14)", "rpm", depends_on=())

    def exit_initialization_mode(self):
        self.allocator = StaticAllocator(thruster_data(self, self.data))
        self.n_ref = self.allocator.allocate(self.tau_d)

    def step(self, current_time, step_size):
        self.n_ref = self.allocator.step(step_size, self.tau_d)
