"""Forward and inverse kinematics of the Reach Alpha 5 on the vehicle (docs/manipulator.md, eqs M1-M3).

    T_0 = T_mount,   T_i = T_{i-1} Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),   theta_i = q_i + offset_i   (M1)

(standard DH, [KD] Table 1), all in the vehicle's body frame (FRD at O'). Link i's own frame is
P_i = T_{i-1} Rz(theta_i) (its joint's axis z_{i-1} through the origin of T_{i-1}); link 0's is T_0.
The jaw centre is the origin of T_4 (M2). Joints E, D, C, B are q_1 .. q_4 with the URDF's zero and sign.
`chain` is a `@kernel` (fmus/common/jit.py); ArmPose holds its result.
"""
import math

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import R_zyx
from .data import N_JOINTS


@kernel
def chain(q, d, a, alpha, offset, tool_offset, R0, p0, R, p, axis, point, R_jaw, p_jaw):
    """Eq M1 into the given arrays: R (5, 3, 3) and p (5, 3) of the links' frames P_0 .. P_4, the joints'
    axes and points (4, 3), the jaw frame R_jaw (3, 3) and the jaw centre p_jaw (3,) (M2)."""
    Rc = R0.copy()
    pc = p0.copy()
    R[0] = Rc
    p[0] = pc
    for i in range(q.shape[0]):
        axis[i] = Rc[:, 2]
        point[i] = pc
        c, s = math.cos(q[i] + offset[i]), math.sin(q[i] + offset[i])
        Rn = np.empty((3, 3))
        for r in range(3):                                   # Rc Rz(theta_i)
            Rn[r, 0] = Rc[r, 0] * c + Rc[r, 1] * s
            Rn[r, 1] = -Rc[r, 0] * s + Rc[r, 1] * c
            Rn[r, 2] = Rc[r, 2]
        R[i + 1] = Rn
        p[i + 1] = pc
        pn = pc + Rn[:, 0] * a[i] + Rn[:, 2] * d[i]
        ca, sa = math.cos(alpha[i]), math.sin(alpha[i])
        Rc = np.empty((3, 3))
        for r in range(3):                                   # Rn Rx(alpha_i)
            Rc[r, 0] = Rn[r, 0]
            Rc[r, 1] = Rn[r, 1] * ca + Rn[r, 2] * sa
            Rc[r, 2] = -Rn[r, 1] * sa + Rn[r, 2] * ca
        pc = pn
    c, s = math.cos(tool_offset), math.sin(tool_offset)
    for r in range(3):
        R_jaw[r, 0] = Rc[r, 0] * c + Rc[r, 1] * s
        R_jaw[r, 1] = -Rc[r, 0] * s + Rc[r, 1] * c
        R_jaw[r, 2] = Rc[r, 2]
    p_jaw[:] = pc


class ArmPose:
    """The chain at joint angles q (M1): for link i = 0..4 its frame (R[i], p[i]) in the vehicle frame,
    for joint j = 1..4 its axis axis[j-1] through point[j-1], and the jaw frame (R_jaw, p_jaw)."""

    __slots__ = ("R", "p", "axis", "point", "R_jaw", "p_jaw")

    def __init__(self, arm, q):
        self.R = np.empty((N_JOINTS + 1, 3, 3))
        self.p = np.empty((N_JOINTS + 1, 3))
        self.axis = np.empty((N_JOINTS, 3))
        self.point = np.empty((N_JOINTS, 3))
        self.R_jaw, self.p_jaw = np.empty((3, 3)), np.empty(3)
        chain(np.asarray(q, dtype=float), arm.d, arm.a, arm.alpha, arm.offset, arm.tool_offset,
              R_zyx(*arm.mount_rpy), arm.mount_r, self.R, self.p, self.axis, self.point, self.R_jaw, self.p_jaw)

    def to_vehicle(self, i, points):
        """Points (n, 3) given in link i's frame, in the vehicle frame."""
        return self.p[i] + np.asarray(points, dtype=float) @ self.R[i].T


def jaw_centre(arm, q):
    """The jaw centre in the vehicle frame (M2)."""
    return ArmPose(arm, q).p_jaw


def to_ned(eta, points):
    """A point (3,) or points (n, 3) of the vehicle frame in NED for the vehicle at eta = [x y z phi theta
    psi]: eta[:3] + R_zyx(phi, theta, psi) p."""
    eta, points = np.asarray(eta, dtype=float), np.asarray(points, dtype=float)
    R = R_zyx(eta[3], eta[4], eta[5])
    return eta[:3] + (R @ points if points.ndim == 1 else points @ R.T)


def jaw_ned(arm, q, eta):
    """The jaw centre in NED for the vehicle at eta = [x y z phi theta psi]."""
    return to_ned(eta, jaw_centre(arm, q))


def jaw_residual(arm, x, q_rest, target):
    """(r, J): the jaw centre at q = [x, q_rest] minus `target`, and its Jacobian in x, column j the velocity
    z_j x (p_jaw - o_j) of the jaw centre turning about joint j's axis z_j through o_j (M1, M2)."""
    pose = ArmPose(arm, np.concatenate((x, q_rest)))
    n = x.shape[0]
    return pose.p_jaw - target, np.cross(pose.axis[:n], pose.p_jaw - pose.point[:n]).T


IK_ITERATIONS = 200       # of the Levenberg-Marquardt loop: a reachable target takes about 10


def levenberg_marquardt(arm, x, q_rest, target, limits=None):
    """(x, r): joint angles x of E, D, C from `x` that minimise |r|, r = jaw_residual(...)[0]. The step
    (J^T J + mu I) dx = -J^T r, projected onto limits = (lower, upper) when given, is taken when it lowers
    |r| (mu then falls tenfold) and refused otherwise (mu grows tenfold), until a taken step moves no angle
    by more than 1e-15 rad or mu leaves no step to take."""
    r, J = jaw_residual(arm, x, q_rest, target)
    mu = 1e-3 * float(np.max(np.sum(J * J, axis=0)))
    for _ in range(IK_ITERATIONS):
        x_new = x + np.linalg.solve(J.T @ J + mu * np.eye(x.shape[0]), -(J.T @ r))
        if limits is not None:
            x_new = np.clip(x_new, *limits)
        r_new, J_new = jaw_residual(arm, x_new, q_rest, target)
        if r_new @ r_new < r @ r:
            moved = float(np.max(np.abs(x_new - x)))
            x, r, J, mu = x_new, r_new, J_new, mu / 10.0
            if moved <= 1e-15:
                break
        elif np.array_equal(x_new, x) or mu > 1e30:
            break
        else:
            mu *= 10.0
    return x, r


def inverse_kinematics(arm, target, q_guess, tol=1e-6):
    """Joint angles putting the jaw centre at `target` (vehicle frame) within the joint limits (M3).

    The jaw centre lies on joint B's axis, so E, D and C place it and q_4 stays at q_guess[3]. From q_guess
    (inside the limits), Levenberg-Marquardt unbounded: a square system, whose root near the guess it finds
    even where the path to it leaves the limits for a while; only when that root lies outside the limits,
    again with every step projected onto them. Raises ValueError, with the distance left, when the target is
    out of reach.
    """
    q_guess = np.asarray(q_guess, dtype=float)
    target = np.asarray(target, dtype=float)
    lower, upper = arm.q_min[:3], arm.q_max[:3]
    start = np.clip(q_guess[:3], lower + 1e-9, upper - 1e-9)
    x, r = levenberg_marquardt(arm, start, q_guess[3:], target)
    if np.any(x < lower) or np.any(x > upper):
        x, r = levenberg_marquardt(arm, start, q_guess[3:], target, (lower, upper))
    miss = float(np.linalg.norm(r))
    if miss > tol:
        raise ValueError(f"the jaw cannot reach {target.round(4).tolist()} m (vehicle frame) within the joint "
                         f"limits: the closest pose leaves {1000 * miss:.1f} mm")
    return np.concatenate((x, q_guess[3:]))
