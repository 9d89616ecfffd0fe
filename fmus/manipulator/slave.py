"""FMI 2.0 co-simulation slave of the Reach Alpha 5 on the vehicle: a thin wrapper around model.py.

Inputs (the contract of docs/manipulator.md): x y z phi theta psi and u v w p q r (the vehicle's pose, NED,
and body velocity at O'), u_dot .. r_dot (its body acceleration), q_ref_1 .. q_ref_4 (joint references,
rad), grip (0 open, 1 closed), V_c_N V_c_E V_c_D (sea current, NED); beyond the contract q_set_1 .. 4,
qd_set_1 .. 4, qdd_set_1 .. 4, the joints' prescribed motion, used with `joint_drive` = 1. Outputs: F_X .. F_N (the wrench of
arm and object on the vehicle at O', body frame), q_1 .. q_4, ee_x ee_y ee_z (jaw centre, NED),
held_mass; beyond the contract M_m_11 .. M_m_66 (the reflected inertia, eq M8), joint rates and torques,
torque saturation, the grasp's outcome and the arm's mass and centre of mass, and F_meas_X .. F_meas_N (the
wrench as a base load cell measures it, load_cell.py). The wrench and the jaw
depend directly on the inputs (computed when read). The numbers of alpha5.yaml are parameters (the links'
cylinder segments and the jaw frame's turn excepted: the data file's).
"""
import math

import numpy as np

from ..common.fmi import UnitSlave
from ..common.sname import ACC_UNITS, DOF, ETA, ETA_UNITS, FORCE_UNITS, NU, NU_UNITS, UPPER_TRIANGLE, inertia_unit
from .data import N_JOINTS, N_LINKS, ArmData
from .load_cell import LoadCell
from .model import PRESCRIBED, SERVO, ManipulatorModel, ObjectSpec
from .schedule import OBJECT, STOW

DEFAULTS = ArmData.from_yaml()
M_M_ROWS, M_M_COLS = np.array(UPPER_TRIANGLE).T
ACC = [f"{n}_dot" for n in NU]
XYZ = "xyz"
JOINTS = range(1, N_JOINTS + 1)
PRESCRIBED_INPUTS = [f"{kind}_set_{j}" for kind in ("q", "qd", "qdd") for j in JOINTS]

# scalar parameters of ArmData: name, unit, description, bounds
SCALARS = [
    ("rate_limit", "rad/s", "joint rate limit of the servos (M11)", {"min": 0.0}),
    ("torque_limit", "N.m", "joint torque rating: a larger torque is reported as saturation", {"min": 0.0}),
    ("position_gain", "1/s", "K_p of the servos' saturated position loop (M11)", {"min": 0.0}),
    ("velocity_time_constant", "s", "T_v of the servos' velocity loop (M11)", {"min": 0.0}),
    ("diameter", "m", "diameter of the links' cylinders (inertia, added mass, drag)", {"min": 0.0}),
    ("C_A", "1", "added-mass coefficient of the links, normal to their axes (Morison)", {"min": 0.0}),
    ("C_D", "1", "drag coefficient of the links, normal to their axes (Morison)", {"min": 0.0}),
    ("object_C_A", "1", "added-mass coefficient of the held object (a sphere)", {"min": 0.0}),
    ("object_C_D", "1", "drag coefficient of the held object (a sphere)", {"min": 0.0}),
    ("grasp_tolerance", "m", "jaw centre to object distance within which closing the jaws holds it (M12)",
     {"min": 0.0}),
    ("rated_lift", "kg", "rated lift at full reach: a heavier held object is flagged in over_rating",
     {"min": 0.0}),
]
LINK_ARRAYS = [  # ArmData field, parameter name, unit, description (per link i = 0..4, per axis for 3-vectors)
    ("mass", "link_mass", "kg", "mass of link {i}"),
    ("volume", "link_volume", "m3", "displaced volume of link {i}"),
    ("com", "link_com", "m", "centre of mass of link {i}, {axis} in its frame"),
    ("cob", "link_cob", "m", "centre of buoyancy of link {i}, {axis} in its frame"),
]
DH_ARRAYS = [("d", "m"), ("a", "m"), ("alpha", "rad"), ("offset", "rad")]


class Manipulator(UnitSlave):
    """Reach Alpha 5 on the moving vehicle: servos, Newton-Euler dynamics with hydrodynamics, grasp."""

    description = ("Reach Alpha 5 manipulator on the vehicle: joint servos, recursive Newton-Euler dynamics on "
                   "the moving base with link weight, buoyancy, added mass and drag, and the grasp of an "
                   "object; its wrench on the vehicle at O' and its reflected inertia")
    default_stop = 100.0

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.model = None
        self._declare_parameters(DEFAULTS)
        self.eta = np.zeros(6)
        self.nu = np.zeros(6)
        self.nu_dot = np.zeros(6)
        self.q_ref = np.array(STOW)
        self.grip = np.zeros(1)
        self.v_c = np.zeros(3)
        self.inputs(ETA, self.eta, "vehicle pose eta (NED) that carries the arm", ETA_UNITS)
        self.inputs(NU, self.nu, "vehicle velocity nu, body frame at O'", NU_UNITS)
        self.inputs(ACC, self.nu_dot, "vehicle acceleration nu_dot, body frame at O'", ACC_UNITS)
        self.inputs([f"q_ref_{j}" for j in JOINTS], self.q_ref,
                    "position reference of joint {i} (E, D, C, B), clipped to its limits", "rad")
        self.inputs(["grip"], self.grip, "jaw command: 0 open, 1 closed (closed from 0.5)", "1", min=0.0, max=1.0)
        self.inputs(["V_c_N", "V_c_E", "V_c_D"], self.v_c, "sea current velocity, NED", "m/s")
        self.prescribed = np.concatenate((STOW, np.zeros(2 * N_JOINTS)))     # q_set, qd_set, qdd_set
        self.q_set, self.qd_set, self.qdd_set = np.split(self.prescribed, 3)
        self.inputs(PRESCRIBED_INPUTS[:4], self.q_set, "prescribed angle of joint {i} (joint_drive = 1; taken "
                    "as given, the limits not applied)", "rad")
        self.inputs(PRESCRIBED_INPUTS[4:8], self.qd_set, "prescribed rate of joint {i} (joint_drive = 1)", "rad/s")
        self.inputs(PRESCRIBED_INPUTS[8:], self.qdd_set, "prescribed acceleration of joint {i} (joint_drive = 1)",
                    "rad/s2")
        self._values = np.zeros(len(OUTPUTS))
        self._stamp = None
        self._stepped = 0
        self.t_tau_sat = 0.0
        direct = [*ETA[3:], *NU, *ACC, "V_c_N", "V_c_E", "V_c_D"]
        read = self._outputs                # one bound method: the master gathers all outputs in one read
        for name, (start, _), description, units, depends in _output_groups(direct, PRESCRIBED_INPUTS):
            self.outputs(name, read, description, units, depends_on=depends, offset=start)
        self.load_cell = LoadCell()
        self.outputs([f"F_meas_{d}" for d in DOF], lambda: self.load_cell.y,
                     "the wrench F_X .. F_N as the base load cell measures it (sampled each step, noise, "
                     "load_cell_latency late; load_cell.py)", FORCE_UNITS, depends_on=())

    # -- declarations -----------------------------------------------------------------------------

    def _declare_parameters(self, arm):
        par = self.parameter
        for axis, value, name in zip("xyz", OBJECT, ("north", "east", "down")):
            par(f"object_{axis}", value, f"position of the object on the sea bed, {name} (NED)", "m")
        par("object_mass", 1.0, "mass of the object (0: no object)", "kg", min=0.0)
        par("object_density", 2700.0, "density of the object (its buoyancy and size as a sphere)", "kg/m3",
            min=0.0)
        par("rho", 1000.0, "water density", "kg/m3", min=0.0)
        par("g", 9.82, "gravitational acceleration", "m/s2", min=0.0)
        for j, value in enumerate(STOW, start=1):
            par(f"q_{j}_0", value, f"initial angle of joint {j} (E, D, C, B; the stowed pose)", "rad")
        for axis, value in zip(XYZ, arm.mount_r):
            par(f"mount_{axis}", value, f"arm base frame 0 on the vehicle, {axis} about O' (FRD)", "m")
        for name, value in zip(("mount_phi", "mount_theta", "mount_psi"), arm.mount_rpy):
            par(name, value, "arm base frame 0 on the vehicle: roll, pitch, yaw of Rz Ry Rx", "rad")
        for name, unit, description, bounds in SCALARS:
            par(name, getattr(arm, name), description, unit, **bounds)
        par("load_cell_latency", 0.0, "base load cell: delay from sampling the wrench to its output F_meas_*",
            "s", min=0.0)
        par("load_cell_sigma_force", 0.0, "base load cell: noise standard deviation of F_meas_X .. _Z", "N",
            min=0.0)
        par("load_cell_sigma_moment", 0.0, "base load cell: noise standard deviation of F_meas_K .. _N", "N.m",
            min=0.0)
        par("load_cell_seed", 0, "base load cell: seed of its noise", kind=int, min=0)
        par("servo_substeps", arm.servo_substeps, "RK4 sub-steps of the servos per step", kind=int, min=1)
        par("strips", arm.strips, "strips per link of the drag integral", kind=int, min=1)
        par("joint_drive", SERVO, "joint drive: 0 servos towards q_ref_* (M11), 1 prescribed motion (the joints "
            "are q_set_*, qd_set_*, qdd_set_* at every communication point)", kind=int, min=SERVO, max=PRESCRIBED)
        for j in range(N_JOINTS):
            par(f"q_min[{j + 1}]", arm.q_min[j], f"lower limit of joint {j + 1}", "rad")
            par(f"q_max[{j + 1}]", arm.q_max[j], f"upper limit of joint {j + 1}", "rad")
        for field, unit in DH_ARRAYS:
            for j in range(N_JOINTS):
                par(f"dh_{field}[{j + 1}]", getattr(arm, field)[j], f"standard DH {field} of row {j + 1}", unit)
        for field, name, unit, description in LINK_ARRAYS:
            values = getattr(arm, field)
            for i in range(N_LINKS):
                if values.ndim == 1:
                    par(f"{name}[{i}]", values[i], description.format(i=i), unit,
                        **({"min": 0.0} if field in ("mass", "volume") else {}))
                else:
                    for k, axis in enumerate(XYZ):
                        par(f"{name}[{i},{k + 1}]", values[i, k], description.format(i=i, axis=axis), unit)

    def arm_data(self):
        """ArmData from the current parameter values."""
        p = self.par
        changes = {name: p[name] for name, *_ in SCALARS}
        changes.update(servo_substeps=p["servo_substeps"], strips=p["strips"],
                       mount_r=[p[f"mount_{a}"] for a in XYZ],
                       mount_rpy=[p["mount_phi"], p["mount_theta"], p["mount_psi"]],
                       q_min=[p[f"q_min[{j}]"] for j in JOINTS], q_max=[p[f"q_max[{j}]"] for j in JOINTS])
        changes.update({field: [p[f"dh_{field}[{j}]"] for j in JOINTS] for field, _ in DH_ARRAYS})
        for field, name, *_ in LINK_ARRAYS:
            if getattr(DEFAULTS, field).ndim == 1:
                changes[field] = [p[f"{name}[{i}]"] for i in range(N_LINKS)]
            else:
                changes[field] = [[p[f"{name}[{i},{k}]"] for k in (1, 2, 3)] for i in range(N_LINKS)]
        changes["rated_lift"] = p["rated_lift"]
        return DEFAULTS.with_values(**changes)

    # -- FMI --------------------------------------------------------------------------------------

    def enter_initialization_mode(self):
        self._build()           # so that outputs read in Initialization Mode are those of t = 0

    def exit_initialization_mode(self):
        self._build()           # with the parameters as they are now

    def _build(self):
        """The arm model from the parameters, in its initial pose, the grip applied."""
        p = self.par
        obj = ObjectSpec([p["object_x"], p["object_y"], p["object_z"]], p["object_mass"], p["object_density"])
        drive = p["joint_drive"]
        q0 = [p[f"q_{j}_0"] for j in JOINTS] if drive == SERVO else self.q_set
        self.model = ManipulatorModel(self.arm_data(), q0, obj, p["rho"], p["g"], drive)
        self._prescribe()
        self.model.update_grip(self.grip[0], self.eta)
        self.t_tau_sat = 0.0
        self._stamp = None
        self.load_cell = LoadCell(p["load_cell_latency"], p["load_cell_sigma_force"], p["load_cell_sigma_moment"],
                                  p["load_cell_seed"])
        self.load_cell.reset(self._outputs()[:6])

    def _prescribe(self):
        """The prescribed drive: the joints are the inputs q_set, qd_set, qdd_set as they are now."""
        if self.model.drive == PRESCRIBED:
            self.model.prescribe(self.q_set, self.qd_set, self.qdd_set)

    def step(self, current_time, step_size):
        model = self.model
        self._prescribe()
        event = model.update_grip(self.grip[0], self.eta)
        if event is not None:
            self._stamp = None
            self.log(f"t = {current_time:.3f} s: grasp {event} (jaw {1000 * model.grasp_distance:.1f} mm from "
                     f"the object, tolerance {1000 * model.arm.grasp_tolerance:.0f} mm)")
        model.step(step_size, self.q_ref)
        self._stepped += 1
        values = self._outputs()             # at the step's end, what the master reads next
        self.load_cell.sample(step_size, values[:6])
        if values[TAU_SAT] > 0.5:
            self.t_tau_sat += step_size
            values[T_TAU_SAT] = self.t_tau_sat

    def _outputs(self):
        """Every output, recomputed when the state or an input changed since the last evaluation: the
        arm's own quantities once per state, the wrench and the jaw (fed through from the vehicle's
        motion and the current) whenever those inputs change too (the master's refresh at a step's end)."""
        if self.model is None:
            return self._values
        state = (self._stepped, self.prescribed.tobytes())
        inputs = (state, self.eta.tobytes(), self.nu.tobytes(), self.nu_dot.tobytes(), self.v_c.tobytes())
        if inputs == self._stamp:
            return self._values
        model = self.model
        values = self._values
        if self._stamp is None or state != self._stamp[0]:
            self._prescribe()
            m, c, _, _ = model.dynamics.mass_properties()
            values[Q] = model.q
            values[HELD_MASS] = model.held_mass
            values[M_M] = model.dynamics.M_m[M_M_ROWS, M_M_COLS]
            values[QD] = model.qd
            values[GRASP] = (float(model.held), float(model.misses),
                             model.grasp_distance if math.isfinite(model.grasp_distance) else -1.0,
                             float(model.held_mass > model.arm.rated_lift))
            values[M_ARM] = m
            values[C_ARM] = c
        F, tau = model.wrench(self.eta, self.nu, self.nu_dot, self.v_c)
        values[F_M] = F
        values[JAW] = model.jaw_ned(self.eta)
        values[TAU] = tau
        values[TAU_SAT] = float(np.any(np.abs(tau) > model.arm.torque_limit))
        values[T_TAU_SAT] = self.t_tau_sat
        self._stamp = inputs
        return values


def _output_groups(direct, prescribed=()):
    """(names, (start, stop), description, units, depends_on) of each output group, in OUTPUTS order.
    `prescribed`: the inputs of the prescribed motion, on which the pose- and motion-dependent outputs
    depend directly when joint_drive = 1 (declared whatever the drive: ModelStructure is fixed)."""
    q_set, qd_set = [n for n in prescribed if n.startswith("q_set")], [n for n in prescribed if n.startswith("qd_set")]
    direct = [*direct, *prescribed]
    position = [*ETA, *q_set]
    groups = [
        ([f"F_{d}" for d in DOF], "wrench of arm and object on the vehicle at O', body frame (M7)", FORCE_UNITS,
         direct),
        ([f"q_{j}" for j in JOINTS], "angle of joint {i} (E, D, C, B; the URDF's zero and sign)", "rad", q_set),
        (["ee_x", "ee_y", "ee_z"], "jaw centre, NED", "m", position),
        (["held_mass"], "mass of the object held in the jaws (0: none)", "kg", ()),
        ([f"M_m_{i + 1}{j + 1}" for i, j in UPPER_TRIANGLE],
         "entry of the arm's and object's inertia (with added mass) reflected at O' (M8)",
         [inertia_unit(i, j) for i, j in UPPER_TRIANGLE], q_set),
        ([f"qd_{j}" for j in JOINTS], "rate of joint {i}", "rad/s", qd_set),
        ([f"tau_{j}" for j in JOINTS], "torque joint {i} needs for its motion under the loads (M7)", "N.m",
         direct),
        (["tau_sat"], "1 while a joint needs more than torque_limit, else 0", "1", direct),
        (["t_tau_sat"], "time spent with a joint torque above torque_limit", "s", ()),
        (["grasped"], "1 while the object is held, else 0", "1", ()),
        (["grasp_misses"], "number of jaw closings that missed the object", "1", ()),
        (["grasp_distance"], "jaw centre to object distance at the last closing (-1 before any)", "m", ()),
        (["over_rating"], "1 while the held object is heavier than rated_lift, else 0", "1", ()),
        (["m_arm"], "mass of arm and held object", "kg", ()),
        (["x_G_arm", "y_G_arm", "z_G_arm"], "centre of mass of arm and held object, body frame about O'", "m",
         q_set),
    ]
    start = 0
    for names, description, units, depends in groups:
        yield names, (start, start + len(names)), description, units, depends
        start += len(names)


OUTPUTS = [name for names, *_ in _output_groups(()) for name in names]
_SPAN = {names[0]: slice(*span) for names, span, *_ in _output_groups(())}
F_M, Q, JAW, M_M, QD, TAU = (_SPAN[n] for n in ("F_X", "q_1", "ee_x", "M_m_11", "qd_1", "tau_1"))
GRASP = slice(OUTPUTS.index("grasped"), OUTPUTS.index("over_rating") + 1)
HELD_MASS, TAU_SAT, T_TAU_SAT, M_ARM = (OUTPUTS.index(n) for n in ("held_mass", "tau_sat", "t_tau_sat", "m_arm"))
C_ARM = _SPAN["x_G_arm"]
