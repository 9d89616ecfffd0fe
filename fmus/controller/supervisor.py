"""A supervisor of the adaptive controller: precise inside its delay margin, bounded outside it
(docs/controller.md, section 10; docs/robustness.md). Off unless the controller is given one.

At every step it reads what the controller already has (h the step, k a DOF, b_k the error bound):

    growth       g = LP_wg( d/dt ln(1 + sum_i ||U_i||_F) ), from growth_arm_time on    limit: growth_limit (1/s)
    oscillation  o = max_k LP_we( BP(eta_tilde_k)^2 ) / b_k^2,  BP = LP_whi - LP_wlo   limit: oscillation_limit
    error        e = max_k |eta_tilde_k| / b_k                                     limit: 1
    demand       s = sum_k |F_t,k| / tau_max_k  (DOFs with tau_max_k > 0)          limit: 1

(LP_w: a first-order low-pass of bandwidth w, discretised exactly over h; BP the band of the loop's
crossover between w_lo and w_hi.) Stages, each change an output and a line of the run's summary:

    0 ADAPTING   the paper's controller, eq (24) with the laws (26)-(31)
    1 FROZEN     a detector fired: the U_i and the bias b are held (no law advances)
    2 FALLBACK   a detector still fires escalate_time after the freeze, or the error passes its bound:
                 F_t blends, over blend_time, from the frozen adaptive law to the fixed-gain law
                     F_fb = -K_v,fb nu_tilde - J^T eta_tilde - J^T K_i xi + F_ff,   xi_dot = eta_tilde (clamped)
                 the PID baseline's structure and gains (K_v,fb, K_i; the controller's K_p and errors)
                 with, as feed-forward F_ff, the frozen estimates that feed back no velocity:
                 U_14 F_b1 + U_15 F_b2 + F_bias; xi starts where -J^T K_i xi is the low-passed rest of
                 the adaptive law's output (bumpless transfer of the static loads it held);
                 a demand over its limit, in any other stage, enters FALLBACK in that very step with the
                 blend at trip_blend (the thrusters are about to saturate)
    3 RECOVERING quiet for dwell in FALLBACK: the fallback's integral action is handed to the bias b (bumpless),
                 and the blend runs back over recover_time (the U_i still held),
                 then ADAPTING; the quiet lost on the way (a detector above calm_fraction of its limit, or
                 the error or oscillation above recover_fraction) goes back to FALLBACK

FROZEN returns to ADAPTING once calm for freeze_dwell (a transient such as a pick-up, not an instability:
the growth detector is silenced by the freeze itself, so a long hold would only starve the laws).
Calm: every detector below calm_fraction of its limit.
Each fallback doubles the dwell before the next re-arm (up to 8 times), so that a loop beyond its margin
settles in the fallback instead of cycling through it.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from ..common.clock import whole_steps
from .bias import bias_terms
from .gains import DEFAULT_INTEGRAL_LIMIT, DEFAULT_K_I, DEFAULT_K_V, gain_matrix, integral_bounds

ADAPTING, FROZEN, FALLBACK, RECOVERING = range(4)
STAGES = ("adapting", "frozen", "fallback", "recovering")
CAUSES = ("", "growth", "oscillation", "error", "demand")     # index: the cause code of an output


@dataclass
class SupervisorConfig:
    """The supervisor's limits and times (SI units; docs/controller.md, section 10)."""
    error_bound: tuple = (0.1, 0.1, 0.1, 0.15, 0.15, 0.15)       # m on x y z, rad on phi theta psi
    # limits above the largest transient of a legitimate pick-up (3 kg in the realistic loop: growth 1.59
    # 1/s; the band energy of a 2.25 kg pick-up's step response: 0.05-0.15, 0.21 under Jacobi exchange),
    # docs/controller.md, section 10
    growth_limit: float = 2.0              # 1/s, of the low-passed log-growth of sum ||U_i||
    growth_bandwidth: float = 1.0          # rad/s
    # s: the growth detector is armed after this (the U_i start from zero, "no information", and grow
    # fast by design: in a 0.25 m/s beam current the log-growth passes 2 1/s at 0.46 s)
    growth_arm_time: float = 5.0
    oscillation_limit: float = 0.3         # of the band energy relative to the squared error bound
    band: tuple = (1.0, 20.0)              # rad/s: w_lo, w_hi of the band-pass
    energy_bandwidth: float = 2.0          # rad/s: the low-pass of the squared band signal
    tau_max: tuple = (0.0,) * 6            # N, N m: demand limits per DOF (0: not watched)
    escalate_time: float = 0.05            # s
    dwell: float = 30.0                    # s in FALLBACK before a re-arm (doubled at each fallback, up to 8 times)
    freeze_dwell: float = 2.0              # s calm in FROZEN before the laws advance again
    blend_time: float = 0.05               # s: to the fallback (an instability beyond the margin grows ~3/s)
    # the blend a demand over its limit starts at, in the step it trips: half the fixed-gain law at once, the
    # rest over blend_time (at once in full, the lost damping let a latency step's pitch swing to 19.9 deg
    # instead of 17.7; from 0, a thruster reached 98 % instead of 66 %: docs/controller.md, section 10)
    trip_blend: float = 0.5
    recover_time: float = 10.0             # s: back from it, watched (a loop beyond its margin shows early)
    calm_fraction: float = 0.5
    # the stricter calm of a re-arm, on the error and the oscillation (the demand of a moving vehicle is
    # 0.3 of its limit): to start recovering and to keep at it (a loop just past its margin drifts off
    # slowly as the blend runs back)
    recover_fraction: float = 0.25
    # the fallback's damping and integral gains (N s/m, N m s/rad; N/(m s), N m/(rad s)): the PID's on
    # x y z; on phi theta psi half the PID's damping, which keeps its phase at 200 ms of latency (the
    # PID's 5 N m s/rad pitches 25 deg at 120 ms), with the integral inside the Hurwitz bound
    # K_i < K_v (K_v K_p + 1) / I of section 8
    K_v: tuple = DEFAULT_K_V[:3] + (2.5, 2.5, 2.5)
    K_i: tuple = DEFAULT_K_I[:3] + (5.0, 5.0, 5.0)
    integral_limit: float = DEFAULT_INTEGRAL_LIMIT      # m s, rad s: its anti-windup clamp
    # rad/s: the low-pass of the adaptive law's output beyond the fallback's terms, whose value at the
    # fallback's start sets its integral (slow: the static loads, not the oscillation that tripped it)
    offset_bandwidth: float = 1.0

    def checked(self):
        """The configuration as arrays, after checking every value (ValueError naming the bad one)."""
        def positive(name, value, allow_zero=False):
            array = np.broadcast_to(np.asarray(value, dtype=float), np.shape(value) or ())
            if not np.all(np.isfinite(array)) or np.any(array < 0) or (not allow_zero and np.any(array == 0)):
                raise ValueError(f"supervisor {name} must be finite and {'>= 0' if allow_zero else '> 0'}, "
                                 f"got {value}")
            return array
        for name in ("growth_limit", "growth_bandwidth", "oscillation_limit", "energy_bandwidth", "blend_time",
                     "recover_time", "offset_bandwidth"):
            positive(name, getattr(self, name))
        for name in ("escalate_time", "dwell", "freeze_dwell", "growth_arm_time"):
            positive(name, getattr(self, name), allow_zero=True)
        positive("error_bound", self.error_bound)
        positive("tau_max", self.tau_max, allow_zero=True)
        low, high = positive("band", self.band)
        if not low < high:
            raise ValueError(f"supervisor band must be (w_lo, w_hi) with w_lo < w_hi, got {self.band}")
        if not 0.0 <= self.trip_blend <= 1.0:
            raise ValueError(f"supervisor trip_blend must be in [0, 1], got {self.trip_blend}")
        for name in ("calm_fraction", "recover_fraction"):
            if not 0.0 < getattr(self, name) < 1.0:
                raise ValueError(f"supervisor {name} must be in (0, 1), got {getattr(self, name)}")
        return self


def _first_over(ratios):
    """The cause code of the first detector over its limit (0: none)."""
    for code, ratio in enumerate(ratios, start=1):
        if ratio > 1.0:
            return code
    return 0


def _loudest(ratios):
    """The cause code of the detector nearest its limit."""
    return 1 + max(range(len(ratios)), key=ratios.__getitem__)


def _smooth(state, target, bandwidth, h):
    """One exact step of a first-order low-pass over h (state and target arrays or floats)."""
    return state + (1.0 - math.exp(-bandwidth * h)) * (target - state)


@dataclass
class Supervisor:
    """The staged supervisor of one AdaptiveController (its `step` calls `adapting` and `apply`)."""
    config: SupervisorConfig = field(default_factory=SupervisorConfig)
    time: float = 0.0                        # s: at the start of the next step (a host may set it)

    def __post_init__(self):
        c = self.config.checked()
        self.bound = np.broadcast_to(np.asarray(c.error_bound, dtype=float), (6,)).copy()
        self.tau_max = np.broadcast_to(np.asarray(c.tau_max, dtype=float), (6,)).copy()
        self.K_i = gain_matrix(c.K_i, "supervisor K_i")
        self.K_v = gain_matrix(c.K_v, "supervisor K_v")
        self.fallbacks = 0
        self.integral_limit = integral_bounds(c.integral_limit)
        self.stage, self.cause, self.blend = ADAPTING, 0, 0.0
        self.growth = self.oscillation = self.error = self.demand = 0.0
        self.events = []                     # (time s, stage name, cause name): every stage change
        self._log_norm = None
        self._watched = 0                    # steps since the first step
        self._low = np.zeros(6)
        self._high = np.zeros(6)
        self._energy = np.zeros(6)
        self._xi = np.zeros(6)
        self._offset = np.zeros(6)               # LP of F_t,adaptive - F_fb without its integral
        self._since = 0                      # steps in the current stage
        self._calm_for = 0                   # steps every detector has been calm
        self._quiet_for = 0                  # steps calm, with the error and oscillation under recover_fraction
        self._force = np.zeros(6)
        self._gradient = np.zeros(6)

    @property
    def adapting(self):
        """Whether the laws advance in this step (only in ADAPTING)."""
        return self.stage == ADAPTING

    def apply(self, h, F_t, law):
        """F_t of this step, blended towards the fallback if the stage says so; then watch the detectors
        over h and move the stage. `law` is the AdaptiveController whose step this is (its errors,
        Jacobian, fixed part, regressors, U_i and bias at the step's inputs). h is the fixed step: the
        times of the stages are counted in whole steps of it (common/clock.py), not summed as floats."""
        c = self.config
        J_T = law._jac[0].T                      # law._fixed = K_v nu_tilde + J^T eta_tilde (eq 24)
        if self.stage != FALLBACK and self._demand_of(F_t) > 1.0:
            # the thrusters are about to saturate: this very step is already trip_blend the fixed-gain law's
            # (a freeze first and a blend from 0 left an instability beyond the margin the steps it needed to
            # take a thruster to its limit)
            if self.stage != RECOVERING:         # (recovering: the integral runs on from the hand-over)
                self._start_integral(J_T)
            self._enter(FALLBACK, CAUSES.index("demand"))
            self.fallbacks += 1
            self.blend = max(self.blend, self.config.trip_blend)
        if self.blend > 0.0:
            F_fb = self._proportional(law) - J_T @ (self.K_i @ self._xi)
            F_t = (1.0 - self.blend) * F_t + self.blend * F_fb
            np.clip(self._xi + h * law.eta_tilde, -self.integral_limit, self.integral_limit, out=self._xi)
        elif self.stage in (ADAPTING, FROZEN):  # what the adaptive law holds beyond the fallback's terms
            self._offset = _smooth(self._offset, F_t - self._proportional(law), c.offset_bandwidth, h)
        self._watch(h, F_t, law)
        self.time += h
        self._since += 1
        ratios = self._ratios()                  # growth, oscillation, error, demand: each over its limit
        fired = _first_over(ratios)
        calm = all(ratio < c.calm_fraction for ratio in ratios)
        self._calm_for = self._calm_for + 1 if calm else 0
        quiet = calm and ratios[1] < c.recover_fraction and ratios[2] < c.recover_fraction
        self._quiet_for = self._quiet_for + 1 if quiet else 0
        if self.stage == ADAPTING and fired:
            self._enter(FROZEN, fired)
        elif self.stage == FROZEN:
            if self.error > 1.0 or (fired and self._since >= whole_steps(c.escalate_time, h)):
                self._enter(FALLBACK, fired or CAUSES.index("error"))
                self._start_integral(J_T)
                self.fallbacks += 1
            elif self._calm_for >= whole_steps(c.freeze_dwell, h):
                self._enter(ADAPTING, 0)
        elif self.stage == FALLBACK:
            self.blend = min(1.0, self.blend + h / c.blend_time)
            dwell = whole_steps(c.dwell * 2 ** min(self.fallbacks - 1, 3), h)
            if self._quiet_for >= dwell and self.blend == 1.0:
                self._hand_over_integral(law)
                self._enter(RECOVERING, 0)
        elif self.stage == RECOVERING:
            if not quiet:                        # stricter than a trip: the loop was quiet a moment ago
                self._enter(FALLBACK, fired or _loudest(ratios))
                self.fallbacks += 1
            else:
                self.blend = max(0.0, self.blend - h / c.recover_time)
                if self.blend == 0.0:
                    self._enter(ADAPTING, 0)
        return F_t

    def _proportional(self, law):
        """F_fb without its integral term: -K_v,fb nu_tilde - J^T eta_tilde + F_ff."""
        return -(law._fixed - law.K_v @ law.nu_tilde) - self.K_v @ law.nu_tilde + self._feed_forward(law)

    def _start_integral(self, J_T):
        """xi at the fallback's start such that -J^T K_i xi is the offset the adaptive law held (its output
        beyond the fallback's other terms, low-passed): the static loads it carried, e.g. an object picked
        up moments before, stay held (bumpless transfer), within the integral's clamp."""
        target = np.linalg.lstsq(J_T @ self.K_i, -self._offset, rcond=None)[0]
        np.clip(target, -self.integral_limit, self.integral_limit, out=self._xi)

    def _hand_over_integral(self, law):
        """The fallback's integral action -J^T K_i xi moved into the adaptive law's bias b (F_bias = [R^T b_1;
        b_2]), xi zeroed: F_fb is unchanged (its feed-forward holds F_bias), and the blend back finds the
        offset the integral held already in the adaptive law, whose laws are still held."""
        K_xi = self.K_i @ self._xi
        law.bias[:3] -= K_xi[:3]
        law.bias[3:] -= (law._jac[0].T @ K_xi)[3:]
        self._xi[:] = 0.0

    def _feed_forward(self, law):
        """The frozen estimates that feed back no velocity: U_14 F_b1 + U_15 F_b2 (diagonal) + F_bias."""
        regressors, U = law._regressors, law._U
        bias_terms(law._pose, law.bias, law.nu_tilde, self._force, self._gradient)
        return self._force + np.diagonal(U[13]) * regressors[0] + np.diagonal(U[14]) * regressors[1]

    def _watch(self, h, F_t, law):
        c = self.config
        log_norm = math.log1p(float(np.sum(law.u_norms)))
        self._watched += 1
        if self._watched <= whole_steps(c.growth_arm_time, h):
            self.growth = 0.0                    # the laws grow from zero by design at the start
        elif self._log_norm is not None:
            self.growth = _smooth(self.growth, (log_norm - self._log_norm) / h, c.growth_bandwidth, h)
        self._log_norm = log_norm
        low, high = c.band
        self._low = _smooth(self._low, law.eta_tilde, low, h)
        self._high = _smooth(self._high, law.eta_tilde, high, h)
        band = (self._high - self._low) / self.bound
        self._energy = _smooth(self._energy, band * band, c.energy_bandwidth, h)
        self.oscillation = float(self._energy.max())
        self.error = float(np.max(np.abs(law.eta_tilde) / self.bound))
        self.demand = self._demand_of(F_t)

    def _demand_of(self, F_t):
        """sum_k |F_t,k| / tau_max_k over the watched DOFs (tau_max_k > 0), or 0: with tau_max_k a fraction p
        of the bank's capacity c_k in DOF k alone, the static load of every thruster is at most p times its
        limit while this is <= 1 (thruster_bank.capacity_per_dof)."""
        watched = self.tau_max > 0.0
        return float(np.sum(np.abs(F_t[watched]) / self.tau_max[watched])) if watched.any() else 0.0

    def _ratios(self):
        c = self.config
        return (self.growth / c.growth_limit, self.oscillation / c.oscillation_limit, self.error, self.demand)

    def _enter(self, stage, cause):
        self.stage, self.cause, self._since = stage, cause, 0
        self.events.append((self.time, STAGES[stage], CAUSES[cause]))
