"""Robustness options of the adaptive controller (docs/robustness.md): off means the paper's controller,
the bias law is a speed gradient like the other 16, and each option does what its equation says."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import J, R_zyx  # noqa: E402
from fmus.controller import AdaptiveController  # noqa: E402
from fmus.controller.robust import LATENCY_TOLERATED, SampleAge, dead_zone_weights, latency_schedule  # noqa: E402

from test_controller_adaptive import random_inputs, random_U  # noqa: E402

OPTIONS = dict(latency=0.05, leakage=0.1, dead_zone=0.01, filter_bandwidth=20.0, bias_gammas=50.0, projection=True,
               transport_latency=0.05)


def trajectory(ctrl, steps=200, h=0.01, seed=3):
    """F_t and U over a sequence of random inputs, as the master would feed them."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        out.append(ctrl.step(h, *random_inputs(rng)))
    return np.array(out), ctrl.U


def test_options_switched_off_are_the_papers_controller_bit_for_bit():
    plain = trajectory(AdaptiveController())
    off = trajectory(AdaptiveController(latency=0.0, leakage=0.0, dead_zone=0.0, filter_bandwidth=0.0,
                                        bias_gammas=0.0, projection=False, dead_zone_bandwidth=0.0))
    assert np.array_equal(plain[0], off[0]) and np.array_equal(plain[1], off[1])


@pytest.mark.parametrize("name", sorted(OPTIONS))
def test_each_option_changes_the_controller(name):
    plain = trajectory(AdaptiveController())
    changed = trajectory(AdaptiveController(**{name: OPTIONS[name]}))
    assert not np.allclose(plain[0], changed[0], rtol=1e-9, atol=1e-9)


def test_bias_law_is_minus_gamma_times_the_numerical_gradient_of_Qdot():
    """Qdot depends on b only through nu_tilde^T F_t (eq 23 with F_bias added to eq 24)."""
    rng = np.random.default_rng(7)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c = random_inputs(rng)
    gammas = rng.uniform(0.5, 3.0, size=6)
    ctrl = AdaptiveController(U0=random_U(rng), bias_gammas=gammas)
    ctrl.bias = rng.normal(size=6)
    ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)
    rates = ctrl.bias_rates()
    nt = ctrl.nu_tilde.copy()

    def Qdot_part(b):
        ctrl.bias = b
        return nt @ ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot, F_c)

    b0, step = ctrl.bias.copy(), 1e-4
    grad = np.array([(Qdot_part(b0 + step * e) - Qdot_part(b0 - step * e)) / (2 * step) for e in np.eye(6)])
    np.testing.assert_allclose(rates, -gammas * grad, rtol=0, atol=1e-8 * np.abs(rates).max())


def test_bias_force_is_an_earth_frame_force_and_a_body_moment():
    rng = np.random.default_rng(2)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, _ = random_inputs(rng)
    ctrl = AdaptiveController(bias_gammas=1.0)
    base = ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    ctrl.bias = np.array([3.0, -2.0, 1.0, 0.5, 0.0, -0.2])
    added = ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot) - base
    R = R_zyx(*eta[3:])
    np.testing.assert_allclose(R @ added[:3], ctrl.bias[:3], atol=1e-12)   # back in NED: the bias itself
    np.testing.assert_allclose(added[3:], ctrl.bias[3:], atol=1e-12)


def test_bias_law_removes_a_constant_earth_frame_force_that_the_regressor_cannot_span():
    """Surge/sway hold at level attitude against a constant NED force: PD plus the 16 laws frozen leave an
    offset; the bias law drives the error to zero (the plant is a unit mass per axis, J = I)."""
    def hold(bias_gammas, seconds=60.0, h=0.01):
        ctrl = AdaptiveController(gammas=0.0, bias_gammas=bias_gammas)
        eta, nu = np.zeros(6), np.zeros(6)
        disturbance = np.array([2.0, -1.5, 0.0, 0.0, 0.0, 0.0])
        mass = np.array([25.0, 30.0, 35.0, 0.5, 0.6, 0.5])
        zero = np.zeros(6)
        for _ in range(int(seconds / h)):
            F = ctrl.step(h, eta, nu, zero, zero, zero)
            nu = nu + h * (F + disturbance) / mass
            eta = eta + h * (J(eta) @ nu)
        return eta
    offset = hold(0.0)
    assert np.abs(offset[:2]).min() > 0.02                   # 1/61 m per N
    assert np.abs(hold(50.0)[:2]).max() < 1e-3 * np.abs(offset[:2]).max()


def test_latency_schedule_keeps_the_default_gains_at_zero_latency_and_falls_as_one_over_latency_squared():
    assert np.array_equal(latency_schedule(0.0), np.ones(6))
    np.testing.assert_allclose(latency_schedule(0.2), (LATENCY_TOLERATED / 0.2) ** 2)
    np.testing.assert_allclose(latency_schedule(0.4) / latency_schedule(0.2), 0.25)
    assert np.all(latency_schedule(1e-3) == 1.0)
    with pytest.raises(ValueError, match="latency"):
        latency_schedule(-0.01)


def test_latency_predicts_the_pose_by_eq_2():
    rng = np.random.default_rng(4)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, _ = random_inputs(rng)
    lagging = AdaptiveController(latency=0.08)
    lagging.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    plain = AdaptiveController()
    plain.output(eta + 0.08 * J(eta) @ nu, nu, eta_r, eta_r_dot, eta_r_ddot)
    np.testing.assert_allclose(lagging.eta_tilde, plain.eta_tilde, atol=1e-14)


def test_dead_zone_weights_are_zero_inside_and_approach_one_outside():
    w = np.empty(6)
    dead_zone_weights(np.array([0.0, 0.005, -0.01, 0.02, -1.0, 10.0]), np.full(6, 0.01), w)
    np.testing.assert_allclose(w, [0.0, 0.0, 0.0, 0.5, 0.99, 0.999])


def test_leakage_decays_U_towards_U0_exactly_when_the_error_vanishes():
    """At zero error every gradient vanishes: U - U0 decays as exp(-sigma t)."""
    rng = np.random.default_rng(5)
    U0 = random_U(rng)
    ctrl = AdaptiveController(U0=U0, leakage=0.5)
    ctrl._U[:] = U0 + 1.0                              # a deviation from the prior (in place: a view of the laws)
    zero = np.zeros(6)
    for _ in range(100):
        ctrl.step(0.01, zero, zero, zero, zero, zero)
    np.testing.assert_allclose(ctrl.U - U0, np.exp(-0.5) * np.ones((16, 6, 6)), rtol=1e-12)


def test_filter_passes_a_constant_and_lags_a_step_as_a_first_order_filter():
    rng = np.random.default_rng(6)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, _ = random_inputs(rng)
    U0 = random_U(rng)
    raw = AdaptiveController(U0=U0, gammas=0.0).output(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    filtered = AdaptiveController(U0=U0, gammas=0.0, filter_bandwidth=10.0, leakage=1e-12)
    first = filtered.step(0.01, eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    np.testing.assert_allclose(first, raw, rtol=1e-12)          # starts at its input: no start-up kick
    for _ in range(300):
        last = filtered.step(0.01, eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    np.testing.assert_allclose(last, raw, rtol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    (dict(latency=-0.1), "latency"), (dict(leakage=-1.0), "leakage"), (dict(dead_zone=np.nan), "dead_zone"),
    (dict(filter_bandwidth=-5.0), "filter_bandwidth"), (dict(bias_gammas=-1.0), "bias_gammas"),
    (dict(transport_latency=-0.05), "transport_latency"),
])
def test_bad_option_values_are_refused_with_their_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        AdaptiveController(**kwargs)


def test_latency_per_dof_schedules_each_row_and_predicts_each_dof():
    latency = np.array([0.1, 0.1, 0.1, 0.05, 0.05, 0.05])
    np.testing.assert_allclose(latency_schedule(latency), np.minimum(1.0, (LATENCY_TOLERATED / latency) ** 2))
    rng = np.random.default_rng(8)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, _ = random_inputs(rng)
    ctrl = AdaptiveController(latency=latency)
    ctrl.output(eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    plain = AdaptiveController()
    plain.output(eta + latency * (J(eta) @ nu), nu, eta_r, eta_r_dot, eta_r_ddot)
    np.testing.assert_allclose(ctrl.eta_tilde, plain.eta_tilde, atol=1e-14)


def test_projection_keeps_the_physically_signed_entries_non_negative():
    from fmus.controller.robust import sign_mask
    mask = sign_mask()
    assert mask.sum() == 18 and mask[6].trace() == 6 and mask[15].trace() == 6
    assert all(mask[7 + k, k, k] for k in range(6))
    ctrl = AdaptiveController(projection=True)
    rng = np.random.default_rng(9)
    for _ in range(300):
        ctrl.step(0.01, *random_inputs(rng))
    U = ctrl.U
    assert (U[mask] >= 0.0).all() and (U[mask] == 0.0).any()       # the bound was met, and held
    assert (U[~mask] < 0.0).any()                                   # the other entries are free


def test_dead_zone_on_the_low_passed_error_ignores_zero_mean_noise_that_the_raw_one_follows():
    """At rest on the reference, then nu_tilde alternating +-2 delta: the raw dead zone adapts, the
    filtered one (starting from the first, zero, error) does not."""
    def adapted(bandwidth):
        ctrl = AdaptiveController(dead_zone=0.01, dead_zone_bandwidth=bandwidth)
        zero, nu = np.zeros(6), np.zeros(6)
        for k in range(400):
            nu = np.full(6, 0.0 if k == 0 else 0.02 if k % 2 else -0.02)   # nu_tilde = nu on the reference
            ctrl.step(0.01, zero, nu, zero, zero, zero)
        return np.abs(ctrl.U).max()
    assert adapted(0.0) > 1e-3
    assert adapted(0.5) == 0.0


def test_sample_age_is_the_time_since_a_held_value_changed_plus_the_transport_latency():
    # a 10 Hz sensor on 100 Hz steps: a sample is shown for 10 steps, its age 0, 10, ..., 90 ms; a new
    # sample that repeats the old value (x, quantised at rest) is seen by the period and wraps
    ages = SampleAge(np.array([0.05, 0.05, 0.02, 0.0, 0.0, 0.0]))
    horizons = []
    for k in range(40):
        eta = np.full(6, float(k // 10))
        if 20 <= k < 30:
            eta[0] = 1.0                                  # the sample of k = 20 repeats x of k = 10
        horizons.append(ages.update(0.01, eta).copy())
    horizons = np.array(horizons)
    saw = 0.01 * (np.arange(40) % 10)
    np.testing.assert_allclose(horizons[11:, 1], 0.05 + saw[11:], atol=1e-12)
    np.testing.assert_allclose(horizons[11:, 2], 0.02 + saw[11:], atol=1e-12)
    np.testing.assert_allclose(horizons[20:, 0], 0.05 + saw[20:], atol=1e-12)   # wrapped at the period


def test_sample_age_predicts_over_the_transport_latency_plus_the_age_and_keeps_the_schedule():
    rng = np.random.default_rng(6)
    eta, nu, eta_r, eta_r_dot, eta_r_ddot, _ = random_inputs(rng)
    aged = AdaptiveController(latency=0.1, transport_latency=0.05, gammas=0.0)
    for _ in range(4):                                    # the same sample held: 30 ms old at the 4th step
        aged.step(0.01, eta, nu, eta_r, eta_r_dot, eta_r_ddot)
    plain = AdaptiveController(gammas=0.0)
    plain.output(eta + 0.08 * (J(eta) @ nu), nu, eta_r, eta_r_dot, eta_r_ddot)
    np.testing.assert_allclose(aged.eta_tilde, plain.eta_tilde, atol=1e-14)
    np.testing.assert_array_equal(AdaptiveController(latency=0.1, transport_latency=0.05)._gamma,
                                  AdaptiveController(latency=0.1)._gamma)
