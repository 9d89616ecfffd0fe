"""A unit that fails mid-run: clear message with unit and time, results kept and marked incomplete."""
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cosim import build, catalog
from cosim.build import build_unit
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system
from cosim.units import FmuUnit
from conftest import ROOT, write_scenario

PITCH_OVER = """\
step: 0.05
stop: 30.0
units:
  vehicle:
    builtin: vehicle
    inputs: {tau_M: 8.0}
output: {file: out.csv}
"""


@pytest.mark.parametrize("mode", ["fmu", "in-process"])
def test_vehicle_pitching_over_stops_with_a_clear_error(tmp_path, fmu_dir, mode):
    path = write_scenario(tmp_path, PITCH_OVER)
    system = build_system(load(path), mode=mode, fmu_dir=fmu_dir)
    result = run_system(system, tmp_path / "out.csv")
    assert not result.complete
    message = str(result.error)
    assert "unit 'vehicle'" in message and "theta" in message and "85" in message
    assert 0 < result.simulated < 30.0
    assert not (tmp_path / "out.csv").exists()
    header = (tmp_path / "out.incomplete.csv").read_text().splitlines()
    assert len(header) == len(result.rows) + 1 > 2
    meta = json.loads((tmp_path / "out.incomplete.meta.json").read_text())
    assert meta["complete"] is False and "theta" in meta["error"]


def test_cli_exit_code_and_message_on_a_failed_run(tmp_path):
    path = write_scenario(tmp_path, PITCH_OVER.replace("out.csv", str(tmp_path / "cli.csv")))
    earlier = tmp_path / "cli.csv"                       # a complete result of an earlier run: left as it was
    earlier.write_text("time\n0.0\n")
    proc = subprocess.run([sys.executable, "-m", "cosim", "run", str(path), "--in-process"],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert "the run stopped at t = " in proc.stderr and "marked incomplete" in proc.stderr
    assert f"{earlier}, the complete result of an earlier run, is kept as it was" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert (tmp_path / "cli.incomplete.csv").exists() and earlier.read_text() == "time\n0.0\n"


def test_rebuilt_fmu_runs_its_new_code_beside_the_old_one(tmp_path, monkeypatch):
    """A changed unit gets a new bundle name, so old and new builds coexist in one process."""
    root = tmp_path / "fmus"
    shutil.copytree(catalog.FMUS_ROOT, root, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(catalog, "FMUS_ROOT", root)
    monkeypatch.setattr(build, "FMUS_ROOT", root)
    old = build_unit("vehicle", tmp_path / "old").path
    slave = root / "vehicle" / "slave.py"
    slave.write_text(slave.read_text().replace("self.model.step(step_size, self.tau,",
                                               "self.model.step(step_size, 2.0 * self.tau,"))
    new = build_unit("vehicle", tmp_path / "new").path
    surge = []
    for path in (old, new, old):
        unit = FmuUnit("vehicle", path)
        unit.setup(0.0, 1.0)
        unit.enter_initialization()
        unit.exit_initialization()
        unit.set_values([unit.variables["tau_X"].vr], [5.0])
        unit.do_step(0.0, 0.1)
        surge.append(unit.get_real([unit.variables["u"].vr])[0])
        unit.terminate()
    assert surge[0] == surge[2]
    np.testing.assert_allclose(surge[1], 2.0 * surge[0], rtol=0.02)


FAULTY = """\
step: 0.1
stop: 2.0
units:
  faulty:
    fmu: {fmu}
    parameters: {{mode: {mode}, fail_at: 1.0}}
  gain:
    fmu: {gain}
connections:
  - faulty.y -> gain.u
output: {{file: {out}}}
"""


@pytest.mark.parametrize("mode, expected", [
    (1, "the faulty unit refuses this step"),
    (2, "the faulty unit raised on purpose"),
    (3, "y = nan is not finite"),
])
def test_a_third_party_unit_failing_mid_run(tmp_path, third_party_fmus, mode, expected):
    out = tmp_path / "faulty.csv"
    path = write_scenario(tmp_path, FAULTY.format(fmu=third_party_fmus["tp_faulty"], mode=mode,
                                                  gain=third_party_fmus["tp_gain"], out=out))
    proc = subprocess.run([sys.executable, "-m", "cosim", "run", str(path)], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert expected in proc.stderr and "unit 'faulty'" in proc.stderr
    assert "t = 1" in proc.stderr                                  # the time of the failure
    rows = (tmp_path / "faulty.incomplete.csv").read_text().splitlines()
    assert rows[0] == "time,faulty.y,gain.y" and len(rows) == 1 + 11  # t = 0 .. 1.0 were recorded
    meta = json.loads((tmp_path / "faulty.incomplete.meta.json").read_text())
    assert meta["complete"] is False and expected in meta["error"]


def test_an_fmu_freed_at_the_end_of_a_run_refuses_every_later_call_instead_of_calling_freed_memory(fmu_dir):
    """The master's fast readers and writers hold the FMU's C functions and component: after terminate
    (fmi2FreeInstance) a call through them would run on freed memory. They raise a UnitError instead."""
    from cosim.build import fmu_path
    from cosim.catalog import CATALOG
    from cosim.units import FmuUnit
    from cosim.units.base import UnitError

    unit = FmuUnit("vehicle", fmu_path(CATALOG["vehicle"], fmu_dir))
    unit.setup(0.0, 1.0)
    unit.enter_initialization()
    unit.exit_initialization()
    vrs = [unit.variables["z"].vr]
    read, write = unit.real_reader(vrs), unit.real_writer([unit.variables["tau_Z"].vr])
    get = unit.getter("Real")
    assert read().shape == (1,)
    unit.terminate()
    for call in (read, lambda: write(np.array([1.0])), lambda: get(vrs), lambda: unit.do_step(0.0, 0.01)):
        with pytest.raises(UnitError, match="already freed"):
            call()


RELEASE_SCRIPT = """
import ctypes, os, sys
sys.path.insert(0, sys.argv[1])
from cosim.units import FmuUnit
from cosim.units import fmu

def run(name):
    unit = FmuUnit(name, sys.argv[2])
    unit.setup(0.0, 1.0)
    unit.enter_initialization()
    unit.exit_initialization()
    unit.do_step(0.0, 0.1)
    unit.terminate()

run("gain")
(path,) = fmu._PYTHONFMU_LIBRARIES
ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_NOW)   # OSError if it were unloaded
fmu._release_pythonfmu_states()
run("gain_again")                                      # the library makes its state again
print("ok")
"""


def test_a_pythonfmu_library_outlives_its_instance_and_its_state_is_released_before_exit(third_party_fmus):
    """pythonfmu 0.7's library stays loaded after fmi2FreeInstance (so its destructor, which resets a
    C++ static the exit handlers have already destroyed, runs at exit on freed memory: the "corrupted
    double-linked list" of issue 17). The master records every such library and releases its state
    from Python's atexit; that release is safe while the process goes on: a later instance works."""
    proc = subprocess.run([sys.executable, "-c", RELEASE_SCRIPT, str(ROOT), str(third_party_fmus["tp_gain"])],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr
