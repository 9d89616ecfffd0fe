"""Adaptive bias law: a constant disturbance that the regressor of eq (24) does not span.

A sea current's drag is nearly constant in the earth frame, in surge and sway, where the restoring
regressors F_b1, F_b2 vanish (s(theta), c(theta) s(phi) ~ 0). The option adds to eq (24)

    F_bias = [R(Theta)^T b_1 ; b_2]        (b_1: earth-frame force, b_2: body-frame moment)

so Qdot of eq (23) gains nu_tilde^T (F_bias - F_dist), affine in b with the gradient

    dQdot/db_1 = R(Theta) nu_tilde_1,   dQdot/db_2 = nu_tilde_2,

and the speed-gradient law of the same form as (26)-(31) is b_dot = -Gamma_b dQdot/db
(docs/robustness.md). Gamma_b = 0 (default) switches it off.
"""
from ..common.jit import kernel
from ..common.kinematics import R_rows


@kernel
def bias_terms(eta, b, nu_tilde, force, gradient):
    """F_bias (6,) = [R^T b_1; b_2] for the bias b = [b_1 (earth frame, N); b_2 (body frame, N m)] into
    force, and dQdot/db (6,) = [R nu_tilde_1; nu_tilde_2] into gradient."""
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R_rows(eta[3], eta[4], eta[5])
    force[0] = r11 * b[0] + r21 * b[1] + r31 * b[2]
    force[1] = r12 * b[0] + r22 * b[1] + r32 * b[2]
    force[2] = r13 * b[0] + r23 * b[1] + r33 * b[2]
    gradient[0] = r11 * nu_tilde[0] + r12 * nu_tilde[1] + r13 * nu_tilde[2]
    gradient[1] = r21 * nu_tilde[0] + r22 * nu_tilde[1] + r23 * nu_tilde[2]
    gradient[2] = r31 * nu_tilde[0] + r32 * nu_tilde[1] + r33 * nu_tilde[2]
    for i in range(3, 6):
        force[i], gradient[i] = b[i], nu_tilde[i]
