"""Fixed-gain baseline with the adaptive controller's interface (docs/controller.md, "PID baseline").

    F_t = -K_v nu_tilde - J^T eta_tilde - K_i J^T xi - F_c,    xi_dot = eta_tilde, |xi_k| <= limit_k

with eta_tilde, nu_tilde of eqs (19)-(20) (the same K_p), i.e. eq (24) with every U_i = 0 plus an
integral of the earth-fixed position error, clamped component-wise against wind-up.
"""
import numpy as np

from .gains import DEFAULT_INTEGRAL_LIMIT, DEFAULT_K_I, DEFAULT_K_P, DEFAULT_K_V, gain_matrix, integral_bounds
from .tracking import check_attitude, tracking, tracking_arrays


class PIDController:
    """PD on (eta_tilde, nu_tilde) plus a clamped integral of eta_tilde, integrated by explicit Euler.

    K_p, K_v, K_i: scalar, (6,) diagonal or symmetric (6, 6) >= 0. integral_limit: scalar or (6,) bound
    on each component of xi (m s, rad s), np.inf for none.
    """

    def __init__(self, K_p=DEFAULT_K_P, K_v=DEFAULT_K_V, K_i=DEFAULT_K_I, integral_limit=DEFAULT_INTEGRAL_LIMIT):
        self.K_p = gain_matrix(K_p, "K_p")
        self.K_v = gain_matrix(K_v, "K_v")
        self.K_i = gain_matrix(K_i, "K_i")
        self.integral_limit = integral_bounds(integral_limit)
        self._zero = np.zeros(6)
        self._rows, self._jac = tracking_arrays()        # tracking's outputs, updated in place at each call
        self.eta_tilde, self.nu_tilde = self._rows[0], self._rows[1]
        self.reset()

    def reset(self):
        """Zero the integral state xi."""
        self.integral = np.zeros(6)
        self._rows[:] = 0.0

    def output(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot=None, F_c=None):
        """F_t from the current integral, without advancing it; eta_r_ddot is accepted and unused."""
        eta = np.asarray(eta, dtype=float)
        check_attitude(eta)
        tracking(eta, np.asarray(nu, dtype=float), np.asarray(eta_r, dtype=float),
                 np.asarray(eta_r_dot, dtype=float), self._zero, self.K_p, self.K_v, self._rows, self._jac)
        F_t = -self._rows[3] - self._jac[0].T @ (self.K_i @ self.integral)
        return F_t if F_c is None else F_t - F_c

    def step(self, h, eta, nu, eta_r, eta_r_dot, eta_r_ddot=None, F_c=None):
        """Return F_t at the start of the step, then integrate xi over h and clamp it."""
        F_t = self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        np.clip(self.integral + h * self.eta_tilde, -self.integral_limit, self.integral_limit, out=self.integral)
        return F_t
