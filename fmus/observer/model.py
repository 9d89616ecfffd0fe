"""State/disturbance observer of section 3.3 (eqs 32-41), realised on the exact zero-order-hold driver model.

Per thruster and macro step h, with the demand tau_d held over the step (derivation in docs/observer.md):
  f_ideal = B^+ tau_d (36),  n_ideal = C^-1(f_ideal) (37),
  n_r_hat = k_nhat (n_ideal - c^T Phi x_hat) + k_n_s (n_ideal - c^T x_hat)   (38) on the sampled model,
  n_ref = n_r_hat clipped to the rpm limits,  f_r = C(n_ref) (32),
  x_hat <- Phi x_hat + Gamma n_ref   (35) with k_x = 0: x_hat replicates the drivers, saturation included.
Gains (40) for the sampled model: k_nhat = 1/(c^T Gamma), k_n_s = -mu k_nhat, mu = exp(-k_n h / T_d).
The step is one `@kernel` (fmus/common/jit.py), observer_step; ThrusterObserver keeps the state and designs.
"""
from typing import NamedTuple

import numpy as np

from ..common.jit import kernel
from ..common.thruster_bank import driver_step_limited, load_thruster_data, right_pseudo_inverse, rpm_of, \
    thrust_of

RECOMMENDED_MACRO_STEP = 0.01   # s; justified in docs/observer.md
DEFAULT_K_N = 6.0               # output error of (39) decays as exp(-k_n t / T_d)


class ObserverDesignError(ValueError):
    """The error matrix of eq (39) is not stable for the chosen gains."""


class ObserverDesign(NamedTuple):
    """Gains (40) and error matrix (39) of the observer for one step size h."""

    Phi: np.ndarray
    Gamma: np.ndarray
    mu: float                # assigned eigenvalue of (39): the factor on the rpm error per step
    k_nhat: float            # 1 / (c^T Gamma), eq (40) with b_{n-1} -> c^T Gamma
    k_n_s: float             # sampled k_n of (38)
    k_xhat: np.ndarray       # (38): n_r_tilde = k_xhat x_tilde, k_xhat = -(k_n_s c^T + k_nhat c^T Phi)
    error_matrix: np.ndarray # (39) with k_x = 0: Phi + Gamma k_xhat
    eigenvalues: np.ndarray


@kernel
def observer_step(tau_d, B_pinv, k_fwd, k_rev, n_min, n_max, gain, k_xhat, Phi, Gamma, rate_x, rate_r, x_hat,
                  out):
    """One step of eqs (36), (37), (38), (32) and (35), written into out = [f_ideal, n_ideal, n_ref, f_r]
    (4, n) and x_hat (n, order): n_r_hat = gain n_ideal + x_hat k_xhat with gain = k_nhat + k_n_s (38),
    n_ref = n_r_hat clipped to [n_min, n_max], f_r = C(n_ref) (32), x_hat <- Phi x_hat + Gamma n_ref (35)
    with the drivers' own clamp of the true rpm at the limits (driver_step_limited), so that the replica
    stays the drivers' state also when they are pushed against a limit."""
    f_ideal, n_ideal, n_ref, f_r = out[0], out[1], out[2], out[3]
    for i in range(f_ideal.shape[0]):
        acc = 0.0
        for j in range(tau_d.shape[0]):
            acc += B_pinv[i, j] * tau_d[j]
        f_ideal[i] = acc
        n_ideal[i] = rpm_of(acc, k_fwd, k_rev)
        n_r_hat = 0.0
        for j in range(k_xhat.shape[0]):
            n_r_hat += x_hat[i, j] * k_xhat[j]
        n_r_hat += gain * n_ideal[i]
        n_ref[i] = n_min if n_r_hat < n_min else (n_max if n_r_hat > n_max else n_r_hat)
        f_r[i] = thrust_of(n_ref[i], k_fwd, k_rev)
    driver_step_limited(x_hat, Phi, Gamma, n_ref, n_min, n_max, rate_x, rate_r)


class ThrusterObserver:
    """Inverse driver dynamics: tau_d (6,) -> n_ref (8,) rpm so that the true rpm follows n_ideal (37).

    data: ThrusterData (default: the bundled yaml), from which the observer takes B, C, the rpm limits and
    its own driver MODEL of the given order (default data.default_order); it never reads the thrusters.
    k_n: design gain, the rpm error decays as exp(-k_n t / T_d), T_d the model's mean delay (k_n > 0;
    inf gives a dead-beat observer). h: the macro step designed and checked at construction; step() with
    another h designs (and checks) again.
    """

    def __init__(self, data=None, order=None, k_n=DEFAULT_K_N, h=RECOMMENDED_MACRO_STEP):
        data = load_thruster_data() if data is None else data
        self.B_pinv = np.ascontiguousarray(right_pseudo_inverse(data.B))
        self.characteristic = data.characteristic
        self.driver = data.driver(order)
        self.n_min, self.n_max = -data.max_rpm_rev, data.max_rpm_fwd
        self.k_n = float(k_n)
        self._designs = {}
        self.design(h)
        count = self.B_pinv.shape[0]
        self.x_hat = np.zeros((count, self.driver.order))
        self._out = np.zeros((4, count))
        self.f_ideal, self.n_ideal, self.n_ref, self.f_r = self._out   # views, updated in place

    @property
    def saturated(self):
        """Per thruster: n_r_hat was at or beyond an rpm limit in the last step (n_ref clipped to it)."""
        return (self.n_ref >= self.n_max) | (self.n_ref <= self.n_min)

    def design(self, h):
        """Gains (40) and error matrix (39) for step h; raise ObserverDesignError unless (39) is stable."""
        h = float(h)
        if h in self._designs:
            return self._designs[h]
        Phi, Gamma = self.driver.discretise(h)
        c = self.driver.c
        beta = float(c @ Gamma)
        mu = float(np.exp(-self.k_n * h / self.driver.mean_delay))
        k_nhat = 1.0 / beta
        k_n_s = -mu * k_nhat
        k_xhat = -(k_n_s * c + k_nhat * (c @ Phi))
        M = Phi + np.outer(Gamma, k_xhat)
        eig = np.linalg.eigvals(M)
        if not np.all(np.abs(eig) < 1.0):
            with np.errstate(divide="ignore"):
                rates = np.log(eig.astype(complex)) / h
            raise ObserverDesignError(
                f"error matrix of eq (39) is not Hurwitz (sampled form: some |eigenvalue| >= 1) for "
                f"k_n={self.k_n:g} at h={h:g} s: gains k_nhat={k_nhat:.6g}, k_n(sampled)={k_n_s:.6g}, "
                f"k_xhat={np.array2string(k_xhat, precision=6)}, k_x=0; eigenvalues "
                f"{np.array2string(eig, precision=4)}, i.e. continuous-time rates "
                f"{np.array2string(rates, precision=4)} 1/s")
        if len(self._designs) >= 16:
            self._designs.clear()
        self._designs[h] = ObserverDesign(Phi, Gamma, mu, k_nhat, k_n_s, k_xhat, M, eig)
        return self._designs[h]

    def step(self, h, tau_d):
        """n_ref for the step [t, t + h] from tau_d held over it, for the drivers to hold over that step."""
        d = self.design(h)
        observer_step(np.asarray(tau_d, dtype=float), self.B_pinv, self.characteristic.k_fwd,
                      self.characteristic.k_rev, self.n_min, self.n_max, d.k_nhat + d.k_n_s, d.k_xhat,
                      d.Phi, d.Gamma, self.driver.rate_x, self.driver.rate_r, self.x_hat, self._out)
        return self.n_ref
