"""fmus/common/matrix_exp.py: e^M in numpy alone, against scipy.linalg.expm and a 60-digit Taylor sum."""
import math
from decimal import Decimal, localcontext

import numpy as np
import pytest

from fmus.common.matrix_exp import balance, expm, pade_coefficients
from fmus.common.thruster_bank import load_thruster_data

STEPS = (1e-4, 1e-3, 5e-3, 0.01, 0.02, 0.05, 0.1, 1.0)


def augmented(driver, h):
    """[[A, b], [0, 0]] h, the matrix of the driver's zero-order hold (DriverModel.discretise)."""
    m = driver.order
    aug = np.zeros((m + 1, m + 1))
    aug[:m, :m] = driver.A * h
    aug[:m, m] = driver.b * h
    return aug


def taylor_reference(M, digits=60, halvings=20, terms=30):
    """e^M as (sum_k (M / 2^20)^k / k!)^(2^20) in `digits`-digit decimal arithmetic, rounded to floats."""
    with localcontext() as ctx:
        ctx.prec = digits
        n = len(M)
        X = [[Decimal(float(v)) / 2 ** halvings for v in row] for row in M]
        product = lambda P, Q: [[sum(P[i][k] * Q[k][j] for k in range(n)) for j in range(n)]  # noqa: E731
                                for i in range(n)]
        E = [[Decimal(int(i == j)) for j in range(n)] for i in range(n)]
        term = [row[:] for row in E]
        for k in range(1, terms):
            term = [[v / k for v in row] for row in product(term, X)]
            E = [[e + t for e, t in zip(er, tr)] for er, tr in zip(E, term)]
        for _ in range(halvings):
            E = product(E, E)
        return np.array([[float(v) for v in row] for row in E])


@pytest.mark.parametrize("order", (1, 2))
def test_driver_exponential_is_exact_to_rounding(order):
    """Against the 60-digit sum, the drivers' e^M over 0.1 ms .. 1 s is within 3e-16 of its largest entry."""
    driver = load_thruster_data().driver(order)
    for h in STEPS:
        M = augmented(driver, h)
        exact = taylor_reference(M)
        assert np.max(np.abs(expm(M) - exact)) <= 3e-16 * np.max(np.abs(exact)), h


@pytest.mark.parametrize("order", (1, 2))
def test_driver_exponential_matches_scipy(order):
    """scipy.linalg.expm (the drivers' exponential before it was replaced) agrees to 1e-13 relative."""
    scipy_linalg = pytest.importorskip("scipy.linalg")
    driver = load_thruster_data().driver(order)
    for h in STEPS:
        M = augmented(driver, h)
        reference = scipy_linalg.expm(M)
        assert np.max(np.abs(expm(M) - reference)) <= 1e-13 * np.max(np.abs(reference)), h


def test_random_symmetric_matrices_against_their_eigendecomposition():
    """For symmetric M = Q diag(l) Q^T, e^M = Q diag(e^l) Q^T: within 1e-13 of its 2-norm, norms 1e-3 .. 30."""
    rng = np.random.default_rng(7)
    for n in range(1, 7):
        for scale in (1e-3, 0.3, 3.0, 30.0):
            A = rng.normal(size=(n, n)) * scale / n
            M = A + A.T
            lam, Q = np.linalg.eigh(M)
            reference = (Q * np.exp(lam)) @ Q.T
            assert np.linalg.norm(expm(M) - reference, 2) <= 1e-13 * np.exp(lam.max()), (n, scale)


def test_balancing_is_an_exact_similarity_of_powers_of_two():
    """B = D^-1 M D with d a power of 2 in every entry, reproduced bit for bit; the companion matrix's
    1-norm falls from 110 to under 3 (h = 10 ms)."""
    M = augmented(load_thruster_data().driver(2), 0.01)
    B, d = balance(M)
    assert np.all(np.log2(d) == np.round(np.log2(d)))
    assert np.array_equal(B, M * d[None, :] / d[:, None])
    assert np.linalg.norm(M, 1) > 100.0 and np.linalg.norm(B, 1) < 3.0


def test_pade_coefficients_as_written():
    """c_j = (2m-j)! m! / ((2m)! j! (m-j)!): c_0 = 1, c_1 = 1/2, and c_13 = 13! / 26! for m = 13."""
    c = pade_coefficients(13)
    assert c[0] == 1.0 and c[1] == 0.5
    assert c[13] == math.factorial(13) / math.factorial(26)
