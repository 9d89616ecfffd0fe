"""Euler-angle (zyx) kinematics of eq (2), eta_dot = J(eta) nu, after Fossen (1994, sec 2.2).

eta = [x y z phi theta psi] (earth-fixed NED), nu = [u v w p q r] (body frame at O').
Only the attitude enters: J(eta) = blockdiag(R(phi, theta, psi), T(phi, theta)).
"""
import math

import numpy as np

from .jit import kernel

_ZERO6 = np.zeros(6)


def skew(a):
    """S(a), the cross-product matrix: S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]],
                     [a[2], 0.0, -a[0]],
                     [-a[1], a[0], 0.0]])


def R_zyx(phi, theta, psi):
    """Rotation body -> NED, R = Rz(psi) Ry(theta) Rx(phi) (linear part of J in eq 2)."""
    return np.array(R_rows(phi, theta, psi))


@kernel
def attitude_trig(eta):
    """(cos phi, sin phi, cos theta, sin theta, tan theta, cos psi, sin psi) of eta: the functions J(eta)
    of eq (2) and F_b(eta) of eq (12) are built of, computed once per attitude."""
    phi, theta, psi = eta[3], eta[4], eta[5]
    return (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.tan(theta),
            math.cos(psi), math.sin(psi))


@kernel
def R_rows(phi, theta, psi):
    """The rows of R_zyx as plain floats (scalar math: this runs at every integrator stage)."""
    return R_rows_of(math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi))


@kernel
def R_rows_of(cphi, sphi, cth, sth, cpsi, spsi):
    """The rows of R_zyx from the sines and cosines of phi, theta, psi."""
    return ((cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth),
            (spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi),
            (-sth, cth * sphi, cth * cphi))


def T_zyx(phi, theta):
    """Euler-angle rate matrix, [phi_dot theta_dot psi_dot] = T [p q r] (angular part of J in eq 2)."""
    return np.array(T_rows(phi, theta))


@kernel
def T_rows(phi, theta):
    """The rows of T_zyx as plain floats."""
    return T_rows_of(math.cos(phi), math.sin(phi), math.cos(theta), math.tan(theta))


@kernel
def T_rows_of(cphi, sphi, cth, tth):
    """The rows of T_zyx from cos phi, sin phi, cos theta and tan theta."""
    return ((1.0, sphi * tth, cphi * tth),
            (0.0, cphi, -sphi),
            (0.0, sphi / cth, cphi / cth))


def T_zyx_inv(phi, theta):
    """Closed-form inverse of T_zyx: [p q r] = T^-1 [phi_dot theta_dot psi_dot]."""
    return J_inv(np.array([0.0, 0.0, 0.0, phi, theta, 0.0]))[3:, 3:]


def J(eta):
    """J(eta) of eq (2): the 6 x 6 transformation from body velocities nu to eta_dot."""
    return _jacobians(eta, _ZERO6, False)[0]


@kernel
def eta_dot(eta, nu):
    """eta_dot = J(eta) nu, eq (2), as a new array (eta_dot_into)."""
    out = np.empty(6)
    eta_dot_into(attitude_trig(eta), nu, out)
    return out


@kernel
def eta_dot_into(trig, nu, out):
    """eta_dot = J(eta) nu, eq (2), into out (6,), without forming J, from trig = attitude_trig(eta) (the
    vehicle evaluates it at every RK4 stage)."""
    cphi, sphi, cth, sth, tth, cpsi, spsi = trig
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R_rows_of(cphi, sphi, cth, sth, cpsi, spsi)
    (_, t12, t13), (_, t22, t23), (_, t32, t33) = T_rows_of(cphi, sphi, cth, tth)
    out[0] = r11 * u + r12 * v + r13 * w
    out[1] = r21 * u + r22 * v + r23 * w
    out[2] = r31 * u + r32 * v + r33 * w
    out[3] = p + t12 * q + t13 * r
    out[4] = t22 * q + t23 * r
    out[5] = t32 * q + t33 * r


def J_inv(eta):
    """J^-1(eta) in closed form: blockdiag(R^T, T^-1) (used by eqs 20 and 25)."""
    return _jacobians(eta, _ZERO6, False)[1]


def J_inv_dot(eta, eta_dot):
    """d/dt J^-1(eta) for a given eta_dot, analytically (needed by eqs 23 and 25)."""
    return _jacobians(eta, eta_dot, False)[2]


def _jacobians(eta, rate, body):
    out = np.empty((3, 6, 6))
    jacobians(np.asarray(eta, dtype=float), np.asarray(rate, dtype=float), body, out)
    return out


@kernel
def jacobians(eta, rate, body, out):
    """J(eta) of eq (2), J^-1(eta) = blockdiag(R^T, T^-1) (eqs 20, 25) and d/dt J^-1(eta) (eqs 23, 25)
    into out (3, 6, 6), in that order, from the rows of R and T (the controller's kinematics).

    The time derivative is taken along eta_dot = rate, or, if body is True, along eta_dot = J(eta) rate
    (rate = nu, the controller's case: only the Euler-angle rates Theta_dot = T nu_2 enter).
    d(R^T)/dt = -S(omega_b) R^T with omega_b = T^-1 Theta_dot (Fossen 1994, eq 2.27), and T^-1 is
    differentiated entry by entry in phi and theta. Scalar code only (no array temporaries: each costs
    compile time, docs/performance.md).
    """
    phi, theta = eta[3], eta[4]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R_rows(phi, theta, eta[5])
    (t11, t12, t13), (t21, t22, t23), (t31, t32, t33) = T_rows(phi, theta)
    if body:                                              # Theta_dot = T nu_2, as in eta_dot
        p, q, r = rate[3], rate[4], rate[5]
        phi_dot, theta_dot, psi_dot = p + t12 * q + t13 * r, t22 * q + t23 * r, t32 * q + t33 * r
    else:
        phi_dot, theta_dot, psi_dot = rate[3], rate[4], rate[5]
    w1 = phi_dot - sth * psi_dot                          # omega_b = T^-1 Theta_dot
    w2 = cphi * theta_dot + cth * sphi * psi_dot
    w3 = -sphi * theta_dot + cth * cphi * psi_dot
    for a in range(3):
        for i in range(6):
            for j in range(6):
                out[a, i, j] = 0.0
    out[0, 0, 0], out[0, 0, 1], out[0, 0, 2] = r11, r12, r13              # J: R and T
    out[0, 1, 0], out[0, 1, 1], out[0, 1, 2] = r21, r22, r23
    out[0, 2, 0], out[0, 2, 1], out[0, 2, 2] = r31, r32, r33
    out[0, 3, 3], out[0, 3, 4], out[0, 3, 5] = t11, t12, t13
    out[0, 4, 3], out[0, 4, 4], out[0, 4, 5] = t21, t22, t23
    out[0, 5, 3], out[0, 5, 4], out[0, 5, 5] = t31, t32, t33
    out[1, 3, 3], out[1, 3, 4], out[1, 3, 5] = 1.0, 0.0, -sth             # J^-1: R^T and T^-1
    out[1, 4, 3], out[1, 4, 4], out[1, 4, 5] = 0.0, cphi, cth * sphi
    out[1, 5, 3], out[1, 5, 4], out[1, 5, 5] = 0.0, -sphi, cth * cphi
    out[2, 3, 5] = -cth * theta_dot                                       # d/dt T^-1
    out[2, 4, 4], out[2, 4, 5] = -sphi * phi_dot, -sth * sphi * theta_dot + cth * cphi * phi_dot
    out[2, 5, 4], out[2, 5, 5] = -cphi * phi_dot, -sth * cphi * theta_dot - cth * sphi * phi_dot
    for j in range(3):                                    # row j of R: column j of R^T and of -S R^T
        rj0, rj1, rj2 = out[0, j, 0], out[0, j, 1], out[0, j, 2]
        out[1, 0, j], out[1, 1, j], out[1, 2, j] = rj0, rj1, rj2
        out[2, 0, j] = -(-w3 * rj1 + w2 * rj2)
        out[2, 1, j] = -(w3 * rj0 - w1 * rj2)
        out[2, 2, j] = -(-w2 * rj0 + w1 * rj1)
