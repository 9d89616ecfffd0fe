"""The compiled kernels of the thrusters, the observer and the allocator (eqs 13-16, 32-41) against the
numpy evaluation of the same source (fmus/common/jit.py).

Each kernel is compared with its own Python function (`py_func`) on random inputs; the composed steps of
ThrusterObserver, ThrusterBank and StaticAllocator with the models evaluated as Python code
(UVMS_NO_JIT=1, in a child process).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fmus.common.thruster_bank import (  # noqa: E402
    driver_step, driver_step_limited, load_thruster_data, rpm_of, thrust_of)
from fmus.observer.model import ThrusterObserver, observer_step  # noqa: E402
from fmus.thrusters.model import bank_step  # noqa: E402
from conftest import close, numpy_and_compiled  # noqa: E402

compiled = pytest.mark.skipif(not hasattr(bank_step, "py_func"), reason="numba not installed or UVMS_NO_JIT set")
DATA = load_thruster_data()
K = (DATA.characteristic.k_fwd, DATA.characteristic.k_rev)
LIMITS = (-DATA.max_rpm_rev, DATA.max_rpm_fwd)


def both(f, args, written):
    """Run the kernel f and its Python function on copies of args; the arrays at positions `written`."""
    results = []
    for g in (f, f.py_func):
        copies = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        g(*copies)
        results.append([copies[i] for i in written])
    return results


def rpm_values(rng, n=8):
    """rpm references across both limits, with exact zeros and limits among them."""
    n_ref = rng.uniform(1.3 * LIMITS[0], 1.3 * LIMITS[1], n)
    n_ref[rng.integers(n)] = 0.0
    n_ref[rng.integers(n)] = LIMITS[rng.integers(2)]
    return n_ref


@compiled
@pytest.mark.parametrize("order", [1, 2])
def test_each_kernel_equals_its_numpy_evaluation(order):
    rng = np.random.default_rng(5)
    driver = DATA.driver(order)
    Phi, Gamma = driver.discretise(0.01)
    B = np.ascontiguousarray(DATA.B)
    observer = ThrusterObserver(DATA, order)
    d = observer.design(0.01)
    for _ in range(100):
        n_ref = rpm_values(rng)
        f = DATA.characteristic.thrust(n_ref)
        state = rng.normal(0.0, 1500.0, (8, order))
        wide = rng.normal(0.0, 1.0, (8, order)) * np.array([6000.0, 6.0e5])[:order]   # x_2 ~ a_1 x_1
        tau_d = rng.normal(0.0, 40.0, 6)
        for n_i, f_i in zip(n_ref, f):
            assert close(thrust_of(n_i, *K), thrust_of.py_func(n_i, *K))
            assert close(rpm_of(f_i, *K), rpm_of.py_func(f_i, *K))
        cases = [
            (driver_step, (state, Phi, Gamma, n_ref), [0]),
            # a wide state, so that rows end beyond both limits and are clamped (with the rate zeroed)
            (driver_step_limited, (wide, Phi, Gamma, n_ref, *LIMITS, driver.rate_x, driver.rate_r), [0]),
            (bank_step, (0.01, n_ref, *LIMITS, Phi, Gamma, driver.rate_x, driver.rate_r, *K, B, wide,
                         np.zeros((3, 8)), np.zeros(6), rng.uniform(0.0, 1.0, 8)), [11, 12, 13, 14]),
            (observer_step, (tau_d, observer.B_pinv, *K, *LIMITS, d.k_nhat + d.k_n_s, d.k_xhat, d.Phi,
                             d.Gamma, driver.rate_x, driver.rate_r, wide, np.zeros((4, 8))), [12, 13]),
        ]
        for kernel, args, written in cases:
            fast, reference = both(kernel, args, written)
            for a, b in zip(fast, reference):
                assert close(a, b), kernel.__name__


def test_characteristic_and_inverse_keep_any_shape_and_zero():
    C = DATA.characteristic
    n = np.linspace(-3000.0, 3000.0, 12).reshape(3, 4)
    assert C.thrust(n).shape == (3, 4) and C.rpm(C.thrust(n.T)).shape == (4, 3)
    np.testing.assert_allclose(C.rpm(C.thrust(n.T)), n.T, rtol=1e-15)
    assert C.thrust(0.0) == 0.0 and C.rpm(-0.0) == 0.0


@compiled
def test_composed_steps_equal_the_models_evaluated_as_numpy_code():
    """Observer -> thrusters and allocator -> thrusters over 300 steps of a random demand that saturates
    at times, driver orders 1 and 2, compiled against UVMS_NO_JIT=1 in a child."""
    script = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from fmus.allocator.model import StaticAllocator
from fmus.observer.model import ThrusterObserver
from fmus.thrusters.model import ThrusterBank
rng = np.random.default_rng(11)
out = []
for order in (1, 2):
    observer, allocator = ThrusterObserver(order=order), StaticAllocator()
    banks = ThrusterBank(order=order), ThrusterBank(order=order)
    for k in range(300):
        tau_d = rng.normal(0.0, 15.0 if k % 100 < 80 else 120.0, 6)
        n_ref = allocator.step(0.01, tau_d)
        banks[0].step(0.01, observer.step(0.01, tau_d))
        banks[1].step(0.01, n_ref)
        row = [observer.n_ref, observer.f_r, observer.x_hat, n_ref]
        for bank in banks:
            row += [bank.tau, bank.n, bank.f, bank.sat, bank.time_saturated]
        out.append([a.tolist() for a in row])
print(json.dumps(out))
"""

    reference, fast = numpy_and_compiled(script)
    assert max(max(row[-1]) for row in reference) > 0.0           # some thruster saturated
    for row_fast, row_reference in zip(fast, reference):
        for a, b in zip(row_fast, row_reference):                  # quantity by quantity
            assert close(a, b)
