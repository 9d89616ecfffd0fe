"""Every FMU of the catalogue in a host Python with nothing but fmpy and numpy (issue 29): a fresh virtual
environment, `pip install fmpy numpy` at this environment's versions, and in it each FMU validates with
fmpy, instantiates, steps and logs that it runs numpy kernels. Its results equal those of the same FMU in
this environment (numba's compiled kernels) to 1e-9 relative, with an absolute floor of 1e-12 (in each
variable's SI unit) for values near zero: |a - b| <= 1e-9 |b| + 1e-12."""
import json
import subprocess
import sys
import venv
from importlib.metadata import version

import numpy as np
import pytest

from conftest import FIXTURES
from cosim.build import fmu_path
from cosim.catalog import CATALOG

pytestmark = pytest.mark.slow

RTOL, ATOL = 1e-9, 1e-12
ONLY = ("fmpy", "numpy")
ABSENT = ("ruamel", "scipy", "numba", "click", "pythonfmu")   # what the FMUs must not need from the host
UNREACHABLE = ("No matching distribution", "Could not find a version", "NewConnectionError", "Network is unreachable",
               "Temporary failure in name resolution", "ConnectTimeout", "Max retries exceeded")

# start values that make each unit move (every unit steps 2 s at 10 ms: 200 steps)
STARTS = {
    "vehicle": {"tau_X": 20.0, "tau_Z": 10.0, "tau_N": 2.0, "V_c_N": 0.1, "payload_mass": 0.5},
    "vehicle_no_arm": {"tau_X": -10.0, "tau_Y": 5.0, "tau_M": 1.0, "F_c_Z": 3.0},
    "thrusters": {"n_ref_1": 2000.0, "n_ref_3": 3600.0, "n_ref_5": -1500.0, "n_ref_8": -3500.0},
    "observer": {"tau_d_X": 20.0, "tau_d_Z": -15.0, "tau_d_M": 1.0, "tau_d_N": 2.0},
    "allocator": {"tau_d_X": 20.0, "tau_d_Y": -5.0, "tau_d_Z": -15.0, "tau_d_N": 2.0},
    "controller": {"x_r": 0.5, "z_r": 1.0, "psi_r": 0.2, "z": 0.8, "u": 0.1, "z_r_dot": 0.05},
    "pid": {"x_r": 0.5, "z_r": 1.0, "psi_r": 0.2, "z": 0.8, "u": 0.1, "z_r_dot": 0.05},
    "reference": {},
    "navigation": {"preset": "bluerov2", "x_true": 1.0, "z_true": 2.0, "psi_true": 0.3, "u_true": 0.2},
    "manipulator": {"q_ref_1": 3.0, "q_ref_2": 1.2, "q_set_1": 3.0, "q_set_2": 1.2, "u": 0.1, "grip": 1.0},
    "arm_reference": {"t_deploy": 0.0},                 # the swing of joint E from t = 0
}


@pytest.fixture(scope="module")
def numpy_only_python(tmp_path_factory):
    """The interpreter of a fresh virtual environment holding only fmpy and numpy (and what fmpy needs)."""
    folder = tmp_path_factory.mktemp("fmpy_numpy_venv")
    venv.create(folder, with_pip=True)
    python = folder / "bin" / "python"
    pins = [f"{name}=={version(name)}" for name in ONLY]
    proc = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check", "-q", *pins],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        if any(sign in proc.stdout + proc.stderr for sign in UNREACHABLE):
            pytest.skip(f"pip cannot install {' '.join(pins)} from its index: {proc.stderr.strip()[-300:]}")
        pytest.fail(f"pip install {' '.join(pins)} failed:\n{proc.stderr}")
    return python


def simulate(python, cases, out_dir):
    """{model identifier: (result, report)} of running the cases with fmpy in `python`."""
    out_dir.mkdir()
    (out_dir / "cases.json").write_text(json.dumps(cases))
    proc = subprocess.run([str(python), str(FIXTURES / "fmpy_host.py"), str(out_dir / "cases.json"), str(out_dir)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = json.loads((out_dir / "report.json").read_text())
    return {name: (np.load(out_dir / f"{name}.npy"), entry) for name, entry in report.items()}


def test_every_fmu_runs_in_a_host_with_only_fmpy_and_numpy(numpy_only_python, fmu_dir, tmp_path):
    absent = subprocess.run([str(numpy_only_python), "-c", "import importlib.util as u; print([m for m in "
                             f"{ABSENT!r} if u.find_spec(m)])"], capture_output=True, text=True, check=True)
    assert absent.stdout.strip() == "[]"            # the host really lacks them
    cases = [{"fmu": str(fmu_path(CATALOG[name], fmu_dir)), "stop": 2.0, "step": 0.01, "start": STARTS[name]}
             for name in CATALOG]
    bare = simulate(numpy_only_python, cases, tmp_path / "numpy_only")
    ours = simulate(sys.executable, cases, tmp_path / "project")
    assert sorted(bare) == sorted(ours) == sorted(entry.cls for entry in CATALOG.values())
    worst = {}
    for name, (result, report) in bare.items():
        assert report["problems"] == [], name
        assert report["messages"][0][1].startswith("numba not installed in ") and "numpy kernels" in \
            report["messages"][0][1], (name, report["messages"][:2])
        assert ours[name][1]["messages"][0][1].startswith(f"numba {version('numba')}: compiled kernels"), name
        assert not [m for m in report["messages"] if m[0] >= 2], (name, report["messages"])
        reference = ours[name][0]
        assert len(result) == 201 and result.dtype == reference.dtype, name
        nonzero = 0
        for column in reference.dtype.names[1:]:
            a, b = result[column], reference[column]
            assert np.all(np.abs(a - b) <= RTOL * np.abs(b) + ATOL), (name, column, np.max(np.abs(a - b)))
            nonzero += np.any(b != 0.0)
            scale = np.maximum(np.abs(b), ATOL / RTOL)
            worst[name] = max(worst.get(name, 0.0), float(np.max(np.abs(a - b) / scale)))
        assert nonzero > 0, f"{name}: every output is zero, the comparison shows nothing"
    print("largest relative difference (values below 1e-3 counted as 1e-3):",
          ", ".join(f"{name} {value:.1e}" for name, value in sorted(worst.items())))
