"""Tracking errors (eqs 19-20), the vector d of eq (25) and the fixed-gain part of eq (24), shared by
both controllers; `tracking` is a compiled kernel (fmus/common/jit.py)."""
import math

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import eta_dot, jacobians
from ..common.linalg import matvec

THETA_LIMIT = np.radians(89.0)


def check_attitude(eta):
    """Raise ValueError near the Euler-angle singularity theta = +-90 deg, where J(eta) is not defined."""
    if abs(eta[4]) > THETA_LIMIT:
        raise ValueError(f"controller: pitch theta = {np.degrees(eta[4]):.2f} deg is within 1 deg of the "
                         "Euler-angle singularity (+-90 deg), J(eta) is not defined there")


@kernel
def tracking(eta, nu, eta_r, eta_r_dot, eta_r_ddot, K_p, K_v):
    """eta_tilde (19), nu_tilde (20), d (25), the fixed-gain part K_v nu_tilde + J^T eta_tilde of eq (24)
    and J(eta), for a pose within the range of check_attitude.

    The attitude part of eta_tilde is wrapped to [-pi, pi), so that a yaw measured modulo 2 pi does not
    make a 2 pi error. d is the time derivative of the virtual reference velocity
    nu - nu_tilde = J^-1 (eta_r_dot - K_p eta_tilde), with dJ^-1/dt at eta_dot = J(eta) nu and
    d/dt (J^-1 eta_r_dot) = dJ^-1/dt eta_r_dot + J^-1 eta_r_ddot, both analytic.
    """
    eta_tilde = np.empty(6)
    for k in range(6):
        eta_tilde[k] = eta[k] - eta_r[k]
        if k >= 3:
            eta_tilde[k] = (eta_tilde[k] + math.pi) % (2.0 * math.pi) - math.pi
    Jm, Ji, Ji_dot = jacobians(eta, eta_dot(eta, nu))
    K_p_eta_tilde = matvec(K_p, eta_tilde)
    reference_rate = np.empty(6)                 # J^-1 of it is nu - nu_tilde
    for k in range(6):
        reference_rate[k] = eta_r_dot[k] - K_p_eta_tilde[k]
    nu_tilde = matvec(Ji, reference_rate)
    for k in range(6):
        nu_tilde[k] = nu[k] - nu_tilde[k]
    K_p2_eta_tilde, K_p_J_nu_tilde = matvec(K_p, K_p_eta_tilde), matvec(K_p, matvec(Jm, nu_tilde))
    acceleration = np.empty(6)
    for k in range(6):
        acceleration[k] = eta_r_ddot[k] + K_p2_eta_tilde[k] - K_p_J_nu_tilde[k]
    d, fixed = matvec(Ji_dot, reference_rate), matvec(K_v, nu_tilde)
    J_acceleration = matvec(Ji, acceleration)
    for k in range(6):
        d[k] += J_acceleration[k]
        for j in range(6):
            fixed[k] += Jm[j, k] * eta_tilde[j]
    return eta_tilde, nu_tilde, d, fixed, Jm
