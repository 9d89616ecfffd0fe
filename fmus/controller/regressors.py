"""The regressor of eq (24): the known functions of nu, eta and d that multiply the U_i.

F_t's adaptive part is  sum_i sum_l U_i[k, l] Phi_i[k, l]  (row k), with

    Phi_i    = nu_i P_i .x (1 nu^T)      i = 1..6    C_0i(nu_i) nu,  eq (26)
    Phi_7    = 1 nu^T                                D_l nu,         eq (27)
    Phi_j    = |nu_k| 1 nu^T             j = 8..13   D_0k(|nu_k|) nu, k = j - 7, eq (28)
    Phi_14   = diag(F_b1),  Phi_15 = diag(F_b2)      eqs (29)-(30)
    Phi_16   = 1 d^T                                 M d,            eq (31)

so that dQdot/dU_i = nu_tilde[:, None] * Phi_i (docs/controller.md).

adaptive.adaptive_law evaluates them entry by entry (a compiled kernel, fmus/common/jit.py).
"""
import math

import numpy as np

from ..common.jit import kernel

# Pattern of C = C_b + C_a (eqs 4, 8, 9): P_i[k, l] = 1 where entry (k, l) of C depends on nu_i.
#
# C_a (eq 9) = [[0, S(c1)], [S(c1), S(c2)]] with c = M_a nu: for a full M_a every c_j depends on every
# nu_i, so every off-diagonal entry of the upper-right, lower-left and lower-right 3 x 3 blocks holds
# every nu_i; the upper-left block and the block diagonals are zero.
BLOCK_OFFDIAG = np.kron([[0, 1], [1, 1]], 1 - np.eye(3))


def _entry_patterns():
    """P_1..P_6 from C_b (Fossen 1994, eq 2.102; paper eq 8) + C_a (eq 9).

    C_b = [[0, C12], [-C12^T, -S(I_O nu2)]], C12 = -m S(nu1) - m S(nu2) S(r_G). Its off-diagonal entries
    are already in BLOCK_OFFDIAG. The block diagonals of C12 and -C12^T are
    -m (S(nu2) S(r_G))_jj = m sum_{n != j} r_G,n nu2_n (e.g. C_b[0, 3] = m (y_G q + z_G r)), so the
    angular rate nu_{3+n} also appears at (j, 3+j) and (3+j, j) for every j != n.
    """
    P = np.repeat(BLOCK_OFFDIAG[None].astype(float), 6, axis=0)
    for n in range(3):
        for j in range(3):
            if j != n:
                P[3 + n, j, 3 + j] = P[3 + n, 3 + j, j] = 1.0
    return P


# "entries": the patterns derived above (default; eq 24 read as C_0i = nu_i P_i). "eq26": the single pattern
# printed in eq (26), BLOCK_OFFDIAG for every i, which is what C_b gives with r_G = 0 (docs/controller.md
# compares them).
CORIOLIS_PATTERNS = {
    "entries": _entry_patterns(),
    "eq26": np.repeat(BLOCK_OFFDIAG[None].astype(float), 6, axis=0),
}


@kernel
def restoring_regressors(eta, out):
    """F_b1 and F_b2 into out[0] and out[1] (out (2, 6)): the tilt functions multiplying the diagonals B_1
    and B_2 in F_b = B_1 F_b1 + B_2 F_b2 (split of eq 12; the regressors of eqs 29-30)."""
    sth = math.sin(eta[4])
    cc, cs = math.cos(eta[4]) * math.cos(eta[3]), math.cos(eta[4]) * math.sin(eta[3])
    out[0, 0], out[0, 1], out[0, 2], out[0, 3], out[0, 4], out[0, 5] = sth, 0.0, cc, cc, cc, sth
    out[1, 0], out[1, 1], out[1, 2], out[1, 3], out[1, 4], out[1, 5] = 0.0, cs, 0.0, cs, sth, cs


def _restoring(eta):
    out = np.empty((2, 6))
    restoring_regressors(np.asarray(eta, dtype=float), out)
    return out


def F_b1(eta):
    """Tilt functions multiplying the diagonal B_1 (eq 29)."""
    return _restoring(eta)[0]


def F_b2(eta):
    """Tilt functions multiplying the diagonal B_2 (eq 30)."""
    return _restoring(eta)[1]
