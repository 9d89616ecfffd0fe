"""FMI 2.0 slaves of the two tracking controllers, which share one interface:

inputs  x .. r (the vehicle's eta and nu), x_r .. psi_r, x_r_dot .., x_r_ddot .. (the reference and its
        derivatives), F_c_X .. F_c_N (the measured umbilical force);
outputs tau_d_X .. tau_d_N (the demand F_t), e_x .. e_psi (eta_tilde, eq 19), e_u .. e_r (nu_tilde, eq 20).

`Controller` is the adaptive speed-gradient controller of eqs (19)-(31); `PidController` the fixed-gain
baseline. Each samples its inputs at the start of a step, outputs F_t for that step and then advances its
own state (the U_i, or the integral) over the step.
"""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import DOF, ETA, ETA_UNITS, FORCE_UNITS, NU, NU_UNITS
from .adaptive import AdaptiveController
from .gains import DEFAULT_GAMMAS, DEFAULT_INTEGRAL_LIMIT, DEFAULT_K_I, DEFAULT_K_P, DEFAULT_K_V, N_LAWS
from .pid import PIDController
from .robust import FirstOrderFilter
from .supervisor import Supervisor, SupervisorConfig



def _per_time(units, power):
    return [u + ("/s" if power == 1 else "/s2") if u != "rad" else ("rad/s" if power == 1 else "rad/s2")
            for u in units]


class _TrackingSlave(UnitSlave):
    """The interface both controllers share, and the sampling of their inputs.

    Every output is an entry of one array, `y` (F_t, eta_tilde, nu_tilde, then a subclass's own), copied
    from the law after each step, so that a master reads them all with one gather; every input is an
    entry of one array, `u` (eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c, each a view of it).
    """

    law_class = None
    n_outputs = 18             # F_t, eta_tilde, nu_tilde
    # parameter name -> (its symbol in the paper or docs/controller.md, the equation or section it enters):
    # the parameter table of docs/controller.md (cosim/interfaces.py)
    symbols = {
        "F_c_bandwidth": ("w (low-pass of F_c)", "F_c of (24)"),
        "K_p": ("K_p = diag(K_p[1..6])", "(20), (25)"),
        "K_v": ("K_v = diag(K_v[1..6])", "(24)"),
    }

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = np.zeros(self.n_outputs)
        self._read = self.read_y           # one bound method for every output: the master's one gather
        self.u = np.zeros(36)              # every input, in one array: the master sets them with one scatter
        self.eta, self.nu, self.eta_r, self.eta_r_dot, self.eta_r_ddot, self.F_c = self.u.reshape(6, 6)
        self.F_t = np.zeros(6)
        self.inputs(ETA, self.eta, "vehicle position and attitude eta (NED, eq 2)", ETA_UNITS)
        self.inputs(NU, self.nu, "vehicle velocity nu (body frame, eq 1)", NU_UNITS)
        self.inputs([f"{n}_r" for n in ETA], self.eta_r, "reference eta_r (eq 19)", ETA_UNITS)
        self.inputs([f"{n}_r_dot" for n in ETA], self.eta_r_dot, "first derivative of the reference (eq 20)",
                    _per_time(ETA_UNITS, 1))
        self.inputs([f"{n}_r_ddot" for n in ETA], self.eta_r_ddot,
                    "second derivative of the reference (eq 25)", _per_time(ETA_UNITS, 2))
        self.inputs([f"F_c_{d}" for d in DOF], self.F_c, "measured umbilical force F_c, body frame (eq 24)",
                    FORCE_UNITS)
        # F_t and the errors are computed in doStep from the inputs sampled at its start (and at the
        # exit of initialisation): an input set at a communication point reaches them at the next step
        self.outputs([f"tau_d_{d}" for d in DOF], self._read,
                     "demanded generalised thrust F_t, body frame at O' (eq 24)", FORCE_UNITS, depends_on=())
        self.outputs([f"e_{n}" for n in ETA], self._read, "tracking error eta_tilde (eq 19)",
                     ETA_UNITS, depends_on=(), offset=6)
        self.outputs([f"e_{n}" for n in NU], self._read, "velocity error nu_tilde (eq 20)",
                     NU_UNITS, depends_on=(), offset=12)
        self.parameter("F_c_bandwidth", 0.0, "low-pass of the measured F_c before it enters eq (24), for a "
                       "wrench measured with the dynamics of what exerts it (e.g. an arm's base load cell; "
                       "0: F_c as it comes)", "rad/s", min=0.0)
        for i, value in enumerate(DEFAULT_K_P, start=1):
            self.parameter(f"K_p[{i}]", value, "diagonal of the gain K_p of eq (20)", "1/s", min=0.0)
        for i, value in enumerate(DEFAULT_K_V, start=1):
            self.parameter(f"K_v[{i}]", value, "diagonal of the gain K_v of eq (24)",
                           "N.s/m" if i <= 3 else "N.m.s", min=0.0)
        self.law = self.make_law()

    def gains(self, name):
        """The diagonal gain `name`[1] .. `name`[6] as a list."""
        return [self.par[f"{name}[{i}]"] for i in range(1, 7)]

    def _sample(self, h):
        F_c = self.F_c
        if self._F_c_filter is not None:            # starts at rest: a wrench there at the start ramps in
            F_c = self._F_c_filter.apply(h, F_c) if h > 0.0 else self._F_c_filter.value(np.zeros(6))
        return self.eta, self.nu, self.eta_r, self.eta_r_dot, self.eta_r_ddot, F_c

    def exit_initialization_mode(self):
        self.law = self.make_law()
        bandwidth = self.par["F_c_bandwidth"]
        self._F_c_filter = None
        if bandwidth > 0.0:
            self._F_c_filter = FirstOrderFilter(bandwidth)
            self._F_c_filter.y = np.zeros(6)
        self.F_t = self.law.output(*self._sample(0.0))
        self.publish()

    def step(self, current_time, step_size):
        self.F_t = self.law.step(step_size, *self._sample(step_size))
        self.publish()

    def read_y(self):
        """The output array."""
        return self.y

    def publish(self):
        """Copy F_t and the law's errors into the outputs."""
        y, law = self.y, self.law
        y[0:6] = self.F_t
        y[6:12] = law.eta_tilde
        y[12:18] = law.nu_tilde


class Controller(_TrackingSlave):
    """Direct adaptive controller by the speed-gradient method, eqs (19)-(31)."""

    n_outputs = 41             # F_t, eta_tilde, nu_tilde, U16_11, U_norm_1..16, supervision (6)

    description = ("Direct adaptive tracking controller by the speed-gradient method (eqs 19-31): F_t of "
                   "eq (24) with 16 adaptive matrices U_1..U_16 (laws 26-31); knows no vehicle parameter")
    symbols = {
        **_TrackingSlave.symbols,
        "Gamma": ("Gamma_i,k (row k of Gamma_i)", "i 1-6 (26), 7 (27), 8-13 (28), 14 (29), 15 (30), 16 (31)"),
        "U0": ("U_i(0), entry (k, l)", "(24), (26)-(31)"),
        "eq26_pattern": ("P_i as printed", "(26); section 2"),
        "design_latency": ("tau_k", "section 9"),
        "sample_age": ("a_k", "section 9"),
        "transport_latency": ("tau_T,k", "section 9"),
        "leakage": ("sigma", "section 9"),
        "dead_zone": ("delta_k", "section 9"),
        "dead_zone_bandwidth": ("omega_e", "section 9"),
        "filter_bandwidth": ("omega_f", "section 9"),
        "Gamma_b": ("Gamma_b,k", "section 9 (bias law)"),
        "projection": ("-", "section 9"),
        "supervisor": ("-", "section 10"),
        **{f"sup_{name}": ("-", "section 10") for name in (
            "error_bound", "tau_max", "K_v", "K_i", "growth_limit", "growth_bandwidth", "growth_arm_time",
            "oscillation_limit", "energy_bandwidth", "escalate_time", "dwell", "freeze_dwell", "blend_time",
            "trip_blend", "recover_time", "calm_fraction", "recover_fraction", "integral_limit", "offset_bandwidth",
            "band_low", "band_high")},
    }

    def __init__(self, **kwargs):
        self.U0 = np.zeros((N_LAWS, 6, 6))
        super().__init__(**kwargs)
        for i, rows in enumerate(DEFAULT_GAMMAS, start=1):
            for k, value in enumerate(np.broadcast_to(rows, (6,)), start=1):
                self.parameter(f"Gamma[{i},{k}]", value, "adaptation gain Gamma_i of eqs (26)-(31), row k "
                               "(diagonal Gamma_i; SI units of U_i per unit of dQdot/dU_i and second)", "1",
                               min=0.0)
        for i in range(N_LAWS):
            for k in range(6):
                for col in range(6):
                    self.declare(f"U0[{i + 1},{k + 1},{col + 1}]", "parameter",
                                 "initial value of entry (k,l) of U_i (0: no prior information)", "1",
                                 get=lambda i=i, k=k, col=col: self.U0[i, k, col],
                                 set=lambda v, i=i, k=k, col=col: self.U0.__setitem__((i, k, col), v),
                                 variability="fixed")
        self.parameter("eq26_pattern", False, "use the Coriolis regressor pattern as printed in eq (26) "
                       "instead of the entries of C_b + C_a (docs/controller.md)", kind=bool)
        for k, name in enumerate(ETA, start=1):
            self.parameter(f"design_latency[{k}]", 0.0, f"measurement latency of {name} the controller is "
                           "designed for: that DOF of the pose is predicted over it and row k of the adaptation "
                           "gains is scheduled for it (docs/robustness.md)", "s", min=0.0)
        self.parameter("sample_age", False, "predict the pose over transport_latency plus the age of each "
                       "held sample, measured from the inputs, instead of over design_latency (which still "
                       "schedules the gains; docs/robustness.md)", kind=bool)
        for k, name in enumerate(ETA, start=1):
            self.parameter(f"transport_latency[{k}]", 0.0, f"with sample_age: the link's latency of {name}, "
                           "before the sensor's hold", "s", min=0.0)
        self.parameter("leakage", 0.0, "sigma-modification: U_i decay towards U0 at this rate (0: off)", "1/s",
                       min=0.0)
        for k in range(1, 7):
            self.parameter(f"dead_zone[{k}]", 0.0, "relative dead zone of row k: no adaptation while |nu_tilde_k| "
                           "(or its low-pass) is below this (m/s on force rows, rad/s on moment rows; 0: off)", "1",
                           min=0.0)
        self.parameter("dead_zone_bandwidth", 0.0, "the dead zone acts on nu_tilde low-passed at this "
                       "bandwidth, where the measurement noise is averaged out (0: on nu_tilde itself)", "rad/s",
                       min=0.0)
        self.parameter("filter_bandwidth", 0.0, "low-pass filter of the adaptive part of F_t (0: off)", "rad/s",
                       min=0.0)
        for k, dof in enumerate(DOF, start=1):
            self.parameter(f"Gamma_b[{k}]", 0.0, f"gain of the adaptive bias law, row {dof} (earth-frame force "
                           "rows 1-3, body moment rows 4-6; 0: off; docs/robustness.md)", "1", min=0.0)
        self.parameter("projection", False, "keep the diagonals of U_7, U_16 and the diagonal quadratic "
                       "damping entries >= 0, as their physical counterparts are (docs/robustness.md)", kind=bool)
        self._declare_supervisor()
        self.outputs(["U16_11"], self._read, "element (1,1) of U_16 (figure 6)", "kg", depends_on=(),
                     offset=18)
        self.outputs([f"U_norm_{i}" for i in range(1, N_LAWS + 1)], self._read,
                     "Frobenius norm of U_{i}", "1", depends_on=(), offset=19)

    def _declare_supervisor(self):
        """The supervisor's switch and settings (supervisor.py; off by default: the paper's controller)."""
        d = SupervisorConfig()
        self.parameter("supervisor", False, "supervise the adaptation: hold it, then blend to a fixed-gain law, "
                       "at the onset of instability, and re-arm when calm (docs/controller.md, section 10)",
                       kind=bool)
        for k, name in enumerate(ETA, start=1):
            self.parameter(f"sup_error_bound[{k}]", d.error_bound[k - 1], f"supervisor: the bound of the "
                           f"tracking error of {name}, the scale of its error and oscillation detectors",
                           ETA_UNITS[k - 1], min=0.0)
            self.parameter(f"sup_tau_max[{k}]", d.tau_max[k - 1], f"supervisor: the demand limit of row {k}; the "
                           "demand sums |F_t,k| / sup_tau_max[k] over the rows (0: not watched)", FORCE_UNITS[k - 1],
                           min=0.0)
            self.parameter(f"sup_K_v[{k}]", d.K_v[k - 1], "supervisor: the fallback law's damping gain",
                           "N.s/m" if k <= 3 else "N.m.s", min=0.0)
            self.parameter(f"sup_K_i[{k}]", d.K_i[k - 1], "supervisor: the fallback law's integral gain",
                           "N/(m.s)" if k <= 3 else "N.m/s", min=0.0)
        for name, description, unit in (
                ("growth_limit", "limit of the low-passed log-growth rate of sum ||U_i||", "1/s"),
                ("growth_bandwidth", "bandwidth of that low-pass", "rad/s"),
                ("growth_arm_time", "the growth detector is armed after this time from the start (the U_i "
                 "grow from zero by design)", "s"),
                ("oscillation_limit", "limit of the band energy of eta_tilde relative to the squared bound", "1"),
                ("energy_bandwidth", "bandwidth of the low-pass of the squared band signal", "rad/s"),
                ("escalate_time", "a detector still firing this long after the freeze starts the fallback", "s"),
                ("dwell", "quiet (calm, the error and oscillation under recover_fraction) this long in the "
                 "fallback re-arms (doubled at each fallback)", "s"),
                ("freeze_dwell", "calm this long in the freeze lets the laws advance again", "s"),
                ("blend_time", "duration of the blend to the fallback law", "s"),
                ("trip_blend", "the blend a demand over its limit starts the fallback at, in the step it trips",
                 "1"),
                ("recover_time", "duration of the blend back from the fallback law", "s"),
                ("calm_fraction", "calm: every detector below this fraction of its limit", "1"),
                ("recover_fraction", "a re-arm's stricter calm: the error and the oscillation below this "
                 "fraction of their limits, to start recovering and to keep at it", "1"),
                ("integral_limit", "anti-windup clamp of the fallback law's integral", "1"),
                ("offset_bandwidth", "low-pass of the adaptive law's output beyond the fallback's terms, which "
                 "starts the fallback's integral", "rad/s")):
            self.parameter(f"sup_{name}", getattr(d, name), f"supervisor: {description}", unit, min=0.0)
        self.parameter("sup_band_low", d.band[0], "supervisor: lower edge of the oscillation band", "rad/s",
                       min=0.0)
        self.parameter("sup_band_high", d.band[1], "supervisor: upper edge of the oscillation band", "rad/s",
                       min=0.0)
        self.outputs(["supervisor_stage", "supervisor_cause", "supervisor_blend", "supervisor_growth",
                      "supervisor_oscillation", "supervisor_error"], self._read,
                     "supervisor: stage (0 adapting, 1 frozen, 2 fallback, 3 recovering), cause of the last change "
                     "(1 growth, 2 oscillation, 3 error, 4 demand), blend to the fallback law, and the growth (1/s), "
                     "oscillation and error detectors (docs/controller.md, section 10)",
                     ["1", "1", "1", "1/s", "1", "1"], depends_on=(), offset=35)

    def step(self, current_time, step_size):
        supervisor = self.law.supervisor
        if supervisor is not None:
            supervisor.time = current_time
        super().step(current_time, step_size)
        if supervisor is not None:
            for time, stage, cause in supervisor.events[self._logged:]:
                self.log(f"t = {time:.2f} s: supervisor {stage}" + (f" ({cause})" if cause else ""))
            self._logged = len(supervisor.events)

    def publish(self):
        """The shared outputs, then U_16's (1, 1) entry, the U_i's norms and the supervisor's state."""
        super().publish()
        y, law = self.y, self.law
        y[18] = law.u16_11
        y[19:35] = law.u_norms
        supervisor = law.supervisor
        if supervisor is not None:
            y[35:41] = (supervisor.stage, supervisor.cause, supervisor.blend, supervisor.growth,
                        supervisor.oscillation, supervisor.error)

    def _make_supervisor(self):
        p = self.par
        if not p["supervisor"]:
            return None
        config = SupervisorConfig(
            error_bound=tuple(self.gains("sup_error_bound")), tau_max=tuple(self.gains("sup_tau_max")),
            K_v=tuple(self.gains("sup_K_v")), K_i=tuple(self.gains("sup_K_i")),
            band=(p["sup_band_low"], p["sup_band_high"]),
            **{name: p[f"sup_{name}"] for name in ("growth_limit", "growth_bandwidth", "growth_arm_time",
                                                     "oscillation_limit",
                                                     "energy_bandwidth", "escalate_time", "dwell", "freeze_dwell",
                                                     "blend_time", "trip_blend", "recover_time", "calm_fraction",
                                                     "recover_fraction",
                                                     "integral_limit", "offset_bandwidth")})
        self._logged = 0
        return Supervisor(config)

    def make_law(self):
        if "Gamma[1,1]" not in self.par:          # during __init__, before the gains are declared
            return AdaptiveController()
        gammas = [[self.par[f"Gamma[{i},{k}]"] for k in range(1, 7)] for i in range(1, N_LAWS + 1)]
        return AdaptiveController(K_p=self.gains("K_p"), K_v=self.gains("K_v"), gammas=gammas, U0=self.U0,
                                  coriolis_pattern="eq26" if self.par["eq26_pattern"] else "entries",
                                  latency=self.gains("design_latency"), leakage=self.par["leakage"],
                                  dead_zone=self.gains("dead_zone"), filter_bandwidth=self.par["filter_bandwidth"],
                                  dead_zone_bandwidth=self.par["dead_zone_bandwidth"],
                                  bias_gammas=self.gains("Gamma_b"), projection=self.par["projection"],
                                  supervisor=self._make_supervisor(),
                                  transport_latency=self.gains("transport_latency") if self.par["sample_age"] else None)


class PidController(_TrackingSlave):
    """Fixed-gain PID baseline with the adaptive controller's interface (docs/controller.md)."""

    description = ("Fixed-gain PID baseline: F_t = -K_v nu_tilde - J^T eta_tilde - K_i J^T integral of "
                   "eta_tilde - F_c, with the adaptive controller's K_p, K_v and interface")
    symbols = {
        **_TrackingSlave.symbols,
        "K_i": ("K_i = diag(K_i[1..6])", "section 8"),
        "integral_limit": ("limit_k", "section 8"),
    }

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i, value in enumerate(DEFAULT_K_I, start=1):
            self.parameter(f"K_i[{i}]", value, "diagonal of the integral gain K_i",
                           "N/(m.s)" if i <= 3 else "N.m/s", min=0.0)
        self.parameter("integral_limit", DEFAULT_INTEGRAL_LIMIT, "anti-windup clamp of every component of "
                       "the integral of eta_tilde (m s for positions, rad s for angles)", "1", min=0.0)

    def make_law(self):
        if "K_i[1]" not in self.par:
            return PIDController()
        return PIDController(K_p=self.gains("K_p"), K_v=self.gains("K_v"), K_i=self.gains("K_i"),
                             integral_limit=self.par["integral_limit"])
