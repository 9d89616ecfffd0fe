"""The joint servos (docs/manipulator.md, "Servos", eq M11): a saturated position loop over a first-order
velocity loop, per joint,

    qd_c = sat_{omega_max}(K_p (q_ref - q)),    qdd = (qd_c - qd) / T_v                              (M11)

the independent-joint position control of Spong, Hutchinson & Vidyasagar (Robot Modeling and Control,
2006, ch. 8: a proportional position loop around a velocity-controlled, high-ratio geared actuator),
with the rate limit of the joints (0.5 rad/s, URDF). The gear ratios of 340-1754 ([KD] Table 4) make
the joints non-backdrivable, so the load does not change the motion: the torque each joint needs is
computed by the dynamics (M7) and reported, with its saturation, but does not feed back. q_ref is
clipped to the joint limits; q is integrated by RK4 with the reference held over the step (`@kernel`s).
"""
import numpy as np

from ..common.jit import kernel


@kernel
def servo_acceleration(q, qd, target, K_p, rate_limit, T_v):
    """qdd of eq M11 for a reference `target` already within the joint limits."""
    qd_c = np.minimum(np.maximum(K_p * (target - q), -rate_limit), rate_limit)
    return (qd_c - qd) / T_v


@kernel
def servo_rk4(q, qd, target, K_p, rate_limit, T_v, h, n):
    """(q, qd) after h: n RK4 steps of eq M11 with the reference held."""
    dt = h / n
    for _ in range(n):
        k1q, k1v = qd, servo_acceleration(q, qd, target, K_p, rate_limit, T_v)
        k2q = qd + 0.5 * dt * k1v
        k2v = servo_acceleration(q + 0.5 * dt * k1q, k2q, target, K_p, rate_limit, T_v)
        k3q = qd + 0.5 * dt * k2v
        k3v = servo_acceleration(q + 0.5 * dt * k2q, k3q, target, K_p, rate_limit, T_v)
        k4q = qd + dt * k3v
        k4v = servo_acceleration(q + dt * k3q, k4q, target, K_p, rate_limit, T_v)
        q = q + dt / 6.0 * (k1q + 2.0 * (k2q + k3q) + k4q)
        qd = qd + dt / 6.0 * (k1v + 2.0 * (k2v + k3v) + k4v)
    return q, qd


class JointServos:
    """State (q, qd) of the four joint servos of eq M11."""

    def __init__(self, arm, q0):
        self.arm = arm
        self.q = np.clip(np.asarray(q0, dtype=float), arm.q_min, arm.q_max)
        self.qd = np.zeros_like(self.q)

    def acceleration(self, q, qd, q_ref):
        """qdd of eq M11."""
        arm = self.arm
        return servo_acceleration(q, qd, np.clip(q_ref, arm.q_min, arm.q_max), arm.position_gain,
                                  arm.rate_limit, arm.velocity_time_constant)

    def step(self, h, q_ref):
        """Advance (q, qd) by h with q_ref held: `servo_substeps` RK4 steps."""
        arm = self.arm
        target = np.clip(np.asarray(q_ref, dtype=float), arm.q_min, arm.q_max)
        self.q, self.qd = servo_rk4(self.q, self.qd, target, arm.position_gain, arm.rate_limit,
                                    arm.velocity_time_constant, float(h), arm.servo_substeps)
