"""Adaptive bias law: a constant disturbance that the regressor of eq (24) does not span.

A sea current's drag is nearly constant in the earth frame, in surge and sway, where the restoring
regressors F_b1, F_b2 vanish (s(theta), c(theta) s(phi) ~ 0). The option adds to eq (24)

    F_bias = [R(Theta)^T b_1 ; b_2]        (b_1: earth-frame force, b_2: body-frame moment)

so Qdot of eq (23) gains nu_tilde^T (F_bias - F_dist), affine in b with the gradient

    dQdot/db_1 = R(Theta) nu_tilde_1,   dQdot/db_2 = nu_tilde_2,

and the speed-gradient law of the same form as (26)-(31) is b_dot = -Gamma_b dQdot/db
(docs/robustness.md). Gamma_b = 0 (default) switches it off.
"""
import numpy as np

from ..common.kinematics import R_zyx


def bias_force(eta, b):
    """F_bias (6,) for the bias b = [b_1 (earth frame, N); b_2 (body frame, N m)]."""
    R = R_zyx(eta[3], eta[4], eta[5])
    return np.concatenate((R.T @ b[:3], b[3:]))


def bias_gradient(eta, nu_tilde):
    """dQdot/db (6,) = [R nu_tilde_1; nu_tilde_2]."""
    R = R_zyx(eta[3], eta[4], eta[5])
    return np.concatenate((R @ nu_tilde[:3], nu_tilde[3:]))
