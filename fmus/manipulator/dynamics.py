"""Dynamics of the arm on the moving vehicle: recursive Newton-Euler (RNEA) in spatial vectors
(Featherstone 2008, ch. 5, table 5.1; on a floating base, Antonelli, Underwater Robots, 3rd ed. 2014,
ch. 6), with the hydrodynamic loads of each link relative to the water (docs/manipulator.md, eqs M4-M10).

All vectors are in the vehicle's body frame at O' (fmus/common/spatial.py). Link 0 is the arm's base
(fixed to the vehicle), links 1..4 the moving links, link i moved by joint i on its parent
p = lambda(i) = PARENTS[i] (data.py: i - 1, a serial chain); the bodies are the links and a held object,
one more body on link 4.

    V_0 = nu,  A_0 = nu_dot;  V_i = V_p + S_i qd_i,  A_i = A_p + S_i qdd_i + V_p x S_i qd_i                 (M4)
    f_i = I_i A_i + V_i x* I_i V_i + M_Ai A_ri + V_ri x* M_Ai V_ri - f_Di - f_Wi - f_Bi                   (M5)
    V_ri = V_i - V_c,  A_ri = A_i + V_i x V_c,  V_c = [R^T v_c; 0]   (Fossen 2011, eq 10.1, per link)    (M6)
    wrench on the vehicle  F_m = -sum_i f_i;  joint torque  tau_j = S_j^T sum_{i >= j} f_i                  (M7)
    F_m = F_m0 - M_m A_0,   M_m = sum_i (I_i + M_Ai)  (the arm's inertia reflected at O')                  (M8)

S_j = [p_j x s_j; s_j] is joint j's axis s_j through p_j. f_Wi and f_Bi are the link's weight at its
centre of mass and its buoyancy at its centre of buoyancy (M9); f_Di is Morison's drag on the link as a
cylinder, by strips, normal to its axis, or on the object as a sphere (M10); M_Ai is Morison's added
mass of the cylinder (C_A rho pi D^2/4 per unit length, normal to the axis, with its strip-integrated
rotational part) or of the sphere. The Kirchhoff form of eq M5 for the added mass is the link-level
counterpart of the vehicle's C_a (eq 9).

The passes are pinocchio's (algorithm/rnea.hxx): `forward_pass` from the base out (M4, its
RneaForwardStep), `link_forces` (M5, M6, M9, M10 for each body, summed on its link) and `backward_pass`
from the tip in (M7, its RneaBackwardStep); `arm_loads` composes them. Every vector being at O', no
transform between a link and its parent appears (pinocchio's liMi). `arm_bodies` builds one pose's
`Bodies`, the model of the passes. The equations are `@kernel`s (fmus/common/jit.py); ArmDynamics holds
one pose's screws and bodies.
"""
import math
from typing import NamedTuple

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import R_rows
from ..common.linalg import matvec
from ..common.spatial import crf_times, crm_times, cross, mat3vec, shift_inertia
from .data import N_JOINTS, N_LINKS, PARENTS
from .kinematics import ArmPose

HOLDING_LINK = N_LINKS - 1      # link 4, whose jaws hold the object


class Bodies(NamedTuple):
    """The bodies at one pose (arm_bodies), all in the vehicle frame at O': body k < N_LINKS is link k, the
    last one (with an object held) the object. Arrays over the bodies; numba takes it as a named tuple."""

    link: np.ndarray            # (n,) int: the link the body moves with (the object: HOLDING_LINK)
    mass: np.ndarray            # (n,) kg
    volume: np.ndarray          # (n,) m^3, displaced
    com: np.ndarray             # (n, 3) m, centre of mass c
    cob: np.ndarray             # (n, 3) m, centre of buoyancy b
    inertia: np.ndarray         # (n, 6, 6) spatial inertia I at O'
    added_mass: np.ndarray      # (n, 6, 6) added mass M_A at O'
    seg_start: np.ndarray       # (n, 3) m, the drag segment's start (the object: its centre)
    seg_end: np.ndarray         # (n, 3) m, its end (the object: its centre)
    radius: np.ndarray          # (n,) m, the object's radius, 0 for a link


@kernel
def cylinder_inertia(m, e, D, L):
    """Spatial inertia at its centre of a solid cylinder of mass m, unit axis e, diameter D, length L."""
    out = np.zeros((6, 6))
    axial, normal = m * D * D / 8.0, m * (3.0 * (D / 2.0) ** 2 + L * L) / 12.0
    for i in range(3):
        out[i, i] = m
        for j in range(3):
            out[3 + i, 3 + j] = (axial - normal) * e[i] * e[j] + (normal if i == j else 0.0)
    return out


@kernel
def cylinder_added_mass(rho, C_A, e, D, L):
    """Morison added mass of a cylinder at its centre, normal to its axis e (strip theory): translation
    m_a (1 - e e^T), rotation about the normal axes m_a L^2/12 (1 - e e^T), m_a = C_A rho pi D^2 L / 4."""
    m_a = C_A * rho * math.pi * D * D / 4.0 * L
    out = np.zeros((6, 6))
    for i in range(3):
        for j in range(3):
            n_ij = (1.0 if i == j else 0.0) - e[i] * e[j]
            out[i, j] = m_a * n_ij
            out[3 + i, 3 + j] = m_a * L * L / 12.0 * n_ij
    return out


@kernel
def screws(point, axis):
    """The joints' motion subspaces S_j = [p_j x s_j; s_j] (eq M4), as rows (4, 6)."""
    out = np.empty((point.shape[0], 6))
    for j in range(point.shape[0]):
        out[j, :3] = cross(point[j], axis[j])
        out[j, 3:] = axis[j]
    return out


@kernel
def arm_bodies(R, p, p_jaw, mass, com, volume, cob, cyl_start, cyl_end, D, C_A, rho,
               held_mass, held_density, object_C_A):
    """The Bodies at one pose (links' frames R, p and jaw centre p_jaw of ArmPose): each link a cylinder
    from cyl_start to cyl_end with its centres of mass and buoyancy, and the object held, if held_mass > 0,
    a sphere at the jaw centre."""
    n = N_LINKS + (1 if held_mass > 0.0 else 0)
    link = np.empty(n, dtype=np.int64)
    m, vol, radius = np.empty(n), np.empty(n), np.zeros(n)
    c, b, seg_a, seg_b = np.empty((n, 3)), np.empty((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    I, M_A = np.empty((n, 6, 6)), np.empty((n, 6, 6))
    for i in range(N_LINKS):
        Ri, pi = R[i], p[i]
        a = pi + mat3vec(Ri, cyl_start[i])
        e = pi + mat3vec(Ri, cyl_end[i])
        L = math.sqrt(np.sum((e - a) ** 2))
        axis = (e - a) / L
        link[i] = i
        m[i] = mass[i]
        vol[i] = volume[i]
        c[i] = pi + mat3vec(Ri, com[i])
        b[i] = pi + mat3vec(Ri, cob[i])
        seg_a[i] = a
        seg_b[i] = e
        I[i] = shift_inertia(cylinder_inertia(mass[i], axis, D, L), c[i])
        M_A[i] = shift_inertia(cylinder_added_mass(rho, C_A, axis, D, L), 0.5 * (a + e))
    if n > N_LINKS:
        k = N_LINKS
        V = held_mass / held_density
        r = (3.0 * V / (4.0 * math.pi)) ** (1.0 / 3.0)
        link[k] = HOLDING_LINK
        m[k] = held_mass
        vol[k] = V
        radius[k] = r
        c[k] = p_jaw
        b[k] = p_jaw
        seg_a[k] = p_jaw
        seg_b[k] = p_jaw
        sphere = np.zeros((6, 6))
        added = np.zeros((6, 6))
        for j in range(3):
            sphere[j, j] = held_mass
            sphere[3 + j, 3 + j] = 0.4 * held_mass * r * r
            added[j, j] = object_C_A * rho * V
        I[k] = shift_inertia(sphere, p_jaw)
        M_A[k] = shift_inertia(added, p_jaw)
    return Bodies(link, m, vol, c, b, I, M_A, seg_a, seg_b, radius)


@kernel
def drag(Vr, seg_a, seg_b, radius, D, C_D, object_C_D, rho, strips):
    """Morison drag on one body (M10): on a link, strip by strip, -rho/2 C_D D dL |u_n| u_n with u_n the
    velocity relative to the water normal to the axis at the strip's centre; on the object (radius > 0),
    -rho/2 C_D pi r^2 |u| u at its centre. Returned as a force vector at O'."""
    out = np.zeros(6)
    if radius > 0.0:
        u = Vr[:3] + cross(Vr[3:], seg_a)
        F = -0.5 * rho * object_C_D * math.pi * radius * radius * math.sqrt(np.sum(u * u)) * u
        out[:3] = F
        out[3:] = cross(seg_a, F)
        return out
    d = seg_b - seg_a
    L = math.sqrt(np.sum(d * d))
    e = d / L
    for k in range(strips):
        r = seg_a + (k + 0.5) / strips * d
        u = Vr[:3] + cross(Vr[3:], r)
        u_n = u - np.sum(u * e) * e
        F = -0.5 * rho * C_D * D * (L / strips) * math.sqrt(np.sum(u_n * u_n)) * u_n
        out[:3] += F
        out[3:] += cross(r, F)
    return out


@kernel
def forward_pass(S, nu, nu_dot, qd, qdd):
    """(V, A) (N_LINKS, 6), eq M4 from the base out (pinocchio's RneaForwardStep): V_0 = nu, A_0 = nu_dot
    and, for link i = 1..4 on its parent p = PARENTS[i], joint i's screw S_i = S[i - 1] and rate
    qd_i = qd[i - 1]: V_i = V_p + S_i qd_i, A_i = A_p + S_i qdd_i + V_p x S_i qd_i."""
    V = np.empty((N_LINKS, 6))
    A = np.empty((N_LINKS, 6))
    V[0] = nu
    A[0] = nu_dot
    for i in range(1, N_LINKS):
        parent, j = PARENTS[i], i - 1
        Sq = S[j] * qd[j]
        V[i] = V[parent] + Sq
        A[i] = A[parent] + S[j] * qdd[j] + crm_times(V[parent], Sq)
    return V, A


@kernel
def link_forces(bodies, V, A, g_b, V_c, rho, D, C_D, object_C_D, strips):
    """f (N_LINKS, 6): row i the force at O' that link i's motion takes, with what it holds (eq M5): for
    each body on it I A_i + V_i x* I V_i + M_A A_ri + V_ri x* M_A V_ri (V_ri, A_ri of eq M6 for the
    current V_c = [R^T v_c; 0]) less its weight and buoyancy (M9, g_b = R^T [0 0 g]) and drag (M10)."""
    f_link = np.zeros((N_LINKS, 6))
    for k in range(bodies.link.shape[0]):
        i = bodies.link[k]
        I, M_A = bodies.inertia[k], bodies.added_mass[k]
        Vi, Ai = V[i], A[i]
        Vr = Vi - V_c
        Ar = Ai + crm_times(Vi, V_c)                                       # M6
        f = matvec(I, Ai) + crf_times(Vi, matvec(I, Vi)) + matvec(M_A, Ar) + crf_times(Vr, matvec(M_A, Vr))
        W = bodies.mass[k] * g_b                                           # M9
        B = rho * bodies.volume[k] * g_b
        f[:3] += -W + B
        f[3:] += -cross(bodies.com[k], W) + cross(bodies.cob[k], B)
        f -= drag(Vr, bodies.seg_start[k], bodies.seg_end[k], bodies.radius[k], D, C_D, object_C_D, rho,
                  strips)                                                  # M10
        f_link[i] += f                                                     # M5
    return f_link


@kernel
def backward_pass(S, f):
    """(F_m, tau), eq M7 from the tip in (pinocchio's RneaBackwardStep): for link i = 4..1,
    tau_i = S_i^T f_i, then f_p += f_i on its parent p = PARENTS[i], so that f_i is the force of link i
    and all it carries; F_m = -f_0. Sums into f (N_LINKS, 6) of link_forces."""
    tau = np.zeros(N_JOINTS)
    for i in range(N_LINKS - 1, 0, -1):
        tau[i - 1] = np.sum(S[i - 1] * f[i])
        f[PARENTS[i]] += f[i]
    return -f[0], tau


@kernel
def arm_loads(bodies, S, attitude, nu, nu_dot, qd, qdd, v_c, rho, g, D, C_D, object_C_D, strips):
    """(F_m, tau): eqs M4-M7 for the Bodies of arm_bodies, the joint screws S (4, 6), the vehicle's
    attitude [phi theta psi], nu and nu_dot, the joint rates qd and accelerations qdd, the NED current."""
    V, A = forward_pass(S, nu, nu_dot, qd, qdd)
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R_rows(attitude[0], attitude[1], attitude[2])
    g_b = np.array((r31 * g, r32 * g, r33 * g))                            # R^T [0 0 g]
    V_c = np.zeros(6)                                                      # [R^T v_c; 0]
    V_c[0] = r11 * v_c[0] + r21 * v_c[1] + r31 * v_c[2]
    V_c[1] = r12 * v_c[0] + r22 * v_c[1] + r32 * v_c[2]
    V_c[2] = r13 * v_c[0] + r23 * v_c[1] + r33 * v_c[2]
    return backward_pass(S, link_forces(bodies, V, A, g_b, V_c, rho, D, C_D, object_C_D, strips))


class ArmDynamics:
    """Eqs M4-M10 at one pose: joint screws, bodies and M_m (M8) are built once per pose (q, held object)."""

    def __init__(self, arm, q, rho, g, held_mass=0.0, held_density=1.0):
        self.arm, self.rho, self.g = arm, float(rho), float(g)
        self.pose = pose = ArmPose(arm, q)
        self.S = screws(pose.point, pose.axis)
        self.bodies = arm_bodies(pose.R, pose.p, pose.p_jaw, arm.mass, arm.com, arm.volume, arm.cob,
                                 arm.cyl_start, arm.cyl_end, arm.diameter, arm.C_A, self.rho,
                                 float(held_mass), float(held_density), arm.object_C_A)
        M_m = self.bodies.inertia.sum(axis=0) + self.bodies.added_mass.sum(axis=0)  # M8
        self.M_m = 0.5 * (M_m + M_m.T)            # symmetric to the last bit (the sums round unevenly)

    def wrench(self, eta, nu, nu_dot, qd, qdd, v_c):
        """(F_m, tau): the wrench of arm and object on the vehicle at O' (M7) and the joint torques."""
        arm = self.arm
        return arm_loads(self.bodies, self.S, np.asarray(eta, dtype=float)[3:6], np.asarray(nu, dtype=float),
                         np.asarray(nu_dot, dtype=float), np.asarray(qd, dtype=float),
                         np.asarray(qdd, dtype=float), np.asarray(v_c, dtype=float), self.rho, self.g,
                         arm.diameter, arm.C_D, arm.object_C_D, arm.strips)

    def momentum(self, nu, qd):
        """The spatial momentum of the arm and its object at O', sum_i I_i V_i (no added mass)."""
        link, I = self.bodies.link, self.bodies.inertia
        nu, qd = np.asarray(nu, dtype=float), np.asarray(qd, dtype=float)
        V, _ = forward_pass(self.S, nu, np.zeros(6), qd, np.zeros(N_JOINTS))       # M4's velocities
        return sum(I[k] @ V[link[k]] for k in range(len(link)))

    def mass_properties(self):
        """(mass, centre of mass, displaced volume, centre of buoyancy) of arm and object, vehicle frame."""
        m, vol, c, b = self.bodies.mass, self.bodies.volume, self.bodies.com, self.bodies.cob
        return float(m.sum()), m @ c / m.sum(), float(vol.sum()), vol @ b / vol.sum()


def static_wrench(arm, q, eta, rho, g, held_mass=0.0, held_density=1.0):
    """F_m at rest in still water: the links' (and object's) weight minus buoyancy with their moments."""
    zero = np.zeros(6)
    dynamics = ArmDynamics(arm, q, rho, g, held_mass, held_density)
    return dynamics.wrench(eta, zero, zero, np.zeros(N_JOINTS), np.zeros(N_JOINTS), np.zeros(3))[0]

