"""The manipulator unit's model: joint servos (servo.py, M11) or prescribed joint motion, the dynamics on
the moving vehicle (dynamics.py, M4-M10) and the object with its grasp (M12), without any FMI code.

Joint drive: SERVO (0) integrates the servos of M11 towards q_ref; PRESCRIBED (1) has no joint state of
its own: at every communication point the joints are (q, qd, qdd) as given (`prescribe`, e.g. a replayed
record with its rates and accelerations from a smoothing spline), and the dynamics use them as they are
(docs/manipulator.md, "Prescribed motion").

Grasp (M12): the object lies at a NED point. When `grip` rises through 0.5 (the jaws close) at a
communication point, the object is held if the jaw centre is within `grasp_tolerance` of it; from then
on it is a body of the chain at the jaw centre (weight, buoyancy, inertia, added mass, drag). A closing
that misses counts in `misses` and leaves the object where it lies. When `grip` falls through 0.5 the
jaws open and a held object is released where the jaw is.
"""
import math

import numpy as np

from .data import N_JOINTS
from .dynamics import ArmDynamics
from .kinematics import to_ned
from .servo import JointServos

GRIP_CLOSED = 0.5          # grip >= this: the jaws are closed
SERVO, PRESCRIBED = 0, 1   # joint drives


class ObjectSpec:
    """The object on the sea bed: NED position (m), mass (kg), density (kg/m^3)."""

    def __init__(self, position, mass, density):
        self.position = np.array(position, dtype=float)
        self.mass, self.density = float(mass), float(density)
        if self.position.shape != (3,) or not np.all(np.isfinite(self.position)):
            raise ValueError(f"the object's position must be 3 finite NED coordinates, got {position}")
        if not (math.isfinite(self.mass) and self.mass >= 0.0):
            raise ValueError(f"the object's mass must be finite and >= 0 kg, got {mass}")
        if not (math.isfinite(self.density) and self.density > 0.0):
            raise ValueError(f"the object's density must be finite and > 0 kg/m3, got {density}")


class ManipulatorModel:
    """State of the arm (servos, jaws, held object) and its wrench on the vehicle."""

    def __init__(self, arm, q0, obj, rho, g, drive=SERVO):
        if not (math.isfinite(rho) and rho >= 0.0 and math.isfinite(g) and g >= 0.0):
            raise ValueError(f"rho and g must be finite and >= 0, got rho = {rho}, g = {g}")
        if drive not in (SERVO, PRESCRIBED):
            raise ValueError(f"the joint drive must be {SERVO} (servos) or {PRESCRIBED} (prescribed), got {drive}")
        self.arm, self.obj, self.rho, self.g = arm, obj, float(rho), float(g)
        self.drive = drive
        self.servos = JointServos(arm, q0) if drive == SERVO else None
        self._prescribed = [np.array(q0, dtype=float), np.zeros(N_JOINTS), np.zeros(N_JOINTS)]
        self.closed = False
        self.held = False
        self.misses = 0
        self.grasp_distance = math.nan      # jaw centre to object at the last closing, m
        self.qdd_mean = np.zeros(N_JOINTS)  # the servos' mean acceleration over the last step (M14)
        self._dynamics = None               # ArmDynamics of the current pose, made on demand

    @property
    def q(self):
        """The joint angles: the servos' or the prescribed ones."""
        return self.servos.q if self.servos is not None else self._prescribed[0]

    @property
    def qd(self):
        return self.servos.qd if self.servos is not None else self._prescribed[1]

    @property
    def qdd(self):
        """The joint accelerations the wrench uses: the servos' mean over the last step (M14) or the
        prescribed ones."""
        return self.qdd_mean if self.servos is not None else self._prescribed[2]

    def prescribe(self, q, qd, qdd):
        """The joints' state now (PRESCRIBED drive): angles, rates and accelerations, taken as given (no
        clipping to the joint limits, no rate limit)."""
        if self.servos is not None:
            raise ValueError("prescribe() needs the prescribed joint drive; this model has servos")
        q = np.array(q, dtype=float)
        if not np.array_equal(q, self._prescribed[0]):
            self._dynamics = None
        self._prescribed = [q, np.array(qd, dtype=float), np.array(qdd, dtype=float)]

    @property
    def held_mass(self):
        return self.obj.mass if self.held else 0.0

    @property
    def dynamics(self):
        """ArmDynamics at the current joint angles and held object."""
        if self._dynamics is None:
            self._dynamics = ArmDynamics(self.arm, self.q, self.rho, self.g, self.held_mass,
                                         self.obj.density)
        return self._dynamics

    def jaw_ned(self, eta):
        return to_ned(eta, self.dynamics.pose.p_jaw)

    def update_grip(self, grip, eta):
        """Eq M12 at a communication point: close or open the jaws; returns 'held', 'missed',
        'released' or None."""
        closing = grip >= GRIP_CLOSED
        if closing == self.closed:
            return None
        self.closed = closing
        if closing:
            jaw = self.jaw_ned(eta)
            self.grasp_distance = float(np.linalg.norm(jaw - self.obj.position))
            if self.grasp_distance <= self.arm.grasp_tolerance and self.obj.mass > 0.0:
                self.held = True
                self._dynamics = None
                return "held"
            self.misses += 1
            return "missed"
        if self.held:
            self.obj.position = self.jaw_ned(eta)
            self.held = False
            self._dynamics = None
            return "released"
        return None

    def step(self, h, q_ref):
        """Advance the servos by h with q_ref held (M11); qdd_mean becomes the step's mean joint
        acceleration (qd_{k+1} - qd_k) / h. With the prescribed drive the joints have no state: nothing
        to advance (the next `prescribe` gives the joints at the step's end)."""
        if self.servos is None:
            return
        qd = self.servos.qd
        self.servos.step(h, q_ref)
        self.qdd_mean = (self.servos.qd - qd) / h
        self._dynamics = None

    def wrench(self, eta, nu, nu_dot, v_c):
        """(F_m, tau) at the current state for the vehicle's eta, nu, nu_dot and the NED current v_c.

        The joint accelerations are the mean of the last step (M14, docs/manipulator.md "Coupling"): a
        servo whose reference is held over each step accelerates in a saw-tooth within the step, and the
        acceleration at its start would hand the vehicle the tooth's peak for the whole next step, a
        bias that accumulates (free floating: 0.1 kg m/s of momentum over the unfolding at 10 ms); the
        mean hands it the momentum the joints really exchanged, one step later. With the prescribed
        drive: the prescribed qd and qdd.
        """
        return self.dynamics.wrench(eta, nu, nu_dot, self.qd, self.qdd, v_c)
