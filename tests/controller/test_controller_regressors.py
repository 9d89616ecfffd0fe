"""The regressor patterns of eqs (26)-(30), checked against the vehicle matrices they stand for.

C_b follows Fossen (1994, eq 2.102) about an origin away from G (paper eq 8), C_a eq (9) with a full
added-mass matrix; both are rebuilt here from random parameters, independently of the controller.
"""
import sys
from itertools import product
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import skew  # noqa: E402
from fmus.controller.regressors import BLOCK_OFFDIAG, CORIOLIS_PATTERNS, F_b1, F_b2  # noqa: E402


def random_vehicle(rng, r_G=None):
    m = 15.0 + rng.random()
    r_G = rng.normal(scale=0.05, size=3) if r_G is None else np.asarray(r_G, dtype=float)
    A = rng.normal(size=(3, 3))
    I_O = A @ A.T + np.eye(3)                       # full inertia, all products non-zero
    B = rng.normal(size=(6, 6))
    M_a = B @ B.T + np.eye(6)                       # full added mass
    return m, r_G, I_O, M_a


def coriolis(nu, m, r_G, I_O, M_a):
    """C_b (Fossen 1994, eq 2.102) + C_a (eq 9)."""
    C12 = -m * skew(nu[:3]) - m * skew(nu[3:]) @ skew(r_G)
    c = M_a @ nu
    C = np.zeros((6, 6))
    C[:3, 3:] = C12 + skew(c[:3])
    C[3:, :3] = -C12.T + skew(c[:3])
    C[3:, 3:] = -skew(I_O @ nu[3:]) + skew(c[3:])
    return C


def test_helper_coriolis_is_skew_in_its_quadratic_form():
    rng = np.random.default_rng(1)
    par = random_vehicle(rng)
    for _ in range(5):
        nu = rng.normal(size=6)
        assert abs(nu @ coriolis(nu, *par) @ nu) < 1e-12 * np.linalg.norm(nu) ** 3 * 100


def test_entry_patterns_are_where_each_nu_i_appears_in_C():
    """P_i[k, l] = 1 exactly where dC[k, l]/dnu_i != 0 (C is linear in nu, so dC/dnu_i = C(e_i))."""
    rng = np.random.default_rng(2)
    par = random_vehicle(rng)
    for i in range(6):
        dC = coriolis(np.eye(6)[i], *par)
        np.testing.assert_array_equal(np.abs(dC) > 1e-12, CORIOLIS_PATTERNS["entries"][i] == 1.0)


def test_printed_eq26_pattern_is_the_case_r_G_zero():
    rng = np.random.default_rng(3)
    par = random_vehicle(rng, r_G=np.zeros(3))
    for i in range(6):
        dC = coriolis(np.eye(6)[i], *par)
        np.testing.assert_array_equal(np.abs(dC) > 1e-12, CORIOLIS_PATTERNS["eq26"][i] == 1.0)
    extra = CORIOLIS_PATTERNS["entries"] - CORIOLIS_PATTERNS["eq26"]
    assert extra.min() == 0.0                        # eq26 is a subset of the entry patterns
    assert not extra[:3].any()                       # u, v, w add nothing
    for n in range(3):                               # p, q, r: the block diagonals (j, 3+j), j != n
        expected = np.zeros((6, 6))
        for j in set(range(3)) - {n}:
            expected[j, 3 + j] = expected[3 + j, j] = 1.0
        np.testing.assert_array_equal(extra[3 + n], expected)
    np.testing.assert_array_equal(CORIOLIS_PATTERNS["eq26"][0], BLOCK_OFFDIAG)


def _fit_residual(pattern, rng, par, n_samples=200):
    """Largest least-squares residual of C(nu) nu (row by row) on the monomials nu_i nu_l of pattern."""
    nus = rng.normal(size=(n_samples, 6))
    forces = np.array([coriolis(nu, *par) @ nu for nu in nus])
    worst = 0.0
    for k in range(6):
        pairs = [(i, l) for i, l in product(range(6), range(6)) if pattern[i][k, l]]
        X = np.array([[nu[i] * nu[l] for i, l in pairs] for nu in nus])
        coef, *_ = np.linalg.lstsq(X, forces[:, k], rcond=None)
        worst = max(worst, np.abs(X @ coef - forces[:, k]).max() / np.abs(forces[:, k]).max())
    return worst


def test_both_patterns_span_the_coriolis_force():
    """With r_G != 0 the printed pattern still reproduces C(nu) nu: the extra entries are redundant."""
    rng = np.random.default_rng(4)
    par = random_vehicle(rng)
    assert _fit_residual(CORIOLIS_PATTERNS["entries"], rng, par) < 1e-10
    assert _fit_residual(CORIOLIS_PATTERNS["eq26"], rng, par) < 1e-10


def test_restoring_force_splits_into_two_diagonal_terms():
    """F_b of eq (12) = B_1 F_b1 + B_2 F_b2 with constant diagonal B_1, B_2 (eqs 29-30)."""
    rng = np.random.default_rng(5)
    W, Ww = 150.0, 148.0
    xG, yG, zG, xB, yB, zB = rng.normal(scale=0.05, size=6)
    a, b, c = W - Ww, W * xG - Ww * xB, W * yG - Ww * yB
    e = W * zG - Ww * zB
    B1 = np.diag([a, 0.0, -a, -c, b, -c])
    B2 = np.diag([0.0, -a, 0.0, e, e, -b])
    for _ in range(10):
        phi, theta = rng.uniform(-1.0, 1.0, size=2)
        eta = np.array([0.0, 0.0, 0.0, phi, theta, rng.uniform(-3, 3)])
        s, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
        F_b = np.array([a * s, -a * ct * sp, -a * ct * cp,
                        -c * ct * cp + e * ct * sp,
                        b * ct * cp + e * s,
                        -c * s - b * ct * sp])
        np.testing.assert_allclose(B1 @ F_b1(eta) + B2 @ F_b2(eta), F_b, atol=1e-12)
