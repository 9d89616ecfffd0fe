"""Bank of thrusters: n_ref -> saturation -> driver (33)-(34), its true rpm held inside the limits -> n
-> f = C(n) (16) -> tau = B f (13).

The step is one `@kernel` (fmus/common/jit.py), bank_step; ThrusterBank keeps the state.
"""
import numpy as np

from ..common.jit import kernel
from ..common.thruster_bank import driver_step_limited, load_thruster_data, thrust_of


@kernel
def bank_step(h, n_ref, n_min, n_max, Phi, Gamma, rate_x, rate_r, k_fwd, k_rev, B, state, out, tau,
              time_saturated):
    """Eqs (33)-(34), (16), (13) over a step h with n_ref held, written into out = [n, f, sat] (3, n),
    tau (6,), time_saturated and the drivers' state (n, order): sat = 1 where n_ref is at or beyond
    [n_min, n_max] (and h is added to its time), the drivers hold n_ref clipped to it, their true rpm
    n = c^T x = x_1 is held inside [n_min, n_max] (driver_step_limited, with rate_x = c^T A, rate_r = c^T b),
    f = C(n), tau = B f."""
    n, f, sat = out[0], out[1], out[2]
    for i in range(n_ref.shape[0]):
        saturated = n_ref[i] >= n_max or n_ref[i] <= n_min
        sat[i] = 1.0 if saturated else 0.0
        if saturated:
            time_saturated[i] += h
        n[i] = n_min if n_ref[i] < n_min else (n_max if n_ref[i] > n_max else n_ref[i])   # held
    driver_step_limited(state, Phi, Gamma, n, n_min, n_max, rate_x, rate_r)
    for i in range(n.shape[0]):
        n[i] = state[i, 0]
        f[i] = thrust_of(n[i], k_fwd, k_rev)
    for r in range(tau.shape[0]):
        acc = 0.0
        for i in range(f.shape[0]):
            acc += B[r, i] * f[i]
        tau[r] = acc


class ThrusterBank:
    """8 identical drivers integrated exactly over each step with n_ref held (zero-order hold).

    data: ThrusterData (default: the bundled yaml); order: driver order 1 or 2 (default: data.default_order).
    The reference is clipped to [-max_rpm_rev, max_rpm_fwd] and so is the true rpm at the end of every
    step (the driver state is clamped there, its outward rate zeroed: docs/thrusters.md).
    After step(h, n_ref): n (rpm), f (N), tau (6,) at the end of the step; sat (1.0 per thruster whose
    n_ref was at or beyond a limit during this step, else 0.0; `saturated` as booleans) and
    time_saturated (s, cumulative per thruster). The arrays are updated in place, as views of one array
    `y` = [n, f, sat, tau, time_saturated] (the slave's outputs, gathered in one read).
    """

    def __init__(self, data=None, order=None):
        data = load_thruster_data() if data is None else data
        self.B = np.ascontiguousarray(data.B)
        self.characteristic = data.characteristic
        self.driver = data.driver(order)
        self.n_min, self.n_max = -data.max_rpm_rev, data.max_rpm_fwd
        count = self.B.shape[1]
        self.state = np.zeros((count, self.driver.order))
        self.y = np.zeros(4 * count + 6)
        self._out = self.y[:3 * count].reshape(3, count)
        self.n, self.f, self.sat = self._out           # views
        self.tau = self.y[3 * count:3 * count + 6]
        self.time_saturated = self.y[3 * count + 6:]

    @property
    def saturated(self):
        """Per thruster: n_ref was at or beyond a limit during the last step."""
        return self.sat > 0.0

    def step(self, h, n_ref):
        """Advance by h with n_ref (rpm) held, clipped to [-max_rpm_rev, max_rpm_fwd]; return tau.
        The true rpm n ends the step inside the same limits."""
        Phi, Gamma = self.driver.discretise(h)
        bank_step(float(h), np.asarray(n_ref, dtype=float), self.n_min, self.n_max, Phi, Gamma,
                  self.driver.rate_x, self.driver.rate_r, self.characteristic.k_fwd, self.characteristic.k_rev,
                  self.B, self.state, self._out, self.tau, self.time_saturated)
        return self.tau
