"""Bad scenarios give one clear message naming file, line and key, never a traceback."""
import subprocess
import sys

import pytest

from cosim.errors import CosimError
from cosim.scenario import load
from cosim.system import build_system
from conftest import ROOT, write_scenario

GOOD = """\
step: 0.01
stop: 1.0
units:
  vehicle:
    builtin: vehicle
    inputs: {tau_X: 1.0}
events:
  - {at: 0.5, set: vehicle.payload_mass, value: 1.0}
"""


def error_of(tmp_path, text):
    path = write_scenario(tmp_path, text)
    with pytest.raises(CosimError) as info:
        build_system(load(path), mode="in-process")
    return str(info.value)


@pytest.mark.parametrize("old, new, expected", [
    ("builtin: vehicle", "builtin: vehicel", ":5: units.vehicle.builtin: unknown built-in unit 'vehicel'"),
    ("tau_X: 1.0", "tau_Q: 1.0", ":6: units.vehicle.inputs.tau_Q: unit 'vehicle' has no variable 'tau_Q'"),
    ("tau_X: 1.0", "tau_X: fast", ":6: units.vehicle.inputs.tau_X: tau_X is a Real variable; 'fast' does not fit"),
    ("inputs: {tau_X: 1.0}", "parameters: {tau_X: 1.0}", "vehicle.tau_X is an input, not a parameter"),
    ("step: 0.01", "step: -0.01", ":1: step: Input should be greater than 0"),
    ("stop: 1.0", "stop: 0.0", "stop (0.0) must be after start (0.0)"),
    ("at: 0.5", "at: 3.0", ":8: events.0.at: event time 3.0 s is outside the run"),
    ("at: 0.5", "at: 0.505", "is not on the step grid"),
    ("set: vehicle.payload_mass", "set: boat.payload_mass", ":8: events.0.set: unknown unit 'boat'"),
    ("stop: 1.0", "stop: [1.0", "YAML syntax error"),
])
def test_scenario_error_messages(tmp_path, old, new, expected):
    assert old in GOOD
    assert expected in error_of(tmp_path, GOOD.replace(old, new))


def test_unknown_variable_suggests_the_close_name(tmp_path):
    message = error_of(tmp_path, GOOD.replace("tau_X: 1.0", "tau_x: 1.0"))
    assert "did you mean 'tau_X'" in message


def test_cli_prints_one_message_and_exits_nonzero(tmp_path):
    path = write_scenario(tmp_path, GOOD.replace("builtin: vehicle", "builtin: vehicel"))
    proc = subprocess.run([sys.executable, "-m", "cosim", "run", str(path), "--in-process"],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"error: {path}:5: units.vehicle.builtin: unknown built-in unit")
    assert "Traceback" not in proc.stderr
