"""Bad scenarios give one clear message naming file, line and key, never a traceback."""
import subprocess
import zipfile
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
    ("step: 0.01", "step: -0.01", ":1: step: must be > 0, got -0.01"),
    ("stop: 1.0", "stop: 0.0", ":2: stop: stop (0.0) must be after start (0.0)"),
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


TWO = """\
step: 0.1
stop: 1.0
units:
  a: {{fmu: {gain}}}
  b: {{fmu: {gain}}}
  c: {{fmu: {source}}}
connections:
{connections}
"""


def two(tmp_path, third_party_fmus, connections):
    return TWO.format(gain=third_party_fmus["tp_gain"], source=third_party_fmus["tp_clock"],
                      connections="\n".join(f"  - {c}" for c in connections))


def test_an_input_connected_twice(tmp_path, third_party_fmus):
    message = error_of(tmp_path, two(tmp_path, third_party_fmus, ["a.y -> b.u", "c.y -> b.u"]))
    assert ":9: connections.1: input b.u is connected twice (first at" in message and ":8: connections.0" in message


def test_output_to_output(tmp_path, third_party_fmus):
    assert "b.y is an output, not an input" in error_of(tmp_path, two(tmp_path, third_party_fmus, ["a.y -> b.y"]))


def test_unconnected_inputs_are_a_warning_with_their_start_values(tmp_path, third_party_fmus):
    path = write_scenario(tmp_path, two(tmp_path, third_party_fmus, ["c.y -> b.u"]))
    system = build_system(load(path), mode="in-process")
    assert system.warnings == ["unit 'a': 1 unconnected input(s) keep their start values: u = 0"]


@pytest.mark.parametrize("content, expected", [
    (None, "does not exist"),
    (b"not a zip archive", "is not an FMU (not a ZIP archive)"),
    ("1.0", "is an FMI 1.0 FMU; this master runs FMI 2.0"),
    ("3.0", "is an FMI 3.0 FMU; this master runs FMI 2.0"),
])
def test_bad_fmu_files(tmp_path, content, expected):
    fmu = tmp_path / "unit.fmu"
    if isinstance(content, bytes):
        fmu.write_bytes(content)
    elif content is not None:
        with zipfile.ZipFile(fmu, "w") as archive:
            archive.writestr("modelDescription.xml", MODEL_DESCRIPTIONS[content])
    text = "step: 0.1\nstop: 1.0\nunits:\n  x:\n    fmu: unit.fmu\n"
    message = error_of(tmp_path, text)
    assert expected in message and ":5: units.x.fmu" in message


MODEL_DESCRIPTIONS = {
    "1.0": '<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="old" modelIdentifier="old" '
           'guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" numberOfContinuousStates="0" '
           'numberOfEventIndicators="0"><ModelVariables/></fmiModelDescription>',
    "3.0": '<?xml version="1.0"?><fmiModelDescription fmiVersion="3.0" modelName="new" '
           'instantiationToken="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"><CoSimulation modelIdentifier="new"/>'
           '<ModelVariables/><ModelStructure/></fmiModelDescription>',
}


def test_yaml_is_loaded_safely(tmp_path):
    marker = tmp_path / "pwned"
    text = GOOD + f"description: !!python/object/apply:os.system ['touch {marker}']\n"
    message = error_of(tmp_path, text)
    assert not marker.exists()
    assert ":9: description: YAML tag" in message and "is not allowed" in message


def test_fmu_archives_are_extracted_only_inside_their_folder(tmp_path):
    from cosim.units import safe_extract
    for member in ("../escaped.txt", "/tmp/absolute_escape.txt", "resources/../../up.txt"):
        archive_path = tmp_path / "evil.fmu"
        with zipfile.ZipFile(archive_path, "w") as archive:
            archive.writestr("modelDescription.xml", "<x/>")
            archive.writestr(member, "payload")
        target = tmp_path / "out"
        target.mkdir(exist_ok=True)
        with pytest.raises(CosimError, match="points outside the archive"):
            safe_extract(archive_path, target)
        assert not (tmp_path / "escaped.txt").exists() and not (tmp_path / "up.txt").exists()


def test_a_mis_indented_connection_item_is_called_an_indentation_slip(tmp_path):
    text = ("step: 0.01\nstop: 1.0\nunits:\n  reference: {builtin: reference}\n  vehicle: {builtin: vehicle}\n"
            "connections:\n"
            "  - reference.x_r -> vehicle.tau_X\n"
            "    - reference.y_r -> vehicle.tau_Y\n")   # indented deeper: YAML reads it into the line above
    message = error_of(tmp_path, text)
    assert ":7: connections.0: connection " in message and "holds 2 arrows: two list items read as one line" in message
    assert "probably an indentation slip" in message
