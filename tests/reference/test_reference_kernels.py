"""The compiled kernels of the reference path (section 3.4) against the numpy evaluation of the same
source (fmus/common/jit.py): each kernel against its `py_func` on random times, SamplingPath.evaluate
against UVMS_NO_JIT=1 in a child process."""
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fmus.reference.model import PRESETS, SamplingPath, path_point, smooth_step  # noqa: E402
from conftest import close, numpy_and_compiled  # noqa: E402

compiled = pytest.mark.skipif(not hasattr(path_point, "py_func"), reason="numba not installed or UVMS_NO_JIT set")


@compiled
def test_each_kernel_equals_its_numpy_evaluation():
    rng = np.random.default_rng(7)
    path = SamplingPath(start=(1.0, -2.0, 3.0), heading=0.7, turn_angle=-2.0)
    for t in np.r_[rng.uniform(-10.0, path.end_time + 10.0, 300), path.joint_times]:
        tau = (t - 60.0) / 40.0
        assert close(smooth_step(tau), smooth_step.py_func(tau))
        fast, reference = np.empty((3, 6)), np.empty((3, 6))
        args = (t, path.eta0, path._t0, path._T, path._A)
        path_point(*args, fast)
        path_point.py_func(*args, reference)
        for a, b in zip(fast, reference):
            assert close(a, b), t


@compiled
def test_evaluate_equals_the_path_evaluated_as_numpy_code():
    script = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from fmus.reference.model import SamplingPath
paths = [SamplingPath.from_preset(name) for name in sys.argv[2:]]
print(json.dumps([[p.evaluate(t).tolist() for t in np.arange(-1.0, p.end_time + 2.0, 0.37)] for p in paths]))
"""

    reference, fast = numpy_and_compiled(script, *PRESETS)
    for path_fast, path_reference in zip(fast, reference):
        for fast, reference in zip(path_fast, path_reference):
            for a, b in zip(fast, reference):
                assert close(a, b)
