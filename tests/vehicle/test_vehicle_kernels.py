"""The compiled kernels of eqs (1)-(2) (fmus/common/jit.py) against the numpy evaluation of the same source.

Each equation function is compared with its own Python function (`py_func`) on random states; the
composed RK4 step with the whole model evaluated as numpy code (UVMS_NO_JIT=1, in a child process).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fmus.common import jit  # noqa: E402
from fmus.common.kinematics import R_rows, T_rows, eta_dot  # noqa: E402
from fmus.common.linalg import matvec  # noqa: E402
from fmus.vehicle.current import current_kernel  # noqa: E402
from fmus.vehicle.equations import C_a, C_b, D_q, D_q_terms_into, F_b, body_parts, quadratic_terms  # noqa: E402
from fmus.vehicle.model import VehicleModel  # noqa: E402
from fmus.vehicle.parameters import VehicleParameters  # noqa: E402
from conftest import close, numpy_and_compiled  # noqa: E402

compiled = pytest.mark.skipif(not hasattr(C_b, "py_func"), reason="numba not installed or UVMS_NO_JIT set")


def states(n=100, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-1.2, 1.2, 3)]
        yield eta, rng.normal(0, 0.5, 6), rng.normal(0, 20, 6)


@compiled
def test_each_equation_kernel_equals_its_numpy_evaluation():
    params = VehicleParameters.from_yaml()
    model = VehicleModel(params)
    m, r_G, I_O, W, W_w, r_B, M_a, D_l, D_qm, M_inv = body_parts(model.body)
    for eta, nu, _ in states():
        cases = [(C_b, (nu, m, r_G, I_O)), (C_a, (nu, M_a)), (D_q, (np.abs(nu), D_qm)),
                 (F_b, (eta, W, W_w, r_G, r_B)), (eta_dot, (eta, nu)), (matvec, (M_a, nu)),
                 (R_rows, (eta[3], eta[4], eta[5])), (T_rows, (eta[3], eta[4])),
                 (current_kernel, (eta, nu, np.array([0.1, -0.2, 0.05]), np.array([0.01, 0.0, -0.02]), 0.003))]
        for f, args in cases:
            assert close(f(*args), f.py_func(*args)), f.__name__


def test_the_sparse_quadratic_damping_is_the_dense_one_bit_for_bit():
    """D_q_terms_into, which adds only D_q's non-zero entries (the RK4 step's form), equals D_q (all 216)
    exactly, for tensors from the default's 6 non-zero entries to dense ones of either sign, at speeds
    with zero and subnormal entries."""
    rng = np.random.default_rng(11)
    default = VehicleParameters.from_yaml().D_q
    tensors = [default] + [rng.normal(0, 50, (6, 6, 6)) * (rng.random((6, 6, 6)) < density)
                           for density in (0.05, 0.3, 1.0)]
    for D in tensors:
        terms = quadratic_terms(D)
        assert len(terms) == np.count_nonzero(D)
        for _, nu, _ in states(40):
            nu[rng.random(6) < 0.3] = 0.0
            nu[rng.random(6) < 0.1] = 1e-310                 # subnormal speeds
            sparse = np.empty((6, 6))
            D_q_terms_into(nu, D, terms, sparse)
            dense = D_q(np.abs(nu), D)
            assert np.array_equal(sparse.view(np.int64), dense.view(np.int64))   # every bit, signs of zero too


@compiled
def test_composed_kernels_equal_the_model_evaluated_as_numpy_code():
    """nu_dot (eq 1) and VehicleModel.step (RK4 of eqs 1-2, in still water and in a current) compiled,
    against UVMS_NO_JIT=1 in a child."""
    script = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from fmus.vehicle.equations import nu_dot
from fmus.vehicle.model import VehicleModel
from fmus.vehicle.parameters import VehicleParameters
rng = np.random.default_rng(3)
model = VehicleModel(VehicleParameters.from_yaml())
out = []
for _ in range(50):
    eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-1.2, 1.2, 3)]
    nu, force = rng.normal(0, 0.5, 6), rng.normal(0, 20, 6)
    model.eta, model.nu = eta.copy(), nu.copy()
    model.step(0.01, force)
    still = model.eta.tolist() + model.nu.tolist()
    model.eta, model.nu = eta.copy(), nu.copy()
    model.step(0.01, force, v_c=[0.1, -0.2, 0.05], v_c_dot=[0.01, 0.0, -0.02])
    out.append([nu_dot(eta, nu, force, model.body).tolist(), still + model.eta.tolist() + model.nu.tolist()])
print(json.dumps(out))
"""
    reference, fast = numpy_and_compiled(script)
    for (ref_nu_dot, ref_x), (nu_dot_, x) in zip(reference, fast):
        assert close(nu_dot_, ref_nu_dot) and close(x, ref_x)


def test_the_kernel_cache_is_named_by_content_not_by_path(tmp_path):
    """The same sources copied elsewhere (as an FMU is unpacked at every load) give the same digest."""
    src = ROOT / "fmus"
    for folder in ("vehicle", "common"):
        (tmp_path / folder).mkdir()
        for path in (src / folder).glob("*.py"):
            (tmp_path / folder / path.name).write_bytes(path.read_bytes())
    copy, original = tmp_path / "vehicle" / "equations.py", src / "vehicle" / "equations.py"
    assert jit.sources_digest(copy) == jit.sources_digest(original)
    (tmp_path / "common" / "linalg.py").write_text("# changed\n")
    assert jit.sources_digest(copy) != jit.sources_digest(original)
