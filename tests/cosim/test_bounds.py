"""Physical bounds: every unit declares FMI min/max, and the master refuses a scenario value outside them
(or a non-finite one) before the run, naming file, line, unit and variable. Inputs the scenario gives a
value are not reported as unconnected, and `*` in their names gives many at once."""
import importlib
import re
import subprocess
import sys
import zipfile

import pytest
from fmpy import read_model_description

from cosim import build
from cosim.catalog import CATALOG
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
    parameters: {n_substeps: 2}
    inputs: {tau_X: 1.0, F_c_*: 0.0, F_m_*: 0.0, M_m_*: 0.0}
events:
  - {at: 0.5, set: vehicle.payload_mass, value: 1.0}
  - {at: 0.6, ramp: vehicle.payload_mass, to: 0.5, duration: 0.2}
"""


def error_of(path, mode="in-process", **kwargs):
    with pytest.raises(CosimError) as info:
        build_system(load(path), mode=mode, **kwargs)
    return str(info.value)


@pytest.mark.parametrize("old, new, expected", [
    ("n_substeps: 2", "rho_p: -1.0", ":6: units.vehicle.parameters.rho_p: vehicle.rho_p = -1 kg/m3 is below its "
     "minimum 0 kg/m3\n  hint: give a value >= 0 kg/m3 (the range unit 'vehicle' declares for rho_p)"),
    ("n_substeps: 2", "n_substeps: 0", ":6: units.vehicle.parameters.n_substeps: vehicle.n_substeps = 0 is below "
     "its minimum 1\n  hint: give a value >= 1 (the range unit 'vehicle' declares for n_substeps)"),
    ("n_substeps: 2", "theta_max: 1.6", ":6: units.vehicle.parameters.theta_max: vehicle.theta_max = 1.6 rad is "
     "above its maximum 1.5707963267948966 rad\n  hint: give a value from 0 to 1.5707963267948966 rad (the range "
     "unit 'vehicle' declares for theta_max)"),
    ("tau_X: 1.0", "payload_mass: -0.5", ":7: units.vehicle.inputs.payload_mass: vehicle.payload_mass = -0.5 kg "
     "is below its minimum 0 kg"),
    ("value: 1.0", "value: -1", ":9: events.0.value: vehicle.payload_mass = -1 kg is below its minimum 0 kg\n"
     "  hint: give a value >= 0 kg (the range unit 'vehicle' declares for payload_mass)"),
    ("to: 0.5", "to: -0.25", ":10: events.1.to: vehicle.payload_mass = -0.25 kg is below its minimum 0 kg"),
])
def test_values_outside_the_declared_range_are_refused_at_their_line(tmp_path, old, new, expected):
    assert old in GOOD
    path = write_scenario(tmp_path, GOOD.replace(old, new))
    assert f"{path}{expected}" in error_of(path)


@pytest.mark.parametrize("old, new, expected", [
    ("n_substeps: 2", "z_0: .nan", ":6: units.vehicle.parameters.z_0: nan"),
    ("tau_X: 1.0", "tau_X: .inf", ":7: units.vehicle.inputs.tau_X: inf"),
    ("value: 1.0", "value: .nan", ":9: events.0.value: nan"),
    ("to: 0.5", "to: -.inf", ":10: events.1.to: -inf"),
    ("stop: 1.0", "stop: .inf", ":2: stop: inf"),
])
def test_non_finite_values_are_refused_at_their_line(tmp_path, old, new, expected):
    path = write_scenario(tmp_path, GOOD.replace(old, new))
    assert f"{path}{expected} is not a finite number: give a finite value" in error_of(path)


def test_the_check_command_refuses_a_negative_payload_before_the_run(tmp_path):
    path = write_scenario(tmp_path, GOOD.replace("value: 1.0", "value: -1.0"))
    proc = subprocess.run([sys.executable, "-m", "cosim", "check", str(path), "--in-process"],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"error: {path}:9: events.0.value: vehicle.payload_mass = -1 kg is below its "
                                  "minimum 0 kg\n")


@pytest.mark.parametrize("name", list(CATALOG))
def test_every_fmu_declares_the_bounds_of_its_slave(fmu_dir, name):
    entry = CATALOG[name]
    md = read_model_description(str(build.fmu_path(entry, fmu_dir)))
    declared = {v.name: (v.min, v.max) for v in md.modelVariables if v.min is not None or v.max is not None}
    module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
    bounds = getattr(module, entry.cls)(instance_name="t", resources=None).bounds()
    assert declared
    as_text = {name: tuple(None if b is None else repr(b) for b in sides) for name, sides in bounds.items()}
    assert as_text == declared


@pytest.mark.parametrize("unit, name, bounds", [
    ("vehicle", "payload_mass", (0.0, None)), ("vehicle", "m", (0.0, None)), ("vehicle", "rho", (0.0, None)),
    ("vehicle", "I_x", (0.0, None)), ("vehicle", "current_sigma", (0.0, None)),
    ("vehicle", "current_seed", (0, None)),
    ("thrusters", "T_driver", (0.0, None)), ("thrusters", "n_max_fwd", (0.0, None)),
    ("thrusters", "driver_order", (1, 2)), ("observer", "h_design", (0.0, None)),
    ("allocator", "k_fwd", (0.0, None)), ("controller", "Gamma[1,1]", (0.0, None)),
    ("controller", "design_latency[3]", (0.0, None)), ("pid", "integral_limit", (0.0, None)),
    ("reference", "approach_time", (0.0, None)), ("navigation", "rate_depth", (0.0, None)),
    ("navigation", "sigma_z", (0.0, None)), ("navigation", "latency", (0.0, None)),
])
def test_physical_bounds_of_the_units(unit, name, bounds):
    entry = CATALOG[unit]
    module = importlib.import_module(f"fmus.{entry.package}.{entry.module}")
    assert getattr(module, entry.cls)(instance_name="t", resources=None).bounds()[name] == bounds


def test_products_of_inertia_and_off_diagonal_entries_are_unbounded():
    from fmus.vehicle.slave import Vehicle
    bounds = Vehicle(instance_name="t", resources=None).bounds()
    assert "I_xz" not in bounds and "M_a[1,5]" not in bounds and bounds["M_a[5,5]"] == (0.0, None)
    assert "D_q[1,1,2]" not in bounds and bounds["D_q[6,6,6]"] == (0.0, None)


def test_the_fmu_mode_reads_the_range_from_the_model_description(tmp_path, fmu_dir):
    path = write_scenario(tmp_path, GOOD.replace("value: 1.0", "value: -1.0"))
    assert f"{path}:9: events.0.value: vehicle.payload_mass = -1 kg is below its minimum 0 kg" in \
        error_of(path, mode="fmu", fmu_dir=fmu_dir)


def _bounded_gain(fmu, target):
    """A copy of the third-party gain FMU whose modelDescription.xml declares 0 <= k <= 10."""
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(target, "w") as copy:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                data, count = re.subn(rb'(<ScalarVariable name="k"[^>]*>\s*<Real)', rb'\1 min="0" max="10"',
                                      data)
                assert count == 1
            copy.writestr(item, data)
    return target


THIRD_PARTY = """\
step: 0.1
stop: 1.0
units:
  a:
    fmu: {fmu}
    parameters: {{k: {k}}}
    inputs: {{u: 0.0}}
events:
  - {{at: 0.5, set: a.k, value: {value}}}
"""


@pytest.mark.parametrize("k, value, expected", [
    (11, 1.0, ":6: units.a.parameters.k: a.k = 11 is above its maximum 10\n  hint: give a value from 0 to 10 "
     "(the range unit 'a' declares for k)"),
    (1.0, -0.5, ":9: events.0.value: a.k = -0.5 is below its minimum 0"),
])
def test_the_range_of_a_third_party_fmu_is_checked(tmp_path, third_party_fmus, k, value, expected):
    fmu = _bounded_gain(third_party_fmus["tp_gain"], tmp_path / "bounded_gain.fmu")
    path = write_scenario(tmp_path, THIRD_PARTY.format(fmu=fmu, k=k, value=value))
    assert f"{path}{expected}" in error_of(path)


def test_a_value_within_the_range_of_a_third_party_fmu_passes(tmp_path, third_party_fmus):
    fmu = _bounded_gain(third_party_fmus["tp_gain"], tmp_path / "bounded_gain.fmu")
    system = build_system(load(write_scenario(tmp_path, THIRD_PARTY.format(fmu=fmu, k=10, value=0))),
                          mode="in-process")
    assert [(var.name, value) for var, value in system.start_values["a"]] == [("k", 10.0), ("u", 0.0)]


def test_the_slave_still_refuses_a_negative_payload_at_run_time():
    from fmus.vehicle.slave import Vehicle
    slave = Vehicle(instance_name="t", resources=None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    payload = next(vr for vr, var in slave.vars.items() if var.name == "payload_mass")
    slave.set_real([payload], [-1.0])
    assert slave.do_step(0.0, 0.01) is False
    assert "payload mass must be finite and >= 0 kg, got -1.0" in slave.log_queue[-1].msg


def test_a_pattern_gives_every_matching_input_and_a_full_name_overrides_it(tmp_path):
    text = GOOD.replace("F_c_*: 0.0", "F_c_*: 0.5, F_c_Z: 2.0")
    system = build_system(load(write_scenario(tmp_path, text)), mode="in-process")
    given = {var.name: value for var, value in system.start_values["vehicle"]}
    assert {name: given[name] for name in given if name.startswith("F_c_")} == \
        {"F_c_X": 0.5, "F_c_Y": 0.5, "F_c_Z": 2.0, "F_c_K": 0.5, "F_c_M": 0.5, "F_c_N": 0.5}
    assert system.warnings == ["unit 'vehicle': 8 unconnected input(s) keep their start values: tau_Y = 0 N, "
                               "tau_Z = 0 N, tau_K = 0 N.m, tau_M = 0 N.m, tau_N = 0 N.m, V_c_N = 0 m/s, "
                               "V_c_E = 0 m/s, V_c_D = 0 m/s"]


def test_a_pattern_matches_brackets_literally(tmp_path):
    text = "step: 0.01\nstop: 1.0\nunits:\n  c:\n    builtin: pid\n    parameters: {\"K_i[*]\": 50.0}\n"
    system = build_system(load(write_scenario(tmp_path, text)), mode="in-process")
    assert [(var.name, value) for var, value in system.start_values["c"]] == \
        [(f"K_i[{i}]", 50.0) for i in range(1, 7)]


def test_a_pattern_that_matches_no_input_is_refused(tmp_path):
    path = write_scenario(tmp_path, GOOD.replace("F_c_*", "F_x_*"))
    assert error_of(path).startswith(f"{path}:7: units.vehicle.inputs.F_x_*: no input of unit 'vehicle' matches "
                                     "'F_x_*'\n  hint: vehicle's variables are tau_X, tau_Y")


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios").glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_leave_no_input_unaccounted_for(path, tmp_path, serve):
    text = path.read_text()
    if "dcp: ../build/thrusters.dcpx" in text:         # a DCP scenario: its slave served here, on a free port
        served = serve("thrusters")
        text = text.replace("dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}").replace("port: 5555",
                                                                                     f"port: {served.port}")
        path = write_scenario(tmp_path, text, path.name)
    system = build_system(load(path), mode="in-process")
    try:
        assert system.warnings == []
    finally:
        for unit in system.units.values():
            unit.terminate()
