"""A test-only reference: vehicle and arm integrated together as one body of equations (no exchange),

    (M + M_m(q)) nu_dot = F_t + F_c - C(nu) nu - D(nu) nu - g(eta) + F_m0(eta, nu, q, qd, qdd)     (eq 1 + M13)
    eta_dot = J(eta) nu,   q_dot = qd,   qd_dot = qdd(q, qd, q_ref)                            (eq 2, M11)

with the same functions as the units (the vehicle's nu_dot with its body array, the arm's Newton-Euler
wrench at zero base acceleration and its reflected inertia, the servos' law), every quantity evaluated at
every RK4 stage. The slave has the vehicle's and the arm's interface in one unit, so a mission scenario
can put it in place of the pair.
"""
import numpy as np

from fmus.common.fmi import UnitSlave
from fmus.common.kinematics import eta_dot
from fmus.common.sname import DOF, ETA, ETA_UNITS, FORCE_UNITS, NU, NU_UNITS
from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.model import ManipulatorModel, ObjectSpec
from fmus.manipulator.schedule import OBJECT, STOW
from fmus.vehicle.equations import M_b, nu_dot, pack_body
from fmus.vehicle.parameters import with_payload
from fmus.vehicle.slave import NO_ARM

ZERO3, ZERO4, ZERO6 = np.zeros(3), np.zeros(4), np.zeros(6)


class VehicleArm:
    """State [eta, nu, q, qd] of vehicle and arm; the grasp as the arm unit does it (ManipulatorModel)."""

    def __init__(self, vehicle_params, arm, eta0, q0, obj, substeps):
        self.par, self.substeps = vehicle_params, substeps
        self.arm_model = ManipulatorModel(arm, q0, obj, vehicle_params.rho, vehicle_params.g)
        self.x = np.concatenate((eta0, ZERO6))
        props = with_payload(vehicle_params, 0.0)
        self.M = M_b(props.m, props.r_G, props.I_O) + vehicle_params.M_a
        p = vehicle_params
        self.body_rest = (props.m, props.r_G, props.I_O, props.W, props.W_w, props.r_B, p.M_a, p.D_l, p.D_q)

    def derivative(self, x, q, qd, q_ref, force):
        """d/dt of ([eta, nu], q, qd) with the arm's wrench and inertia at this state."""
        model = self.arm_model
        eta, nu = x[:6], x[6:]
        qdd = model.servos.acceleration(q, qd, q_ref)
        dynamics = ArmDynamics(model.arm, q, model.rho, model.g, model.held_mass, model.obj.density)
        F0, _ = dynamics.wrench(eta, nu, ZERO6, qd, qdd, ZERO3)
        body = pack_body(*self.body_rest, np.linalg.inv(self.M + dynamics.M_m))
        return np.concatenate((eta_dot(eta, nu), nu_dot(eta, nu, force + F0, body))), qd, qdd

    def step(self, h, q_ref, force):
        """One communication step: `substeps` RK4 steps of the whole state, inputs held."""
        servos = self.arm_model.servos
        q_ref = np.clip(q_ref, servos.arm.q_min, servos.arm.q_max)
        x, q, qd = self.x, servos.q, servos.qd
        dt = h / self.substeps
        for _ in range(self.substeps):
            k1 = self.derivative(x, q, qd, q_ref, force)
            k2 = self.derivative(x + 0.5 * dt * k1[0], q + 0.5 * dt * k1[1], qd + 0.5 * dt * k1[2], q_ref, force)
            k3 = self.derivative(x + 0.5 * dt * k2[0], q + 0.5 * dt * k2[1], qd + 0.5 * dt * k2[2], q_ref, force)
            k4 = self.derivative(x + dt * k3[0], q + dt * k3[1], qd + dt * k3[2], q_ref, force)
            x, q, qd = (v + dt / 6.0 * (a + 2.0 * (b + c) + d) for v, a, b, c, d in zip((x, q, qd), k1, k2, k3, k4))
        self.x = x
        servos.q, servos.qd = q, qd
        self.arm_model._dynamics = None


class MonolithicVehicleArm(UnitSlave):
    """The vehicle and arm pair as one unit: the vehicle's inputs and outputs and the arm's."""

    description = "test reference: vehicle without arm and Reach Alpha 5 integrated together"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.tau, self.F_c, self.V_c = np.zeros(6), np.zeros(6), np.zeros(3)
        self.payload = np.zeros(1)
        self.q_ref, self.grip = np.array(STOW), np.zeros(1)
        self.inputs([f"tau_{d}" for d in DOF], self.tau, "thrust", FORCE_UNITS)
        self.inputs([f"F_c_{d}" for d in DOF], self.F_c, "cable", FORCE_UNITS)
        self.inputs(["V_c_N", "V_c_E", "V_c_D"], self.V_c, "current (must be 0)", "m/s")
        self.inputs(["payload_mass"], self.payload, "lumped payload (must be 0)", "kg")
        self.inputs([f"q_ref_{j}" for j in range(1, 5)], self.q_ref, "joint reference", "rad")
        self.inputs(["grip"], self.grip, "jaw command", "1")
        self.parameter("z_0", 0.0, "initial depth", "m")
        self.parameter("object_mass", 1.0, "object mass", "kg")
        self.parameter("substeps", 2, "RK4 steps per communication step", kind=int)
        self.y = np.zeros(13)
        self.outputs(list(ETA) + list(NU), lambda: self.y[:12], "vehicle state", ETA_UNITS + NU_UNITS,
                     depends_on=())
        self.outputs(["held_mass"], lambda: self.y[12:], "held mass", "kg", depends_on=())
        self.state = None

    def exit_initialization_mode(self):
        eta0 = np.array([0.0, 0.0, self.par["z_0"], 0.0, 0.0, 0.0])
        obj = ObjectSpec(OBJECT, self.par["object_mass"], 2700.0)
        self.state = VehicleArm(NO_ARM, ArmData.from_yaml(), eta0, STOW, obj, self.par["substeps"])
        self.y = np.concatenate((self.state.x, [0.0]))

    def step(self, current_time, step_size):
        if self.V_c.any() or self.payload.any():
            raise ValueError("the monolithic reference runs in still water without a lumped payload")
        state = self.state
        state.arm_model.update_grip(self.grip[0], state.x[:6])
        state.step(step_size, self.q_ref, self.tau + self.F_c)
        self.y = np.concatenate((state.x, [state.arm_model.held_mass]))
