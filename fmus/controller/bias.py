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

from ..common.jit import kernel
from ..common.kinematics import _R_rows


@kernel
def bias_terms(eta, b, nu_tilde):
    """F_bias (6,) = [R^T b_1; b_2] for the bias b = [b_1 (earth frame, N); b_2 (body frame, N m)], and
    dQdot/db (6,) = [R nu_tilde_1; nu_tilde_2]."""
    R = _R_rows(eta[3], eta[4], eta[5])
    force, gradient = np.empty(6), np.empty(6)
    for i in range(3):
        force[i] = R[0][i] * b[0] + R[1][i] * b[1] + R[2][i] * b[2]
        gradient[i] = R[i][0] * nu_tilde[0] + R[i][1] * nu_tilde[1] + R[i][2] * nu_tilde[2]
        force[3 + i], gradient[3 + i] = b[3 + i], nu_tilde[3 + i]
    return force, gradient
