"""Speed-gradient adaptive tracking controller, eqs (19)-(31).

Per call it takes eta, nu, the reference eta_r, eta_r_dot, eta_r_ddot and the measured cable force F_c,
and returns the generalised thrust demand F_t of eq (24). Its state is U_1..U_16 (eq 24), adapted by
U_i_dot = -Gamma_i dQdot/dU_i (eqs 26-31). It uses no vehicle parameter (section 3.1: eqs 6-12 unknown).
"""
import numpy as np

from .bias import bias_force, bias_gradient
from .gains import DEFAULT_GAMMAS, DEFAULT_K_P, DEFAULT_K_V, N_LAWS, gain_matrix, law_gains
from .regressors import Regressor
from .robust import FirstOrderFilter, dead_zone_weights, latency_schedule, predict_pose, sign_mask
from .tracking import d_vector, tracking_errors

DIAGONAL_LAWS = (13, 14)          # U_14 and U_15 (0-based): eqs (29)-(30) are diagonal


class AdaptiveController:
    """F_t of eq (24) with the adaptive laws (26)-(31), integrated by explicit Euler over each step.

    K_p, K_v: scalar, (6,) diagonal or symmetric (6, 6) >= 0 (eqs 20, 24). gammas: Gamma_1..16, one
    scalar or 16 items (scalar, (6,) or diagonal (6, 6)), >= 0. U0: (16, 6, 6) initial U_i, zero by default;
    U0[13] and U0[14] must be diagonal. coriolis_pattern: "entries" (C_0i patterns of C_b + C_a, default)
    or "eq26" (the pattern printed in eq 26).

    Robustness options (robust.py, bias.py, docs/robustness.md), all off by default, where the
    controller is exactly the paper's: latency (s, scalar or (6,) per DOF of eta) the measurements are
    known to lag by: the pose is predicted over it and the gammas of each row are scheduled for it;
    leakage sigma (1/s); dead_zone (scalar or (6,): m/s on the force rows, rad/s on the moment rows),
    applied to nu_tilde low-passed at dead_zone_bandwidth (rad/s; 0: nu_tilde itself);
    filter_bandwidth (rad/s) of the adaptive part of F_t; bias_gammas Gamma_b (scalar or (6,)) of the
    bias law; projection (bool): the physically non-negative entries of U_7, U_8..U_13 and U_16 kept >= 0.
    """

    def __init__(self, K_p=DEFAULT_K_P, K_v=DEFAULT_K_V, gammas=DEFAULT_GAMMAS, U0=None,
                 coriolis_pattern="entries", latency=0.0, leakage=0.0, dead_zone=0.0, filter_bandwidth=0.0,
                 bias_gammas=0.0, projection=False, dead_zone_bandwidth=0.0):
        self.K_p = gain_matrix(K_p, "K_p")
        self.K_v = gain_matrix(K_v, "K_v")
        self._K_p2 = self.K_p @ self.K_p
        self._gamma = law_gains(gammas) * latency_schedule(latency)
        self.latency = np.broadcast_to(np.asarray(latency, dtype=float), (6,)).copy()
        self._regressor = Regressor(coriolis_pattern)
        for name, value in (("leakage", leakage), ("dead_zone", dead_zone)):
            if not (np.all(np.isfinite(value)) and np.all(np.asarray(value) >= 0.0)):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        self.leakage = float(leakage)
        self.dead_zone = np.broadcast_to(np.asarray(dead_zone, dtype=float), (6,)).copy()
        self._error_filter = FirstOrderFilter(dead_zone_bandwidth) if dead_zone_bandwidth != 0.0 else None
        self._bias_gamma = np.broadcast_to(np.asarray(bias_gammas, dtype=float), (6,)).copy()
        if not np.all(np.isfinite(self._bias_gamma)) or (self._bias_gamma < 0.0).any():
            raise ValueError(f"bias_gammas must be finite and >= 0, got {bias_gammas}")
        self._filter = FirstOrderFilter(filter_bandwidth) if filter_bandwidth != 0.0 else None
        self._signed = sign_mask() if projection else None
        self._plain = not (self.leakage or self.dead_zone.any() or self._filter or self._bias_gamma.any() or projection)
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
        self._U0 = U.copy()
        self.bias = np.zeros(6)
        self._phi = None
        self._eta = None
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
        adaptive, damping, stiffness = self._terms(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
        if self._filter is not None:
            adaptive = self._filter.value(adaptive)
        F_t = adaptive - damping - stiffness
        return F_t if F_c is None else F_t - F_c

    def _terms(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot):
        """The parts of eq (24): sum_i U_i Phi_i (+ F_bias), K_v nu_tilde and J^T eta_tilde."""
        eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
        if self.latency.any():
            eta = predict_pose(eta, nu, self.latency)
        eta_r_dot = np.asarray(eta_r_dot, dtype=float)
        et, nt, Jm, Ji = tracking_errors(eta, nu, np.asarray(eta_r, dtype=float), eta_r_dot, self.K_p)
        d = d_vector(eta, nu, eta_r_dot, np.asarray(eta_r_ddot, dtype=float), et, nt, Jm, Ji,
                     self.K_p, self._K_p2)
        self._phi = self._regressor(nu, eta, d)
        self._eta = eta
        self.eta_tilde, self.nu_tilde, self.d = et, nt, d
        adaptive = np.einsum("ikl,ikl->k", self._U, self._phi)
        if self._bias_gamma.any():
            adaptive = adaptive + bias_force(eta, self.bias)
        return adaptive, self.K_v @ nt, Jm.T @ et

    def adaptation_rates(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """U_i_dot = -Gamma_i dQdot/dU_i, eqs (26)-(31), shape (16, 6, 6), at the given inputs."""
        self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        return self._rates()

    def _rates(self):
        """dQdot/dU_i[k, l] = nu_tilde_k Phi_i[k, l] (docs/controller.md), times -Gamma_i row-wise."""
        return -(self._gamma * self.nu_tilde)[:, :, None] * self._phi

    def bias_rates(self):
        """b_dot = -Gamma_b dQdot/db of the bias law (bias.py) at the last inputs."""
        return -self._bias_gamma * bias_gradient(self._eta, self.nu_tilde)

    def step(self, h, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """Return F_t at the start of the step, then advance the U_i over h (inputs held, explicit Euler)."""
        if self._plain:
            F_t = self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
            self._U += h * self._rates()
            return F_t
        adaptive, damping, stiffness = self._terms(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
        if self._filter is not None:
            adaptive = self._filter.apply(h, adaptive)
        F_t = adaptive - damping - stiffness
        if F_c is not None:
            F_t = F_t - F_c
        weights = 1.0
        if self.dead_zone.any():           # on nu_tilde, or on its low-pass (noise averaged out) if asked
            error = self.nu_tilde if self._error_filter is None else self._error_filter.apply(h, self.nu_tilde)
            weights = dead_zone_weights(error, self.dead_zone)[:, None]
        rates, bias_rates = self._rates() * weights, self.bias_rates() * np.ravel(weights)
        if self.leakage:                   # sigma-modification, its decay integrated exactly over h
            decay = np.exp(-self.leakage * h)
            self._U = self._U0 + decay * (self._U - self._U0)
            self.bias *= decay
        self._U += h * rates
        if self._signed is not None:       # projection onto the physically signed set (robust.sign_mask)
            np.maximum(self._U, 0.0, out=self._U, where=self._signed)
        self.bias += h * bias_rates
        return F_t
