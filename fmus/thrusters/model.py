"""Bank of thrusters: n_ref -> saturation -> driver (33)-(34) -> n -> f = C(n) (16) -> tau = B f (13)."""
import numpy as np

from ..common.thruster_bank import load_thruster_data


class ThrusterBank:
    """8 identical drivers integrated exactly over each step with n_ref held (zero-order hold).

    data: ThrusterData (default: the bundled yaml); order: driver order 1 or 2 (default: data.default_order).
    After step(h, n_ref): n (rpm), f (N), tau (6,) at the end of the step; saturated (bool per thruster:
    n_ref was at or beyond a limit during this step) and time_saturated (s, cumulative per thruster).
    """

    def __init__(self, data=None, order=None):
        data = load_thruster_data() if data is None else data
        self.B = data.B
        self.characteristic = data.characteristic
        self.driver = data.driver(order)
        self.n_min, self.n_max = -data.max_rpm_rev, data.max_rpm_fwd
        count = self.B.shape[1]
        self.state = np.zeros((count, self.driver.order))
        self.n = np.zeros(count)
        self.f = np.zeros(count)
        self.tau = np.zeros(6)
        self.saturated = np.zeros(count, dtype=bool)
        self.time_saturated = np.zeros(count)

    def step(self, h, n_ref):
        """Advance by h with n_ref (rpm) held, clipped to [-max_rpm_rev, max_rpm_fwd]; return tau."""
        n_ref = np.asarray(n_ref, dtype=float)
        self.saturated = (n_ref >= self.n_max) | (n_ref <= self.n_min)
        held = np.clip(n_ref, self.n_min, self.n_max)
        self.time_saturated += h * self.saturated
        Phi, Gamma = self.driver.discretise(h)
        self.state = self.state @ Phi.T + np.outer(held, Gamma)
        self.n = self.state[:, 0]
        self.f = self.characteristic.thrust(self.n)
        self.tau = self.B @ self.f
        return self.tau
