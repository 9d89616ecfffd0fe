"""Euler-angle kinematics of eq (2): J, its closed-form inverse and derivative, eta_dot = J nu."""
import numpy as np
import pytest

from fmus.common.kinematics import J, J_inv, J_inv_dot, R_zyx, eta_dot, skew

RNG = np.random.default_rng(7)
POSES = [np.concatenate((RNG.normal(size=3), RNG.uniform(-1.2, 1.2, size=3))) for _ in range(20)]


@pytest.mark.parametrize("eta", POSES)
def test_rotation_is_orthonormal_with_unit_determinant(eta):
    R = R_zyx(*eta[3:])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("eta", POSES)
def test_closed_form_inverse_and_product(eta):
    np.testing.assert_allclose(J_inv(eta) @ J(eta), np.eye(6), atol=1e-12)
    nu = RNG.normal(size=6)
    np.testing.assert_allclose(eta_dot(eta, nu), J(eta) @ nu, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("eta", POSES)
def test_derivative_of_the_inverse_matches_central_differences(eta):
    rate = RNG.normal(size=6)
    h = 1e-6
    numeric = (J_inv(eta + h * rate) - J_inv(eta - h * rate)) / (2 * h)
    np.testing.assert_allclose(J_inv_dot(eta, rate), numeric, atol=1e-8)


def test_skew_is_the_cross_product():
    a, b = RNG.normal(size=3), RNG.normal(size=3)
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-15)


def test_yaw_of_90_deg_turns_surge_into_east():
    np.testing.assert_allclose(eta_dot(np.array([0, 0, 0, 0, 0, np.pi / 2]), np.array([1.0, 0, 0, 0, 0, 0]))[:3],
                               [0.0, 1.0, 0.0], atol=1e-15)
