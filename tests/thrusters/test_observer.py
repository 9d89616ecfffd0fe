"""Observer (eqs 32-41) against the static allocator (eqs 13-14), both driving the thruster bank.

Closed loop per macro step h: the demand tau_d(t_k) is held over [t_k, t_k+1]; the observer (or allocator)
turns it into n_ref, which the bank holds over the same step. The error is B f(t_k+1) - tau_d(t_k) at the
communication points (what the master passes on), and also at 20 points inside every step.
"""
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigvals

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.allocator.model import StaticAllocator  # noqa: E402
from fmus.common.thruster_bank import load_thruster_data, right_pseudo_inverse  # noqa: E402
from fmus.observer.model import RECOMMENDED_MACRO_STEP, ObserverDesignError, ThrusterObserver  # noqa: E402
from fmus.thrusters.model import ThrusterBank  # noqa: E402

DATA = load_thruster_data()
H = RECOMMENDED_MACRO_STEP
ORDERS = [DATA.default_order, 3 - DATA.default_order]   # the default configuration first


def demanding_profile(t):
    """Steps in X and N, 1 Hz sines in Y, Z and M (N, N m)."""
    return np.array([
        8.0 * (t >= 0.3) - 16.0 * (t >= 1.3) + 8.0 * (t >= 2.1),
        6.0 * np.sin(2 * np.pi * t) * (t >= 0.5),
        -10.0 * (t >= 0.2) + 10.0 * np.sin(2 * np.pi * t),
        0.0,
        np.sin(2 * np.pi * t + 1.0),
        1.5 * (t >= 0.7) - 1.5 * (t >= 1.7),
    ])


def run(unit, bank, demand, duration, h=H, inner=20):
    """Errors at the communication points (k, 6) and inside the steps (k * inner, 6)."""
    sampled, inside = [], []
    for k in range(int(round(duration / h))):
        tau_d = demand(k * h)
        n_ref = unit.step(h, tau_d)
        for _ in range(inner):
            bank.step(h / inner, n_ref)
            inside.append(bank.tau - tau_d)
        sampled.append(bank.tau - tau_d)
        assert np.all(np.isfinite(bank.tau)) and np.all(np.isfinite(n_ref))
    return np.array(sampled), np.array(inside)


def rms(e):
    return float(np.sqrt(np.mean(np.square(e))))


def test_profile_is_well_inside_capacity():
    B_pinv = right_pseudo_inverse(DATA.B)
    n = DATA.characteristic.rpm(np.array([B_pinv @ demanding_profile(t) for t in np.arange(0.0, 3.0, 0.001)]))
    assert np.abs(n).max() < 0.45 * min(DATA.max_rpm_fwd, DATA.max_rpm_rev)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("make_unit", [StaticAllocator, ThrusterObserver], ids=["allocator", "observer"])
def test_constant_demand_is_reached(make_unit, order):
    tau_d = np.array([10.0, -5.0, -20.0, 0.5, -0.8, 1.0])
    unit = make_unit(DATA) if make_unit is StaticAllocator else make_unit(DATA, order)
    bank = ThrusterBank(DATA, order)
    sampled, _ = run(unit, bank, lambda t: tau_d, 0.5, inner=1)
    assert np.linalg.norm(sampled[-1]) <= 0.005 * np.linalg.norm(tau_d)
    assert not bank.saturated.any()


@pytest.mark.parametrize("order", ORDERS)
def test_observer_beats_the_allocator_on_a_demanding_profile(order):
    allocator = run(StaticAllocator(DATA), ThrusterBank(DATA, order), demanding_profile, 3.0)
    observer = run(ThrusterObserver(DATA, order), ThrusterBank(DATA, order), demanding_profile, 3.0)
    ratio = rms(observer[0]) / rms(allocator[0])
    ratio_inside = rms(observer[1]) / rms(allocator[1])
    print(f"\norder {order}, h = {H} s: RMS |B f - tau_d| at the communication points: observer "
          f"{rms(observer[0]):.4f}, allocator {rms(allocator[0]):.4f} (ratio {ratio:.3f}); inside the steps: "
          f"observer {rms(observer[1]):.4f}, allocator {rms(allocator[1]):.4f} (ratio {ratio_inside:.3f})")
    assert ratio <= 1.0 / 3.0
    assert ratio_inside <= 0.7


@pytest.mark.parametrize("order", ORDERS)
def test_rpm_error_decays_by_the_assigned_eigenvalue_of_39(order):
    observer, bank = ThrusterObserver(DATA, order), ThrusterBank(DATA, order)
    mu = observer.design(H).mu
    assert mu == pytest.approx(np.exp(-observer.k_n * H / observer.driver.mean_delay), rel=1e-15)
    tau_d = np.array([3.0, 1.5, -4.0, 0.1, 0.15, -0.2])
    errors = []
    for _ in range(4):
        bank.step(H, observer.step(H, tau_d))
        errors.append(observer.n_ideal - bank.n)
        assert not observer.saturated.any()
    errors = np.array(errors)
    np.testing.assert_allclose(errors[1:], mu * errors[:-1], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(errors[0], mu * observer.n_ideal, rtol=1e-9)


def test_error_matrix_eigenvalues_are_the_assigned_one_and_the_sampling_zero():
    observer = ThrusterObserver(DATA, 2)
    d = observer.design(H)
    rosenbrock = np.block([[d.Phi, d.Gamma[:, None]], [observer.driver.c[None, :], np.zeros((1, 1))]])
    zeros = eigvals(rosenbrock, np.diag([1.0, 1.0, 0.0]))
    zero = zeros[np.isfinite(zeros)].real   # the sampling zero of the ZOH driver model, about -0.53 at 0.01 s
    assert zero.shape == (1,) and -1.0 < zero[0] < 0.0
    np.testing.assert_allclose(np.sort(d.eigenvalues.real), np.sort([d.mu, zero[0]]), atol=1e-9)
    assert np.all(np.abs(d.eigenvalues) < 1.0)


@pytest.mark.parametrize("k_n", [0.0, -1.0])
def test_unstable_gains_raise_a_design_error_naming_them(k_n):
    with pytest.raises(ObserverDesignError, match=r"k_n=.*k_nhat=.*k_xhat=.*eigenvalues") as info:
        ThrusterObserver(DATA, k_n=k_n)
    assert isinstance(info.value, ValueError)


def test_design_is_redone_and_checked_for_another_step_size():
    observer = ThrusterObserver(DATA)
    assert observer.design(0.005) is not observer.design(H)
    assert observer.design(0.005) is observer.design(0.005)


@pytest.mark.parametrize("order", ORDERS)
def test_saturation_is_reported_and_the_observer_recovers(order):
    observer, bank = ThrusterObserver(DATA, order), ThrusterBank(DATA, order)
    too_much = np.array([400.0, 0.0, -400.0, 0.0, 0.0, 0.0])   # twice the capacity in X and Z
    feasible = np.array([10.0, 0.0, -10.0, 0.0, 0.5, 0.0])
    run(observer, bank, lambda t: too_much, 0.5, inner=1)
    assert observer.saturated.any() and bank.saturated.any()
    assert np.all(observer.n_ref <= DATA.max_rpm_fwd) and np.all(observer.n_ref >= -DATA.max_rpm_rev)
    np.testing.assert_allclose(bank.time_saturated[bank.saturated], 0.5, atol=0.05)
    np.testing.assert_allclose(observer.x_hat, bank.state, rtol=1e-12, atol=1e-9)   # model stays consistent
    sampled, _ = run(observer, bank, lambda t: feasible, 0.1, inner=1)
    assert np.linalg.norm(sampled[-1]) <= 0.005 * np.linalg.norm(feasible)
    assert not bank.saturated.any() and not observer.saturated.any()
    saturated_time = bank.time_saturated.copy()
    run(observer, bank, lambda t: feasible, 0.1, inner=1)
    np.testing.assert_array_equal(bank.time_saturated, saturated_time)


def test_allocator_saturation_is_reported_by_the_thrusters():
    bank = ThrusterBank(DATA)
    run(StaticAllocator(DATA), bank, lambda t: np.array([400.0, 0.0, -400.0, 0.0, 0.0, 0.0]), 0.3, inner=1)
    assert bank.saturated.any()
    np.testing.assert_allclose(bank.time_saturated[bank.saturated], 0.3, rtol=1e-9)
    assert np.all(np.isfinite(bank.tau))
