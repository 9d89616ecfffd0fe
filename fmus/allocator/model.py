"""Static thrust allocation without driver dynamics, eqs (13)-(14): n_ref = C^-1(B^T (B B^T)^-1 F_t)."""
import numpy as np

from ..common.thruster_bank import load_thruster_data, right_pseudo_inverse


class StaticAllocator:
    """Stateless map tau_d (6,) -> n_ref (8,) rpm. data: ThrusterData (default: the bundled yaml)."""

    def __init__(self, data=None):
        data = load_thruster_data() if data is None else data
        self.B_pinv = right_pseudo_inverse(data.B)
        self.characteristic = data.characteristic

    def allocate(self, tau_d):
        """n_ref = C^-1(B^+ tau_d) (13)-(14)."""
        return self.characteristic.rpm(self.B_pinv @ np.asarray(tau_d, dtype=float))

    def step(self, h, tau_d):
        """Same call shape as ThrusterObserver.step; h is unused because the map is static."""
        return self.allocate(tau_d)
