"""The compiled kernels of eqs (19)-(31) (fmus/common/jit.py) against the numpy evaluation of the same source.

Each kernel is compared with its own Python function (`py_func`) on random inputs; the composed steps of
both controllers, with every robustness option, with the whole controller evaluated as numpy code
(UVMS_NO_JIT=1, in a child process).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fmus.common.kinematics import J, J_inv, J_inv_dot, jacobians  # noqa: E402
from fmus.controller import AdaptiveController  # noqa: E402
from fmus.controller.adaptive import LAWS_SIZE, adaptive_law, law_parts  # noqa: E402
from fmus.controller.bias import bias_terms  # noqa: E402
from fmus.controller.regressors import CORIOLIS_PATTERNS, restoring_regressors  # noqa: E402
from fmus.controller.robust import dead_zone_weights, sign_mask  # noqa: E402
from fmus.controller.tracking import tracking, tracking_arrays  # noqa: E402
from conftest import close, numpy_and_compiled  # noqa: E402

compiled = pytest.mark.skipif(not hasattr(tracking, "py_func"), reason="numba not installed or UVMS_NO_JIT set")


def same(a, b):
    """close() over nested tuples of results."""
    if isinstance(b, tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return close(a, b)


def inputs(n=60, seed=5):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-4, 4), rng.uniform(-1.4, 1.4), rng.uniform(-4, 4)]
        yield rng, eta, rng.normal(0, 0.5, 6), eta + rng.normal(0, 1.5, 6), rng.normal(0, 0.5, 6), \
            rng.normal(0, 0.5, 6)


def outputs(f, args):
    """Call f on copies of args; its results are what it returns and every array it writes into."""
    args = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
    result = f(*args)
    return tuple(a for a in args if isinstance(a, np.ndarray)) + (() if result is None else (result,))


def packed_laws(U, U0, b, gamma, bias_gamma, pattern):
    """A `laws` array of adaptive_law holding these (its rates, norms and outputs zero)."""
    laws = np.zeros(LAWS_SIZE)
    parts = law_parts.py_func(laws)
    for index, value in ((0, U), (2, U0), (4, b), (8, gamma), (9, bias_gamma), (10, pattern)):
        parts[index][...] = value
    return laws


@compiled
def test_each_kernel_equals_its_numpy_evaluation():
    for rng, eta, nu, eta_r, eta_r_dot, eta_r_ddot in inputs():
        A = rng.normal(size=(6, 6))
        K_p, K_v = A @ A.T, np.diag(rng.uniform(1, 60, 6))
        U, U0 = rng.normal(size=(2, 16, 6, 6))
        b, nu_tilde, d, weights = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6), rng.uniform(0, 1, 6)
        gamma, bias_gamma = rng.uniform(0, 5000, (16, 6)), rng.uniform(0, 100, 6)
        width = np.where(rng.uniform(size=6) < 0.3, 0.0, rng.uniform(0, 1, 6))
        cases = [(jacobians, (eta, rng.normal(size=6), False, np.empty((3, 6, 6)))),
                 (jacobians, (eta, nu, True, np.empty((3, 6, 6)))),
                 (tracking, (eta, nu, eta_r, eta_r_dot, eta_r_ddot, K_p, K_v) + tracking_arrays()),
                 (restoring_regressors, (eta, np.empty((2, 6)))),
                 (bias_terms, (eta, b, nu_tilde, np.empty(6), np.empty(6))),
                 (dead_zone_weights, (nu_tilde, width, np.empty(6)))]
        for pattern in CORIOLIS_PATTERNS.values():
            for decay, signed in ((1.0, np.zeros((16, 6, 6), dtype=bool)), (0.999, sign_mask())):
                for advance in (False, True):
                    laws, rows = packed_laws(U, U0, b, gamma, bias_gamma, pattern), np.zeros((8, 6))
                    rows[1], rows[2] = nu_tilde, d
                    cases.append((adaptive_law, (laws, signed, rows, nu, eta, weights, 0.01, decay, advance)))
        for f, args in cases:
            assert same(outputs(f, args), outputs(f.py_func, args)), f.__name__


def test_the_kernels_write_what_their_wrappers_and_the_controller_state_say():
    """J, J_inv, J_inv_dot are slices of jacobians' output; a step of adaptive_law leaves U, b and the norms
    consistent; dead_zone_weights gives 0 inside the zone and 1 - width/|e| outside."""
    rng = np.random.default_rng(2)
    eta, rate = rng.uniform(-1, 1, 6), rng.normal(size=6)
    out = np.empty((3, 6, 6))
    jacobians(eta, rate, False, out)
    assert np.array_equal(out[0], J(eta)) and np.array_equal(out[1], J_inv(eta))
    assert np.array_equal(out[2], J_inv_dot(eta, rate))
    np.testing.assert_allclose(out[0] @ out[1], np.eye(6), atol=1e-14)
    jacobians(eta, rate, True, out)                      # along eta_dot = J(eta) nu
    np.testing.assert_allclose(out[2], J_inv_dot(eta, J(eta) @ rate), rtol=1e-14, atol=1e-14)
    ctrl = AdaptiveController(U0=rng.normal(size=(16, 6, 6)) * (np.arange(16) != 13)[:, None, None]
                              * (np.arange(16) != 14)[:, None, None], bias_gammas=10.0)
    ctrl.step(0.01, eta, rng.normal(size=6), eta + 0.1, rng.normal(size=6), rng.normal(size=6))
    np.testing.assert_allclose(ctrl.u_norms, np.linalg.norm(ctrl.U, axis=(1, 2)), rtol=1e-15)
    weights = np.empty(6)
    dead_zone_weights(np.array([0.0, 0.005, -0.01, 0.02, -1.0, 0.0]),
                      np.array([0.01, 0.01, 0.01, 0.01, 0.01, 0.0]), weights)
    np.testing.assert_allclose(weights, [0.0, 0.0, 0.0, 0.5, 0.99, 0.0])


@compiled
def test_the_controllers_equal_the_controllers_evaluated_as_numpy_code():
    """200 steps of the adaptive controller (plain, with every option, with the printed eq-26 pattern) and
    of the PID on random inputs: F_t, the errors, d and the states, compiled against UVMS_NO_JIT=1."""
    script = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from fmus.controller import AdaptiveController, PIDController
options = dict(latency=[0.1, 0.1, 0.1, 0.05, 0.05, 0.05], leakage=0.1, dead_zone=0.004, dead_zone_bandwidth=0.5,
               filter_bandwidth=20.0, bias_gammas=50.0, projection=True)
controllers = [AdaptiveController(), AdaptiveController(**options), AdaptiveController(coriolis_pattern="eq26"),
               PIDController()]
rng = np.random.default_rng(3)
out = []
for _ in range(200):
    eta = np.r_[rng.normal(size=3), rng.uniform(-0.6, 0.6, 3)]
    args = (eta, rng.normal(0, 0.5, 6), eta + rng.normal(0, 0.2, 6), rng.normal(0, 0.5, 6), rng.normal(0, 0.5, 6),
            rng.normal(size=6))
    for ctrl in controllers:
        out.append(ctrl.step(0.01, *args).tolist() + ctrl.eta_tilde.tolist() + ctrl.nu_tilde.tolist())
for ctrl in controllers[:3]:
    out.append(ctrl.U.ravel().tolist() + ctrl.bias.tolist() + ctrl.d.tolist())
out.append(controllers[3].integral.tolist())
print(json.dumps(out))
"""
    reference, fast = numpy_and_compiled(script)
    assert len(reference) == len(fast)
    for ref, value in zip(reference, fast):
        assert close(value, ref)
