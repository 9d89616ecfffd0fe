"""Tracking errors (eqs 19-20), the vector d of eq (25) and the fixed-gain part of eq (24), shared by
both controllers; `tracking` is a compiled kernel (fmus/common/jit.py) writing into arrays its caller
allocates once (`tracking_arrays`)."""
import math

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import jacobians

THETA_LIMIT = np.radians(89.0)


def check_attitude(eta):
    """Raise ValueError near the Euler-angle singularity theta = +-90 deg, where J(eta) is not defined."""
    if abs(eta[4]) > THETA_LIMIT:
        raise ValueError(f"controller: pitch theta = {np.degrees(eta[4]):.2f} deg is within 1 deg of the "
                         "Euler-angle singularity (+-90 deg), J(eta) is not defined there")


def tracking_arrays():
    """The output arrays of `tracking`: (rows (8, 6), jac (3, 6, 6)), zero."""
    return np.zeros((8, 6)), np.zeros((3, 6, 6))


@kernel
def tracking(eta, nu, eta_r, eta_r_dot, eta_r_ddot, K_p, K_v, rows, jac):
    """eta_tilde (19), nu_tilde (20), d (25) and the fixed-gain part K_v nu_tilde + J^T eta_tilde of eq (24)
    into rows[0], rows[1], rows[2], rows[3] (rows 4-7 are scratch), and J(eta), J^-1(eta), dJ^-1/dt into
    jac (kinematics.jacobians), for a pose within the range of check_attitude.

    The attitude part of eta_tilde is wrapped to [-pi, pi), so that a yaw measured modulo 2 pi does not
    make a 2 pi error. d is the time derivative of the virtual reference velocity
    nu - nu_tilde = J^-1 (eta_r_dot - K_p eta_tilde), with dJ^-1/dt at eta_dot = J(eta) nu and
    d/dt (J^-1 eta_r_dot) = dJ^-1/dt eta_r_dot + J^-1 eta_r_ddot, both analytic:
    d = dJ^-1/dt (eta_r_dot - K_p eta_tilde) + J^-1 (eta_r_ddot + K_p^2 eta_tilde - K_p J nu_tilde).
    """
    jacobians(eta, nu, True, jac)
    eta_tilde, nu_tilde, d, fixed = rows[0], rows[1], rows[2], rows[3]
    K_p_eta_tilde, reference_rate, J_nu_tilde, acceleration = rows[4], rows[5], rows[6], rows[7]
    for k in range(6):
        eta_tilde[k] = eta[k] - eta_r[k]
        if k >= 3:
            eta_tilde[k] = (eta_tilde[k] + math.pi) % (2.0 * math.pi) - math.pi
    for k in range(6):                                   # J^-1 of reference_rate is nu - nu_tilde
        acc = 0.0
        for j in range(6):
            acc += K_p[k, j] * eta_tilde[j]
        K_p_eta_tilde[k] = acc
        reference_rate[k] = eta_r_dot[k] - acc
    for k in range(6):
        acc = 0.0
        for j in range(6):
            acc += jac[1, k, j] * reference_rate[j]
        nu_tilde[k] = nu[k] - acc
    for k in range(6):
        acc = 0.0
        for j in range(6):
            acc += jac[0, k, j] * nu_tilde[j]
        J_nu_tilde[k] = acc
    for k in range(6):                                   # K_v nu_tilde + J^T eta_tilde
        acc = 0.0
        for j in range(6):
            acc += K_v[k, j] * nu_tilde[j]
        for j in range(6):
            acc += jac[0, j, k] * eta_tilde[j]
        fixed[k] = acc
    for k in range(6):                                   # eta_r_ddot + K_p^2 eta_tilde - K_p J nu_tilde
        squared, feedback = 0.0, 0.0
        for j in range(6):
            squared += K_p[k, j] * K_p_eta_tilde[j]
            feedback += K_p[k, j] * J_nu_tilde[j]
        acceleration[k] = eta_r_ddot[k] + squared - feedback
    for k in range(6):
        rate, acc = 0.0, 0.0
        for j in range(6):
            rate += jac[2, k, j] * reference_rate[j]
            acc += jac[1, k, j] * acceleration[j]
        d[k] = rate + acc
