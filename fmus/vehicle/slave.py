"""FMI 2.0 co-simulation slave of the vehicle (eqs 1-12): a thin wrapper around model.VehicleModel.

Inputs: tau_X .. tau_N (F_t, body frame at O'), payload_mass, F_c_X .. F_c_N (umbilical force),
V_c_N V_c_E V_c_D (sea current, NED), F_m_X .. F_m_N and M_m_11 .. M_m_66 (an arm's wrench and its
inertia reflected at O', docs/manipulator.md). Outputs: x y z phi theta psi (eta, NED), u v w p q r (nu,
body) and u_dot .. r_dot (nu_dot after the step). Every model number is a parameter whose start value
comes from the unit's data file (bluerov2_heavy.yaml: the arm lumped in; VehicleNoArm:
bluerov2_heavy_no_arm.yaml); the current adds current_tau, current_sigma and current_seed (its
Gauss-Markov part). See docs/interfaces.md.
"""
import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import ACC_UNITS, DOF, ETA, ETA_UNITS, FORCE_UNITS, NU, NU_UNITS, UPPER_TRIANGLE, inertia_unit
from .current import GaussMarkovCurrent
from .equations import inertia_matrix
from .model import VehicleModel
from .parameters import NO_ARM_DATA, VehicleParameters

# Read once, when the module is imported: every instance of an FMU shares this module, and the
# host may delete an FMU's unzip folder while the module lives on (fmpy's simulate_fmu does).
DEFAULTS = VehicleParameters.from_yaml()
NO_ARM = VehicleParameters.from_yaml(NO_ARM_DATA)
M_M_ROWS, M_M_COLS = np.array(UPPER_TRIANGLE).T

INERTIA = ("I_x", "I_y", "I_z", "I_xy", "I_xz", "I_yz")

# unit of a matrix entry by (row is a moment, column is an angular quantity)
_LINEAR_DAMPING_UNIT = {(False, False): "N.s/m", (False, True): "N.s", (True, False): "N.s",
                        (True, True): "N.m.s"}
_QUADRATIC_DAMPING_UNIT = {(False, 0): "N.s2/m2", (False, 1): "N.s2/m", (False, 2): "N.s2",
                           (True, 0): "N.s2/m", (True, 1): "N.s2", (True, 2): "N.m.s2"}


class Vehicle(UnitSlave):
    """Mass-varying 6-DOF underwater vehicle with manipulator payload, eqs (1)-(12)."""

    description = ("6-DOF underwater vehicle (eqs 1-12 of the adaptive-control paper) whose mass, centre "
                   "of gravity, inertia and buoyancy change when payload_mass changes; RK4 integration")

    data = DEFAULTS            # the start values of the parameters

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = None
        self._declare_parameters(self.data)
        # every input in one array, u = [tau, payload, F_c, V_c, F_m, M_m]: the master sets them with one
        # scatter, and one count of u[13:] tells a step in still water without an arm
        self.u = np.zeros(6 + 1 + 6 + 3 + 6 + len(UPPER_TRIANGLE))
        self.tau, self.payload, self.F_c = self.u[0:6], self.u[6:7], self.u[7:13]
        self.inputs([f"tau_{d}" for d in DOF], self.tau,
                    "generalised thrust F_t (eq 1), body frame at O'", FORCE_UNITS)
        self.inputs(["payload_mass"], self.payload,
                    "mass of the object held at the grip point (0 = none); a change is a pick-up", "kg",
                    min=0.0)
        self.inputs([f"F_c_{d}" for d in DOF], self.F_c,
                    "umbilical-cable force F_c (eq 1), body frame at O'", FORCE_UNITS)
        self.y = self._outputs_at_rest()               # [eta; nu; nu_dot], the model's after every step
        # eta and nu are the state after the last step: no input reaches them without a doStep
        self._read = lambda: self.y                    # noqa: E731  (one read for every output: one gather)
        self.outputs(ETA, self._read, "position and Euler angles eta, earth-fixed NED (eq 2)", ETA_UNITS,
                     depends_on=())
        self.outputs(NU, self._read, "velocity nu, body frame at O' (eq 1)", NU_UNITS, depends_on=(), offset=6)
        self._declare_current()                        # after eta, nu: the earlier value references stay
        self._declare_arm()

    def _declare_arm(self):
        """An attached arm's wrench F_m and reflected inertia M_m (eq M13), and the acceleration it reads."""
        self.F_m, self.M_m = self.u[16:22], self.u[22:]
        self.inputs([f"F_m_{d}" for d in DOF], self.F_m,
                    "wrench of an attached manipulator on the vehicle at O', body frame (0: none)", FORCE_UNITS)
        self.inputs([f"M_m_{i + 1}{j + 1}" for i, j in UPPER_TRIANGLE], self.M_m,
                    "entry of the attached manipulator's inertia reflected at O' (symmetric; 0: none, or an "
                    "arm that gives only its wrench; eq M13)",
                    [inertia_unit(i, j) for i, j in UPPER_TRIANGLE])
        self.outputs([f"{n}_dot" for n in NU], self._read,
                     "body acceleration nu_dot at O' after the step (eq 1), with the step's inputs",
                     ACC_UNITS, depends_on=(), offset=12)

    def _declare_current(self):
        """The sea current: its constant part as inputs, its Gauss-Markov part as parameters."""
        self.V_c = self.u[13:16]
        self.gauss_markov = None                       # GaussMarkovCurrent, made at exit of initialisation
        self.inputs(["V_c_N", "V_c_E", "V_c_D"], self.V_c,
                    "sea current velocity, NED: its constant part, held over a step (the Gauss-Markov "
                    "part adds to it)", "m/s")
        par = self.parameter
        par("current_tau", 60.0, "time constant T of the current's Gauss-Markov part (> 0; used when "
                                 "current_sigma > 0)", "s", min=0.0)
        par("current_sigma", 0.0, "stationary standard deviation of each NED component of the current's "
                                  "Gauss-Markov part (0 = no Gauss-Markov part)", "m/s", min=0.0)
        par("current_seed", 0, "seed (>= 0) of the current's Gauss-Markov generator", kind=int, min=0)

    def _declare_parameters(self, p):
        par = self.parameter
        par("m", p.m, "vehicle mass without payload", "kg", min=0.0)
        for axis, value in zip("xyz", p.r_G):
            par(f"{axis}_G", value, f"centre of gravity G, {axis} about O' (no payload)", "m")
        for axis, value in zip("xyz", p.r_B):
            par(f"{axis}_B", value, f"centre of buoyancy B, {axis} about O' (no payload)", "m")
        moments = (p.I_O[0, 0], p.I_O[1, 1], p.I_O[2, 2], -p.I_O[0, 1], -p.I_O[0, 2], -p.I_O[1, 2])
        for name, value in zip(INERTIA, moments):
            par(name, value, f"{'product' if len(name) > 3 else 'moment'} of inertia {name} about O' "
                             "(eq 6)", "kg.m2", min=None if len(name) > 3 else 0.0)
        par("V", p.V, "displaced volume of the vehicle (buoyancy W_w = rho g V)", "m3", min=0.0)
        par("rho", p.rho, "water density", "kg/m3", min=0.0)
        par("g", p.g, "gravitational acceleration", "m/s2", min=0.0)
        for i in range(6):
            for j in range(6):
                par(f"M_a[{i + 1},{j + 1}]", p.M_a[i, j], "added mass m_a_ij (eq 7), positive convention",
                    inertia_unit(i, j), min=0.0 if i == j else None)
        for i in range(6):
            for j in range(6):
                par(f"D_l[{i + 1},{j + 1}]", p.D_l[i, j], "linear damping d_l_ij (eq 10)",
                    _LINEAR_DAMPING_UNIT[i > 2, j > 2], min=0.0 if i == j else None)
        for k in range(6):
            for i in range(6):
                for j in range(6):
                    par(f"D_q[{k + 1},{i + 1},{j + 1}]", p.D_q[k, i, j],
                        "quadratic damping: D_q[k,i,j] is entry (i,j) of D_qk (eq 11), "
                        "(D_q nu)_k = |nu|^T D_qk nu",
                        _QUADRATIC_DAMPING_UNIT[k > 2, (i > 2) + (j > 2)], min=0.0 if k == i == j else None)
        for axis, value in zip("xyz", p.r_p):
            par(f"{axis}_p", value, f"grip point of the payload, {axis} about O'", "m")
        par("rho_p", p.rho_p, "payload density (its own buoyancy is rho g m_p / rho_p)", "kg/m3", min=0.0)
        for name, unit in zip(ETA + NU, ETA_UNITS + NU_UNITS):
            par(f"{name}_0", 0.0, f"initial value of {name}", unit)
        par("n_substeps", 2, "RK4 sub-steps per communication step", kind=int, min=1)
        par("theta_max", np.radians(85.0), "|theta| at which the run stops (Euler-angle singularity)", "rad",
            min=0.0, max=np.pi / 2)

    def parameters(self):
        """VehicleParameters from the current parameter values (eqs 6-12)."""
        q = self.par
        return VehicleParameters(
            m=q["m"], r_G=[q["x_G"], q["y_G"], q["z_G"]], r_B=[q["x_B"], q["y_B"], q["z_B"]],
            I_O=inertia_matrix(*(q[name] for name in INERTIA)), V=q["V"], rho=q["rho"], g=q["g"],
            M_a=[[q[f"M_a[{i},{j}]"] for j in range(1, 7)] for i in range(1, 7)],
            D_l=[[q[f"D_l[{i},{j}]"] for j in range(1, 7)] for i in range(1, 7)],
            D_q=[[[q[f"D_q[{k},{i},{j}]"] for j in range(1, 7)] for i in range(1, 7)] for k in range(1, 7)],
            r_p=[q["x_p"], q["y_p"], q["z_p"]], rho_p=q["rho_p"],
        )

    def _initial_state(self):
        return np.array([self.par[f"{name}_0"] for name in ETA + NU])

    def _outputs_at_rest(self):
        """[eta; nu; nu_dot] before the first step: the initial state, no acceleration."""
        return np.concatenate((self._initial_state(), np.zeros(6)))

    def _gauss_markov(self):
        """The current's Gauss-Markov part, freshly seeded (None when current_sigma = 0)."""
        q = self.par
        if q["current_sigma"] == 0.0:
            return None
        return GaussMarkovCurrent(q["current_tau"], q["current_sigma"], q["current_seed"])

    def enter_initialization_mode(self):
        self.y = self._outputs_at_rest()
        self.gauss_markov = None

    def exit_initialization_mode(self):
        initial = self._initial_state()
        self.model = VehicleModel(self.parameters(), initial[:6], initial[6:],
                                  n_substeps=self.par["n_substeps"], theta_max=self.par["theta_max"])
        self.model.set_payload(self.payload[0])
        self.gauss_markov = self._gauss_markov()
        self.y = self.model.result

    def _attached_inertia(self):
        """M_m as a symmetric 6x6 matrix from its upper-triangle inputs."""
        M = np.zeros((6, 6))
        M[M_M_ROWS, M_M_COLS] = self.M_m
        M[M_M_COLS, M_M_ROWS] = self.M_m
        return M

    def _current(self, h):
        """(v_c, v_c_dot) for the next step: V_c + v_gm_k and (v_gm_{k+1} - v_gm_k) / h (v_c linear in t)."""
        if self.gauss_markov is None:
            return self.V_c, None
        v_k = self.gauss_markov.value
        v_next = self.gauss_markov.advance(h)
        return self.V_c + v_k, (v_next - v_k) / h

    def step(self, current_time, step_size):
        self.model.set_payload(self.payload[0])
        if not (np.count_nonzero(self.u[13:]) or self.model.attached or self.gauss_markov is not None):
            self.model.step(step_size, self.tau, self.F_c, t=current_time)   # still water, no arm: V_c, F_m, M_m zero
        else:
            if np.count_nonzero(self.M_m) or self.model.attached:   # (count_nonzero: cheaper than .any())
                self.model.set_attached_inertia(self._attached_inertia())
            v_c, v_c_dot = self._current(step_size)
            if v_c_dot is None and not np.count_nonzero(v_c):
                v_c = None                               # still water: the model skips the current's terms
            self.model.step(step_size, self.tau, self.F_c, t=current_time, v_c=v_c, v_c_dot=v_c_dot,
                            F_m=self.F_m if np.count_nonzero(self.F_m) else None)
        self.y = self.model.result


class VehicleNoArm(Vehicle):
    """The vehicle without the arm (bluerov2_heavy_no_arm.yaml: vehicle and trim foam, trimmed for the
    stowed arm), for a system whose manipulator is a unit of its own (docs/manipulator.md)."""

    description = ("6-DOF underwater vehicle (eqs 1-12 of the adaptive-control paper) without its arm: the "
                   "manipulator unit's wrench F_m and reflected inertia M_m are inputs; RK4 integration")
    data = NO_ARM
