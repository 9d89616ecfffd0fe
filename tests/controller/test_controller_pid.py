"""Fixed-gain PID baseline: same interface as the adaptive controller, integral removes a constant offset."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import J  # noqa: E402
from fmus.controller import AdaptiveController, PIDController  # noqa: E402

M = np.diag([22.0, 23.0, 34.0, 0.5, 0.55, 0.7])
D = np.diag([14.0, 10.0, 33.0, 0.5, 0.8, 0.5])
DISTURBANCE_NED = np.array([4.0, -3.0, 6.0])       # N, constant in the earth frame (e.g. net weight, current)
MOMENT = np.array([0.5, -0.8, 0.3])                 # N m, constant in the body frame


def hold_station(ctrl, T=60.0, h=0.01):
    """Mass-damper plant M nu_dot = F_t - D nu + disturbance, eta_dot = J nu (explicit midpoint); the
    reference is a fixed pose. Returns the final eta_tilde."""
    eta_r = np.array([1.0, 2.0, 3.0, 0.05, -0.1, 0.5])
    zero = np.zeros(6)
    eta, nu = eta_r.copy(), np.zeros(6)

    def deriv(eta, nu, F_t):
        dist = np.concatenate([J(eta)[:3, :3].T @ DISTURBANCE_NED, MOMENT])
        return J(eta) @ nu, np.linalg.solve(M, F_t - D @ nu + dist)

    for _ in range(int(round(T / h))):
        F_t = ctrl.step(h, eta, nu, eta_r, zero, zero)
        d_eta, d_nu = deriv(eta, nu, F_t)
        d_eta, d_nu = deriv(eta + 0.5 * h * d_eta, nu + 0.5 * h * d_nu, F_t)
        eta, nu = eta + h * d_eta, nu + h * d_nu
    return eta - eta_r


@pytest.mark.slow
def test_integral_removes_the_steady_state_error_of_a_constant_disturbance():
    """Default gains, 200 s: PD alone keeps ~F / (K_v K_p + 1) = 0.04-0.14; the PID ends below 1e-5
    (the angular integral rows, tuned on the mission, settle slowly on this lightly damped plant)."""
    pd = hold_station(PIDController(K_i=0.0), T=200.0)
    pid = hold_station(PIDController(), T=200.0)
    assert np.abs(pd).min() > 0.03
    assert np.abs(pid).max() < 1e-4


def test_anti_windup_clamps_the_integral():
    ctrl = PIDController(integral_limit=[0.1, 0.1, 0.1, 0.2, 0.2, 0.2])
    zero = np.zeros(6)
    for _ in range(100):
        ctrl.step(0.1, np.full(6, 0.3), zero, zero, zero)
    np.testing.assert_allclose(ctrl.integral, [0.1, 0.1, 0.1, 0.2, 0.2, 0.2])
    with pytest.raises(ValueError, match="integral_limit"):
        PIDController(integral_limit=0.0)


def test_same_interface_and_pd_part_as_the_adaptive_controller_with_zero_U():
    rng = np.random.default_rng(20)
    args = (rng.normal(size=6) * 0.3, rng.normal(size=6), rng.normal(size=6) * 0.3, rng.normal(size=6),
            rng.normal(size=6), rng.normal(size=6))
    pid, adaptive = PIDController(), AdaptiveController()
    np.testing.assert_allclose(pid.output(*args), adaptive.output(*args), rtol=1e-12)  # integral still zero
    F0 = pid.step(0.5, *args)
    np.testing.assert_allclose(pid.integral, 0.5 * pid.eta_tilde)
    F1 = pid.output(*args)
    np.testing.assert_allclose(F1 - F0, -J(args[0]).T @ pid.K_i @ pid.integral, atol=1e-12)
    pid.reset()
    assert not pid.integral.any()
