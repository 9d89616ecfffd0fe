"""Tracking errors (eqs 19-20) and the vector d of eq (25), shared by both controllers."""
import numpy as np

from ..common.kinematics import J, J_inv, J_inv_dot

THETA_LIMIT = np.radians(89.0)


def tracking_errors(eta, nu, eta_r, eta_r_dot, K_p):
    """eta_tilde (19) and nu_tilde (20), with J(eta) and J^-1(eta) for reuse.

    The attitude part of eta_tilde is wrapped to [-pi, pi), so that a yaw measured modulo 2 pi does not
    make a 2 pi error. Raises ValueError near the Euler-angle singularity theta = +-90 deg.
    """
    if abs(eta[4]) > THETA_LIMIT:
        raise ValueError(f"controller: pitch theta = {np.degrees(eta[4]):.2f} deg is within 1 deg of the "
                         "Euler-angle singularity (+-90 deg), J(eta) is not defined there")
    eta_tilde = eta - eta_r
    eta_tilde[3:] = (eta_tilde[3:] + np.pi) % (2.0 * np.pi) - np.pi
    Jm, Ji = J(eta), J_inv(eta)
    nu_tilde = nu - Ji @ (eta_r_dot - K_p @ eta_tilde)
    return eta_tilde, nu_tilde, Jm, Ji


def d_vector(eta, nu, eta_r_dot, eta_r_ddot, eta_tilde, nu_tilde, Jm, Ji, K_p, K_p2):
    """d of eq (25), with dJ^-1/dt = J_inv_dot(eta, J(eta) nu) and
    d/dt (J^-1 eta_r_dot) = dJ^-1/dt eta_r_dot + J^-1 eta_r_ddot, both analytic.

    d is the time derivative of the virtual reference velocity nu - nu_tilde = J^-1 (eta_r_dot - K_p eta_tilde).
    """
    Ji_dot = J_inv_dot(eta, Jm @ nu)
    return (Ji_dot @ (eta_r_dot - K_p @ eta_tilde)
            + Ji @ (eta_r_ddot + K_p2 @ eta_tilde - K_p @ (Jm @ nu_tilde)))
