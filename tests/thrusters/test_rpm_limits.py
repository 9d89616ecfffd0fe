"""The true rpm of the thruster bank stays inside the rpm limits (issue 17, item 6).

The reference is clipped to [-max_rpm_rev, max_rpm_fwd] = [-3465, 3533] rpm, but a linear second-order
driver (zeta = 0.92) still overshoots a step by exp(-pi zeta / sqrt(1 - zeta^2)) = 0.063 % of its size:
3535.2 rpm from rest, 4.4 rpm beyond the limit after a full swing. The bank therefore clamps the driver
state at the limits at the end of every step (driver_step_limited: n = x_1 set to the limit, its outward
rate zeroed). Checked here for both driver orders, several step sizes and references to and beyond both
limits; inside the limits the limited step is bit for bit the linear one (docs/thrusters.md).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.thruster_bank import driver_step, driver_step_limited, load_thruster_data  # noqa: E402
from fmus.observer.model import ThrusterObserver  # noqa: E402
from fmus.thrusters.model import ThrusterBank  # noqa: E402

DATA = load_thruster_data()
LO, HI = -DATA.max_rpm_rev, DATA.max_rpm_fwd           # -3465, 3533 rpm ([T200])
OVERSHOOT = np.exp(-np.pi * DATA.zeta / np.sqrt(1.0 - DATA.zeta ** 2))   # 6.27e-4 for zeta = 0.92


def reference_steps(h, hold=0.3):
    """Per thruster, a sequence of held references (steps, 8): from rest to and beyond both limits and full
    swings between them; each value is held for `hold` seconds."""
    columns = [
        [HI, 0.0, LO, 0.0],                     # exactly at the limits, from rest
        [5000.0, 0.0, -5000.0, 0.0],            # beyond them (clipped to the limits)
        [HI, LO, HI, LO],                       # full swings, at the limits
        [6000.0, -6000.0, 6000.0, -6000.0],     # full swings, beyond
        [LO, 0.0, HI, 0.0],
        [-5000.0, 0.0, 5000.0, 0.0],
        [LO, HI, LO, HI],
        [0.999 * HI, 0.999 * LO, 0.999 * HI, 0.999 * LO],   # just inside: the state may still reach a limit
    ]
    per_value = int(round(hold / h))
    return np.repeat(np.array(columns).T, per_value, axis=0)


def linear_max(order, h, refs):
    """Largest and smallest rpm of the linear driver (no clamp) driven by the clipped references."""
    Phi, Gamma = DATA.driver(order).discretise(h)
    x = np.zeros((refs.shape[1], order))
    top, bottom = -np.inf, np.inf
    for n_ref in refs:
        driver_step(x, Phi, Gamma, np.clip(n_ref, LO, HI))
        top, bottom = max(top, x[:, 0].max()), min(bottom, x[:, 0].min())
    return top, bottom


@pytest.mark.parametrize("h", [0.01, 0.001, 0.0005])
@pytest.mark.parametrize("order", [2, 1], ids=["second-order (default)", "first-order"])
def test_true_rpm_never_leaves_the_limits(order, h):
    bank = ThrusterBank(DATA, order)
    refs = reference_steps(h)
    top, bottom = -np.inf, np.inf
    for n_ref in refs:
        bank.step(h, n_ref)
        assert np.all(bank.n <= HI) and np.all(bank.n >= LO), (bank.n, n_ref)
        np.testing.assert_array_equal(bank.f, DATA.characteristic.thrust(bank.n))
        top, bottom = max(top, bank.n.max()), min(bottom, bank.n.min())
    # the limits are reached: held there (order 2) or within 0.01 rpm after 15 time constants (order 1)
    reach = 1e-9 if order == 2 else 0.01
    assert 0.0 <= HI - top < reach and 0.0 <= bottom - LO < reach
    print(f"\norder {order}, h = {h} s: true rpm in [{bottom:.4f}, {top:.4f}] rpm")
    if order == 2:
        # without the clamp the same references overshoot by the linear driver's 0.063 % of the swing
        lin_top, lin_bottom = linear_max(order, h, refs)
        print(f"linear driver without the clamp: [{lin_bottom:.4f}, {lin_top:.4f}] rpm")
        assert lin_top > HI + 0.9 * OVERSHOOT * (HI - LO) and lin_bottom < LO - 0.9 * OVERSHOOT * (HI - LO)
        assert lin_top < HI + 1.01 * OVERSHOOT * (HI - LO)


@pytest.mark.parametrize("order", [2, 1])
def test_a_step_from_rest_to_the_limit_overshoots_only_without_the_clamp(order):
    """The issue's case: from rest, a reference at (or beyond) the forward / reverse limit."""
    h = 0.001
    for target, limit in ((HI, HI), (5000.0, HI), (LO, LO), (-5000.0, LO)):
        bank = ThrusterBank(DATA, order)
        refs = np.full((400, 8), target)
        n = []
        for n_ref in refs:
            bank.step(h, n_ref)
            n.append(bank.n[0])
        n = np.array(n)
        assert np.all(n <= HI) and np.all(n >= LO)
        assert n[-1] == pytest.approx(limit, abs=1e-9 if order == 2 else 1e-4)
        lin_top, lin_bottom = linear_max(order, h, refs)
        beyond = lin_top - HI if limit == HI else LO - lin_bottom
        if order == 2:   # 3535.2 / -3467.2 rpm without the clamp
            assert beyond == pytest.approx(OVERSHOOT * abs(limit), rel=0.01)
        else:            # a first-order driver approaches the limit from inside
            assert beyond <= 0.0


def test_second_order_driver_does_not_wind_up_at_the_limit():
    """Pushed against the forward limit for 0.5 s, the driver sits at its equilibrium there (n = n_max,
    n' = 0), so a drop of the reference starts at once, as from a driver at rest at the limit."""
    h = 0.001
    bank = ThrusterBank(DATA, 2)
    for _ in range(500):
        bank.step(h, np.full(8, 6000.0))
    a1 = 2.0 * DATA.zeta * DATA.wn
    np.testing.assert_allclose(bank.state, [[HI, a1 * HI]] * 8, rtol=1e-12)   # equilibrium: x_2 = a_1 n
    rpm = []
    for _ in range(100):
        bank.step(h, np.zeros(8))
        rpm.append(bank.n[0])
    t = h * np.arange(1, 101)
    wd = DATA.wn * np.sqrt(1.0 - DATA.zeta ** 2)
    unit = 1.0 - np.exp(-DATA.zeta * DATA.wn * t) * (np.cos(wd * t) + DATA.zeta / np.sqrt(1 - DATA.zeta ** 2)
                                                     * np.sin(wd * t))
    np.testing.assert_allclose(rpm, HI * (1.0 - unit), rtol=1e-9, atol=1e-8)


@pytest.mark.parametrize("order", [1, 2])
def test_inside_the_limits_the_limited_step_is_the_linear_step_bit_for_bit(order):
    rng = np.random.default_rng(3)
    driver = DATA.driver(order)
    Phi, Gamma = driver.discretise(0.01)
    x_lin = np.zeros((8, order))
    x_lim = x_lin.copy()
    for _ in range(300):
        n_ref = rng.uniform(0.9 * LO, 0.9 * HI, 8)
        driver_step(x_lin, Phi, Gamma, n_ref)
        driver_step_limited(x_lim, Phi, Gamma, n_ref, LO, HI, driver.rate_x, driver.rate_r)
        assert np.array_equal(x_lin, x_lim)


@pytest.mark.parametrize("order", [2, 1])
def test_the_observers_replica_stays_the_drivers_state_through_the_clamp(order):
    """The observer advances its replica with the drivers' own clamp (observer_step calls
    driver_step_limited with the same limits): pushed beyond capacity and back, through full swings that
    clamp the true rpm at both limits, the replica's rpm equals the drivers' to rounding at every step."""
    h = 0.01
    observer, bank = ThrusterObserver(DATA, order), ThrusterBank(DATA, order)
    too_much = np.array([400.0, 0.0, -400.0, 0.0, 0.0, 0.0])       # twice the capacity in X and Z
    demands = [too_much] * 50 + [-too_much] * 50 + [np.array([10.0, 0.0, -10.0, 0.0, 0.5, 0.0])] * 30
    gap, clamped = [], 0
    for tau_d in demands:
        bank.step(h, observer.step(h, tau_d))
        assert np.all(bank.n <= HI) and np.all(bank.n >= LO)
        clamped += int(np.any((bank.n == HI) | (bank.n == LO)))
        gap.append(np.abs(observer.x_hat[:, 0] - bank.n).max())
    assert max(gap) < 1e-9
    assert clamped > 0 or order == 1             # a first-order driver only nears a limit: no clamp
    assert np.linalg.norm(bank.tau - demands[-1]) <= 0.005 * np.linalg.norm(demands[-1])
