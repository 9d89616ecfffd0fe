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
    return np.array(_R_rows(phi, theta, psi))


@kernel
def _R_rows(phi, theta, psi):
    """The rows of R_zyx as plain floats (scalar math: this runs at every integrator stage)."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return ((cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth),
            (spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi),
            (-sth, cth * sphi, cth * cphi))


def T_zyx(phi, theta):
    """Euler-angle rate matrix, [phi_dot theta_dot psi_dot] = T [p q r] (angular part of J in eq 2)."""
    return np.array(_T_rows(phi, theta))


@kernel
def _T_rows(phi, theta):
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, tth = math.cos(theta), math.tan(theta)
    return ((1.0, sphi * tth, cphi * tth),
            (0.0, cphi, -sphi),
            (0.0, sphi / cth, cphi / cth))


def T_zyx_inv(phi, theta):
    """Closed-form inverse of T_zyx: [p q r] = T^-1 [phi_dot theta_dot psi_dot]."""
    return J_inv(np.array([0.0, 0.0, 0.0, phi, theta, 0.0]))[3:, 3:]


def J(eta):
    """J(eta) of eq (2): the 6 x 6 transformation from body velocities nu to eta_dot."""
    return jacobians(np.asarray(eta, dtype=float), _ZERO6)[0]


@kernel
def eta_dot(eta, nu):
    """eta_dot = J(eta) nu, eq (2), without forming J (the vehicle evaluates it at every RK4 stage)."""
    phi, theta, psi = eta[3], eta[4], eta[5]
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = _R_rows(phi, theta, psi)
    (_, t12, t13), (_, t22, t23), (_, t32, t33) = _T_rows(phi, theta)
    return np.array((r11 * u + r12 * v + r13 * w, r21 * u + r22 * v + r23 * w, r31 * u + r32 * v + r33 * w,
                     p + t12 * q + t13 * r, t22 * q + t23 * r, t32 * q + t33 * r))


def J_inv(eta):
    """J^-1(eta) in closed form: blockdiag(R^T, T^-1) (used by eqs 20 and 25)."""
    return jacobians(np.asarray(eta, dtype=float), _ZERO6)[1]


def J_inv_dot(eta, eta_dot):
    """d/dt J^-1(eta) for a given eta_dot, analytically (needed by eqs 23 and 25)."""
    return jacobians(np.asarray(eta, dtype=float), np.asarray(eta_dot, dtype=float))[2]


@kernel
def jacobians(eta, eta_dot):
    """J(eta) of eq (2), J^-1(eta) = blockdiag(R^T, T^-1) (eqs 20, 25) and d/dt J^-1(eta) for the given
    eta_dot (eqs 23, 25), as three (6, 6) arrays, from the rows of R and T (the controller's kinematics).

    d(R^T)/dt = -S(omega_b) R^T with omega_b = T^-1 Theta_dot (Fossen 1994, eq 2.27), and T^-1 is
    differentiated entry by entry in phi and theta.
    """
    phi, theta = eta[3], eta[4]
    phi_dot, theta_dot, psi_dot = eta_dot[3], eta_dot[4], eta_dot[5]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    R = _R_rows(phi, theta, eta[5])
    T = _T_rows(phi, theta)
    T_inv = ((1.0, 0.0, -sth), (0.0, cphi, cth * sphi), (0.0, -sphi, cth * cphi))
    T_inv_dot = ((0.0, 0.0, -cth * theta_dot),
                 (0.0, -sphi * phi_dot, -sth * sphi * theta_dot + cth * cphi * phi_dot),
                 (0.0, -cphi * phi_dot, -sth * cphi * theta_dot - cth * sphi * phi_dot))
    w1 = phi_dot - sth * psi_dot                          # omega_b = T^-1 Theta_dot
    w2 = cphi * theta_dot + cth * sphi * psi_dot
    w3 = -sphi * theta_dot + cth * cphi * psi_dot
    S = ((0.0, -w3, w2), (w3, 0.0, -w1), (-w2, w1, 0.0))
    J_ = np.empty((6, 6))
    J_inv_ = np.empty((6, 6))
    J_inv_dot_ = np.empty((6, 6))
    for i in range(6):
        for j in range(6):
            J_[i, j] = J_inv_[i, j] = J_inv_dot_[i, j] = 0.0
    for i in range(3):
        for j in range(3):
            J_[i, j], J_[3 + i, 3 + j] = R[i][j], T[i][j]
            J_inv_[i, j], J_inv_[3 + i, 3 + j] = R[j][i], T_inv[i][j]
            J_inv_dot_[i, j] = -(S[i][0] * R[j][0] + S[i][1] * R[j][1] + S[i][2] * R[j][2])
            J_inv_dot_[3 + i, 3 + j] = T_inv_dot[i][j]
    return J_, J_inv_, J_inv_dot_
