"""FMI 2.0 slave of the state/disturbance observer of the thruster drivers (eqs 32-41)."""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import DOF, FORCE_UNITS
from ..common.thruster_bank import load_thruster_data
from ..common.thruster_params import declare_driver, declare_geometry, declare_limits, \
    thruster_data
from .model import DEFAULT_K_N, RECOMMENDED_MACRO_STEP, ThrusterObserver

DATA = load_thruster_data()   # read once at import (see fmus/vehicle/slave.py)


class Observer(UnitSlave):
    """Inverse driver dynamics: F_t -> n_ref so that the true rpm follows n_ideal (eqs 32-41)."""

    description = ("State/disturbance observer of the thruster drivers (eqs 32-41): from the demand F_t, "
                   "f_ideal = B^+ F_t, n_ideal = C^-1(f_ideal), and the rpm reference n_r_hat that makes "
                   "the drivers' rpm follow n_ideal despite their lag")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.data = DATA
        count = len(self.data.positions)
        declare_geometry(self, self.data)
        declare_limits(self, self.data)
        declare_driver(self, self.data, whose="the observer's driver model")
        self.parameter("k_n", DEFAULT_K_N, "observer design gain of eqs (38)-(40): the rpm error decays as "
                       "exp(-k_n t / T_d), T_d the model's mean delay", "1", min=0.0)
        self.parameter("h_design", RECOMMENDED_MACRO_STEP, "communication step for which eq (39) is checked "
                       "at initialisation (another step is designed and checked when it is used)", "s", min=0.0)
        self.observer = ThrusterObserver(self.data)
        self.tau_d = np.zeros(6)
        ids = range(1, count + 1)
        self.inputs([f"tau_d_{d}" for d in DOF], self.tau_d,
                    "demanded generalised thrust F_t, body frame at O'", FORCE_UNITS)
        # the observer's state and outputs advance in doStep only: tau_d set at a communication point
        # reaches them at the next step
        self.outputs([f"n_ref_{i}" for i in ids], lambda: self.observer.n_ref,
                     "rpm reference n_r_hat for the driver of thruster {i} (eq 38)", "rpm", depends_on=())
        self.outputs([f"n_ideal_{i}" for i in ids], lambda: self.observer.n_ideal,
                     "ideal rpm of thruster {i}, C^-1 of f_ideal (eq 37)", "rpm", depends_on=())
        self.outputs([f"f_r_{i}" for i in ids], lambda: self.observer.f_r,
                     "reference thrust of thruster {i}, f_r = C(n_r_hat) (eq 32)", "N", depends_on=())

    def exit_initialization_mode(self):
        self.observer = ThrusterObserver(thruster_data(self, self.data), k_n=self.par["k_n"],
                                         h=self.par["h_design"])

    def step(self, current_time, step_size):
        self.observer.step(step_size, self.tau_d)
