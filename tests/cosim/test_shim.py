"""The native shim in front of pythonfmu's library in our FMUs (fmus/native/fmi2_shim.c, cosim/native.py):
Python in a host that has none, failures the user can read, no invalid read at exit."""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import vehicle_depth
from cosim import build, native
from cosim.catalog import CATALOG
from cosim.errors import CosimError

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"
ROOT = Path(__file__).resolve().parent.parent.parent
VALGRIND = ["valgrind", "--error-exitcode=99", "--leak-check=no", f"--suppressions={FIXTURES / 'valgrind.supp'}"]
CLEAN_ENV = {"PATH": os.environ["PATH"], "HOME": os.environ.get("HOME", "/tmp")}
needs_cc = pytest.mark.skipif(native.compiler() is None, reason="needs a C compiler for the C host")
needs_valgrind = pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")

# A Python process that instantiates an FMU through fmpy with debug logging off, logs every message it
# receives as JSON lines on stdout, and runs `steps` steps (of 0.1 s) if the instance exists.
FMPY_CHILD = r"""
import json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE
from fmpy import calloc, free
path, steps, parameters = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3])
md = read_model_description(path)
def log(env, name, status, category, message):
    print(json.dumps({"status": status, "message": message.decode()}), flush=True)
callbacks = fmi2CallbackFunctions(logger=fmi2CallbackLoggerTYPE(log), allocateMemory=fmi2CallbackAllocateMemoryTYPE(calloc),
                                  freeMemory=fmi2CallbackFreeMemoryTYPE(free))
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier)
try:
    fmu.instantiate(callbacks=callbacks, loggingOn=False)
except Exception as exc:
    print(json.dumps({"raised": str(exc)}), flush=True)
    sys.exit(0)
vrs = {v.name: v for v in md.modelVariables}
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
for name, value in parameters.items():
    (fmu.setInteger if vrs[name].type == "Integer" else fmu.setReal)([vrs[name].valueReference], [value])
fmu.exitInitializationMode()
try:
    for k in range(steps):
        fmu.doStep(currentCommunicationPoint=0.1 * k, communicationStepSize=0.1)
except Exception as exc:
    print(json.dumps({"raised": str(exc)}), flush=True)
"""


def _fmpy_child(path, steps=0, parameters=None):
    run = subprocess.run([sys.executable, "-c", FMPY_CHILD, str(path), str(steps), json.dumps(parameters or {})],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")], run.stderr


def _without(fmu, tmp_path, predicate):
    """A copy of `fmu` without the archive members `predicate` selects."""
    out = tmp_path / fmu.name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if not predicate(item.filename):
                dst.writestr(item, src.read(item))
    return out


def test_the_prebuilt_shim_was_built_from_the_current_source():
    """Nobody edits fmi2_shim.c without refreshing the prebuilt copy (`python -m cosim.native`)."""
    assert native.PREBUILT.is_file()
    assert native.PREBUILT_SOURCE_HASH.read_text().strip() == native.source_digest()


def test_without_a_compiler_the_build_takes_the_prebuilt_and_refuses_a_stale_one(tmp_path, monkeypatch):
    monkeypatch.setattr(native, "compiler", lambda: None)
    assert native.shim_library(tmp_path / "fmus") == native.PREBUILT
    monkeypatch.setattr(native, "source_digest", lambda: "0" * 64)
    with pytest.raises(CosimError, match="no C compiler"):
        native.shim_library(tmp_path / "fmus")


def test_our_fmu_has_the_shim_in_front_of_pythonfmu_and_records_its_python(fmu_dir):
    import pythonfmu
    with zipfile.ZipFile(build.fmu_path(CATALOG["vehicle"], fmu_dir)) as archive:
        names = archive.namelist()
        config = dict(line.split("=", 1) for line in archive.read(native.CONFIG).decode().splitlines())
        shim = archive.read("binaries/linux64/Vehicle.so")
        inner = archive.read("binaries/linux64/Vehicle_pythonfmu.so")
    original = Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
    assert inner == original.read_bytes()
    assert shim == native.shim_library(fmu_dir).read_bytes()
    assert not [n for n in names if n.startswith("binaries/win64/")]
    assert config["version"] == f"{sys.version_info.major}.{sys.version_info.minor}"
    assert config["base_prefix"] == sys.base_prefix and Path(config["libpython"]).is_file()


def test_a_failed_instantiate_says_its_cause_and_fix_at_error_to_the_logger_and_on_stderr(fmu_dir, tmp_path):
    broken = _without(build.fmu_path(CATALOG["vehicle"], fmu_dir), tmp_path, lambda n: n.endswith("/vehicle/slave.py"))
    messages, stderr = _fmpy_child(broken)
    errors = [m["message"] for m in messages if m.get("status") == 3]
    assert messages[-1] == {"raised": "Failed to instantiate model"}
    assert len(errors) == 1
    assert "the Vehicle FMU could not be instantiated" in errors[0]
    assert "No module named" in errors[0] and "vehicle.slave" in errors[0]          # the cause
    assert "Fix: extract the FMU again, or rebuild it with `python -m cosim build`" in errors[0]
    assert errors[0] in stderr


def test_fmpy_simulate_on_the_command_line_prints_the_cause(fmu_dir, tmp_path):
    broken = _without(build.fmu_path(CATALOG["vehicle"], fmu_dir), tmp_path, lambda n: n.endswith("/vehicle/slave.py"))
    run = subprocess.run([sys.executable, "-m", "fmpy.cli", "simulate", str(broken)], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode != 0
    assert "[ERROR] the Vehicle FMU could not be instantiated" in run.stdout
    assert "No module named" in run.stdout and "rebuild it" in run.stdout


def test_missing_resources_are_reported_before_pythonfmu_runs(fmu_dir, tmp_path):
    for member, said in (("resources/slavemodule.txt", "slavemodule.txt is missing"),
                         ("_fmu.py", "its entry script")):
        broken = _without(build.fmu_path(CATALOG["reference"], fmu_dir), tmp_path, lambda n, m=member: n.endswith(m))
        messages, stderr = _fmpy_child(broken)
        errors = [m["message"] for m in messages if m.get("status") == 3]
        assert len(errors) == 1 and said in errors[0] and "rebuild it" in errors[0], errors
        broken.unlink()


def test_a_do_step_error_reaches_the_host_logger_with_logging_off(tmp_path):
    from pythonfmu.builder import FmuBuilder
    plain = Path(FmuBuilder.build_FMU(FIXTURES / "tp_faulty.py", dest=tmp_path))
    shimmed = tmp_path / "shimmed" / plain.name
    shimmed.parent.mkdir()
    shutil.copy2(plain, shimmed)
    native.add_shim(shimmed, tmp_path / "fmus")
    for path, expected in ((plain, []), (shimmed, ["the faulty unit raised on purpose"])):
        messages, _ = _fmpy_child(path, steps=10, parameters={"mode": 2})
        said = [m["message"] for m in messages if m.get("status", 0) >= 3]
        assert [e for e in expected if any(e in m for m in said)] == expected, (path, messages)
        assert bool(said) == bool(expected)
        assert messages[-1]["raised"].startswith("fmi2DoStep failed")


def _c_host(tmp_path):
    host = tmp_path / "fmi_host"
    subprocess.run([native.compiler(), "-o", str(host), str(FIXTURES / "fmi_host.c"), "-ldl"], check=True)
    return host


def _vehicle_args(host, fmu_dir, tmp_path, steps=20):
    from fmpy import read_model_description
    path = build.fmu_path(CATALOG["vehicle"], fmu_dir)
    folder = tmp_path / "vehicle"
    zipfile.ZipFile(path).extractall(folder)
    md = read_model_description(str(path))
    vr = next(v.valueReference for v in md.modelVariables if v.name == "z")
    return [str(host), str(folder / "binaries" / "linux64" / "Vehicle.so"), md.guid,
            (folder / "resources").as_uri(), str(vr), str(steps), "0.01"]


@needs_cc
def test_a_c_host_runs_our_vehicle_fmu_with_no_python_environment_and_exits_0(fmu_dir, tmp_path):
    args = _vehicle_args(_c_host(tmp_path), fmu_dir, tmp_path)
    run = subprocess.run(args, env=CLEAN_ENV, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) == vehicle_depth(20, 0.01)


@needs_cc
def test_a_c_host_whose_python_lacks_numpy_is_told_to_pip_install_numpy(fmu_dir, tmp_path):
    fake = tmp_path / "no_numpy"
    fake.mkdir()
    (fake / "numpy.py").write_text("raise ModuleNotFoundError(\"No module named 'numpy'\", name='numpy')\n")
    args = _vehicle_args(_c_host(tmp_path), fmu_dir, tmp_path)
    run = subprocess.run(args, env={**CLEAN_ENV, "PYTHONPATH": str(fake)}, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 11                                  # fmi2Instantiate returned NULL
    assert run.stderr.count("log host [3]: ") == 1                # one fmi2Error message, then stderr's copy
    logged, _, printed = run.stderr.partition("log host [3]: ")[2].partition("[host] error: ")
    for text in (logged, printed):
        assert text.startswith("the Vehicle FMU could not be instantiated")
        assert "the Vehicle FMU needs the package numpy" in text
        assert "Fix: `pip install numpy` into the Python that runs the FMU, Python 3." in text


@needs_cc
def test_a_c_host_is_told_which_libpython_paths_it_tried(fmu_dir, tmp_path):
    args = _vehicle_args(_c_host(tmp_path), fmu_dir, tmp_path)
    run = subprocess.run(args, env={**CLEAN_ENV, "UVMS_LIBPYTHON": str(tmp_path / "libpython-nowhere.so")},
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 11
    assert f"no shared libpython was found: tried {tmp_path / 'libpython-nowhere.so'}" in run.stderr
    assert "set UVMS_LIBPYTHON" in run.stderr


@needs_cc
@needs_valgrind
def test_under_valgrind_a_c_host_of_our_vehicle_fmu_exits_without_an_invalid_read(fmu_dir, tmp_path):
    """The kernels run as numpy code (UVMS_NO_JIT): numba's compiler under valgrind takes minutes, and the
    exit is what is checked. Without the shim: an invalid read in finalizePythonInterpreter (docs/fmu-build.md)."""
    args = _vehicle_args(_c_host(tmp_path), fmu_dir, tmp_path, steps=1)
    run = subprocess.run(VALGRIND + args, env={**CLEAN_ENV, "UVMS_NO_JIT": "1"}, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors" in run.stderr


@needs_valgrind
def test_under_valgrind_fmpy_with_three_of_our_fmus_exits_without_an_invalid_read(fmu_dir):
    fmus = [str(build.fmu_path(CATALOG[n], fmu_dir)) for n in ("vehicle", "thrusters", "controller")]
    run = subprocess.run(VALGRIND + [sys.executable, str(ROOT / "scripts" / "exit_check.py"), "--child", "fmpy", *fmus],
                         env={**os.environ, "UVMS_NO_JIT": "1"}, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors" in run.stderr


def test_a_host_python_of_another_version_than_the_builds_is_warned_about_once(fmu_dir, tmp_path):
    source = build.fmu_path(CATALOG["reference"], fmu_dir)
    other = tmp_path / source.name
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(other, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == native.CONFIG:
                data = data.replace(f"version={sys.version_info.major}.{sys.version_info.minor}\n".encode(),
                                    b"version=3.99\n")
            dst.writestr(item, data)
    messages, _ = _fmpy_child(other, steps=2)
    warnings = [m["message"] for m in messages if m.get("status") == 1]
    assert len(warnings) == 1 and "was built for Python 3.99" in warnings[0]
    assert not [m for m in messages if "raised" in m]                 # a warning, not a failure


@needs_cc
def test_a_c_host_with_a_pythonhome_without_a_standard_library_gets_an_error_not_an_abort(fmu_dir, tmp_path):
    args = _vehicle_args(_c_host(tmp_path), fmu_dir, tmp_path)
    run = subprocess.run(args, env={**CLEAN_ENV, "PYTHONHOME": str(tmp_path)}, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 11
    assert f"PYTHONHOME={tmp_path} holds no standard library" in run.stderr
    assert "Fix: set PYTHONHOME to the prefix of that Python" in run.stderr
