"""Robustness options of the adaptive controller (docs/robustness.md); each is off at its default.

The paper's laws (26)-(31) assume the controller sees the vehicle's state at once. With a measurement
latency tau the loop of a law whose regressor is nearly constant (U_14, U_15: cos(theta) cos(phi) ~ 1)
behaves like an integral stiffness Gamma on a mass or inertia M_k, an oscillator of frequency
omega_k = sqrt(Gamma_k / M_k) that loses its phase margin when omega_k tau approaches 1. The options:

- latency compensation: the pose is predicted over the configured latency with eq (2),
  eta_p = eta + tau J(eta) nu, and the adaptation gains are scheduled so that omega_k tau stays
  where the default gains have it at the latency they tolerate: Gamma_k(tau) = Gamma_k min(1, (tau_k / tau)^2);
- sigma-modification (leakage): U_dot = -Gamma dQdot/dU - sigma (U - U_0), which bounds the U_i under
  persistent noise (Ioannou and Sun, Robust Adaptive Control, 1996, ch. 8);
- the age of each held sample (SampleAge): with a sensor held between fixes the lag is the link's
  transport latency plus a sawtooth; predicting over that, instead of its mean, removes the staircase and
  follows a sensor suite whose rates differ from the one designed for;
- a dead zone: row k adapts with the weight max(0, 1 - delta / |e_k|), e = nu_tilde or its low-pass, so
  that errors at the noise level do not drive the laws (Ioannou and Sun, ch. 8);
- projection onto the sign of the physical parameters (Ioannou and Sun, ch. 8): the diagonals of
  U_7 (D_l), U_16 (M) and the diagonal quadratic damping D_q,k[k, k] are kept >= 0;
- a low-pass filter of the adaptive part of F_t, as L1 adaptive control filters its adaptive input
  (Hovakimyan and Cao, L1 Adaptive Control Theory, 2010, sec. 2.1): F_a,f_dot = omega_f (F_a - F_a,f).
"""
import math

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import eta_dot

# tau_k of the schedule, force rows 1-3 and moment rows 4-6, calibrated on the 1 kg mission with the
# bluerov2 sensors (the sweeps of docs/robustness.md): the force rows keep 0.36 of their gains at 100 ms
# of position latency, the moment rows 0.073 at 50 ms of attitude latency, where the mission keeps a
# delay margin of 30 ms over the design; the default gains hold at zero latency (Gauss-Seidel).
LATENCY_TOLERATED = np.array([0.06, 0.06, 0.06, 0.0135, 0.0135, 0.0135])   # s


def latency_schedule(latency):
    """Row factors (6,) on the adaptation gains for a configured latency (scalar or per DOF, (6,)):
    min(1, (tau_k / latency_k)^2), 1 where latency_k is 0."""
    latency = np.broadcast_to(np.asarray(latency, dtype=float), (6,))
    if not np.all(np.isfinite(latency)) or (latency < 0.0).any():
        raise ValueError(f"latency must be finite and >= 0 s, got {latency}")
    with np.errstate(divide="ignore"):
        return np.where(latency > 0.0, np.minimum(1.0, (LATENCY_TOLERATED / latency) ** 2), 1.0)


def predict_pose(eta, nu, horizon):
    """eta advanced by eq (2) to first order, eta + horizon J(eta) nu (horizon scalar or (6,) per DOF, s)."""
    return eta + horizon * eta_dot(eta, nu)


class SampleAge:
    """The age of each DOF's held input sample, from the inputs alone: a sample is new when eta_k differs from
    the previous step's (bit for bit; a held sample repeats exactly), its age then grows by one step per
    step. The sample period T_k is the shortest interval between changes seen; past it (a new sample that
    happened to repeat the value, e.g. a quantised depth at rest) the age wraps modulo T_k.

        horizon_k = transport_k + age_k h          (the prediction horizon of predict_pose, s)

    Ages and periods are counted in whole steps (common/clock.py): a float sum of steps against a float
    period wraps a step early or late with the host's rounding (OMSimulator's 10 ms steps sum to
    0.09999999999999787 s against a period of 0.10000000000000006 s: an age of 0.1 s instead of 0).
    h is the unit's fixed step.
    """

    def __init__(self, transport):
        transport = np.broadcast_to(np.asarray(transport, dtype=float), (6,)).copy()
        if not np.all(np.isfinite(transport)) or (transport < 0.0).any():
            raise ValueError(f"transport_latency must be finite and >= 0 s, got {transport}")
        self.transport = transport
        self.horizon = transport.copy()
        self.reset()

    def reset(self):
        """Forget every sample seen (the horizons back to the transport latency)."""
        self.horizon[:] = self.transport
        self._last = None
        self._since = np.zeros(6, dtype=np.int64)      # steps since the last change
        self._period = np.zeros(6, dtype=np.int64)     # steps, the shortest interval between changes (0: none yet)

    def update(self, h, eta):
        """Advance by one communication step of h whose input is eta (6,); returns the horizons (6,)."""
        if self._last is None:
            self._last = np.array(eta, dtype=float)
            return self.horizon
        since = self._since + 1
        changed = eta != self._last
        shorter = changed & ((self._period == 0) | (since < self._period))
        self._period = np.where(shorter, since, self._period)
        self._since = np.where(changed, 0, since)
        self._last[:] = eta
        age = np.where(self._period > 0, self._since % np.maximum(self._period, 1), self._since)
        np.add(self.transport, age * h, out=self.horizon)
        return self.horizon


def sign_mask():
    """(16, 6, 6) mask of the U_i entries whose physical counterpart is >= 0: the diagonals of D_l (U_7)
    and M (U_16), and the diagonal quadratic damping D_q,k[k, k] (entry (k, k) of U_{7+k}, eq 11)."""
    mask = np.zeros((16, 6, 6), dtype=bool)
    k = np.arange(6)
    mask[6, k, k] = True
    mask[7 + k, k, k] = True
    mask[15, k, k] = True
    return mask


@kernel
def dead_zone_weights(nu_tilde, width, out):
    """Per-row adaptation weights max(0, 1 - width_k / |nu_tilde_k|) into out (6,) (1 where width_k is 0
    and nu_tilde_k is not); width (6,)."""
    for k in range(6):
        magnitude = abs(nu_tilde[k])
        out[k] = 1.0 - width[k] / magnitude if magnitude > width[k] else 0.0


class FirstOrderFilter:
    """y_dot = omega (x - y), integrated exactly over a step with x held; starts at its first input."""

    def __init__(self, bandwidth):
        if bandwidth < 0.0 or not math.isfinite(bandwidth):
            raise ValueError(f"filter_bandwidth must be finite and >= 0 rad/s (0: no filter), got {bandwidth}")
        self.bandwidth = float(bandwidth)
        self.y = None

    def value(self, x):
        """The output without advancing the state (the input itself before the first step)."""
        return x.copy() if self.y is None else self.y.copy()

    def apply(self, h, x):
        """y_k = y_{k-1} + (1 - exp(-omega h)) (x_k - y_{k-1}), the sampled filter; returns y_k."""
        self.y = x.copy() if self.y is None else self.y + (1.0 - math.exp(-self.bandwidth * h)) * (x - self.y)
        return self.y
