"""Adaptive controller of eqs (19)-(31): gradient laws, error signals, control law, closed loop."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import J, J_inv, J_inv_dot  # noqa: E402
from fmus.controller import AdaptiveController  # noqa: E402
from fmus.controller.regressors import CORIOLIS_PATTERNS, F_b1, F_b2  # noqa: E402


def spd(rng, scale, n=6):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T / n + np.eye(n))


def random_U(rng):
    U = rng.normal(size=(16, 6, 6))
    U[13] = np.diag(np.diag(U[13]))
    U[14] = np.diag(np.diag(U[14]))
    return U


def random_inputs(rng):
    eta = np.concatenate([rng.normal(size=3), rng.uniform(-0.6, 0.6, size=3)])
    nu = rng.normal(scale=0.5, size=6)
    eta_r = eta + rng.normal(scale=0.2, size=6)
    return eta, nu, eta_r, rng.normal(scale=0.5, size=6), rng.normal(scale=0.5, size=6), rng.normal(size=6)


@pytest.mark.parametrize("pattern", ["entries", "eq26"])
def test_laws_are_minus_gamma_times_numerical_gradient_of_Qdot(pattern):
    """Qdot of eq (23) with F_t of eq (24), differentiated by central differences in every u_kl of every U_i."""
    rng = np.random.default_rng(10)
    K_p, K_v = spd(rng, 0.8), spd(rng, 20.0)
    gammas = [rng.uniform(0.5, 3.0, size=6) for _ in range(16)]
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c = random_inputs(rng)
    # vehicle-like terms of eq (23) that do not depend on U (they drop out of the gradient)
    M, D_l = spd(rng, 20.0), spd(rng, 10.0)
    C, D_q, F_b = rng.normal(size=(6, 6)), rng.normal(size=(6, 6)), rng.normal(size=6)

    Jm, Ji = J(eta), J_inv(eta)
    et = eta - eta_r
    nt = nu - Ji @ eta_r_dot + Ji @ K_p @ et
    Ji_dot = J_inv_dot(eta, Jm @ nu)
    d_Jinv_etar = Ji_dot @ eta_r_dot + Ji @ eta_r_ddot

    def Qdot(U):
        F_t = AdaptiveController(K_p, K_v, gammas, U0=U, coriolis_pattern=pattern).output(
            eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
        return (-et @ K_p @ et + et @ Jm @ nt - nt @ C @ nu - nt @ D_l @ nu - nt @ D_q @ nu
                - nt @ F_b + nt @ F_c - nt @ M @ d_Jinv_etar
                + nt @ M @ (Ji_dot @ K_p - Ji @ K_p @ K_p) @ et
                + nt @ M @ Ji @ K_p @ Jm @ nt + nt @ F_t)

    U = random_U(rng)
    rates = AdaptiveController(K_p, K_v, gammas, U0=U, coriolis_pattern=pattern).adaptation_rates(
        eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
    step = 1e-3
    grad = np.zeros((16, 6, 6))
    for i in range(16):
        for k in range(6):
            for l in range(6):
                if i in (13, 14) and k != l:
                    continue                 # U_14, U_15 are diagonal: their off-diagonals are not parameters
                Up, Um = U.copy(), U.copy()
                Up[i, k, l] += step
                Um[i, k, l] -= step
                grad[i, k, l] = (Qdot(Up) - Qdot(Um)) / (2.0 * step)
    expected = -np.array(gammas)[:, :, None] * grad
    assert np.abs(grad).max() > 1e-2
    np.testing.assert_allclose(rates, expected, rtol=0, atol=1e-6 * np.abs(expected).max())
    # the diagonal laws keep U_14, U_15 diagonal
    for i in (13, 14):
        assert not np.count_nonzero(rates[i] - np.diag(np.diag(rates[i])))


def trajectory(t):
    """A smooth vehicle motion eta(t), with nu = J^-1 eta_dot, and a reference eta_r(t) with derivatives."""
    w = np.array([0.3, 0.5, 0.7, 0.9, 1.1, 0.4])
    a = np.array([1.0, 0.8, 0.5, 0.3, 0.25, 1.0])
    eta = a * np.sin(w * t) + 0.1
    eta_dot = a * w * np.cos(w * t)
    nu = J_inv(eta) @ eta_dot
    b = np.array([0.9, 0.7, 0.6, 0.2, 0.2, 0.8])
    eta_r = b * np.cos(0.6 * w * t)
    eta_r_dot = -b * 0.6 * w * np.sin(0.6 * w * t)
    eta_r_ddot = -b * (0.6 * w) ** 2 * np.cos(0.6 * w * t)
    return eta, nu, eta_r, eta_r_dot, eta_r_ddot


def test_nu_tilde_and_d_match_finite_differences():
    """nu_tilde (20): J nu_tilde = eta_tilde_dot + K_p eta_tilde; d (25) term by term with numerical
    time derivatives of J^-1(eta(t)) eta_r_dot(t) and J^-1(eta(t)); and d = d/dt (nu - nu_tilde)."""
    rng = np.random.default_rng(11)
    K_p = spd(rng, 0.7)
    ctrl = AdaptiveController(K_p=K_p)
    dt = 1e-5

    def signals(t):
        eta, nu, eta_r, eta_r_dot, eta_r_ddot = trajectory(t)
        ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
        return eta, nu, eta_r, eta_r_dot, ctrl.eta_tilde.copy(), ctrl.nu_tilde.copy(), ctrl.d.copy()

    for t in (0.3, 1.7, 4.2):
        eta, nu, eta_r, eta_r_dot, et, nt, d = signals(t)
        ep, nup, _, erdp, etp, ntp, _ = signals(t + dt)
        em, num, _, erdm, etm, ntm, _ = signals(t - dt)
        et_dot = (etp - etm) / (2 * dt)
        np.testing.assert_allclose(J(eta) @ nt, et_dot + K_p @ et, atol=1e-8)
        Jinv_dot = (J_inv(ep) - J_inv(em)) / (2 * dt)
        d_Jinv_etar = (J_inv(ep) @ erdp - J_inv(em) @ erdm) / (2 * dt)
        Ji = J_inv(eta)
        d_fd = (d_Jinv_etar - Jinv_dot @ K_p @ et + Ji @ K_p @ K_p @ et - Ji @ K_p @ J(eta) @ nt)
        np.testing.assert_allclose(d, d_fd, atol=1e-7)
        np.testing.assert_allclose(d, ((nup - ntp) - (num - ntm)) / (2 * dt), atol=1e-7)


def test_frozen_U_gives_the_direct_formula_of_eq24():
    rng = np.random.default_rng(12)
    K_p, K_v = spd(rng, 1.0), spd(rng, 30.0)
    U = random_U(rng)
    ctrl = AdaptiveController(K_p, K_v, gammas=0.0, U0=U)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c = random_inputs(rng)
    F_t = ctrl.step(0.1, eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
    np.testing.assert_array_equal(ctrl.U, U)                # Gamma = 0: U frozen
    et, nt, d = ctrl.eta_tilde, ctrl.nu_tilde, ctrl.d
    P = CORIOLIS_PATTERNS["entries"]
    direct = np.zeros(6)
    for k in range(6):
        for l in range(6):
            direct[k] += U[6, k, l] * nu[l] + U[15, k, l] * d[l]
            for i in range(6):
                direct[k] += U[i, k, l] * nu[i] * P[i, k, l] * nu[l] + U[7 + i, k, l] * abs(nu[i]) * nu[l]
        direct[k] += U[13, k, k] * F_b1(eta)[k] + U[14, k, k] * F_b2(eta)[k]
    baseline = -F_c - K_v @ nt - J(eta).T @ et
    np.testing.assert_allclose(F_t, direct + baseline, rtol=1e-12, atol=1e-12)
    zero = AdaptiveController(K_p, K_v).output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
    np.testing.assert_allclose(zero, baseline, rtol=1e-12, atol=1e-12)


def test_output_does_not_advance_and_step_integrates_by_euler():
    rng = np.random.default_rng(13)
    inputs = random_inputs(rng)
    ctrl = AdaptiveController(U0=random_U(rng))
    U0 = ctrl.U
    F_out = ctrl.output(*inputs)
    np.testing.assert_array_equal(ctrl.U, U0)
    rates = ctrl.adaptation_rates(*inputs)
    F_step = ctrl.step(0.02, *inputs)
    np.testing.assert_array_equal(F_step, F_out)           # the output uses the U_i at the start of the step
    np.testing.assert_allclose(ctrl.U, U0 + 0.02 * rates, rtol=1e-13, atol=1e-13)
    assert ctrl.u16_11 == ctrl.U[15, 0, 0]
    np.testing.assert_allclose(ctrl.u_norms, np.linalg.norm(ctrl.U, axis=(1, 2)))
    ctrl.reset()
    assert not ctrl.U.any()


def test_errors_are_wrapped_in_angle_and_theta_singularity_is_refused():
    ctrl = AdaptiveController()
    zero = np.zeros(6)
    eta = np.array([0, 0, 0, 0, 0, np.pi - 0.1])
    ctrl.output(eta, zero, np.array([0, 0, 0, 0, 0, -np.pi + 0.1]), zero, zero)
    np.testing.assert_allclose(ctrl.eta_tilde, [0, 0, 0, 0, 0, -0.2], atol=1e-12)
    with pytest.raises(ValueError, match="singularity"):
        ctrl.output(np.array([0, 0, 0, 0, np.radians(89.5), 0]), zero, zero, zero, zero)


def test_invalid_parameters_are_refused():
    with pytest.raises(ValueError, match="K_p"):
        AdaptiveController(K_p=np.triu(np.ones((6, 6))))
    with pytest.raises(ValueError, match="K_v"):
        AdaptiveController(K_v=-1.0)
    with pytest.raises(ValueError, match="Gamma"):
        AdaptiveController(gammas=-1.0)
    with pytest.raises(ValueError, match="16"):
        AdaptiveController(gammas=[1.0] * 15)
    U = np.zeros((16, 6, 6))
    U[13, 0, 1] = 1.0
    with pytest.raises(ValueError, match="U_14"):
        AdaptiveController(U0=U)
    with pytest.raises(ValueError, match="coriolis_pattern"):
        AdaptiveController(coriolis_pattern="printed")


class Plant:
    """M nu_dot = F_t - D_l nu - g(eta), eta_dot = J nu: unknown full M, damping and restoring (RK4)."""

    def __init__(self, rng):
        self.M = np.diag([22.0, 23.0, 34.0, 0.5, 0.55, 0.7]) + 0.02 * spd(rng, 1.0)
        self.M_inv = np.linalg.inv(self.M)
        self.D = np.diag([14.0, 10.0, 33.0, 0.5, 0.8, 0.5])
        self.W_minus_B, self.BG = 3.0, 3.0            # N, N m (weight minus buoyancy, W * BG)

    def restoring(self, eta):
        ph, th = eta[3], eta[4]
        a, e = self.W_minus_B, self.BG
        return np.array([a * np.sin(th), -a * np.cos(th) * np.sin(ph), -a * np.cos(th) * np.cos(ph),
                         e * np.cos(th) * np.sin(ph), e * np.sin(th), 0.0])

    def deriv(self, x, F_t):
        eta, nu = x[:6], x[6:]
        return np.concatenate([J(eta) @ nu, self.M_inv @ (F_t - self.D @ nu - self.restoring(eta))])

    def step(self, x, F_t, h):
        k1 = self.deriv(x, F_t)
        k2 = self.deriv(x + 0.5 * h * k1, F_t)
        k3 = self.deriv(x + 0.5 * h * k2, F_t)
        k4 = self.deriv(x + h * k3, F_t)
        return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def reference(t):
    w = np.array([0.4, 0.3, 0.5, 0.6, 0.5, 0.2])
    a = np.array([1.0, 0.8, 0.6, 0.1, 0.1, 0.8])
    return a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


def closed_loop(ctrl, T=40.0, h=0.01):
    plant = Plant(np.random.default_rng(14))
    x = np.zeros(12)
    x[:6] = [0.3, -0.2, 0.2, 0.05, -0.05, 0.2]             # start off the reference
    errors = []
    for k in range(int(round(T / h))):
        F_t = ctrl.step(h, x[:6], x[6:], *reference(k * h))
        errors.append(np.linalg.norm(ctrl.eta_tilde))
        x = plant.step(x, F_t, h)
    return np.array(errors)


def test_closed_loop_tracking_error_decreases_with_adaptation():
    """40 s at h = 0.01 s: |eta_tilde| over the first 5 s and the last 10 s (measured ratios ~0.05)."""
    adaptive = closed_loop(AdaptiveController())
    frozen = closed_loop(AdaptiveController(gammas=0.0))
    rms = lambda e: np.sqrt(np.mean(e ** 2))                # noqa: E731
    assert rms(adaptive[-1000:]) < 0.1 * rms(adaptive[:500])    # the error dies out
    assert rms(adaptive[-1000:]) < 0.2 * rms(frozen[-1000:])    # and adaptation is what removes it
