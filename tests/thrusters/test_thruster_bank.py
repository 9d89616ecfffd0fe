"""Geometry B (13), characteristic C (14, 16), driver model (33)-(34); numbers from the thruster yaml."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.thruster_bank import (  # noqa: E402
    DriverModel, configuration_matrix, load_thruster_data, right_pseudo_inverse)

DATA = load_thruster_data()


def test_configuration_matrix_matches_published_T_matrix():
    B = configuration_matrix(DATA.positions, DATA.directions)
    assert B.shape == (6, 8)
    np.testing.assert_allclose(B, DATA.T_matrix, rtol=0.0, atol=5e-5)   # half a unit of the 4th digit
    np.testing.assert_allclose(np.linalg.norm(B[:3], axis=0), 1.0, rtol=1e-15)


def test_right_pseudo_inverse():
    B = DATA.B
    B_pinv = right_pseudo_inverse(B)
    np.testing.assert_allclose(B @ B_pinv, np.eye(6), atol=1e-13)
    np.testing.assert_allclose(B_pinv, np.linalg.pinv(B), atol=1e-13)


def _rpm_grid():
    tiny = np.logspace(-140, -6, 60)
    wide = np.linspace(-DATA.max_rpm_rev, DATA.max_rpm_fwd, 2001)
    return np.concatenate([-tiny, tiny, wide, [0.0, -DATA.max_rpm_rev, DATA.max_rpm_fwd]])


def test_characteristic_inverse_is_exact_over_the_whole_range():
    C = DATA.characteristic
    n = _rpm_grid()
    np.testing.assert_allclose(C.rpm(C.thrust(n)), n, rtol=1e-15, atol=0.0)
    f = C.thrust(n)
    np.testing.assert_allclose(C.thrust(C.rpm(f)), f, rtol=1e-15, atol=0.0)
    assert C.rpm(0.0) == 0.0 and C.thrust(0.0) == 0.0


def test_characteristic_is_continuous_and_strictly_increasing():
    C = DATA.characteristic
    n = np.linspace(-DATA.max_rpm_rev, DATA.max_rpm_fwd, 100001)
    f = C.thrust(n)
    assert np.all(np.diff(f) > 0.0)
    lipschitz = 2.0 * max(C.k_fwd, C.k_rev) * max(DATA.max_rpm_fwd, DATA.max_rpm_rev)
    assert np.all(np.abs(np.diff(f)) <= lipschitz * np.diff(n) * (1 + 1e-12))
    for eps in (1e-3, 1e-6, 1e-9):
        assert abs(C.thrust(eps) - C.thrust(-eps)) <= 2 * max(C.k_fwd, C.k_rev) * eps ** 2


def test_characteristic_fits_the_T200_table():
    rpm, thrust = DATA.table_rpm_thrust.T
    for side in (rpm > 0, rpm < 0):
        err = DATA.characteristic.thrust(rpm[side]) - thrust[side]
        # the yaml's 0.48 N / 0.53 N are over the full [T200] data; its 9-point table gives 0.50 N / 0.62 N
        assert np.sqrt(np.mean(err ** 2)) < 0.8


def _step_response(driver, h, steps):
    Phi, Gamma = driver.discretise(h)
    x = np.zeros(driver.order)
    out = []
    for _ in range(steps):
        x = Phi @ x + Gamma * 1.0
        out.append(driver.c @ x)
    return h * np.arange(1, steps + 1), np.array(out)


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_first_order_step_response(h):
    t, n = _step_response(DATA.driver(1), h, int(round(0.2 / h)))
    np.testing.assert_allclose(n, 1.0 - np.exp(-t / DATA.tau), rtol=0.0, atol=1e-12)


def _second_order_step(t, wn, zeta):
    if zeta < 1.0:
        wd = wn * np.sqrt(1.0 - zeta ** 2)
        decay = np.exp(-zeta * wn * t)
        return 1.0 - decay * (np.cos(wd * t) + zeta / np.sqrt(1.0 - zeta ** 2) * np.sin(wd * t))
    if zeta == 1.0:
        return 1.0 - (1.0 + wn * t) * np.exp(-wn * t)
    p1, p2 = wn * (zeta - np.sqrt(zeta ** 2 - 1.0)), wn * (zeta + np.sqrt(zeta ** 2 - 1.0))
    return 1.0 - (p2 * np.exp(-p1 * t) - p1 * np.exp(-p2 * t)) / (p2 - p1)


@pytest.mark.parametrize("zeta", [DATA.zeta, 1.0, 1.5], ids=["fit", "critical", "overdamped"])
@pytest.mark.parametrize("h", [0.001, 0.01])
def test_second_order_step_response(h, zeta):
    driver = DriverModel(2, wn=DATA.wn, zeta=zeta)
    t, n = _step_response(driver, h, int(round(0.2 / h)))
    np.testing.assert_allclose(n, _second_order_step(t, DATA.wn, zeta), rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("order", [1, 2])
def test_driver_transfer_function_and_mean_delay(order):
    driver = DATA.driver(order)
    expected = {1: lambda s: 1.0 / (DATA.tau * s + 1.0),
                2: lambda s: DATA.wn ** 2 / (s * s + 2 * DATA.zeta * DATA.wn * s + DATA.wn ** 2)}[order]
    for s in (0.0, 10.0, 50j, 3.0 + 300j):
        G = driver.c @ np.linalg.solve(s * np.eye(order) - driver.A, driver.b)
        assert abs(G - expected(s)) < 1e-13 * max(1.0, abs(expected(s)))
    assert driver.mean_delay == pytest.approx({1: DATA.tau, 2: 2 * DATA.zeta / DATA.wn}[order], rel=1e-13)
    assert driver.c @ driver.b == (1.0 / DATA.tau if order == 1 else 0.0)   # relative degree 1 or 2


def test_discretisation_is_cached_per_step_size():
    driver = DATA.driver()
    first = driver.discretise(0.01)
    assert driver.discretise(0.01) is first
    assert driver.discretise(0.005) is not first


def test_driver_rejects_bad_parameters():
    for args in [dict(order=3, tau=0.02), dict(order=1), dict(order=2, wn=104.0), dict(order=1, tau=-1.0)]:
        with pytest.raises(ValueError):
            DriverModel(**args)


def test_capacity_per_dof_is_where_the_first_thruster_meets_its_limit_and_bounds_every_load():
    # c_k: the wrench e_k c_k alone takes the most loaded thruster exactly to the smaller (reverse) thrust
    # limit; for any wrench, each thruster's |f_i| / f_lim <= sum_k |F_k| / c_k (the supervisor's demand bound)
    capacity = DATA.capacity_per_dof()
    f_lim = min(DATA.thrust_limits)
    assert DATA.thrust_limits == pytest.approx((50.83, 38.98), abs=0.01)        # N, C(n) at 3533 and -3465 rpm
    B_pinv = right_pseudo_inverse(DATA.B)
    for k in range(6):
        wrench = np.zeros(6)
        wrench[k] = capacity[k]
        assert np.abs(B_pinv @ wrench).max() == pytest.approx(f_lim, rel=1e-12)
    np.testing.assert_allclose(capacity[[0, 1, 2]], [110.26, 110.26, 155.94], atol=0.01)     # N
    np.testing.assert_allclose(capacity[[3, 4, 5]], [33.99, 18.71, 29.44], atol=0.01)       # N m
    rng = np.random.default_rng(3)
    wrenches = rng.normal(size=(2000, 6)) * capacity * rng.uniform(0.0, 1.0, size=(2000, 1))
    load = np.abs(wrenches @ B_pinv.T).max(axis=1) / f_lim
    bound = np.sum(np.abs(wrenches) / capacity, axis=1)
    assert np.all(load <= bound + 1e-12) and load.max() > 0.5 * bound.max()
