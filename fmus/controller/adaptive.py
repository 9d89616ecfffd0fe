"""Speed-gradient adaptive tracking controller, eqs (19)-(31).

Per call it takes eta, nu, the reference eta_r, eta_r_dot, eta_r_ddot and the measured cable force F_c,
and returns the generalised thrust demand F_t of eq (24). Its state is U_1..U_16 (eq 24), adapted by
U_i_dot = -Gamma_i dQdot/dU_i (eqs 26-31). It uses no vehicle parameter (NOTES, "Adaptive controller").
"""
import numpy as np

from .gains import DEFAULT_GAMMAS, DEFAULT_K_P, DEFAULT_K_V, N_LAWS, gain_matrix, law_gains
from .regressors import Regressor
from .tracking import d_vector, tracking_errors

DIAGONAL_LAWS = (13, 14)          # U_14 and U_15 (0-based): eqs (29)-(30) are diagonal


class AdaptiveController:
    """F_t of eq (24) with the adaptive laws (26)-(31), integrated by explicit Euler over each step.

    K_p, K_v: scalar, (6,) diagonal or symmetric (6, 6) >= 0 (eqs 20, 24). gammas: Gamma_1..16, one
    scalar or 16 items (scalar, (6,) or diagonal (6, 6)), >= 0. U0: (16, 6, 6) initial U_i, zero by default;
    U0[13] and U0[14] must be diagonal. coriolis_pattern: "entries" (C_0i patterns of C_b + C_a, default)
    or "eq26" (the pattern printed in eq 26).
    """

    def __init__(self, K_p=DEFAULT_K_P, K_v=DEFAULT_K_V, gammas=DEFAULT_GAMMAS, U0=None,
                 coriolis_pattern="entries"):
        self.K_p = gain_matrix(K_p, "K_p")
        self.K_v = gain_matrix(K_v, "K_v")
        self._K_p2 = self.K_p @ self.K_p
        self._gamma = law_gains(gammas)
        self._regressor = Regressor(coriolis_pattern)
        self.reset(U0)

    def reset(self, U0=None):
        """Set U_1..U_16 to U0 (16, 6, 6), or to zero ("no information is available", section 4)."""
        U = np.zeros((N_LAWS, 6, 6)) if U0 is None else np.array(U0, dtype=float)
        if U.shape != (N_LAWS, 6, 6):
            raise ValueError(f"U0 must have shape ({N_LAWS}, 6, 6), got {U.shape}")
        for i in DIAGONAL_LAWS:
            if np.count_nonzero(U[i] - np.diag(np.diag(U[i]))):
                raise ValueError(f"U0[{i}] (U_{i + 1}) must be diagonal, as its law (eq {i + 16}) is")
        self._U = U
        self._phi = None
        self.eta_tilde = np.zeros(6)
        self.nu_tilde = np.zeros(6)
        self.d = np.zeros(6)

    @property
    def U(self):
        """A copy of U_1..U_16, shape (16, 6, 6) (U[i] is U_{i+1})."""
        return self._U.copy()

    @property
    def u16_11(self):
        """Element (1, 1) of U_16, the surge inertia estimate plotted in figure 6."""
        return float(self._U[15, 0, 0])

    @property
    def u_norms(self):
        """Frobenius norms of U_1..U_16, shape (16,)."""
        return np.sqrt(np.einsum("ikl,ikl->i", self._U, self._U))

    def output(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """F_t of eq (24) from the current U_i, without advancing them (also sets the diagnostics)."""
        eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
        eta_r_dot = np.asarray(eta_r_dot, dtype=float)
        et, nt, Jm, Ji = tracking_errors(eta, nu, np.asarray(eta_r, dtype=float), eta_r_dot, self.K_p)
        d = d_vector(eta, nu, eta_r_dot, np.asarray(eta_r_ddot, dtype=float), et, nt, Jm, Ji,
                     self.K_p, self._K_p2)
        self._phi = self._regressor(nu, eta, d)
        self.eta_tilde, self.nu_tilde, self.d = et, nt, d
        F_t = np.einsum("ikl,ikl->k", self._U, self._phi) - self.K_v @ nt - Jm.T @ et
        return F_t if F_c is None else F_t - F_c

    def adaptation_rates(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """U_i_dot = -Gamma_i dQdot/dU_i, eqs (26)-(31), shape (16, 6, 6), at the given inputs."""
        self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        return self._rates()

    def _rates(self):
        """dQdot/dU_i[k, l] = nu_tilde_k Phi_i[k, l] (docs/controller.md), times -Gamma_i row-wise."""
        return -(self._gamma * self.nu_tilde)[:, :, None] * self._phi

    def step(self, h, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """Return F_t at the start of the step, then advance the U_i over h (inputs held, explicit Euler)."""
        F_t = self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        self._U += h * self._rates()
        return F_t
