"""The matrix exponential e^M by scaling and squaring with the diagonal [13/13] Pade approximant (Higham,
"The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26,
2005, algorithm 2.3), in numpy alone: what the thruster drivers' exact zero-order hold needs inside an FMU,
where scipy is not there (tests/thrusters/test_matrix_exp.py compares it with scipy.linalg.expm).

M is balanced first, B = D^-1 M D with D diagonal of powers of 2 (exact in floating point), e^M = D e^B D^-1:
a driver's companion matrix has entries of 1 and of wn^2 h, and without balancing its squarings cost
digits (5e-12 against 1e-14 on the order-2 driver at h = 10 ms, measured against a 60-digit Taylor sum).
r_m(X) = q_m(X)^-1 p_m(X), p_m(X) = sum_j c_j X^j, q_m(X) = p_m(-X), c_j = (2m - j)! m! / ((2m)! j! (m - j)!),
and e^B = r_13(B / 2^s)^(2^s) with the least s >= 0 for which ||B / 2^s||_1 <= theta_13 = 5.37, the bound
under which r_13's backward error is below the unit roundoff.
"""
import math

import numpy as np

PADE_DEGREE = 13
THETA_13 = 5.371920351148152     # Higham (2005), table 2.3


def pade_coefficients(m):
    """c_j = (2m - j)! m! / ((2m)! j! (m - j)!), j = 0..m: the numerator of the [m/m] Pade approximant."""
    f = math.factorial
    return [f(2 * m - j) * f(m) / (f(2 * m) * f(j) * f(m - j)) for j in range(m + 1)]


_C = pade_coefficients(PADE_DEGREE)


def balance(M):
    """(B, d): B = D^-1 M D, D = diag(d) of powers of 2, with each row's and column's off-diagonal 1-norms
    brought within a factor of 2 of each other (Parlett and Reinsch's iteration, radix 2)."""
    B = np.array(M, dtype=float)
    d = np.ones(B.shape[0])
    changed = True
    while changed:
        changed = False
        for i in range(B.shape[0]):
            c = np.abs(B[:, i]).sum() - abs(B[i, i])
            r = np.abs(B[i, :]).sum() - abs(B[i, i])
            if c == 0.0 or r == 0.0:
                continue
            f = 2.0 ** round(0.5 * math.log2(r / c))        # column i times f, row i over f: c f ~ r / f
            if c * f + r / f < 0.95 * (c + r):
                B[:, i] *= f
                B[i, :] /= f
                d[i] *= f
                changed = True
    return B, d


def expm(M):
    """e^M of a square matrix M (balancing, scaling, r_13, squaring)."""
    B, d = balance(M)
    norm = np.linalg.norm(B, 1)
    s = max(0, math.ceil(math.log2(norm / THETA_13))) if norm > 0.0 else 0
    X = B / 2.0 ** s
    I = np.eye(B.shape[0])
    X2 = X @ X
    X4 = X2 @ X2
    X6 = X4 @ X2
    c = _C
    # p_13(X) = V + U and q_13(X) = V - U, with U the odd powers of X and V the even ones
    U = X @ (X6 @ (c[13] * X6 + c[11] * X4 + c[9] * X2) + c[7] * X6 + c[5] * X4 + c[3] * X2 + c[1] * I)
    V = X6 @ (c[12] * X6 + c[10] * X4 + c[8] * X2) + c[6] * X6 + c[4] * X4 + c[2] * X2 + c[0] * I
    E = np.linalg.solve(V - U, V + U)
    for _ in range(s):
        E = E @ E
    return E * d[:, None] / d[None, :]
