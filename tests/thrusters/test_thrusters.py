"""The thruster bank: exact driver steps, C(n), B f, saturation reporting. Numbers from the thruster yaml."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.thruster_bank import load_thruster_data  # noqa: E402
from fmus.thrusters.model import ThrusterBank  # noqa: E402

DATA = load_thruster_data()


@pytest.mark.parametrize("order", [1, 2])
def test_bank_follows_the_driver_model_and_maps_through_C_and_B(order):
    bank = ThrusterBank(DATA, order)
    n_ref = np.linspace(-0.8 * DATA.max_rpm_rev, 0.8 * DATA.max_rpm_fwd, 8)
    h = 0.01
    for k in range(1, 21):
        tau = bank.step(h, n_ref)
        t = k * h
        if order == 1:
            unit = 1.0 - np.exp(-t / DATA.tau)
        else:
            zeta, wn = DATA.zeta, DATA.wn
            wd = wn * np.sqrt(1.0 - zeta ** 2)
            decay = np.exp(-zeta * wn * t)
            unit = 1.0 - decay * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta ** 2) * np.sin(wd * t))
        np.testing.assert_allclose(bank.n, n_ref * unit, rtol=1e-11, atol=1e-9)
    np.testing.assert_array_equal(bank.f, DATA.characteristic.thrust(bank.n))
    np.testing.assert_allclose(tau, DATA.B @ bank.f, rtol=1e-15, atol=1e-15)
    assert not bank.saturated.any() and not bank.time_saturated.any()


def test_bank_saturates_the_reference_and_reports_it():
    bank = ThrusterBank(DATA)
    n_ref = np.array([5000.0, -5000.0, DATA.max_rpm_fwd, -DATA.max_rpm_rev, 100.0, -100.0, 0.0, 3000.0])
    h = 0.01
    for _ in range(50):
        bank.step(h, n_ref)
    expected = np.array([True, True, True, True, False, False, False, False])
    np.testing.assert_array_equal(bank.saturated, expected)
    np.testing.assert_allclose(bank.time_saturated, 0.5 * expected, rtol=1e-12)
    np.testing.assert_allclose(bank.n[:4], [DATA.max_rpm_fwd, -DATA.max_rpm_rev] * 2, rtol=1e-6)
    bank.step(h, np.zeros(8))
    assert not bank.saturated.any()
    np.testing.assert_allclose(bank.time_saturated, 0.5 * expected, rtol=1e-12)   # cumulative, no reset
