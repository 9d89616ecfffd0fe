"""Speed-gradient adaptive tracking controller, eqs (19)-(31).

Per call it takes eta, nu, the reference eta_r, eta_r_dot, eta_r_ddot and the measured cable force F_c,
and returns the generalised thrust demand F_t of eq (24). Its state is U_1..U_16 (eq 24), adapted by
U_i_dot = -Gamma_i dQdot/dU_i (eqs 26-31). It uses no vehicle parameter (section 3.1: eqs 6-12 unknown).
The arithmetic of a step is two compiled kernels (fmus/common/jit.py): tracking (eqs 19, 20, 25 and the
fixed-gain part of eq 24) and adaptive_law (the adaptive part of eq 24, the laws 26-31 and the robustness
options); AdaptiveController keeps the state, the options and the checks.
"""
import math

import numpy as np

from ..common.jit import kernel
from .bias import bias_terms
from .gains import DEFAULT_GAMMAS, DEFAULT_K_P, DEFAULT_K_V, N_LAWS, gain_matrix, law_gains
from .regressors import CORIOLIS_PATTERNS, restoring_regressors
from .robust import FirstOrderFilter, SampleAge, dead_zone_weights, latency_schedule, predict_pose, sign_mask
from .tracking import check_attitude, tracking, tracking_arrays

DIAGONAL_LAWS = (13, 14)          # U_14 and U_15 (0-based): eqs (29)-(30) are diagonal

# The arrays of the laws, packed in one float64 array `laws` (a compiled call pays for every array it
# is given: 11 arrays in one save about 0.5 us a step); law_parts gives them back as views.
LAWS_SIZE = 3 * N_LAWS * 36 + N_LAWS + 3 * 6 + 12 + N_LAWS * 6 + 6 + 216


@kernel
def law_parts(laws):
    """(U (16, 6, 6), U_dot (16, 6, 6), U0 (16, 6, 6), norms (16,), b (6,), b_dot (6,), F_a (6,),
    regressors (2, 6), gamma (16, 6), bias_gamma (6,), pattern (6, 6, 6)) as views of a `laws` array."""
    return (laws[0:576].reshape((16, 6, 6)), laws[576:1152].reshape((16, 6, 6)),
            laws[1152:1728].reshape((16, 6, 6)), laws[1728:1744], laws[1744:1750], laws[1750:1756],
            laws[1756:1762], laws[1762:1774].reshape((2, 6)), laws[1774:1870].reshape((16, 6)),
            laws[1870:1876], laws[1876:2092].reshape((6, 6, 6)))


@kernel
def adaptive_law(laws, signed, rows, nu, eta, weights, h, decay, advance):
    """The adaptive part F_a of F_t in eq (24), the laws (26)-(31) and the bias law, and, if advance, one
    explicit Euler step of the laws over h, in place. The arrays are the views law_parts(laws) and
    d = rows[2], nu_tilde = rows[1] (tracking's rows).

    F_a,k = sum_i sum_l U_i[k, l] Phi_i[k, l] + F_bias,k with the regressor Phi of regressors.py
    (P_1..P_6 = pattern; F_b1, F_b2 into regressors (2, 6)) and F_bias of bias.py. U_i_dot[k, l] =
    -Gamma_i[k] nu_tilde_k Phi_i[k, l] w_k, as dQdot/dU_i[k, l] = nu_tilde_k Phi_i[k, l] (docs/controller.md),
    and b_dot = -Gamma_b dQdot/db w, with the dead-zone weights w (6,) of the rows (ones: no dead zone).
    Writes F_a (6,), U_dot (16, 6, 6) and b_dot (6,) at U and b. If advance, U_i and b then first decay
    towards U0 and 0 by the factor decay = exp(-sigma h) of the leakage (1.0: none), then take h times
    their rates; the entries where signed (16, 6, 6) is True are projected onto >= 0; U and b are
    overwritten with the result and norms (16,) with the Frobenius norms of the new U_1..U_16 (left as
    they are without advance).
    """
    U, U_dot, U0, norms, b, b_dot, F_a, regressors, gamma, bias_gamma, pattern = law_parts(laws)
    nu_tilde, d = rows[1], rows[2]
    restoring_regressors(eta, regressors)
    bias_terms(eta, b, nu_tilde, F_a, b_dot)             # F_bias into F_a, dQdot/db into b_dot
    if advance:                                          # the norms are those of the U_i: kept unless they move
        for i in range(N_LAWS):
            norms[i] = 0.0
    for k in range(6):
        for i in range(N_LAWS):
            row = -(gamma[i, k] * nu_tilde[k])
            for l in range(6):
                if i < 6:
                    phi = nu[i] * pattern[i, k, l] * nu[l]        # C_0i(nu_i) nu, eq (26)
                elif i == 6:
                    phi = nu[l]                                   # D_l nu, eq (27)
                elif i < 13:
                    phi = abs(nu[i - 7]) * nu[l]                  # D_0i(|nu_i|) nu, eq (28)
                elif i == 15:
                    phi = d[l]                                    # M d, eq (31)
                elif l != k:
                    phi = 0.0                                     # U_14, U_15 diagonal, eqs (29)-(30)
                else:
                    phi = regressors[i - 13, k]                   # F_b1, F_b2, eqs (29)-(30)
                value = U[i, k, l]
                F_a[k] += value * phi
                rate = row * phi * weights[k]
                U_dot[i, k, l] = rate
                if advance:
                    if decay != 1.0:
                        value = U0[i, k, l] + decay * (value - U0[i, k, l])
                    value += h * rate
                    if signed[i, k, l] and value < 0.0:
                        value = 0.0
                    U[i, k, l] = value
                    norms[i] += value * value
    for k in range(6):
        b_dot[k] = -bias_gamma[k] * b_dot[k] * weights[k]
        if advance:
            b[k] = b[k] * decay + h * b_dot[k]
    if advance:
        for i in range(N_LAWS):
            norms[i] = math.sqrt(norms[i])


class AdaptiveController:
    """F_t of eq (24) with the adaptive laws (26)-(31), integrated by explicit Euler over each step.

    K_p, K_v: scalar, (6,) diagonal or symmetric (6, 6) >= 0 (eqs 20, 24). gammas: Gamma_1..16, one
    scalar or 16 items (scalar, (6,) or diagonal (6, 6)), >= 0. U0: (16, 6, 6) initial U_i, zero by default;
    U0[13] and U0[14] must be diagonal. coriolis_pattern: "entries" (C_0i patterns of C_b + C_a, default)
    or "eq26" (the pattern printed in eq 26).

    Robustness options (robust.py, bias.py, docs/robustness.md), all off by default, where the
    controller is exactly the paper's: latency (s, scalar or (6,) per DOF of eta) the measurements are
    known to lag by: the pose is predicted over it and the gammas of each row are scheduled for it;
    transport_latency (s, scalar or (6,); None, the default: not used): the pose is predicted instead over
    this plus the age of each held sample, measured from the inputs (robust.SampleAge), the schedule
    staying that of `latency`;
    leakage sigma (1/s); dead_zone (scalar or (6,): m/s on the force rows, rad/s on the moment rows),
    applied to nu_tilde low-passed at dead_zone_bandwidth (rad/s; 0: nu_tilde itself);
    filter_bandwidth (rad/s) of the adaptive part of F_t; bias_gammas Gamma_b (scalar or (6,)) of the
    bias law; projection (bool): the physically non-negative entries of U_7, U_8..U_13 and U_16 kept >= 0.
    supervisor: a supervisor.Supervisor that holds the laws and falls back to a fixed-gain law at the
    onset of instability (None, the default: none).
    """

    def __init__(self, K_p=DEFAULT_K_P, K_v=DEFAULT_K_V, gammas=DEFAULT_GAMMAS, U0=None,
                 coriolis_pattern="entries", latency=0.0, leakage=0.0, dead_zone=0.0, filter_bandwidth=0.0,
                 bias_gammas=0.0, projection=False, dead_zone_bandwidth=0.0, supervisor=None,
                 transport_latency=None):
        self.K_p = gain_matrix(K_p, "K_p")
        self.K_v = gain_matrix(K_v, "K_v")
        self._laws = np.zeros(LAWS_SIZE)                 # adaptive_law's arrays, all views of it
        (self._U, self._U_dot, self._U0, self._norms, self._bias, self._b_dot, self._F_a, self._regressors,
         self._gamma, self._bias_gamma, self._pattern) = law_parts(self._laws)
        self._gamma[:] = law_gains(gammas) * latency_schedule(latency)
        self.latency = np.broadcast_to(np.asarray(latency, dtype=float), (6,)).copy()
        if coriolis_pattern not in CORIOLIS_PATTERNS:
            raise ValueError(f"coriolis_pattern must be one of {sorted(CORIOLIS_PATTERNS)}, "
                             f"got {coriolis_pattern!r}")
        self._pattern[:] = CORIOLIS_PATTERNS[coriolis_pattern]
        for name, value in (("leakage", leakage), ("dead_zone", dead_zone)):
            if not (np.all(np.isfinite(value)) and np.all(np.asarray(value) >= 0.0)):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
        self.leakage = float(leakage)
        self.dead_zone = np.broadcast_to(np.asarray(dead_zone, dtype=float), (6,)).copy()
        self._error_filter = FirstOrderFilter(dead_zone_bandwidth) if dead_zone_bandwidth != 0.0 else None
        self._bias_gamma[:] = np.broadcast_to(np.asarray(bias_gammas, dtype=float), (6,))
        if not np.all(np.isfinite(self._bias_gamma)) or (self._bias_gamma < 0.0).any():
            raise ValueError(f"bias_gammas must be finite and >= 0, got {bias_gammas}")
        self._filter = FirstOrderFilter(filter_bandwidth) if filter_bandwidth != 0.0 else None
        self._signed = sign_mask() if projection else np.zeros((N_LAWS, 6, 6), dtype=bool)
        # the options are decided here, once: a step only branches on these
        self._ages = None if transport_latency is None else SampleAge(transport_latency)
        self._horizon = self.latency if self._ages is None else self._ages.horizon
        self._predict = bool(self.latency.any()) or self._ages is not None
        self._dead_zone = bool(self.dead_zone.any())
        self._rows, self._jac = tracking_arrays()        # tracking's outputs, updated in place at each call
        self.eta_tilde, self.nu_tilde, self.d, self._fixed = self._rows[:4]
        self._weights, self._ones = np.ones(6), np.ones(6)
        self.supervisor = supervisor             # a supervisor.Supervisor, or None: the paper's controller
        self.reset(U0)

    def reset(self, U0=None):
        """Set U_1..U_16 to U0 (16, 6, 6), or to zero ("no information is available", section 4), and
        forget the samples' ages."""
        U = np.zeros((N_LAWS, 6, 6)) if U0 is None else np.array(U0, dtype=float)
        if U.shape != (N_LAWS, 6, 6):
            raise ValueError(f"U0 must have shape ({N_LAWS}, 6, 6), got {U.shape}")
        for i in DIAGONAL_LAWS:
            if np.count_nonzero(U[i] - np.diag(np.diag(U[i]))):
                raise ValueError(f"U0[{i}] (U_{i + 1}) must be diagonal, as its law (eq {i + 16}) is")
        self._U[:] = U                                  # U and bias are advanced in place by adaptive_law
        self._U0[:] = U
        self._bias[:] = 0.0
        self._U_dot[:] = 0.0
        self._b_dot[:] = 0.0
        self._norms[:] = np.sqrt(np.einsum("ikl,ikl->i", U, U))
        self._rows[:] = 0.0
        if self._ages is not None:
            self._ages.reset()

    @property
    def bias(self):
        """b (6,) of the bias law (bias.py), advanced in place by each step."""
        return self._bias

    @bias.setter
    def bias(self, value):
        self._bias[:] = value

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
        """Frobenius norms of U_1..U_16, shape (16,): an array that every step updates in place."""
        return self._norms

    def output(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """F_t of eq (24) from the current U_i, without advancing them (also sets the diagnostics)."""
        adaptive = self._terms(None, eta, nu, eta_r, eta_r_dot, eta_r_ddot)
        if self._filter is not None:
            adaptive = self._filter.value(adaptive)
        F_t = adaptive - self._fixed
        return F_t if F_c is None else F_t - F_c

    def _terms(self, h, eta, nu, eta_r, eta_r_dot, eta_r_ddot):
        """Evaluate eq (24) at the inputs: returns sum_i U_i Phi_i + F_bias (an array updated in place)
        and leaves K_v nu_tilde + J^T eta_tilde in self._fixed; with a step h (None: the output only) the
        U_i and b are advanced over h. The laws' rates U_dot and b_dot are kept for adaptation_rates and
        bias_rates."""
        eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
        if self._predict:
            eta = predict_pose(eta, nu, self._horizon)
        self._pose = eta
        check_attitude(eta)
        tracking(eta, nu, np.asarray(eta_r, dtype=float), np.asarray(eta_r_dot, dtype=float),
                 np.asarray(eta_r_ddot, dtype=float), self.K_p, self.K_v, self._rows, self._jac)
        weights, decay = self._ones, 1.0
        if h is not None:
            if self._dead_zone:            # on nu_tilde, or on its low-pass (noise averaged out) if asked
                error = self.nu_tilde if self._error_filter is None else self._error_filter.apply(h, self.nu_tilde)
                weights = self._weights
                dead_zone_weights(error, self.dead_zone, weights)
            decay = math.exp(-self.leakage * h)   # sigma-modification, its decay integrated exactly over h
        adaptive_law(self._laws, self._signed, self._rows, nu, eta, weights, 0.0 if h is None else h, decay,
                     h is not None)
        return self._F_a

    def adaptation_rates(self, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """U_i_dot = -Gamma_i dQdot/dU_i, eqs (26)-(31), shape (16, 6, 6), at the given inputs."""
        self.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        return self._U_dot.copy()

    def bias_rates(self):
        """b_dot = -Gamma_b dQdot/db of the bias law (bias.py) at the last inputs (with the dead-zone
        weights if these were a step's)."""
        return self._b_dot.copy()

    def step(self, h, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c=None):
        """Return F_t at the start of the step, then advance the U_i over h (inputs held, explicit Euler).
        With a supervisor (supervisor.py), the U_i advance only while it is ADAPTING, and F_t is the one
        it gives (blended towards its fallback law in its later stages)."""
        supervisor = self.supervisor
        if self._ages is not None:
            self._ages.update(h, eta)            # self._horizon is its array, updated in place
        adaptive = self._terms(h if supervisor is None or supervisor.adapting else None,
                               eta, nu, eta_r, eta_r_dot, eta_r_ddot)
        if self._filter is not None:
            adaptive = self._filter.apply(h, adaptive)
        F_t = adaptive - self._fixed
        if supervisor is not None:
            F_t = supervisor.apply(h, F_t, self)
        return F_t if F_c is None else F_t - F_c
